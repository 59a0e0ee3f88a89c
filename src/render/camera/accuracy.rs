//! What a lens model costs: its rays against the exact trace's for the
//! same film points and pupil samples, and how fast each makes them.
//!
//! Error is measured where the rays land on the focused object plane (the
//! plane the film is conjugate to), in mm there and in pixels of a
//! 1920-wide render (object-plane mm times the paraxial magnification, over
//! the film's pixel pitch). Focused at infinity there is no such plane: the
//! angle between the two rays times the focal length gives the pixels, and
//! the millimetres are absent. A sample is misclassified when one model
//! lets it through and the other does not.

use std::time::Instant;

use glam::{DVec2, DVec3};

use super::{CameraRay, CameraSettings, LensCamera, LensModel};
use crate::optics::{Lens, LensError};
use crate::render::sampling::{SobolSampler, dims};

/// Film points across and down the film.
const FILM_GRID: (usize, usize) = (24, 16);
/// Pupil samples per film point.
const PUPIL_SAMPLES: u32 = 64;
/// The render width the pixel errors are for.
pub const REFERENCE_WIDTH_PX: f64 = 1920.0;

/// A lens model against the exact trace.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelAccuracy {
    /// The model.
    pub model: LensModel,
    /// Samples drawn (film points x pupil samples).
    pub samples: usize,
    /// Samples both models let through (the errors are over these).
    pub rays_compared: usize,
    /// RMS distance between the two rays on the focused object plane, mm;
    /// None at infinity focus or with no ray to compare ([`Self::note`]).
    pub rms_error_mm: Option<f64>,
    /// Largest such distance, mm.
    pub max_error_mm: Option<f64>,
    /// RMS error in pixels of a 1920-wide render; None with no ray to
    /// compare.
    pub rms_error_px_1920: Option<f64>,
    /// Largest error, pixels of a 1920-wide render.
    pub max_error_px_1920: Option<f64>,
    /// Fraction of the samples that one model passes and the other blocks.
    pub misclassified_fraction: f64,
    /// Rays per second through the model, one thread.
    pub rays_per_s: f64,
    /// Rays per second through the exact trace, one thread, same samples.
    pub exact_rays_per_s: f64,
    /// Time to set the model up after an edit (the table's grid; the
    /// thick lens's matrix), ms, one thread.
    pub build_ms: f64,
    /// Why a number is absent, if one is.
    pub note: Option<String>,
}

/// Compares `model` with the exact trace for `lens` set up by `settings`
/// (its `model` field is ignored), at the design wavelength.
pub fn model_accuracy(lens: &Lens, settings: &CameraSettings, model: LensModel) -> Result<ModelAccuracy, LensError> {
    let exact = LensCamera::new(
        lens,
        &CameraSettings {
            model: LensModel::Exact,
            ..*settings
        },
    )?;
    let approx = LensCamera::new(lens, &CameraSettings { model, ..*settings })?;
    let wavelength_um = exact.lens().design_wavelength_um;
    let samples = film_samples(&exact);
    let exact_rays: Vec<Option<CameraRay>> = samples
        .iter()
        .map(|&(f, u)| exact.exact_ray(f, u, wavelength_um))
        .collect();
    let model_rays: Vec<Option<CameraRay>> = samples
        .iter()
        .map(|&(f, u)| approx.generate_ray(f, u, wavelength_um))
        .collect();
    let errors = Errors::of(&exact, &exact_rays, &model_rays);
    let film = exact.film();
    let pitch_mm = film.width_mm / REFERENCE_WIDTH_PX;
    let px = |mm: f64| mm * errors.to_film / pitch_mm;
    let compared = errors.values.len();
    let rms = (compared > 0).then(|| (errors.values.iter().map(|e| e * e).sum::<f64>() / compared as f64).sqrt());
    let max = errors.values.iter().copied().reduce(f64::max);
    let note = if compared == 0 {
        Some("no sample passes both models".to_owned())
    } else if !errors.on_plane {
        Some("focused at infinity: no object plane to measure millimetres on; pixels from the rays' angle".to_owned())
    } else {
        None
    };
    Ok(ModelAccuracy {
        model,
        samples: samples.len(),
        rays_compared: compared,
        rms_error_mm: rms.filter(|_| errors.on_plane),
        max_error_mm: max.filter(|_| errors.on_plane),
        rms_error_px_1920: rms.map(px),
        max_error_px_1920: max.map(px),
        misclassified_fraction: errors.misclassified as f64 / samples.len().max(1) as f64,
        rays_per_s: rays_per_s(&samples, |f, u| approx.generate_ray(f, u, wavelength_um)),
        exact_rays_per_s: rays_per_s(&samples, |f, u| exact.exact_ray(f, u, wavelength_um)),
        build_ms: build_ms(&approx),
        note,
    })
}

