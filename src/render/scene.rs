//! Scenes: shapes with materials and an environment, in scene (camera)
//! space: metres, the camera's first lens vertex at the origin, +z forward,
//! +y up, +x right (a left-handed frame, as in pbrt).

use glam::{DVec2, DVec3};

use super::texture::Texture;

/// A shape.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Centre, m.
        center: DVec3,
        /// Radius, m.
        radius: f64,
    },
    /// An infinite plane through `point` with unit `normal`; (u, v) are the
    /// world x and z in metres (for checker textures).
    Plane {
        /// A point on it, m.
        point: DVec3,
        /// Unit normal (the lit side).
        normal: DVec3,
    },
    /// A parallelogram `center` ± `u` ± `v` (half-extent vectors, m); (u, v)
    /// texture coordinates run 0..1 along them. Its front is the side from
    /// which u points right and v up (normal v x u in this left-handed
    /// space): a card with u = +x, v = +y faces the camera.
    Rect {
        /// Centre, m.
        center: DVec3,
        /// Half-extent along the texture's u (right), m.
        u: DVec3,
        /// Half-extent along the texture's v (up), m.
        v: DVec3,
    },
}

/// A surface material.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Lambertian reflectance (linear RGB, uplifted to a spectrum).
    Diffuse(Texture),
    /// Emits radiance `texture` x `strength` (RGB uplifted) from its front
    /// (spheres: outward).
    Emissive {
        /// Colour (linear RGB).
        texture: Texture,
        /// Radiance scale.
        strength: f64,
    },
    /// A perfect mirror with a tint.
    Mirror(DVec3),
}

/// What a ray sees when it hits nothing.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    /// The same radiance (RGB) in every direction.
    Constant(DVec3),
    /// From `horizon` (and below) to `zenith` (straight up).
    Gradient {
        /// At and below the horizon.
        horizon: DVec3,
        /// Straight up.
        zenith: DVec3,
    },
    /// An equirectangular image (u: azimuth from +z toward +x, v: up).
    Image {
        /// The image (linear RGB).
        texture: Texture,
        /// Radiance scale.
        strength: f64,
    },
}

impl Environment {
    /// RGB radiance seen along unit `dir`.
    #[must_use]
    pub fn radiance(&self, dir: DVec3) -> DVec3 {
        match self {
            Self::Constant(c) => *c,
            Self::Gradient { horizon, zenith } => {
                let t = dir.y.clamp(0.0, 1.0);
                *horizon * (1.0 - t) + *zenith * t
            }
            Self::Image { texture, strength } => {
                let u = 0.5 + dir.x.atan2(dir.z) / std::f64::consts::TAU;
                let v = 0.5 + dir.y.clamp(-1.0, 1.0).asin() / std::f64::consts::PI;
                texture.at(DVec2::new(u, v)) * *strength
            }
        }
    }
}

/// A shape with its material.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// The geometry.
    pub shape: Shape,
    /// The surface.
    pub material: Material,
}

/// A scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Name, for reports.
    pub name: String,
    /// The objects.
    pub objects: Vec<Object>,
    /// The environment.
    pub environment: Environment,
    /// Where the camera stands (None: at the world origin looking down
    /// +z, the frame built-in scenes are laid out in).
    pub pose: Option<super::pose::WorldFromCamera>,
}

impl Scene {
    /// A camera-space ray (origin m, unit direction) in this scene's world.
    #[must_use]
    pub fn world_ray(&self, origin_m: DVec3, direction: DVec3) -> (DVec3, DVec3) {
        match &self.pose {
            Some(pose) => pose.ray(origin_m, direction),
            None => (origin_m, direction),
        }
    }
}

/// A ray-surface hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray, m.
    pub t: f64,
    /// The point, m.
    pub point: DVec3,
    /// Unit geometric normal, facing the ray.
    pub normal: DVec3,
    /// Texture coordinates.
    pub uv: DVec2,
    /// True when the ray hit the shape's front side.
    pub front: bool,
    /// Index of the object.
    pub object: usize,
}

/// Offset for rays leaving a surface, m.
pub const EPSILON_M: f64 = 1e-6;

impl Shape {
    /// Nearest hit of the ray `o + t d` with t in (EPSILON, t_max).
    #[must_use]
    pub fn intersect(&self, o: DVec3, d: DVec3, t_max: f64) -> Option<(f64, DVec3, DVec2, bool)> {
        match *self {
            Self::Sphere { center, radius } => {
                let oc = o - center;
                let b = oc.dot(d);
                let c = oc.length_squared() - radius * radius;
                let disc = b * b - c;
                if disc < 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                let t = [-b - sq, -b + sq].into_iter().find(|&t| t > EPSILON_M && t < t_max)?;
                let n = (o + d * t - center) / radius;
                let uv = DVec2::new(
                    0.5 + n.x.atan2(n.z) / std::f64::consts::TAU,
                    0.5 + n.y.asin() / std::f64::consts::PI,
                );
                Some((t, n, uv, true))
            }
            Self::Plane { point, normal } => {
                let denom = normal.dot(d);
                if denom.abs() < 1e-12 {
                    return None;
                }
                let t = (point - o).dot(normal) / denom;
                (t > EPSILON_M && t < t_max).then(|| {
                    let p = o + d * t;
                    (t, normal, DVec2::new(p.x, p.z), denom < 0.0)
                })
            }
            Self::Rect { center, u, v } => {
                let n = v.cross(u).normalize();
                let denom = n.dot(d);
                if denom.abs() < 1e-12 {
                    return None;
                }
                let t = (center - o).dot(n) / denom;
                if !(t > EPSILON_M && t < t_max) {
                    return None;
                }
                let q = o + d * t - center;
                let (s, w) = (q.dot(u) / u.length_squared(), q.dot(v) / v.length_squared());
                (s.abs() <= 1.0 && w.abs() <= 1.0)
                    .then(|| (t, n, DVec2::new(0.5 * (s + 1.0), 0.5 * (w + 1.0)), denom < 0.0))
            }
        }
    }

