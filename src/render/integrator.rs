//! Light transport in the scene, one wavelength at a time: a small path
//! tracer with next-event estimation (light sampling) and cosine-weighted
//! diffuse bounces, combined by multiple importance sampling (power
//! heuristic). The lens is handled by the camera; this only answers "what
//! spectral radiance arrives along this scene ray".

use glam::{DVec2, DVec3};

use super::sampling::Pcg32;
use super::scene::{EPSILON_M, Material, Scene};
use super::spectrum::rgb_to_spectrum;
use super::texture::Texture;

/// How far paths go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathSettings {
    /// Diffuse bounces after the first hit (0: direct light only).
    pub max_bounces: u32,
}

impl Default for PathSettings {
    fn default() -> Self {
        Self { max_bounces: 3 }
    }
}

/// A scene with its light list, ready for tracing.
#[derive(Clone, Debug)]
pub struct Integrator {
    /// The scene.
    pub scene: Scene,
    lights: Vec<usize>,
    settings: PathSettings,
}

fn spectral(texture: &Texture, uv: DVec2, nm: f64) -> f64 {
    rgb_to_spectrum(texture.at(uv), nm)
}

/// A unit vector in the hemisphere about `n`, cosine-distributed.
fn cosine_hemisphere(n: DVec3, u: DVec2) -> DVec3 {
    let r = u.x.sqrt();
    let phi = std::f64::consts::TAU * u.y;
    let (t, b) = n.any_orthonormal_pair();
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u.x).max(0.0).sqrt()).normalize()
}

fn power_heuristic(a: f64, b: f64) -> f64 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 { a2 / (a2 + b2) } else { 0.0 }
}

impl Integrator {
    /// Prepares `scene`.
    #[must_use]
    pub fn new(scene: Scene, settings: PathSettings) -> Self {
        let lights = scene.lights();
        Self {
            scene,
            lights,
            settings,
        }
    }

    /// Spectral radiance at `nm` arriving at `origin` from direction `-dir`
    /// (that is, seen looking along unit `dir`).
    #[must_use]
    pub fn radiance(&self, origin: DVec3, dir: DVec3, nm: f64, rng: &mut Pcg32) -> f64 {
        let (mut o, mut d) = self.scene.world_ray(origin, dir);
        let mut throughput = 1.0;
        let mut total = 0.0;
        // pdf (solid angle) of the diffuse sample that made this segment;
        // None for camera rays and mirror bounces (no light sampling there).
        let mut bsdf_pdf: Option<f64> = None;
        for bounce in 0..=self.settings.max_bounces + 1 {
            let Some(hit) = self.scene.intersect(o, d, f64::INFINITY) else {
                total += throughput * rgb_to_spectrum(self.scene.environment.radiance(d), nm);
                break;
            };
            match &self.scene.objects[hit.object].material {
                Material::Emissive { texture, strength } => {
                    if hit.front {
                        let le = spectral(texture, hit.uv, nm) * strength;
                        let w = match bsdf_pdf {
                            Some(pb) => power_heuristic(pb, self.light_pdf(hit.object, o, hit.point, hit.normal)),
                            None => 1.0,
                        };
                        total += throughput * le * w;
                    }
                    break;
                }
                Material::Mirror(tint) => {
                    throughput *= rgb_to_spectrum(*tint, nm);
                    d = d - hit.normal * (2.0 * d.dot(hit.normal));
                    o = hit.point + hit.normal * EPSILON_M;
                    bsdf_pdf = None;
                }
                Material::Diffuse(texture) => {
                    if bounce > self.settings.max_bounces {
                        break;
                    }
                    let albedo = spectral(texture, hit.uv, nm);
                    let p = hit.point + hit.normal * EPSILON_M;
                    total += throughput * albedo * self.direct(p, hit.normal, nm, rng);
                    d = cosine_hemisphere(hit.normal, rng.next_2d());
                    bsdf_pdf = Some(d.dot(hit.normal).max(0.0) / std::f64::consts::PI);
                    throughput *= albedo;
                    o = p;
                }
            }
            if throughput == 0.0 {
                break;
            }
        }
        total
    }

    /// Solid-angle pdf of light sampling choosing `point` on emitter
    /// `object` seen from `from`.
    fn light_pdf(&self, object: usize, from: DVec3, point: DVec3, normal: DVec3) -> f64 {
        if !self.lights.contains(&object) {
            return 0.0;
        }
        let to = point - from;
        let dist2 = to.length_squared();
        let cos_l = normal.dot(-to.normalize()).abs();
        if cos_l <= 0.0 {
            return 0.0;
        }
        dist2 / (cos_l * self.scene.objects[object].shape.area() * self.lights.len() as f64)
    }

