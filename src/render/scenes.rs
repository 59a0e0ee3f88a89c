//! The built-in scenes: the default lens-test scene, the flat field, and a
//! photo on a backdrop. Each is laid out for a camera: the chart sits at
//! the focus distance and fills the frame as the lens sees it.

use std::sync::Arc;

use glam::DVec3;

use super::camera::LensCamera;
use super::scene::{Environment, Material, Object, Scene, Shape};
use super::texture::{ImageTexture, Texture};

/// Where the camera looks: distance to the focused object plane (m) and
/// the half-width and half-height of the frame there (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// Distance from the first vertex to the focused plane, m.
    pub distance_m: f64,
    /// Half-width of the frame at that distance, m.
    pub half_width_m: f64,
    /// Half-height of the frame at that distance, m.
    pub half_height_m: f64,
}

impl Framing {
    /// The framing of `camera`: the focused plane (3 m for infinity focus)
    /// and the frame there through the paraxial magnification (framing needs
    /// no more precision than that).
    #[must_use]
    pub fn of(camera: &LensCamera) -> Self {
        let focus = camera.focus();
        let film = camera.film();
        let (distance_m, magnification) = match focus.object_distance_mm {
            Some(d) => (d * 1e-3, focus.magnification.abs()),
            None => {
                let f = lensbench_efl(camera);
                (3.0, f / (3000.0 - f).max(1.0))
            }
        };
        let scale = 1e-3 / magnification.max(1e-9);
        Self {
            distance_m,
            half_width_m: 0.5 * film.width_mm * scale,
            half_height_m: 0.5 * film.height_mm * scale,
        }
    }
}

/// The camera lens's focal length, mm (50 when it cannot be had).
fn lensbench_efl(camera: &LensCamera) -> f64 {
    crate::optics::FirstOrder::compute(camera.lens(), camera.lens().design_wavelength_um).map_or(50.0, |f| f.efl_mm)
}

fn object(shape: Shape, material: Material) -> Object {
    Object { shape, material }
}

fn diffuse(r: f64, g: f64, b: f64) -> Material {
    Material::Diffuse(Texture::Constant(DVec3::new(r, g, b)))
}

/// A rectangle facing the camera at depth `z`, texture upright.
fn card(x: f64, y: f64, z: f64, half_w: f64, half_h: f64) -> Shape {
    Shape::Rect {
        center: DVec3::new(x, y, z),
        u: DVec3::X * half_w,
        v: DVec3::Y * half_h,
    }
}

/// The default scene for `camera`: the test chart at the focus distance
/// covering the middle of the frame, coloured spheres in front of and
/// behind it, small bright lamps far behind (bokeh), black and white cards
/// toward the corners (lateral colour), a ground plane, a sky and a soft
/// light above.
#[must_use]
pub fn default_scene(camera: &LensCamera) -> Scene {
    let f = Framing::of(camera);
    let (d, hw, hh) = (f.distance_m, f.half_width_m, f.half_height_m);
    let mut objects = vec![
        // The chart: square, 60 % of the frame height, centred.
        object(card(0.0, 0.0, d, 0.6 * hh, 0.6 * hh), Material::Diffuse(Texture::Chart)),
        // Ground, 1.2 frame-heights below the axis.
        object(
            Shape::Plane {
                point: DVec3::new(0.0, -1.2 * hh, 0.0),
                normal: DVec3::Y,
            },
            Material::Diffuse(Texture::Checker {
                a: DVec3::splat(0.35),
                b: DVec3::splat(0.15),
                squares: 1.0 / (0.25 * d),
            }),
        ),
        // Soft light above the camera and the chart.
        object(
            Shape::Rect {
                center: DVec3::new(0.0, 2.5 * hh + 0.5 * d, 0.5 * d),
                u: DVec3::X * (0.4 * d),
                v: DVec3::NEG_Z * (0.4 * d),
            },
            Material::Emissive {
                texture: Texture::Constant(DVec3::new(1.0, 0.97, 0.92)),
                strength: 6.0,
            },
        ),
    ];
    // Spheres in front of and behind the focused plane (depth of field).
    let spheres = [
        (-0.75, -0.45, 0.55, 0.10, (0.75, 0.12, 0.10)),
        (0.78, -0.5, 0.7, 0.12, (0.15, 0.55, 0.20)),
        (-0.85, 0.35, 1.6, 0.16, (0.15, 0.25, 0.75)),
        (0.9, 0.3, 2.4, 0.22, (0.80, 0.70, 0.15)),
    ];
    for (x, y, z, r, (cr, cg, cb)) in spheres {
        let depth = z * d;
        let scale = depth / d;
        objects.push(object(
            Shape::Sphere {
                center: DVec3::new(x * hw * scale, y * hh * scale, depth),
                radius: r * hh * scale,
            },
            diffuse(cr, cg, cb),
        ));
    }
    // Small bright lamps far behind focus, near the top of the frame: out
    // of focus they draw the stop's shape.
    for (k, x) in [-0.55, -0.25, 0.25, 0.55].iter().enumerate() {
        let depth = 5.0 * d;
        let colour = [
            DVec3::new(1.0, 0.9, 0.7),
            DVec3::ONE,
            DVec3::new(0.7, 0.85, 1.0),
            DVec3::new(1.0, 0.8, 0.8),
        ][k];
        objects.push(object(
            Shape::Sphere {
                center: DVec3::new(x * hw * 5.0, 0.78 * hh * 5.0, depth),
                radius: 0.004 * d,
            },
            Material::Emissive {
                texture: Texture::Constant(colour),
                strength: 60_000.0,
            },
        ));
    }
    // High-contrast cards toward the corners, at the focus distance.
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let (cx, cy) = (sx * 0.86 * hw, sy * 0.72 * hh);
        objects.push(object(
            card(cx, cy, d, 0.08 * hh, 0.08 * hh),
            Material::Diffuse(Texture::Checker {
                a: DVec3::splat(0.9),
                b: DVec3::splat(0.02),
                squares: 2.0,
            }),
        ));
    }
    Scene {
        name: "default".into(),
        objects,
        environment: Environment::Gradient {
            horizon: DVec3::new(0.9, 0.92, 0.95),
            zenith: DVec3::new(0.35, 0.5, 0.85),
        },
        pose: None,
    }
}

/// A uniform white environment of radiance 1 and nothing else: the film
/// then records the lens's relative illumination.
#[must_use]
pub fn flat_field() -> Scene {
    Scene {
        name: "flat field".into(),
        objects: Vec::new(),
        environment: Environment::Constant(DVec3::ONE),
        pose: None,
    }
}

/// `image` on a backdrop `distance_m` in front of the camera, filling the
/// frame there (wider images overfill it), lit by a soft even light.
#[must_use]
pub fn backdrop(camera: &LensCamera, image: Arc<ImageTexture>, distance_m: f64) -> Scene {
    let f = Framing::of(camera);
    let scale = distance_m / f.distance_m;
    let (hw, hh) = (f.half_width_m * scale, f.half_height_m * scale);
    let aspect = image.width as f64 / image.height.max(1) as f64;
    // Cover the frame: fit the height, or the width if the image is taller.
    let (w, h) = if aspect >= hw / hh {
        (hh * aspect, hh)
    } else {
        (hw, hw / aspect)
    };
    Scene {
        name: "backdrop".into(),
        objects: vec![object(
            card(0.0, 0.0, distance_m, 1.1 * w, 1.1 * h),
            Material::Emissive {
                texture: Texture::Image(image),
                strength: 1.0,
            },
        )],
        environment: Environment::Constant(DVec3::ZERO),
        pose: None,
    }
}
