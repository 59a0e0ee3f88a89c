//! Clear apertures sized from real rays, as optical-design programs size
//! the "automatic" semi-diameters a prescription leaves out: the largest
//! height at which the rays that fill the stop, from every field up to the
//! largest, meet each surface. For a wide angle the paraxial beam is far
//! off (the chief ray's slope tan 50° is not its real path), and apertures
//! sized from it make neighbouring surfaces cross.
//!
//! Also: where two neighbouring surfaces would still cross inside their
//! apertures, the height at which they meet, so an import can limit the
//! apertures there and say so instead of refusing the file.

use glam::DVec2;

use super::aim::{Aimer, ObjectPoint};
use super::error::LensError;
use super::lens::Lens;
use super::paraxial::ParaxialModel;
use super::surface::Surface;
use super::trace::{TraceOptions, TraceSystem};

/// Points aimed around the stop's rim per field (besides its centre).
pub const RIM_POINTS: usize = 24;
/// The fields traced, as fractions of the largest.
pub const FIELD_FRACTIONS: [f64; 6] = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];

/// The largest height, mm, at which real rays meet each surface (index
/// as `lens.surfaces`): light from infinity at `max_field_rad` times
/// [`FIELD_FRACTIONS`] (in the meridional plane, +y), each field's rays
/// aimed at the stop's centre and [`RIM_POINTS`] points of its rim (the
/// stop's semi-aperture as the lens has it), traced without apertures.
/// None for a surface no ray reached (a field that cannot be aimed is
/// left out).
pub fn beam_heights_mm(lens: &Lens, max_field_rad: f64) -> Result<Vec<Option<f64>>, LensError> {
    let wavelength_um = lens.design_wavelength_um;
    let model = ParaxialModel::new(lens, wavelength_um)?;
    let system = TraceSystem::new(lens, wavelength_um);
    let aimer = Aimer::new(&system, &model);
    let stop_mm = lens.surfaces[model.stop].semi_aperture_mm;
    let targets: Vec<DVec2> = std::iter::once(DVec2::ZERO)
        .chain((0..RIM_POINTS).map(|k| {
            let phi = std::f64::consts::TAU * k as f64 / RIM_POINTS as f64;
            DVec2::new(phi.sin(), phi.cos()) * stop_mm
        }))
        .collect();
    let mut heights: Vec<Option<f64>> = vec![None; lens.surfaces.len()];
    // Each field starts from the previous field's solutions.
    let mut guesses: Vec<Option<DVec2>> = vec![None; targets.len()];
    for fraction in FIELD_FRACTIONS {
        let object = ObjectPoint::AtInfinity {
            field_rad: max_field_rad * fraction,
        };
        for (target, guess) in targets.iter().zip(guesses.iter_mut()) {
            let entry = guess
                .and_then(|g| aimer.aim(object, *target, Some(g)))
                .or_else(|| aimer.aim_with_continuation(object, *target));
            *guess = entry;
            let Some(entry) = entry else { continue };
            let (path, _) = system.trace_path(aimer.ray_through(object, entry), TraceOptions::GEOMETRIC);
            // path[0] is the start point; path[i + 1] the hit on surface i.
            for (height, hit) in heights.iter_mut().zip(path.iter().skip(1)) {
                let r = hit.x.hypot(hit.y);
                if r.is_finite() {
                    *height = Some(height.map_or(r, |h: f64| h.max(r)));
                }
            }
        }
    }
    Ok(heights)
}

/// Where surfaces `a` and the next one, `b`, `a.thickness_mm` behind it,
/// first meet going out from the axis within their apertures: the height,
/// mm, at which the gap between them closes, or None when they do not
/// cross.
#[must_use]
pub fn crossing_height_mm(a: &Surface, b: &Surface) -> Option<f64> {
    const SAMPLES: usize = 400;
    let gap = |r: f64| a.thickness_mm + b.sag(r * r).unwrap_or(0.0) - a.sag(r * r).unwrap_or(0.0);
    let r_max = a.semi_aperture_mm.min(b.semi_aperture_mm);
    if r_max.is_nan() || r_max <= 0.0 || gap(0.0) < 0.0 {
        return (gap(0.0) < 0.0).then_some(0.0);
    }
    let mut lo = 0.0;
    for k in 1..=SAMPLES {
        let r = r_max * k as f64 / SAMPLES as f64;
        if gap(r) < 0.0 {
            // Bisect between the last open height and this one.
            let mut hi = r;
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if gap(mid) < 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(lo);
        }
        lo = r;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::medium::Medium;

    #[test]
    fn on_axis_the_beam_is_the_stop_and_off_axis_it_grows_away_from_it() {
        let lens = crate::io::library::default_lens();
        let stop = lens.stop_index().unwrap();
        let axial = beam_heights_mm(&lens, 0.0).unwrap();
        let at_stop = axial[stop].unwrap();
        assert!(
            (at_stop - lens.surfaces[stop].semi_aperture_mm).abs() < 1e-9,
            "{at_stop}"
        );
        let wide = beam_heights_mm(&lens, 20f64.to_radians()).unwrap();
        assert!(
            (wide[stop].unwrap() - at_stop).abs() < 1e-9,
            "the stop is filled, no more"
        );
        assert!(
            wide[0].unwrap() > axial[0].unwrap() + 1.0,
            "the front element takes the oblique beam"
        );
    }

    #[test]
    fn two_surfaces_meet_where_their_sags_close_the_gap() {
        // A front curving away from a flat back: the gap only grows.
        let a = Surface::spherical(-20.0, 1.0, Medium::Constant { index: 1.5 }, 15.0);
        let b = Surface::spherical(f64::INFINITY, 5.0, Medium::Air, 15.0);
        assert_eq!(crossing_height_mm(&a, &b), None);
        let a = Surface::spherical(20.0, 1.0, Medium::Constant { index: 1.5 }, 15.0);
        let b = Surface::spherical(-20.0, 5.0, Medium::Air, 15.0);
        // gap(r) = 1 - 2 (20 - sqrt(400 - r^2)) closes at r^2 = 400 - 19.5^2.
        let expected = (400.0f64 - 19.5 * 19.5).sqrt();
        let got = crossing_height_mm(&a, &b).unwrap();
        assert!((got - expected).abs() < 1e-9, "{got} vs {expected}");
    }
}