    /// Light sampling: radiance from one randomly chosen emitter, times the
    /// Lambertian 1/pi and cosine, MIS-weighted against diffuse sampling.
    fn direct(&self, p: DVec3, n: DVec3, nm: f64, rng: &mut Pcg32) -> f64 {
        if self.lights.is_empty() {
            return 0.0;
        }
        let pick = ((rng.next_f64() * self.lights.len() as f64) as usize).min(self.lights.len() - 1);
        let obj = &self.scene.objects[self.lights[pick]];
        let Some((q, nq)) = obj.shape.sample(rng.next_2d()) else {
            return 0.0;
        };
        let Material::Emissive { texture, strength } = &obj.material else {
            return 0.0;
        };
        let to = q - p;
        let dist2 = to.length_squared();
        let w = to / dist2.sqrt();
        let (cos_s, cos_l) = (n.dot(w), nq.dot(-w));
        if cos_s <= 0.0 || cos_l <= 0.0 || !self.scene.visible(p, q) {
            return 0.0;
        }
        let pdf_light = dist2 / (cos_l * obj.shape.area() * self.lights.len() as f64);
        let pdf_bsdf = cos_s / std::f64::consts::PI;
        let uv = match obj.shape {
            super::scene::Shape::Rect { .. } => DVec2::splat(0.5),
            _ => DVec2::ZERO,
        };
        let le = spectral(texture, uv, nm) * strength;
        le * cos_s / std::f64::consts::PI / pdf_light * power_heuristic(pdf_light, pdf_bsdf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::{Environment, Object, Shape};

    #[test]
    fn furnace_diffuse_sphere_in_uniform_light() {
        // A grey sphere in a uniform environment of radiance 1, albedo a,
        // with enough bounces looks like radiance 1 x (sum of a^k) limited
        // by the bounce count: with one bounce allowed, a + a^2... only the
        // environment lights it, so a view of it gives a (direct) + a^2
        // (one diffuse bounce onto itself is impossible for a convex
        // sphere): exactly a.
        let a = 0.6;
        let scene = Scene {
            name: "furnace".into(),
            objects: vec![Object {
                shape: Shape::Sphere {
                    center: DVec3::new(0.0, 0.0, 3.0),
                    radius: 1.0,
                },
                material: Material::Diffuse(Texture::Constant(DVec3::splat(a))),
            }],
            environment: Environment::Constant(DVec3::ONE),
            pose: None,
        };
        let integrator = Integrator::new(scene, PathSettings { max_bounces: 2 });
        let mut rng = Pcg32::new(1);
        let n = 20_000;
        let mean: f64 = (0..n)
            .map(|_| integrator.radiance(DVec3::ZERO, DVec3::Z, 550.0, &mut rng))
            .sum::<f64>()
            / n as f64;
        let expected = rgb_to_spectrum(DVec3::splat(a), 550.0);
        assert!((mean - expected).abs() < 0.01, "{mean} vs {expected}");
    }

    #[test]
    fn light_sampling_and_hits_agree_under_mis() {
        // A diffuse floor lit by a square emitter: the estimate is the same
        // whatever the mix, and matches the closed form for a small light
        // straight above: E = Le A cos cos / d^2, L = albedo E / pi.
        let le = 10.0;
        let scene = Scene {
            name: "lamp".into(),
            objects: vec![
                Object {
                    shape: Shape::Plane {
                        point: DVec3::ZERO,
                        normal: DVec3::Y,
                    },
                    material: Material::Diffuse(Texture::Constant(DVec3::ONE)),
                },
                Object {
                    shape: Shape::Rect {
                        center: DVec3::new(0.0, 2.0, 0.0),
                        u: DVec3::X * 0.05,
                        v: DVec3::NEG_Z * 0.05,
                    },
                    material: Material::Emissive {
                        texture: Texture::Constant(DVec3::ONE),
                        strength: le,
                    },
                },
            ],
            environment: Environment::Constant(DVec3::ZERO),
            pose: None,
        };
        let integrator = Integrator::new(scene, PathSettings { max_bounces: 0 });
        let mut rng = Pcg32::new(3);
        let n = 40_000;
        let o = DVec3::new(0.0, 1.0, -1.0);
        let d = (DVec3::ZERO - o).normalize();
        let mean: f64 = (0..n).map(|_| integrator.radiance(o, d, 550.0, &mut rng)).sum::<f64>() / n as f64;
        let white = rgb_to_spectrum(DVec3::ONE, 550.0);
        let expected = white * white * le * 0.01 / 4.0 / std::f64::consts::PI;
        assert!((mean / expected - 1.0).abs() < 0.03, "{mean} vs {expected}");
    }
}
