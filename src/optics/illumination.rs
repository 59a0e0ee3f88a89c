//! Relative illumination and geometric vignetting across the film.
//!
//! The irradiance at a film point from scene radiance L is
//! E = L ∫ T cos^4(θ) / Z^2 dA over the passing part of the sampling plane
//! (the realistic-camera paper's E = L A cos^4 θ / Z^2 made exact): θ is
//! the ray's angle to the axis at the film, Z the axial distance from the
//! film to the plane and T the Fresnel transmittance. Relative
//! illumination is E(h) / E(0).

use glam::{DVec2, DVec3};

use super::pupil::ExitPupil;
use super::trace::{Apertures, Outcome, Ray, TraceOptions, TraceSystem};

/// One point of the illumination curves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IlluminationPoint {
    /// Film radius (image height), mm.
    pub image_height_mm: f64,
    /// Irradiance relative to the axis (1 on axis); None when no light
    /// reaches the axis, so there is nothing to be relative to.
    pub relative: Option<f64>,
    /// Fraction of the stop-limited beam that gets past every other
    /// aperture (1: no geometric vignetting); None without a stop-only table.
    pub unvignetted_fraction: Option<f64>,
}

/// Centres of an n x n grid of the unit square.
fn grid(n: usize) -> impl Iterator<Item = DVec2> {
    (0..n * n).map(move |i| DVec2::new(((i % n) as f64 + 0.5) / n as f64, ((i / n) as f64 + 0.5) / n as f64))
}

/// Irradiance per unit radiance at film radius `r` (sr), integrating over
/// the pupil bounds with an n x n stratified grid; 0 where no light passes.
#[must_use]
pub fn irradiance(system: &TraceSystem, pupil: &ExitPupil, r: f64, n: usize, fresnel: bool) -> f64 {
    let Some(region) = pupil.region_at(r) else { return 0.0 };
    let film = DVec3::new(r, 0.0, pupil.film_z_mm);
    let z = (pupil.plane_z_mm - pupil.film_z_mm).abs();
    let options = TraceOptions { clip: true, fresnel };
    let sum: f64 = grid(n)
        .map(|u| {
            let p = region.sample(u);
            let ray = Ray::new(film, DVec3::new(p.x, p.y, pupil.plane_z_mm) - film);
            match system.trace_reverse(ray, options) {
                Outcome::Passed { transmittance, .. } => transmittance * ray.direction.z.powi(4),
                Outcome::Blocked { .. } => 0.0,
            }
        })
        .sum();
    region.area_mm2 * sum / (n * n) as f64 / (z * z)
}

/// Of the rays through the stop alone (sampled from `stop_pupil`, bounds
/// for [`Apertures::StopOnly`]), the share that also passes every other
/// aperture; None where none passes the stop.
#[must_use]
pub fn unvignetted_fraction(system: &TraceSystem, stop_pupil: &ExitPupil, r: f64, n: usize) -> Option<f64> {
    let region = stop_pupil.region_at(r)?;
    let film = DVec3::new(r, 0.0, stop_pupil.film_z_mm);
    let (mut through_stop, mut through_all) = (0usize, 0usize);
    for u in grid(n) {
        let p = region.sample(u);
        let ray = Ray::new(film, DVec3::new(p.x, p.y, stop_pupil.plane_z_mm) - film);
        if system
            .clearance_reverse(ray, Apertures::StopOnly)
            .is_some_and(|c| c.excess_mm <= 0.0)
        {
            through_stop += 1;
            if system
                .clearance_reverse(ray, Apertures::All)
                .is_some_and(|c| c.excess_mm <= 0.0)
            {
                through_all += 1;
            }
        }
    }
    (through_stop > 0).then(|| through_all as f64 / through_stop as f64)
}

/// Relative illumination from the axis to `max_radius_mm` in `steps` equal
/// steps, each integrated on an n x n grid. With `stop_only` (bounds of the
/// stop alone, computed with [`Apertures::StopOnly`]) the geometric
/// vignetting is reported too: the share of the stop's beam that every
/// other aperture lets through.
#[must_use]
pub fn relative_illumination(
    system: &TraceSystem,
    pupil: &ExitPupil,
    stop_only: Option<&ExitPupil>,
    max_radius_mm: f64,
    steps: usize,
    n: usize,
    fresnel: bool,
) -> Vec<IlluminationPoint> {
    let steps = steps.max(1);
    let on_axis = irradiance(system, pupil, 0.0, n, fresnel);
    (0..=steps)
        .map(|i| {
            let r = max_radius_mm * i as f64 / steps as f64;
            let e = irradiance(system, pupil, r, n, fresnel);
            // None where no light gets through the stop at all: a share of
            // nothing is no number.
            let unvignetted_fraction = stop_only.and_then(|stop_pupil| unvignetted_fraction(system, stop_pupil, r, n));
            IlluminationPoint {
                image_height_mm: r,
                relative: (on_axis > 0.0).then(|| e / on_axis),
                unvignetted_fraction,
            }
        })
        .collect()
}

/// The relative-illumination curve of a lens as an analyzer sees it, with
/// the film `film_distance_mm` behind the last vertex, from the axis to
/// `corner_mm`: builds the pupil bounds (all apertures, and the stop alone
/// for the vignetting fraction) and integrates `steps` + 1 points on n x n
/// grids, Fresnel losses included.
#[must_use]
pub fn illumination_curve(
    an: &super::analysis::Analyzer,
    film_distance_mm: f64,
    corner_mm: f64,
    steps: usize,
    n: usize,
) -> Vec<IlluminationPoint> {
    // Bounds of a blade polygon's circle (see `pupil`); the rays are traced
    // through the real stop.
    let round_system = an.system.with_round_stop();
    let bounds = |apertures| {
        ExitPupil::for_film(
            &round_system,
            an.first.exit_pupil_position_mm,
            film_distance_mm,
            corner_mm,
            apertures,
        )
    };
    let (all, stop) = (bounds(Apertures::All), bounds(Apertures::StopOnly));
    relative_illumination(&an.system, &all, Some(&stop), corner_mm, steps, n, true)
}
