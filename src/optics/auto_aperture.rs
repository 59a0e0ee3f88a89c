//! Clear apertures sized from real rays, as optical-design programs size
//! the "automatic" semi-diameters a prescription leaves out: the largest
//! height at which the rays that fill the stop, from every field up to the
//! largest, meet each surface. For a wide angle the paraxial beam is far
//! off (the chief ray's slope tan 50° is not its real path), and apertures
//! sized from it make neighbouring surfaces cross.
//!
//! Also: where two neighbouring surfaces would still cross inside their
//! apertures, the height at which they meet, so an import can limit the
//! apertures there and say so instead of refusing the file; and
//! [`size_apertures`], the floating stop and automatic apertures of a
//! prescription as an import reads them (ENPD or FNUM, the largest field).

use glam::DVec2;

use super::aim::{Aimer, ObjectPoint};
use super::analysis::{Analyzer, max_field_rad};
use super::error::LensError;
use super::lens::{EntrancePupil, Lens};
use super::paraxial::{FirstOrder, ParaxialModel};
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

/// How a prescription sets its aperture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ApertureSpec {
    /// The entrance pupil's diameter, mm (Zemax ENPD).
    EntrancePupilDiameterMm(f64),
    /// The image-space f-number, EFL / EPD (Zemax FNUM).
    ImageFNumber(f64),
    /// The stop's own semi-aperture as given (Zemax FLOA).
    FloatByStop,
}

/// A prescription's largest field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MaxField {
    /// A field angle, degrees.
    AngleDeg(f64),
    /// A paraxial image height, mm.
    ParaxialImageHeightMm(f64),
    /// A real image height, mm (the real chief ray's).
    RealImageHeightMm(f64),
}

/// Margin on automatic clear apertures over the paraxial beam.
const AUTO_APERTURE_MARGIN: f64 = 1.08;

