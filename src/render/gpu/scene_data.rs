//! A [`Scene`] as GPU buffers: objects, textures (images as linear RGB
//! texels, looked up bilinearly as on the CPU), the environment and the
//! light list.

use std::collections::HashMap;
use std::sync::Arc;

use glam::DVec3;

use super::GpuError;
use super::context::GpuContext;
use super::layout::{GpuObject, GpuTexture, SceneHeader};
use super::lens_data::{bind_group, storage, uniform};
use crate::render::scene::{Environment, Material, Scene, Shape};
use crate::render::texture::{ImageTexture, Texture};

/// The scene in the layouts of scene.wgsl.
#[derive(Clone, Debug, Default)]
pub struct SceneData {
    /// Counts and the environment.
    pub header: SceneHeader,
    /// One per scene object, in order.
    pub objects: Vec<GpuObject>,
    /// One per material texture (and the environment's).
    pub textures: Vec<GpuTexture>,
    /// Every image's texels, linear RGB, three floats each.
    pub texels: Vec<f32>,
    /// Indices of the emitters light sampling aims at.
    pub lights: Vec<u32>,
    /// The images whose texels `texels` holds, in order.
    pub images: Vec<Arc<ImageTexture>>,
}

/// A header holding only `pose` (identity without one).
fn pose_rows(pose: Option<&crate::render::pose::WorldFromCamera>) -> SceneHeader {
    let (m, t) = pose.map_or((glam::DMat3::IDENTITY, DVec3::ZERO), |p| (p.rotation, p.translation_m));
    SceneHeader {
        pose_right: v4(m.x_axis, 0.0),
        pose_up: v4(m.y_axis, 0.0),
        pose_forward: v4(m.z_axis, 0.0),
        pose_position: v4(t, 0.0),
        ..SceneHeader::default()
    }
}

