//! Brute-force checks of exit-pupil bounds: how many sampled rays survive
//! (efficiency) and how much of the light the bounds hold (coverage).

use glam::{DVec2, DVec3};

use super::pupil::ExitPupil;
use super::trace::{Outcome, Ray, TraceOptions, TraceSystem};

const CLIP_ONLY: TraceOptions = TraceOptions {
    clip: true,
    fresnel: false,
};

fn passes(system: &TraceSystem, pupil: &ExitPupil, r: f64, p: DVec2) -> bool {
    let film = DVec3::new(r, 0.0, pupil.film_z_mm);
    let ray = Ray::new(film, DVec3::new(p.x, p.y, pupil.plane_z_mm) - film);
    matches!(system.trace_reverse(ray, CLIP_ONLY), Outcome::Passed { .. })
}

/// Centres of an n x n grid of the unit square.
fn grid(n: usize) -> impl Iterator<Item = DVec2> {
    (0..n * n).map(move |i| DVec2::new(((i % n) as f64 + 0.5) / n as f64, ((i / n) as f64 + 0.5) / n as f64))
}

/// Fraction of rays sampled from the bounds (n x n stratified) that pass
/// the lens at film radius `r`; None where the bounds say no light passes.
#[must_use]
pub fn survival(system: &TraceSystem, pupil: &ExitPupil, r: f64, n: usize) -> Option<f64> {
    let region = pupil.region_at(r)?;
    let passed = grid(n).filter(|&u| passes(system, pupil, r, region.sample(u))).count();
    Some(passed as f64 / (n * n) as f64)
}

/// Fraction of the rays that pass the lens at film radius `r` that lie
/// inside the bounds, from an n x n grid over the disc that holds every
/// passing ray (see [`ExitPupil::bounding_disc`]). None when the grid finds
/// no passing ray.
#[must_use]
pub fn coverage(system: &TraceSystem, pupil: &ExitPupil, r: f64, n: usize) -> Option<f64> {
    let (c, radius) = pupil.bounding_disc(system, r);
    let region = pupil.region_at(r);
    let (mut passing, mut covered) = (0usize, 0usize);
    for u in grid(n) {
        let p = DVec2::new(c, 0.0) + (u * 2.0 - DVec2::ONE) * radius;
        if (p - DVec2::new(c, 0.0)).length() > radius || !passes(system, pupil, r, p) {
            continue;
        }
        passing += 1;
        if region.as_ref().is_some_and(|g| g.contains(p)) {
            covered += 1;
        }
    }
    (passing > 0).then(|| covered as f64 / passing as f64)
}
