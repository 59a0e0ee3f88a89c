//! The scene of a shot ([`crate::render::shot`]), with the files it names
//! loaded: the one place `lensbench render` and the viewer build scenes.

use std::path::Path;
use std::sync::Arc;

use super::error::FileError;
use super::image_io::load_texture;
use super::scene_ron::load_scene;
use crate::render::camera::LensCamera;
use crate::render::scene::Scene;
use crate::render::scenes::{Framing, backdrop, default_scene, flat_field};
use crate::render::shot::{SceneChoice, Shot};
use crate::render::texture::ImageTexture;

/// The last decoded backdrop photo, kept while its path stays the same
/// (edits of the lens or the view re-render without decoding it again).
#[derive(Clone, Debug, Default)]
pub struct TextureCache {
    last: Option<(Arc<Path>, Arc<ImageTexture>)>,
}

impl TextureCache {
    /// The decoded image at `path`, from the cache when it holds it.
    ///
    /// # Errors
    /// When the image cannot be read or decoded.
    pub fn get(&mut self, path: &Arc<Path>) -> Result<Arc<ImageTexture>, FileError> {
        if let Some((cached, image)) = &self.last
            && cached == path
        {
            return Ok(Arc::clone(image));
        }
        let image = Arc::new(load_texture(path)?);
        self.last = Some((Arc::clone(path), Arc::clone(&image)));
        Ok(image)
    }
}

/// The scene of `shot`, framed for `framing` (the shot's camera, or the
/// one [`Shot::framing_camera`] gives): built-in scenes and the backdrop
/// fill that camera's frame; a backdrop's distance (object plane to film)
/// is placed in the camera frame, on the focused object plane when the
/// shot names none.
///
/// # Errors
/// When a file cannot be read, or the backdrop would sit inside the lens
/// or behind it.
pub fn scene_of(shot: &Shot, framing: &LensCamera, textures: &mut TextureCache) -> Result<Scene, FileError> {
    Ok(match &shot.settings.scene {
        SceneChoice::Default => default_scene(framing),
        SceneChoice::FlatField => flat_field(),
        SceneChoice::File(path) => load_scene(path)?,
        SceneChoice::Backdrop { path, distance_m } => {
            let from_vertex_m = match distance_m {
                None => Framing::of(framing).distance_m,
                Some(d) => Shot::scene_distance_m(framing, *d).ok_or_else(|| FileError::Refused {
                    path: path.to_path_buf(),
                    reason: format!(
                        "a backdrop {d} m from the film would sit inside or behind the lens \
                         (its first vertex is {:.3} m from the film)",
                        Shot::film_to_first_vertex_m(framing)
                    ),
                })?,
            };
            backdrop(framing, textures.get(path)?, from_vertex_m)
        }
    })
}