/// Sets the stop from `aperture` (the "floating stop" of ENPD and FNUM:
/// sized from the paraxial trace) and fills the clear apertures `lens`
/// leaves out (0) from the beam that fills the stop up to `field`: from
/// real rays where they can be aimed, else the paraxial beam (axial
/// marginal ray plus the chief ray at the largest field). Apertures that
/// cross are limited to where they meet. Returns what it did, one line a
/// surface, for the import's warnings.
///
/// # Errors
/// No stop, an entrance pupil that is not positive, or a lens whose
/// paraxial model cannot be built.
pub fn size_apertures(lens: &mut Lens, aperture: ApertureSpec, field: MaxField) -> Result<Vec<String>, LensError> {
    let mut warnings = Vec::new();
    let warnings = &mut warnings;
    let stop = lens.stop_index().ok_or(LensError::NoStop)?;
    // Given apertures that cross are limited before the model is built.
    limit_crossings(lens, warnings);
    // The stop's own size is the aperture: without one, the widest axial
    // beam the other surfaces' sizes pass, said aloud; else there is none.
    if aperture == ApertureSpec::FloatByStop && lens.surfaces[stop].semi_aperture_mm <= 0.0 {
        let (semi, limit) = stop_from_other_apertures(lens, stop)?.map_err(|why| LensError::NotAnalysable {
            what: "the aperture",
            reason: format!(
                "it floats with the stop's size (Zemax FLOA), but the stop, surface {}, has no size (DIAM), and {why}; give the stop a semi-diameter, or the aperture as ENPD or FNUM",
                stop + 1
            ),
        })?;
        lens.surfaces[stop].semi_aperture_mm = semi;
        warnings.push(format!(
            "the aperture floats with the stop's size (FLOA) but the stop, surface {}, has no size (DIAM): it is opened to the widest axial beam the other surfaces' clear apertures pass, semi-aperture {semi:.4} mm (surface {limit} limits it); give the stop a DIAM to set the aperture",
            stop + 1
        ));
    }
    // A provisional stop size so the paraxial model can be built.
    if lens.surfaces[stop].semi_aperture_mm <= 0.0 {
        lens.surfaces[stop].semi_aperture_mm = 1.0;
    }
    let provisional = |lens: &Lens| {
        let mut l = lens.clone();
        for s in &mut l.surfaces {
            if s.semi_aperture_mm <= 0.0 {
                s.semi_aperture_mm = 1e-3;
            }
            // Only the paraxial model is wanted: no obscuration to check
            // against the provisional sizes.
            s.obscuration_radius_mm = 0.0;
        }
        l
    };
    let model = ParaxialModel::new(&provisional(lens), lens.design_wavelength_um)?;
    let a = model.matrix_to_stop().a.abs();
    let target_epd = match aperture {
        ApertureSpec::EntrancePupilDiameterMm(d) => Some(d),
        ApertureSpec::ImageFNumber(n) => {
            let first = FirstOrder::from_model(&model, lens.length_mm(), lens.design_wavelength_um)?;
            // |EFL|: a system with an intermediate image has a negative
            // focal length and still an entrance pupil EFL / F# across.
            Some(first.efl_mm.abs() / n)
        }
        ApertureSpec::FloatByStop => None,
    };
    if let Some(epd) = target_epd {
        if !(epd.is_finite() && epd > 0.0) {
            return Err(LensError::BadSetting {
                field: "entrance pupil diameter",
                value: format!("{epd}"),
                reason: "must be positive",
            });
        }
        lens.surfaces[stop].semi_aperture_mm = 0.5 * epd * a;
        lens.entrance_pupil = Some(EntrancePupil {
            diameter_mm: epd,
            stop_semi_aperture_mm: lens.surfaces[stop].semi_aperture_mm,
        });
    }
    // Automatic clear apertures: first from the paraxial beam, then, where
    // real rays can be aimed, from them.
    let automatic: Vec<usize> = (0..lens.surfaces.len())
        .filter(|&i| lens.surfaces[i].semi_aperture_mm <= 0.0)
        .collect();
    let epr = 0.5 * lens.surfaces[stop].semi_aperture_mm / a * 2.0;
    let model = ParaxialModel::new(&provisional(lens), lens.design_wavelength_um)?;
    let to_stop = model.matrix_to_stop();
    let u = max_field_slope(&provisional(lens), &model, field);
    let marginal = model.trace(epr, 0.0);
    let chief = model.trace(-to_stop.b / to_stop.a * u, u);
    for (i, s) in lens.surfaces.iter_mut().enumerate() {
        if s.semi_aperture_mm > 0.0 {
            continue;
        }
        let beam = (marginal[i].y.abs() + chief[i].y.abs()) * AUTO_APERTURE_MARGIN;
        let limit = if s.radius_mm.is_finite() {
            0.98 * s.radius_mm.abs()
        } else {
            f64::INFINITY
        };
        s.semi_aperture_mm = beam.min(limit).max(1e-3);
    }
    let real = if automatic.is_empty() {
        None
    } else {
        // Apertures do not bound the rays traced; tiny ones keep the
        // paraxial sizes (which may cross) out of the validation.
        let mut unsized_lens = lens.clone();
        for &i in &automatic {
            unsized_lens.surfaces[i].semi_aperture_mm = 1e-3;
        }
        beam_heights_mm(&unsized_lens, u.atan()).ok()
    };
    for &i in &automatic {
        let s = &mut lens.surfaces[i];
        let limit = if s.radius_mm.is_finite() {
            0.98 * s.radius_mm.abs()
        } else {
            f64::INFINITY
        };
        match real.as_ref().and_then(|h| h[i]) {
            Some(h) => {
                // Just past the rim rays, so they pass.
                s.semi_aperture_mm = (h * (1.0 + 1e-9)).min(limit).max(1e-3);
                warnings.push(format!(
                    "surface {}: no DIAM; clear semi-aperture {:.4} mm from real rays",
                    i + 1,
                    s.semi_aperture_mm
                ));
            }
            None => warnings.push(format!(
                "surface {}: no DIAM; clear semi-aperture {:.4} mm from the paraxial beam (no real ray could be aimed)",
                i + 1,
                s.semi_aperture_mm
            )),
        }
    }
    limit_crossings(lens, warnings);
    Ok(std::mem::take(warnings))
}

