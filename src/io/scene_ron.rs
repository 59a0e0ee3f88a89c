//! Scene files (RON, version 1): shapes, materials, textures, environment,
//! in metres in the world's frame, and optionally where the camera stands
//! in it (`camera: Some((position, look_at, up))`, up +y when left out).
//! Without a camera the world is the camera's space: +z forward, +y up, +x
//! right, the first lens vertex at the origin. Image paths are relative to the scene file
//! and must stay inside its folder; every number is checked (finite,
//! colours not negative, sizes positive) so a scene cannot put NaN in a
//! frame.
//!
//! ```ron
//! (
//!     version: 1,
//!     name: "two spheres",
//!     environment: Gradient(horizon: (0.9, 0.9, 0.95), zenith: (0.3, 0.5, 0.9)),
//!     objects: [
//!         (shape: Sphere(center: (0.0, 0.0, 3.0), radius: 0.5), material: Diffuse(Constant((0.8, 0.2, 0.1)))),
//!         (shape: Rect(center: (0.0, 0.0, 5.0), u: (2.0, 0.0, 0.0), v: (0.0, 1.5, 0.0)), material: Diffuse(Image("photo.jpg"))),
//!         (shape: Plane(point: (0.0, -0.5, 0.0), normal: (0.0, 1.0, 0.0)), material: Mirror((0.9, 0.9, 0.9))),
//!         (shape: Sphere(center: (1.0, 2.0, 4.0), radius: 0.1), material: Emissive(texture: Constant((1.0, 1.0, 1.0)), strength: 50.0)),
//!     ],
//!     camera: Some((position: (0.5, 0.2, -1.0), look_at: (0.0, 0.0, 3.0), up: (0.0, 1.0, 0.0))),
//! )
//! ```

use std::path::Path;
use std::sync::Arc;

use glam::DVec3;
use serde::Deserialize;

use super::error::FileError;
use super::image_io::load_texture;
use crate::render::pose::{CameraPose, WorldFromCamera};
use crate::render::scene::{Environment, Material, Object, Scene, Shape};
use crate::render::texture::{ImageTexture, Texture};

/// The scene format version this build reads.
pub const SCENE_FORMAT_VERSION: u32 = 1;