/// Film points on a grid over the film, each with Sobol pupil samples.
fn film_samples(camera: &LensCamera) -> Vec<(DVec2, DVec2)> {
    let film = camera.film();
    let sampler = SobolSampler { seed: 5 };
    let (nx, ny) = FILM_GRID;
    let mut out = Vec::with_capacity(nx * ny * PUPIL_SAMPLES as usize);
    for j in 0..ny {
        for i in 0..nx {
            let f = DVec2::new(
                ((i as f64 + 0.5) / nx as f64 - 0.5) * film.width_mm,
                ((j as f64 + 0.5) / ny as f64 - 0.5) * film.height_mm,
            );
            let pixel = (j * nx + i) as u32;
            out.extend((0..PUPIL_SAMPLES).map(|k| (f, sampler.get_2d(pixel, k, dims::PUPIL))));
        }
    }
    out
}

/// The errors of the samples both models pass, in object-plane mm (or
/// film mm at infinity), and how many one passes alone.
struct Errors {
    values: Vec<f64>,
    misclassified: usize,
    /// Object-plane (or film) mm to film mm.
    to_film: f64,
    on_plane: bool,
}

impl Errors {
    fn of(exact: &LensCamera, exact_rays: &[Option<CameraRay>], model_rays: &[Option<CameraRay>]) -> Self {
        let focus = exact.focus();
        let plane_m = focus.object_distance_mm.map(|d| d * 1e-3);
        let efl_mm = exact.thick().thick.efl_mm;
        let mut values = Vec::new();
        let mut misclassified = 0;
        for (e, m) in exact_rays.iter().zip(model_rays) {
            match (e, m) {
                (Some(e), Some(m)) => values.push(match plane_m {
                    Some(z) => match (on_plane(e, z), on_plane(m, z)) {
                        (Some(a), Some(b)) => (a - b).length() * 1e3,
                        _ => continue,
                    },
                    None => e.direction.angle_between(m.direction) * efl_mm,
                }),
                (None, None) => {}
                _ => misclassified += 1,
            }
        }
        Self {
            values,
            misclassified,
            to_film: if plane_m.is_some() {
                focus.magnification.abs()
            } else {
                1.0
            },
            on_plane: plane_m.is_some(),
        }
    }
}

/// Where a scene ray meets the plane z = `z_m` (scene metres); None when
/// it runs parallel to it or away from it.
fn on_plane(ray: &CameraRay, z_m: f64) -> Option<DVec3> {
    let t = (z_m - ray.origin_m.z) / ray.direction.z;
    (t.is_finite() && t > 0.0).then(|| ray.origin_m + ray.direction * t)
}

/// Rays per second of `generate` over `samples`, the faster of two runs.
fn rays_per_s(samples: &[(DVec2, DVec2)], generate: impl Fn(DVec2, DVec2) -> Option<CameraRay>) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..2 {
        let start = Instant::now();
        let passed = samples.iter().filter(|&&(f, u)| generate(f, u).is_some()).count();
        std::hint::black_box(passed);
        best = best.min(start.elapsed().as_secs_f64());
    }
    samples.len() as f64 / best.max(1e-12)
}

/// The fastest of five set-ups of the camera's model, ms.
fn build_ms(camera: &LensCamera) -> f64 {
    (0..5)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(camera.rebuild_model());
            start.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min)
}
