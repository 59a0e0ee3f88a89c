//! Lens validation: every check names the surface and the reason, and never
//! panics, whatever numbers it is given.

use super::departure::Departure;
use super::error::LensError;
use super::lens::Lens;
use super::medium::{DESIGN_RANGE_UM, VISIBLE_RANGE_UM};
use super::qpoly::MAX_Q_TERMS;
use super::surface::Surface;

/// Steps across the visible range (0.36-0.83 um) at which every medium
/// must have a finite index of at least 1: fine enough (5 nm) that a
/// dispersion formula's pole inside the band cannot hide between them.
const INDEX_CHECK_STEPS: usize = 94;
/// The most surfaces a lens may have.
pub const MAX_SURFACES: usize = 256;
/// The largest film side, mm (a 1 m plate is already no camera's).
pub const MAX_FILM_MM: f64 = 1000.0;
/// Blade counts of a polygonal stop: a real iris has 5 to about 20; the
/// GPU renderer takes up to 64.
pub const BLADES: std::ops::RangeInclusive<u32> = 3..=64;
/// Heights sampled per surface pair when looking for crossings.
const CROSSING_SAMPLES: usize = 48;
/// Surfaces may touch (edge contact) within this tolerance, in mm.
const CROSSING_TOLERANCE_MM: f64 = 1e-9;

/// Checks that `lens` can be traced; the first problem found is returned.
pub fn validate(lens: &Lens) -> Result<(), LensError> {
    if lens.surfaces.is_empty() {
        return Err(LensError::Empty);
    }
    check_settings(lens)?;
    check_stop(lens)?;
    for (i, s) in lens.surfaces.iter().enumerate() {
        check_surface(i + 1, s)?;
    }
    check_media(lens)?;
    check_placements(lens)?;
    check_crossings(lens)
}

/// Largest thickness or air space, mm (1 km): a telescope's mirrors are
/// metres apart; 1e300 is a typo or a hostile file, not a lens.
pub const MAX_THICKNESS_MM: f64 = 1e6;
/// Largest clear semi-aperture, mm (100 m: the largest telescopes are
/// 40 m across).
pub const MAX_SEMI_APERTURE_MM: f64 = 1e5;
/// Largest refractive index of any optical material (germanium is about
/// 4.0 in the infrared).
pub const MAX_INDEX: f64 = 5.0;

/// Largest decentre, mm: beyond it a group has left any real lens.
const MAX_DECENTRE_MM: f64 = 1000.0;

/// Placements name surfaces that exist, in order without overlaps, with
/// finite values and tilts under 90 degrees (the group still faces along
/// the axis, so rays meet it in sequence).
fn check_placements(lens: &Lens) -> Result<(), LensError> {
    let mut next_free = 0;
    for g in &lens.placements {
        let bad = |field: &'static str, value: String, reason: &'static str| LensError::BadPlacement {
            first: g.first + 1,
            last: g.last + 1,
            field,
            value,
            reason,
        };
        if g.first > g.last || g.last >= lens.surfaces.len() {
            return Err(bad(
                "surfaces",
                format!("{}-{}", g.first + 1, g.last + 1),
                "a group runs from a surface of the lens to one at or after it",
            ));
        }
        if g.first < next_free {
            return Err(bad(
                "surfaces",
                format!("{}-{}", g.first + 1, g.last + 1),
                "groups must be in surface order and must not overlap",
            ));
        }
        next_free = g.last + 1;
        for (field, v) in g.placement.values() {
            if !v.is_finite() {
                return Err(bad(field, format!("{v}"), "must be a finite number"));
            }
        }
        for (field, v) in &g.placement.values()[..2] {
            if v.abs() > MAX_DECENTRE_MM {
                return Err(bad(field, format!("{v}"), "a decentre is at most 1000 mm"));
            }
        }
        for (field, v) in &g.placement.values()[2..4] {
            if v.abs() >= 90.0 {
                return Err(bad(
                    field,
                    format!("{v}"),
                    "a tilt about x or y must be under 90 degrees, so the group still faces along the axis",
                ));
            }
        }
    }
    Ok(())
}