    /// Surface area, m^2 (infinite for planes).
    #[must_use]
    pub fn area(&self) -> f64 {
        match *self {
            Self::Sphere { radius, .. } => 4.0 * std::f64::consts::PI * radius * radius,
            Self::Plane { .. } => f64::INFINITY,
            Self::Rect { u, v, .. } => 4.0 * u.cross(v).length(),
        }
    }

    /// A uniformly distributed point on the surface for u in [0, 1)^2 and
    /// its outward (front) normal; None for planes.
    #[must_use]
    pub fn sample(&self, u: DVec2) -> Option<(DVec3, DVec3)> {
        match *self {
            Self::Sphere { center, radius } => {
                let z = 1.0 - 2.0 * u.x;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = std::f64::consts::TAU * u.y;
                let n = DVec3::new(r * phi.cos(), r * phi.sin(), z);
                Some((center + n * radius, n))
            }
            Self::Plane { .. } => None,
            Self::Rect { center, u: eu, v: ev } => Some((
                center + eu * (2.0 * u.x - 1.0) + ev * (2.0 * u.y - 1.0),
                ev.cross(eu).normalize(),
            )),
        }
    }
}

impl Scene {
    /// The nearest hit along `o + t d` (d unit).
    #[must_use]
    pub fn intersect(&self, o: DVec3, d: DVec3, t_max: f64) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (i, obj) in self.objects.iter().enumerate() {
            let limit = best.map_or(t_max, |b| b.t);
            if let Some((t, n, uv, front)) = obj.shape.intersect(o, d, limit) {
                let normal = if n.dot(d) > 0.0 { -n } else { n };
                best = Some(Hit {
                    t,
                    point: o + d * t,
                    normal,
                    uv,
                    front,
                    object: i,
                });
            }
        }
        best
    }

    /// True when nothing blocks the segment from `a` to `b`.
    #[must_use]
    pub fn visible(&self, a: DVec3, b: DVec3) -> bool {
        let d = b - a;
        let len = d.length();
        len <= 2.0 * EPSILON_M || self.intersect(a, d / len, len - 2.0 * EPSILON_M).is_none()
    }

    /// Indices of the emitters that light sampling can aim at.
    #[must_use]
    pub fn lights(&self) -> Vec<usize> {
        self.objects
            .iter()
            .enumerate()
            .filter(|(_, o)| matches!(o.material, Material::Emissive { .. }) && o.shape.area().is_finite())
            .map(|(i, _)| i)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_hit_where_expected() {
        let sphere = Shape::Sphere {
            center: DVec3::new(0.0, 0.0, 5.0),
            radius: 1.0,
        };
        let (t, n, _, _) = sphere.intersect(DVec3::ZERO, DVec3::Z, 100.0).unwrap();
        assert!((t - 4.0).abs() < 1e-12 && (n + DVec3::Z).length() < 1e-12);
        let rect = Shape::Rect {
            center: DVec3::new(0.0, 0.0, 2.0),
            u: DVec3::X,
            v: DVec3::Y,
        };
        let (t, _, uv, front) = rect.intersect(DVec3::new(0.5, -0.5, 0.0), DVec3::Z, 100.0).unwrap();
        assert!((t - 2.0).abs() < 1e-12 && (uv - DVec2::new(0.75, 0.25)).length() < 1e-12);
        assert!(front, "a card with u = +x, v = +y faces the camera");
        assert!(rect.intersect(DVec3::new(1.5, 0.0, 0.0), DVec3::Z, 100.0).is_none());
        let plane = Shape::Plane {
            point: DVec3::new(0.0, -1.0, 0.0),
            normal: DVec3::Y,
        };
        assert!(
            plane
                .intersect(DVec3::ZERO, DVec3::new(0.0, -1.0, 1.0).normalize(), 100.0)
                .is_some()
        );
    }

    #[test]
    fn area_sampling_lands_on_the_surface() {
        let rect = Shape::Rect {
            center: DVec3::new(1.0, 2.0, 3.0),
            u: DVec3::X * 0.5,
            v: DVec3::Z * 0.25,
        };
        assert!((rect.area() - 0.5).abs() < 1e-12);
        let (p, n) = rect.sample(DVec2::new(1.0, 1.0)).unwrap();
        assert!((p - DVec3::new(1.5, 2.0, 3.25)).length() < 1e-12 && (n - DVec3::Y).length() < 1e-12);
        let s = Shape::Sphere {
            center: DVec3::ZERO,
            radius: 2.0,
        };
        let (p, n) = s.sample(DVec2::new(0.3, 0.7)).unwrap();
        assert!((p.length() - 2.0).abs() < 1e-12 && (p / 2.0 - n).length() < 1e-12);
    }
}