/// The stop semi-aperture, mm, of the widest on-axis beam from infinity
/// that every other surface's clear aperture passes (real rays aimed at
/// the stop's edge, bisected on its height), and the surface (1-based)
/// that limits it; the reason (completing "the stop has no size, and ...")
/// when another surface has no size either, or no axial ray passes.
fn stop_from_other_apertures(lens: &Lens, stop: usize) -> Result<Result<(f64, usize), String>, LensError> {
    let others = lens.surfaces.iter().enumerate().filter(|&(i, _)| i != stop);
    if let Some((i, _)) = others.clone().find(|(_, s)| s.semi_aperture_mm <= 0.0) {
        return Ok(Err(format!(
            "surface {} has none either, so nothing sizes the stop",
            i + 1
        )));
    }
    let widest = others.map(|(_, s)| s.semi_aperture_mm).fold(0.0, f64::max);
    let mut open = lens.clone();
    // Wide enough that the stop itself never clips the rays tried.
    let ceiling = 4.0 * widest;
    open.surfaces[stop].semi_aperture_mm = ceiling;
    let wavelength_um = lens.design_wavelength_um;
    let model = ParaxialModel::new(&open, wavelength_um)?;
    let system = TraceSystem::new(&open, wavelength_um);
    let aimer = Aimer::new(&system, &model);
    let axis = ObjectPoint::AtInfinity { field_rad: 0.0 };
    let clipped = TraceOptions {
        clip: true,
        fresnel: false,
    };
    // What the ray through the stop at height h meets: Ok(None) it passes,
    // Ok(Some(surface)) blocked there, Err(()) it cannot be aimed.
    let blocked_at = |h: f64| -> Result<Option<usize>, ()> {
        let entry = aimer.aim(axis, DVec2::new(0.0, h), None).ok_or(())?;
        Ok(match system.trace(aimer.ray_through(axis, entry), clipped) {
            super::trace::Outcome::Passed { .. } => None,
            super::trace::Outcome::Blocked { surface, .. } => Some(surface),
        })
    };
    let (mut lo, mut hi) = (1e-6 * ceiling, ceiling);
    match blocked_at(lo) {
        Ok(None) => {}
        Ok(Some(surface)) => return Ok(Err(format!("even the axial ray is blocked at surface {surface}"))),
        Err(()) => return Ok(Err("no axial ray can be aimed at its centre".to_owned())),
    }
    let mut limit = match blocked_at(hi) {
        Ok(None) => return Ok(Ok((hi, stop + 1))),
        Ok(Some(surface)) => surface,
        // Past where rays can be aimed: the bisection finds the edge.
        Err(()) => stop + 1,
    };
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        match blocked_at(mid) {
            Ok(None) => lo = mid,
            Ok(Some(surface)) => (hi, limit) = (mid, surface),
            Err(()) => hi = mid,
        }
    }
    Ok(Ok((lo, limit)))
}

/// Where neighbouring surfaces cross inside their clear apertures (the
/// file's design does not fit its own beam), limits both apertures to the
/// height where they meet and says so, instead of refusing the file.
fn limit_crossings(lens: &mut Lens, warnings: &mut Vec<String>) {
    for i in 0..lens.surfaces.len().saturating_sub(1) {
        let (a, b) = (&lens.surfaces[i], &lens.surfaces[i + 1]);
        let Some(height) = crossing_height_mm(a, b) else {
            continue;
        };
        if height <= 1e-3 {
            // Crossing on the axis: nothing to limit; validation says so.
            continue;
        }
        for s in &mut lens.surfaces[i..=i + 1] {
            s.semi_aperture_mm = s.semi_aperture_mm.min(height);
        }
        warnings.push(format!(
            "surfaces {} and {} cross {height:.4} mm from the axis; both clear semi-apertures are limited to that height",
            i + 1,
            i + 2
        ));
    }
}

/// The paraxial chief-ray slope of the largest field: angles directly,
/// paraxial image heights over the focal length, real image heights by
/// solving the real chief ray for that height (so a distorting wide angle
/// gets its true field).
fn max_field_slope(lens: &Lens, model: &ParaxialModel, field: MaxField) -> f64 {
    let efl =
        FirstOrder::from_model(model, lens.length_mm(), lens.design_wavelength_um).map_or(f64::NAN, |f| f.efl_mm.abs());
    match field {
        MaxField::AngleDeg(deg) if deg > 0.0 => deg.to_radians().tan(),
        MaxField::ParaxialImageHeightMm(h) if h > 0.0 => h / efl,
        // The chief ray is traced unclipped, so the provisional apertures
        // do not matter.
        MaxField::RealImageHeightMm(h) if h > 0.0 => {
            Analyzer::new(lens, lens.design_wavelength_um).map_or(h / efl, |an| max_field_rad(&an, h).tan())
        }
        _ => 0.0,
    }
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