/// The lens-wide settings: film, stop shape, focus, f-stop, wavelength,
/// surface count, entrance pupil.
fn check_settings(lens: &Lens) -> Result<(), LensError> {
    let bad = |field: &'static str, value: f64, reason: &'static str| {
        Err(LensError::BadSetting {
            field,
            value: format!("{value}"),
            reason,
        })
    };
    if lens.surfaces.len() > MAX_SURFACES {
        return Err(LensError::BadSetting {
            field: "surfaces",
            value: lens.surfaces.len().to_string(),
            reason: "a lens may have at most 256 surfaces",
        });
    }
    for (field, v) in [
        ("film width_mm", lens.film.width_mm),
        ("film height_mm", lens.film.height_mm),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= MAX_FILM_MM) {
            return bad(field, v, "a film side must be finite, above 0 and at most 1000 mm");
        }
    }
    if let super::lens::StopShape::Polygon { blades, rotation_rad } = lens.stop_shape {
        if !BLADES.contains(&blades) {
            return Err(LensError::BadSetting {
                field: "stop_shape blades",
                value: blades.to_string(),
                reason: "an iris has 3 to 64 blades",
            });
        }
        if !rotation_rad.is_finite() {
            return bad(
                "stop_shape rotation",
                rotation_rad,
                "the rotation must be a finite angle",
            );
        }
    }
    if let Some(d) = lens.focus_distance_m
        && (d <= 0.0 || d.is_nan())
    {
        return bad(
            "focus_distance_m",
            d,
            "the focus distance must be above 0 (or infinity)",
        );
    }
    if let Some(n) = lens.f_stop
        && !(n.is_finite() && n > 0.0)
    {
        return bad("f_stop", n, "the f-number must be finite and above 0");
    }
    let (lo, hi) = DESIGN_RANGE_UM;
    for &w in std::iter::once(&lens.design_wavelength_um).chain(&lens.wavelengths_um) {
        if !(w >= lo && w <= hi) {
            return bad("design_wavelength_um", w, "a design wavelength must lie in 0.2-30 um");
        }
    }
    if let Some(p) = lens.entrance_pupil
        && !(p.diameter_mm.is_finite() && p.diameter_mm > 0.0 && p.stop_semi_aperture_mm.is_finite())
    {
        return bad(
            "entrance_pupil diameter_mm",
            p.diameter_mm,
            "the entrance pupil must be finite and above 0",
        );
    }
    Ok(())
}

fn check_stop(lens: &Lens) -> Result<(), LensError> {
    let stops: Vec<usize> = lens
        .surfaces
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_stop)
        .map(|(i, _)| i + 1)
        .collect();
    match stops.as_slice() {
        [] => Err(LensError::NoStop),
        [_] => Ok(()),
        [first, second, ..] => Err(LensError::SeveralStops {
            first: *first,
            second: *second,
        }),
    }
}

fn check_departure(number: usize, d: &Departure) -> Result<(), LensError> {
    match d {
        Departure::None => Ok(()),
        Departure::Odd(beta) => {
            if beta.iter().all(|b| b.is_finite()) {
                Ok(())
            } else {
                Err(LensError::NotFinite {
                    surface: number,
                    field: "odd-asphere coefficient",
                })
            }
        }
        Departure::Q {
            norm_radius_mm,
            coefficients,
            ..
        } => {
            if coefficients.len() > MAX_Q_TERMS {
                return Err(LensError::BadQType {
                    surface: number,
                    reason: format!(
                        "{} Q coefficients, at most {MAX_Q_TERMS} are supported",
                        coefficients.len()
                    ),
                });
            }
            if !(norm_radius_mm.is_finite() && *norm_radius_mm > 0.0) {
                return Err(LensError::BadQType {
                    surface: number,
                    reason: format!("normalisation radius {norm_radius_mm} mm must be positive"),
                });
            }
            if coefficients.iter().all(|a| a.is_finite()) {
                Ok(())
            } else {
                Err(LensError::NotFinite {
                    surface: number,
                    field: "Q-type coefficient",
                })
            }
        }
    }
}