type V3 = (f64, f64, f64);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneDoc {
    version: u32,
    #[serde(default)]
    name: String,
    environment: EnvironmentDoc,
    #[serde(default)]
    objects: Vec<ObjectDoc>,
    /// Where the camera stands (None: the origin, looking down +z).
    #[serde(default)]
    camera: Option<CameraDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDoc {
    position: V3,
    look_at: V3,
    #[serde(default = "up_y")]
    up: V3,
}

fn up_y() -> V3 {
    (0.0, 1.0, 0.0)
}

#[derive(Deserialize)]
enum EnvironmentDoc {
    Constant(V3),
    Gradient { horizon: V3, zenith: V3 },
    Image { path: String, strength: f64 },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectDoc {
    shape: ShapeDoc,
    material: MaterialDoc,
}

#[derive(Deserialize)]
enum ShapeDoc {
    Sphere { center: V3, radius: f64 },
    Plane { point: V3, normal: V3 },
    Rect { center: V3, u: V3, v: V3 },
}

#[derive(Deserialize)]
enum MaterialDoc {
    Diffuse(TextureDoc),
    Emissive { texture: TextureDoc, strength: f64 },
    Mirror(V3),
}

#[derive(Deserialize)]
enum TextureDoc {
    Constant(V3),
    Checker { a: V3, b: V3, squares: f64 },
    Chart,
    Image(String),
}

fn v3(v: V3) -> DVec3 {
    DVec3::new(v.0, v.1, v.2)
}

/// The largest colour component (an emitter's colour is multiplied by its
/// strength): with [`MAX_STRENGTH`] a pixel stays far inside f32 (an
/// EXR's) and f64 sums, where 1e300 overflowed to infinity and NaN.
pub const MAX_COLOUR: f64 = 1e4;
/// The largest light strength (the sun against a 1-strength sky is about
/// 1e5).
pub const MAX_STRENGTH: f64 = 1e12;

/// The largest scene file read, bytes (100 000 objects of a line each
/// fit in it).
pub const MAX_SCENE_BYTES: u64 = 64 << 20;

/// Reads a scene file.
pub fn load_scene(path: &Path) -> Result<Scene, FileError> {
    let text = super::bounded::read_bounded_text(path, "a scene file", MAX_SCENE_BYTES)?;
    parse_scene(&text, path)
}

/// The most objects a scene file may hold.
pub const MAX_SCENE_OBJECTS: usize = 100_000;
/// The farthest coordinate, and the largest size, in a scene, metres.
pub const MAX_SCENE_EXTENT_M: f64 = 1e6;

/// Parses scene text; `path` names it in errors and anchors image paths,
/// which must stay inside the scene file's folder.
pub fn parse_scene(text: &str, path: &Path) -> Result<Scene, FileError> {
    let doc: SceneDoc =
        ron::from_str(text).map_err(|e| FileError::parse(path, e.span.start.line, e.code.to_string()))?;
    if doc.version != SCENE_FORMAT_VERSION {
        return Err(FileError::parse(
            path,
            0,
            format!(
                "unsupported scene version {} (this build reads {SCENE_FORMAT_VERSION})",
                doc.version
            ),
        ));
    }
    if doc.objects.len() > MAX_SCENE_OBJECTS {
        return Err(FileError::parse(
            path,
            0,
            format!(
                "{} objects; a scene may hold at most {MAX_SCENE_OBJECTS}",
                doc.objects.len()
            ),
        ));
    }
    let reader = SceneReader {
        path,
        images: std::cell::RefCell::default(),
        budget_bytes: super::memory::available_bytes(),
    };
    let mut objects = Vec::with_capacity(doc.objects.len());
    for (i, o) in doc.objects.into_iter().enumerate() {
        let what = format!("object {}", i + 1);
        objects.push(Object {
            shape: reader.shape(o.shape, &what)?,
            material: reader.material(o.material, &what)?,
        });
    }
    let environment = reader.environment(doc.environment)?;
    let pose = doc.camera.map(|c| reader.pose(c)).transpose()?;
    let name = if doc.name.is_empty() {
        path.file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
    } else {
        doc.name
    };
    Ok(Scene {
        name,
        objects,
        environment,
        pose,
    })
}

/// Turns the parsed document into a scene, checking every number.
struct SceneReader<'a> {
    /// The scene file.
    path: &'a Path,
    /// Each image decoded once, however many objects name it (by its
    /// resolved path), and the bytes decoded so far.
    images: std::cell::RefCell<(std::collections::HashMap<std::path::PathBuf, Arc<ImageTexture>>, u64)>,
    /// The memory budget the decoded images must fit.
    budget_bytes: Option<u64>,
}

impl SceneReader<'_> {
    fn bad(&self, what: &str, reason: &str) -> FileError {
        FileError::invalid(self.path, format!("{what}: {reason}"))
    }

    /// A point or vector: finite and within [`MAX_SCENE_EXTENT_M`].
    fn point(&self, v: V3, what: &str) -> Result<DVec3, FileError> {
        let p = v3(v);
        if !p.is_finite() || p.abs().max_element() > MAX_SCENE_EXTENT_M {
            return Err(self.bad(
                what,
                &format!("coordinates must be finite and within {MAX_SCENE_EXTENT_M} m"),
            ));
        }
        Ok(p)
    }

    /// A colour or tint: finite, not negative, at most [`MAX_COLOUR`].
    fn colour(&self, v: V3, what: &str) -> Result<DVec3, FileError> {
        let c = v3(v);
        if !c.is_finite() || c.min_element() < 0.0 || c.max_element() > MAX_COLOUR {
            return Err(self.bad(
                what,
                &format!("colour components must be finite, from 0 to {MAX_COLOUR:e}"),
            ));
        }
        Ok(c)
    }

    /// A light strength: finite, 0 or more, at most [`MAX_STRENGTH`].
    fn strength(&self, s: f64, what: &str) -> Result<f64, FileError> {
        if !(s.is_finite() && (0.0..=MAX_STRENGTH).contains(&s)) {
            return Err(self.bad(
                what,
                &format!("the strength must be a finite number from 0 to {MAX_STRENGTH:e}"),
            ));
        }
        Ok(s)
    }

    /// The camera's pose: finite points, a view direction and an up that
    /// is not along it.
    fn pose(&self, c: CameraDoc) -> Result<WorldFromCamera, FileError> {
        let pose = CameraPose {
            position_m: self.point(c.position, "camera position")?,
            look_at_m: self.point(c.look_at, "camera look_at")?,
            up: self.point(c.up, "camera up")?,
        };
        WorldFromCamera::of(&pose).map_err(|e| self.bad("camera", &e.to_string()))
    }

    fn shape(&self, shape: ShapeDoc, what: &str) -> Result<Shape, FileError> {
        Ok(match shape {
            ShapeDoc::Sphere { center, radius } => {
                if !(radius > 0.0 && radius <= MAX_SCENE_EXTENT_M) {
                    return Err(self.bad(what, "a sphere's radius must be a positive number"));
                }
                Shape::Sphere {
                    center: self.point(center, what)?,
                    radius,
                }
            }
            ShapeDoc::Plane { point, normal } => {
                let normal = self.point(normal, what)?;
                if normal.length() == 0.0 {
                    return Err(self.bad(what, "a plane's normal must not be zero"));
                }
                Shape::Plane {
                    point: self.point(point, what)?,
                    normal: normal.normalize(),
                }
            }
            ShapeDoc::Rect { center, u, v } => {
                let (u, v) = (self.point(u, what)?, self.point(v, what)?);
                if u.cross(v).length() == 0.0 {
                    return Err(self.bad(what, "a rectangle's u and v must span an area"));
                }
                Shape::Rect {
                    center: self.point(center, what)?,
                    u,
                    v,
                }
            }
        })
    }

    fn material(&self, material: MaterialDoc, what: &str) -> Result<Material, FileError> {
        Ok(match material {
            MaterialDoc::Diffuse(t) => Material::Diffuse(self.texture(t, what)?),
            MaterialDoc::Emissive { texture, strength } => Material::Emissive {
                texture: self.texture(texture, what)?,
                strength: self.strength(strength, what)?,
            },
            MaterialDoc::Mirror(tint) => Material::Mirror(self.colour(tint, what)?),
        })
    }

    /// The image `name` names, decoded once per scene, its decoded pixels
    /// counted against the memory budget.
    fn image(&self, name: &str) -> Result<Arc<ImageTexture>, FileError> {
        let path = self.image_path(name)?;
        let mut images = self.images.borrow_mut();
        if let Some(image) = images.0.get(&path) {
            return Ok(Arc::clone(image));
        }
        let image = Arc::new(load_texture(&path)?);
        images.1 += (image.pixels.len() * std::mem::size_of::<[f32; 3]>()) as u64;
        if let Some(free) = self.budget_bytes
            && images.1 > free
        {
            return Err(FileError::refused(
                self.path,
                format!(
                    "its images need {} MiB decoded (with {name:?}); {} MiB is available",
                    images.1 >> 20,
                    free >> 20
                ),
            ));
        }
        images.0.insert(path, Arc::clone(&image));
        Ok(image)
    }

    fn texture(&self, texture: TextureDoc, what: &str) -> Result<Texture, FileError> {
        Ok(match texture {
            TextureDoc::Constant(c) => Texture::Constant(self.colour(c, what)?),
            TextureDoc::Checker { a, b, squares } => {
                if !(squares > 0.0 && squares <= 1e4) {
                    return Err(self.bad(what, "a checker's squares must be above 0 and at most 10000"));
                }
                Texture::Checker {
                    a: self.colour(a, what)?,
                    b: self.colour(b, what)?,
                    squares,
                }
            }
            TextureDoc::Chart => Texture::Chart,
            TextureDoc::Image(p) => Texture::Image(self.image(&p)?),
        })
    }

    fn environment(&self, environment: EnvironmentDoc) -> Result<Environment, FileError> {
        let what = "environment";
        Ok(match environment {
            EnvironmentDoc::Constant(c) => Environment::Constant(self.colour(c, what)?),
            EnvironmentDoc::Gradient { horizon, zenith } => Environment::Gradient {
                horizon: self.colour(horizon, what)?,
                zenith: self.colour(zenith, what)?,
            },
            EnvironmentDoc::Image { path: p, strength } => Environment::Image {
                texture: Texture::Image(self.image(&p)?),
                strength: self.strength(strength, what)?,
            },
        })
    }

    /// An image named in the scene: relative to the scene file's folder and
    /// inside it (no absolute path, no `..`, no symbolic link leading out),
    /// because a scene file may come from anyone and must not make the
    /// program read other files.
    fn image_path(&self, name: &str) -> Result<std::path::PathBuf, FileError> {
        use std::path::Component;
        let refuse = |reason: &str| FileError::refused(self.path, format!("image {name:?}: {reason}"));
        let relative = Path::new(name);
        if name.is_empty() {
            return Err(refuse("the path is empty"));
        }
        if relative.is_absolute() || relative.has_root() {
            return Err(refuse("an image path must be relative to the scene file's folder"));
        }
        if relative
            .components()
            .any(|c| matches!(c, Component::ParentDir | Component::Prefix(_)))
        {
            return Err(refuse(
                "an image path must stay inside the scene file's folder (no \"..\")",
            ));
        }
        let dir = match self.path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let joined = dir.join(relative);
        let io = |p: &Path| {
            let p = p.to_owned();
            move |source| FileError::Io { path: p, source }
        };
        let inside = joined.canonicalize().map_err(io(&joined))?;
        let folder = dir.canonicalize().map_err(io(dir))?;
        if !inside.starts_with(&folder) {
            return Err(refuse(
                "the path leads outside the scene file's folder (a symbolic link)",
            ));
        }
        Ok(joined)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"(
        version: 1,
        environment: Gradient(horizon: (0.9, 0.9, 0.95), zenith: (0.3, 0.5, 0.9)),
        objects: [
            (shape: Sphere(center: (0.0, 0.0, 3.0), radius: 0.5), material: Diffuse(Constant((0.8, 0.2, 0.1)))),
            (shape: Rect(center: (0.0, 0.0, 5.0), u: (2.0, 0.0, 0.0), v: (0.0, 1.5, 0.0)), material: Diffuse(Chart)),
            (shape: Plane(point: (0.0, -0.5, 0.0), normal: (0.0, 2.0, 0.0)), material: Mirror((0.9, 0.9, 0.9))),
            (shape: Sphere(center: (1.0, 2.0, 4.0), radius: 0.1), material: Emissive(texture: Constant((1.0, 1.0, 1.0)), strength: 50.0)),
        ],
    )"#;

    #[test]
    fn parses_every_kind() {
        let scene = parse_scene(SCENE, Path::new("s.ron")).unwrap();
        assert_eq!(scene.name, "s");
        assert_eq!(scene.objects.len(), 4);
        assert_eq!(scene.lights(), vec![3]);
        assert!(matches!(scene.objects[2].shape, Shape::Plane { normal, .. } if (normal - DVec3::Y).length() < 1e-12));
    }

    #[test]
    fn a_camera_pose_is_read_and_checked() {
        let posed = SCENE.replacen(
            "objects:",
            "camera: Some((position: (1.0, 0.5, -2.0), look_at: (0.0, 0.5, 3.0))),\n    objects:",
            1,
        );
        let scene = parse_scene(&posed, Path::new("s.ron")).unwrap();
        let pose = scene.pose.expect("a pose");
        assert_eq!(pose.translation_m, DVec3::new(1.0, 0.5, -2.0));
        let forward = pose.rotation * DVec3::Z;
        assert!((forward - DVec3::new(-1.0, 0.0, 5.0).normalize()).length() < 1e-12);
        assert!(parse_scene(SCENE, Path::new("s.ron")).unwrap().pose.is_none());
        let blind = SCENE.replacen(
            "objects:",
            "camera: Some((position: (1.0, 0.0, 0.0), look_at: (1.0, 0.0, 0.0))),\n    objects:",
            1,
        );
        let e = parse_scene(&blind, Path::new("s.ron")).unwrap_err().to_string();
        assert!(
            e.contains("s.ron") && e.contains("camera") && e.contains("own position"),
            "{e}"
        );
        let rolled = SCENE.replacen(
            "objects:",
            "camera: Some((position: (0.0, 0.0, 0.0), look_at: (0.0, 2.0, 0.0))),\n    objects:",
            1,
        );
        let e = parse_scene(&rolled, Path::new("s.ron")).unwrap_err().to_string();
        assert!(e.contains("up"), "{e}");
    }

    #[test]
    fn errors_say_where() {
        let check = |text: &str, expected: &str| {
            let err = parse_scene(text, Path::new("s.ron")).unwrap_err().to_string();
            assert!(err.contains(expected), "{err:?} should contain {expected:?}");
        };
        check(
            &SCENE.replace("radius: 0.5", "radius: -1.0"),
            "object 1: a sphere's radius",
        );
        check(
            &SCENE.replace("version: 1", "version: 2"),
            "unsupported scene version 2",
        );
        check(&SCENE.replace("Chart", "Image(\"missing.png\")"), "missing.png");
        check("(version: 1,\n environment: Sky)", "s.ron:2:");
    }

    fn scene_with_image(image: &str) -> String {
        SCENE.replace("Chart", &format!("Image({image:?})"))
    }

    /// A folder with a scene beside a small PNG, and a PNG outside it.
    fn folder(tag: &str) -> std::path::PathBuf {
        let root = std::env::temp_dir().join(format!("lensbench-scene-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&root).ok();
        std::fs::create_dir_all(root.join("scene/tex")).unwrap();
        let png = image::RgbImage::from_pixel(4, 2, image::Rgb([200, 100, 50]));
        png.save(root.join("scene/tex/ok.png")).unwrap();
        png.save(root.join("outside.png")).unwrap();
        root
    }

    #[test]
    fn an_image_named_many_times_is_decoded_once() {
        let root = folder("once");
        let scene = root.join("scene/s.ron");
        // Object 2's chart and the environment both name the same PNG.
        let text = scene_with_image("tex/ok.png").replace(
            "Gradient(horizon: (0.9, 0.9, 0.95), zenith: (0.3, 0.5, 0.9))",
            "Image(path: \"tex/ok.png\", strength: 1.0)",
        );
        let s = parse_scene(&text, &scene).unwrap();
        let Material::Diffuse(Texture::Image(a)) = &s.objects[1].material else {
            panic!("object 2 has the image")
        };
        let Environment::Image {
            texture: Texture::Image(b),
            ..
        } = &s.environment
        else {
            panic!("the environment has the image: {:?}", s.environment)
        };
        assert!(Arc::ptr_eq(a, b), "one decoded copy");
        std::fs::remove_dir_all(&root).ok();
    }

    #[test]
    fn images_must_stay_inside_the_scene_folder() {
        let root = folder("paths");
        let scene = root.join("scene/s.ron");
        let load = |image: &str| parse_scene(&scene_with_image(image), &scene);
        let s = load("tex/ok.png").expect("an image beside the scene loads");
        assert!(matches!(&s.objects[1].material, Material::Diffuse(Texture::Image(t)) if t.width == 4));
        let refused = |image: &str, why: &str| {
            let err = load(image).unwrap_err();
            assert!(matches!(err, FileError::Refused { .. }), "{image}: {err}");
            let text = err.to_string();
            assert!(text.contains(&format!("{image:?}")) && text.contains(why), "{text}");
            assert!(text.contains("s.ron"), "{text}");
        };
        refused("../outside.png", "no \"..\"");
        refused("tex/../../outside.png", "no \"..\"");
        refused(root.join("outside.png").to_str().unwrap(), "relative");
        refused("", "empty");
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(root.join("outside.png"), root.join("scene/link.png")).unwrap();
            refused("link.png", "outside the scene file's folder");
            std::os::unix::fs::symlink("/dev/zero", root.join("scene/zero.png")).unwrap();
            refused("zero.png", "outside the scene file's folder");
            let fifo = root.join("scene/pipe.png");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                // Opening a FIFO would block for ever; it is refused unread.
                let err = load("pipe.png").unwrap_err();
                assert!(matches!(err, FileError::Refused { .. }), "{err}");
                assert!(err.to_string().contains("pipe.png: only a regular file"), "{err}");
            }
        }
        std::fs::remove_dir_all(&root).ok();
    }

    #[test]
    fn numbers_that_would_put_nan_in_a_frame_are_refused() {
        let check = |from: &str, to: &str, expected: &str| {
            let text = SCENE.replace(from, to);
            assert_ne!(text, SCENE, "{from} is in the scene");
            let err = parse_scene(&text, Path::new("s.ron")).unwrap_err().to_string();
            assert!(err.contains(expected), "{err:?} should contain {expected:?}");
        };
        check(
            "center: (0.0, 0.0, 3.0)",
            "center: (NaN, 0.0, 3.0)",
            "object 1: coordinates",
        );
        check(
            "center: (0.0, 0.0, 3.0)",
            "center: (0.0, 0.0, 1e300)",
            "object 1: coordinates",
        );
        check("(0.8, 0.2, 0.1)", "(0.8, -0.2, 0.1)", "object 1: colour");
        check("Mirror((0.9, 0.9, 0.9))", "Mirror((inf, 0.9, 0.9))", "object 3: colour");
        check("strength: 50.0", "strength: -5.0", "object 4: the strength");
        check("strength: 50.0", "strength: NaN", "object 4: the strength");
        // Finite but past any light: it overflowed the frame to inf/NaN.
        check("strength: 50.0", "strength: 1e300", "object 4: the strength");
        check("(0.8, 0.2, 0.1)", "(0.8, 1e300, 0.1)", "object 1: colour");
        check("radius: 0.5", "radius: NaN", "object 1: a sphere's radius");
        check(
            "horizon: (0.9, 0.9, 0.95)",
            "horizon: (0.9, NaN, 0.95)",
            "environment: colour",
        );
        check(
            "u: (2.0, 0.0, 0.0)",
            "u: (0.0, 3.0, 0.0)",
            "object 2: a rectangle's u and v",
        );
    }
}
