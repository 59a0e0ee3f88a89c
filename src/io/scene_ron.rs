//! Scene files (RON, version 1): shapes, materials, textures, environment,
//! in metres in the camera's space (+z forward, +y up, +x right, the first
//! lens vertex at the origin). Image paths are relative to the scene file.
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
//! )
//! ```

use std::path::Path;
use std::sync::Arc;

use glam::DVec3;
use serde::Deserialize;

use super::error::FileError;
use super::image_io::load_texture;
use crate::render::scene::{Environment, Material, Object, Scene, Shape};
use crate::render::texture::Texture;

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

/// Reads a scene file.
pub fn load_scene(path: &Path) -> Result<Scene, FileError> {
    let text = std::fs::read_to_string(path).map_err(|source| FileError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_scene(&text, path)
}

/// Parses scene text; `path` names it in errors and anchors image paths.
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
    let dir = path.parent().unwrap_or(Path::new("."));
    let texture = |t: TextureDoc| -> Result<Texture, FileError> {
        Ok(match t {
            TextureDoc::Constant(c) => Texture::Constant(v3(c)),
            TextureDoc::Checker { a, b, squares } => Texture::Checker {
                a: v3(a),
                b: v3(b),
                squares,
            },
            TextureDoc::Chart => Texture::Chart,
            TextureDoc::Image(p) => Texture::Image(Arc::new(load_texture(&dir.join(p))?)),
        })
    };
    let mut objects = Vec::with_capacity(doc.objects.len());
    for (i, o) in doc.objects.into_iter().enumerate() {
        let bad = |what: &str| FileError::parse(path, 0, format!("object {}: {what}", i + 1));
        let shape = match o.shape {
            ShapeDoc::Sphere { center, radius } if radius > 0.0 && radius.is_finite() => Shape::Sphere {
                center: v3(center),
                radius,
            },
            ShapeDoc::Sphere { .. } => return Err(bad("a sphere's radius must be a positive number")),
            ShapeDoc::Plane { point, normal } if v3(normal).length() > 0.0 => Shape::Plane {
                point: v3(point),
                normal: v3(normal).normalize(),
            },
            ShapeDoc::Plane { .. } => return Err(bad("a plane's normal must not be zero")),
            ShapeDoc::Rect { center, u, v } if v3(u).cross(v3(v)).length() > 0.0 => Shape::Rect {
                center: v3(center),
                u: v3(u),
                v: v3(v),
            },
            ShapeDoc::Rect { .. } => return Err(bad("a rectangle's u and v must span an area")),
        };
        let material = match o.material {
            MaterialDoc::Diffuse(t) => Material::Diffuse(texture(t)?),
            MaterialDoc::Emissive { texture: t, strength } => Material::Emissive {
                texture: texture(t)?,
                strength,
            },
            MaterialDoc::Mirror(tint) => Material::Mirror(v3(tint)),
        };
        objects.push(Object { shape, material });
    }
    let environment = match doc.environment {
        EnvironmentDoc::Constant(c) => Environment::Constant(v3(c)),
        EnvironmentDoc::Gradient { horizon, zenith } => Environment::Gradient {
            horizon: v3(horizon),
            zenith: v3(zenith),
        },
        EnvironmentDoc::Image { path: p, strength } => Environment::Image {
            texture: Texture::Image(Arc::new(load_texture(&dir.join(p))?)),
            strength,
        },
    };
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
    })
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
}