fn check_surface(number: usize, s: &Surface) -> Result<(), LensError> {
    let finite = |field: &'static str, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            Err(LensError::NotFinite { surface: number, field })
        }
    };
    if s.radius_mm.is_nan() || s.radius_mm == 0.0 {
        return Err(LensError::NotFinite {
            surface: number,
            field: "radius (use infinity for flat)",
        });
    }
    finite("conic constant", s.conic)?;
    finite("thickness", s.thickness_mm)?;
    finite("clear semi-aperture", s.semi_aperture_mm)?;
    for (field, value, limit) in [
        ("thickness", s.thickness_mm, MAX_THICKNESS_MM),
        ("clear semi-aperture", s.semi_aperture_mm, MAX_SEMI_APERTURE_MM),
    ] {
        if value.abs() > limit {
            return Err(LensError::Implausible {
                surface: number,
                field,
                value,
                limit,
                unit: " mm",
            });
        }
    }
    if let crate::optics::Medium::Model { nd, vd } = s.medium
        && !(nd.is_finite() && vd.is_finite() && vd > 0.0)
    {
        return Err(LensError::NotFinite {
            surface: number,
            field: "model glass nd and Vd (finite, Vd above 0)",
        });
    }
    for a in s.asphere {
        finite("asphere coefficient", a)?;
    }
    check_departure(number, &s.departure)?;
    if s.departure.is_some() && s.asphere.iter().any(|&a| a != 0.0) {
        return Err(LensError::MixedAsphere { surface: number });
    }
    if s.semi_aperture_mm <= 0.0 {
        return Err(LensError::BadAperture {
            surface: number,
            semi_aperture_mm: s.semi_aperture_mm,
        });
    }
    if !(s.obscuration_radius_mm >= 0.0 && s.obscuration_radius_mm < s.semi_aperture_mm) {
        return Err(LensError::BadObscuration {
            surface: number,
            radius_mm: s.obscuration_radius_mm,
            semi_aperture_mm: s.semi_aperture_mm,
        });
    }
    if let Some(limit_mm) = conic_limit_mm(s)
        && s.semi_aperture_mm > limit_mm
    {
        return Err(LensError::ApertureBeyondSurface {
            surface: number,
            semi_aperture_mm: s.semi_aperture_mm,
            limit_mm,
        });
    }
    if s.sag(s.semi_aperture_mm.powi(2)).is_none_or(|z| !z.is_finite()) {
        return Err(LensError::NotFinite {
            surface: number,
            field: "sag at the clear aperture",
        });
    }
    Ok(())
}

/// The largest radius at which a conic surface exists (|R| for a sphere), or
/// None when it exists at every radius.
fn conic_limit_mm(s: &Surface) -> Option<f64> {
    let q = (1.0 + s.conic) * s.curvature_per_mm() * s.curvature_per_mm();
    (q > 0.0).then(|| 1.0 / q.sqrt())
}

/// The visible (0.36-0.83 um) in 5 nm steps.
fn visible_steps() -> impl Iterator<Item = f64> + Clone {
    let (lo, hi) = VISIBLE_RANGE_UM;
    (0..=INDEX_CHECK_STEPS).map(move |k| lo + (hi - lo) * k as f64 / INDEX_CHECK_STEPS as f64)
}