fn v4(v: DVec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

impl SceneData {
    /// Gathers `scene`; an image larger than one GPU binding can hold is
    /// an error (the CPU path renders it).
    pub fn new(scene: &Scene, max_binding_bytes: u64) -> Result<Self, GpuError> {
        let mut data = Self::default();
        let mut images: HashMap<*const ImageTexture, u32> = HashMap::new();
        for (i, object) in scene.objects.iter().enumerate() {
            let (material, texture, tint, strength) = match &object.material {
                Material::Diffuse(t) => (0, Some(t), DVec3::ZERO, 0.0),
                Material::Emissive { texture, strength } => (1, Some(texture), DVec3::ZERO, *strength),
                Material::Mirror(tint) => (2, None, *tint, 0.0),
            };
            let texture = match texture {
                Some(t) => data.texture(t, &mut images),
                None => data.texture(&Texture::Constant(DVec3::ZERO), &mut images),
            };
            let area = object.shape.area();
            let light = material == 1 && area.is_finite();
            if light {
                data.lights.push(i as u32);
            }
            let (shape, a, b, c, e) = match object.shape {
                Shape::Sphere { center, radius } => (0, v4(center, radius), [0.0; 4], [0.0; 4], v4(DVec3::ZERO, area)),
                Shape::Plane { point, normal } => (1, v4(point, 0.0), v4(normal, 0.0), [0.0; 4], [0.0; 4]),
                Shape::Rect { center, u, v } => (
                    2,
                    v4(center, 0.0),
                    v4(u, u.length_squared()),
                    v4(v, v.length_squared()),
                    v4(v.cross(u).normalize(), area),
                ),
            };
            data.objects.push(GpuObject {
                shape,
                material,
                texture,
                light: u32::from(light),
                a,
                b,
                c,
                d: v4(tint, strength),
                e,
            });
        }
        let (env_kind, env_texture, env_a, env_b) = match &scene.environment {
            Environment::Constant(c) => (0, 0, v4(*c, 0.0), [0.0; 4]),
            Environment::Gradient { horizon, zenith } => (1, 0, v4(*horizon, 0.0), v4(*zenith, 0.0)),
            Environment::Image { texture, strength } => {
                let t = data.texture(texture, &mut images);
                (2, t, v4(DVec3::ZERO, *strength), [0.0; 4])
            }
        };
        data.header = SceneHeader {
            object_count: data.objects.len() as u32,
            light_count: data.lights.len() as u32,
            env_kind,
            env_texture,
            env_a,
            env_b,
            ..pose_rows(scene.pose.as_ref())
        };
        let bytes = data.texels.len() as u64 * 4;
        if bytes > max_binding_bytes {
            return Err(GpuError::Unsupported(format!(
                "the scene's images need {} MiB of texels, more than one GPU binding holds ({} MiB)",
                bytes >> 20,
                max_binding_bytes >> 20
            )));
        }
        Ok(data)
    }

    /// The index of a new texture entry for `t` (an image's texels are
    /// stored once however many materials use it).
    fn texture(&mut self, t: &Texture, images: &mut HashMap<*const ImageTexture, u32>) -> u32 {
        let entry = match t {
            Texture::Constant(c) => GpuTexture {
                kind: 0,
                offset: 0,
                width: 0,
                height: 0,
                a: v4(*c, 0.0),
                b: [0.0; 4],
            },
            Texture::Checker { a, b, squares } => GpuTexture {
                kind: 1,
                offset: 0,
                width: 0,
                height: 0,
                a: v4(*a, 0.0),
                b: v4(*b, *squares),
            },
            Texture::Chart => GpuTexture {
                kind: 2,
                offset: 0,
                width: 0,
                height: 0,
                a: [0.0; 4],
                b: [0.0; 4],
            },
            Texture::Image(image) => {
                let offset = *images.entry(Arc::as_ptr(image)).or_insert_with(|| {
                    let offset = self.texels.len() as u32;
                    self.texels.extend(image.pixels.iter().flatten());
                    self.images.push(Arc::clone(image));
                    offset
                });
                GpuTexture {
                    kind: 3,
                    offset,
                    width: image.width as u32,
                    height: image.height as u32,
                    a: [0.0; 4],
                    b: [0.0; 4],
                }
            }
        };
        self.textures.push(entry);
        (self.textures.len() - 1) as u32
    }
}

/// The scene uploaded: the bind group of group 1, and the texels with the
/// images they came from, so a new scene of the same photos (a lens edit
/// reframes the backdrop card) reuses them instead of uploading them again.
#[derive(Debug)]
pub struct GpuScene {
    /// Group 1 of the render program.
    pub bind_group: wgpu::BindGroup,
    texels: wgpu::Buffer,
    images: Vec<Arc<ImageTexture>>,
}

impl GpuScene {
    /// Uploads `scene`.
    pub fn new(ctx: &GpuContext, scene: &Scene) -> Result<Self, GpuError> {
        Self::reusing(ctx, scene, None)
    }

    /// Uploads `scene`, taking the texels of `previous` when it was made
    /// from the same images (the same shared decoded photos).
    pub fn reusing(ctx: &GpuContext, scene: &Scene, previous: Option<&Self>) -> Result<Self, GpuError> {
        let data = SceneData::new(scene, ctx.max_binding_bytes())?;
        if data.texels.len() >= u32::MAX as usize {
            return Err(GpuError::Unsupported("more than 2^32 texel values".into()));
        }
        let same_images = |p: &&Self| {
            p.images.len() == data.images.len() && p.images.iter().zip(&data.images).all(|(a, b)| Arc::ptr_eq(a, b))
        };
        let reused = previous.filter(same_images).map(|p| p.texels.clone());
        let pipelines = ctx.pipelines()?;
        ctx.scoped(|| {
            let header = uniform(ctx, "scene header", &data.header, false);
            let objects = storage(ctx, "objects", &data.objects);
            let textures = storage(ctx, "textures", &data.textures);
            let texels = reused.unwrap_or_else(|| storage(ctx, "texels", &data.texels));
            let lights = storage(ctx, "lights", &data.lights);
            Self {
                bind_group: bind_group(
                    ctx,
                    "scene",
                    &pipelines.scene_layout,
                    &[&header, &objects, &textures, &texels, &lights],
                ),
                texels,
                images: data.images,
            }
        })
    }

    /// True when this scene's texels are `other`'s buffer (reused).
    #[must_use]
    pub fn shares_texels_with(&self, other: &Self) -> bool {
        self.texels == other.texels
    }
}