/// The first medium without a real index of at least 1 at one of
/// `wavelengths`, as the error.
fn check_indices(lens: &Lens, wavelengths: impl Iterator<Item = f64> + Clone) -> Result<(), LensError> {
    for (i, s) in lens.surfaces.iter().enumerate() {
        for wavelength_um in wavelengths.clone() {
            let index = s.medium.index_at(wavelength_um);
            if index.is_finite() && index > MAX_INDEX {
                return Err(LensError::Implausible {
                    surface: i + 1,
                    field: "the index of the medium after it",
                    value: index,
                    limit: MAX_INDEX,
                    unit: "",
                });
            }
            if !index.is_finite() || index < 1.0 {
                return Err(LensError::IndexBelowOne {
                    surface: i + 1,
                    medium: s.medium.label(),
                    index,
                    wavelength_um,
                });
            }
        }
    }
    Ok(())
}

/// Whether every medium of `lens` has an index across the visible, as the
/// renderer needs; an infrared lens in germanium or ZnSe does not.
pub fn check_visible_media(lens: &Lens) -> Result<(), LensError> {
    check_indices(lens, visible_steps()).map_err(|e| match e {
        LensError::IndexBelowOne {
            surface,
            medium,
            wavelength_um,
            ..
        } => LensError::OpaqueInVisible {
            surface,
            medium,
            wavelength_um,
        },
        // An infrared material's formula extrapolated into the visible can
        // run past any real index there: it has none the renderer can use.
        LensError::Implausible { surface, .. } => {
            let medium = &lens.surfaces[surface - 1].medium;
            LensError::OpaqueInVisible {
                surface,
                medium: medium.label(),
                wavelength_um: visible_steps()
                    .find(|&w| medium.index_at(w) > MAX_INDEX)
                    .unwrap_or(VISIBLE_RANGE_UM.0),
            }
        }
        other => other,
    })
}

fn check_media(lens: &Lens) -> Result<(), LensError> {
    // Each design wavelength; and the visible in 5 nm steps for a lens
    // designed in it (one designed outside it, infrared or ultraviolet,
    // may be in a material opaque there: it analyses, and the renderer
    // refuses it).
    let design = std::iter::once(lens.design_wavelength_um).chain(lens.wavelengths_um.iter().copied());
    check_indices(lens, design)?;
    if !lens.designed_outside_visible() {
        check_indices(lens, visible_steps())?;
    }
    check_mirror_media(lens)?;
    let last = lens.surfaces.len();
    let medium = &lens.surfaces[last - 1].medium;
    if medium.index_at(lens.design_wavelength_um) != 1.0 {
        return Err(LensError::ImageSpaceNotAir {
            surface: last,
            medium: medium.label(),
        });
    }
    Ok(())
}

/// A mirror's medium is the one in front of it (light comes back into it).
fn check_mirror_media(lens: &Lens) -> Result<(), LensError> {
    for (i, s) in lens.surfaces.iter().enumerate() {
        let before = lens.medium_before(i);
        if s.mirror && s.medium != *before {
            return Err(LensError::MirrorMedium {
                surface: i + 1,
                before: before.label(),
                after: s.medium.label(),
            });
        }
    }
    Ok(())
}

/// Neighbouring surfaces must not cross inside their clear apertures:
/// the gap along the direction light travels between them (toward -z
/// after an odd number of mirrors) stays at least 0. A dummy plane (a
/// flat surface with the same medium on both sides, e.g. a stop) bends no
/// ray and may sit anywhere, inside an element's sag too (as Zemax allows
/// and lens patents place stops): the check skips it and compares the
/// real surfaces on either side of it.
fn check_crossings(lens: &Lens) -> Result<(), LensError> {
    let signs = lens.travel_signs();
    let z = lens.vertex_positions_mm();
    let has_mirrors = lens.mirror_count() > 0;
    let real: Vec<usize> = (0..lens.surfaces.len()).filter(|&i| !is_dummy(lens, i)).collect();
    for pair in real.windows(2) {
        let (i, j) = (pair[0], pair[1]);
        let (a, b) = (&lens.surfaces[i], &lens.surfaces[j]);
        let sign = signs[i + 1];
        let distance_mm = z[j] - z[i];
        let r_max = a.semi_aperture_mm.min(b.semi_aperture_mm);
        let worst = (0..=CROSSING_SAMPLES)
            .map(|k| {
                let r = r_max * k as f64 / CROSSING_SAMPLES as f64;
                let gap = sign * (distance_mm + b.sag(r * r).unwrap_or(0.0) - a.sag(r * r).unwrap_or(0.0));
                (r, gap)
            })
            .fold((0.0, f64::INFINITY), |w, c| if c.1 < w.1 { c } else { w });
        if worst.1 < -CROSSING_TOLERANCE_MM && has_mirrors && sign * distance_mm < 0.0 {
            return Err(LensError::ThicknessAgainstTravel {
                surface: i + 1,
                thickness_mm: distance_mm,
                travel: if sign > 0.0 { "+z" } else { "-z" },
            });
        }
        if worst.1 < -CROSSING_TOLERANCE_MM {
            return Err(LensError::SurfacesCross {
                surface: i + 1,
                next: j + 1,
                height_mm: worst.0,
                gap_mm: worst.1,
            });
        }
    }
    Ok(())
}

/// A flat, non-reflecting surface between two equal media: a plane that
/// only clips (a stop, a dummy), not an optical surface.
fn is_dummy(lens: &Lens, i: usize) -> bool {
    let s = &lens.surfaces[i];
    !s.mirror && s.curvature_per_mm() == 0.0 && !s.has_asphere() && s.medium == *lens.medium_before(i)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::medium::Medium;

    fn singlet() -> Lens {
        let mut front = Surface::spherical(50.0, 5.0, Medium::Constant { index: 1.5 }, 10.0);
        front.is_stop = true;
        Lens::new(
            "singlet",
            vec![front, Surface::spherical(-50.0, 0.0, Medium::Air, 10.0)],
        )
    }

    fn check(edit: impl FnOnce(&mut Lens), expected: &str) {
        let mut lens = singlet();
        edit(&mut lens);
        let err = validate(&lens).expect_err("lens should be invalid").to_string();
        assert!(err.contains(expected), "message {err:?} should contain {expected:?}");
    }

    #[test]
    fn valid_singlet_passes() {
        validate(&singlet()).expect("valid");
    }

    #[test]
    fn each_problem_names_its_surface() {
        check(|l| l.surfaces[0].is_stop = false, "no surface is marked");
        check(|l| l.surfaces[1].is_stop = true, "surfaces 1 and 2 are both");
        check(|l| l.surfaces[1].thickness_mm = f64::NAN, "surface 2: thickness");
        check(
            |l| l.surfaces[0].medium = Medium::Constant { index: 0.9 },
            "surface 1: the medium",
        );
        check(
            |l| l.surfaces[1].semi_aperture_mm = 60.0,
            "surface 2: clear semi-aperture 60",
        );
        check(|l| l.surfaces[0].semi_aperture_mm = -1.0, "must be positive");
        check(|l| l.surfaces[0].thickness_mm = 0.5, "surfaces 1 and 2 cross");
        check(
            |l| l.surfaces[1].medium = Medium::Constant { index: 1.2 },
            "must be air",
        );
        check(|l| l.surfaces.clear(), "no surfaces");
    }

    #[test]
    fn lengths_and_indices_no_lens_has_are_refused() {
        check(
            |l| l.surfaces[1].thickness_mm = 1e300,
            "surface 2: thickness 1e300 is beyond",
        );
        check(
            |l| l.surfaces[0].medium = Medium::Constant { index: 1e12 },
            "surface 1: the index of the medium after it 1e12 is beyond",
        );
        check(
            |l| l.surfaces[0].medium = Medium::Model { nd: 1.5, vd: f64::NAN },
            "surface 1: model glass nd and Vd",
        );
        check(
            |l| l.surfaces[0].medium = Medium::Model { nd: 1.5, vd: -3.0 },
            "surface 1: model glass nd and Vd",
        );
        // A 22 m telescope's spacings are fine.
        let mut far = singlet();
        far.surfaces[1].thickness_mm = 22_000.0;
        validate(&far).unwrap();
    }
}
