//! Focusing by moving the whole lens (unit focusing): the film stays put and
//! the distance from the last vertex to the film changes.
//!
//! The focus distance is measured from the object plane to the film. The
//! thick lens gives the first answer in closed form; real rays then move
//! the film to the plane of least RMS spot for the axial object point.

use glam::DVec3;

use super::analysis::Analyzer;
use super::error::LensError;
use super::lens::Lens;
use super::paraxial::working_f_number;
use super::quadrature::gauss_legendre_unit;
use super::thick_lens::ThickLens;
use super::trace::{Outcome, Ray, TraceOptions};

/// Pupil rings used for the real-ray refinement.
const FOCUS_RINGS: usize = 12;
/// Fixed-point passes between object distance and film distance (at most).
const FOCUS_PASSES: usize = 8;
/// The passes stop once the film moves less than this, mm.
const FOCUS_TOLERANCE_MM: f64 = 1e-9;

/// Where the lens sits when focused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Focus {
    /// Focus distance asked for, object plane to film, m (None: infinity).
    pub focus_distance_m: Option<f64>,
    /// Object plane in front of the first vertex, mm (None: infinity).
    pub object_distance_mm: Option<f64>,
    /// Last vertex to film after real-ray refinement, mm.
    pub film_distance_mm: f64,
    /// Last vertex to the paraxial image, mm (thick lens).
    pub paraxial_film_distance_mm: f64,
    /// Paraxial lateral magnification (0 at infinity, negative: inverted).
    pub magnification: f64,
    /// Paraxial working f-number at this focus.
    pub working_f_number: f64,
}

/// Focuses `lens` at `focus_distance_m` (object plane to film; None is infinity).
pub fn focus(lens: &Lens, focus_distance_m: Option<f64>, wavelength_um: f64) -> Result<Focus, LensError> {
    let analyzer = Analyzer::new(lens, wavelength_um)?;
    focus_with(&analyzer, focus_distance_m)
}

/// [`focus`] with a prepared analyzer.
pub fn focus_with(analyzer: &Analyzer, focus_distance_m: Option<f64>) -> Result<Focus, LensError> {
    let first = &analyzer.first;
    let thick = ThickLens::from_first_order(first);
    let Some(d_m) = focus_distance_m.filter(|d| d.is_finite()) else {
        let film_distance_mm = best_focus_offset_mm(analyzer, None).unwrap_or(first.bfl_mm);
        return Ok(Focus {
            focus_distance_m: None,
            object_distance_mm: None,
            film_distance_mm,
            paraxial_film_distance_mm: first.bfl_mm,
            magnification: 0.0,
            working_f_number: first.f_number,
        });
    };
    if d_m <= 0.0 {
        return Err(LensError::BadFocusDistance(d_m));
    }
    let f = first.efl_mm;
    let minimum_m = (4.0 * f + thick.hiatus_mm() + 1e-9) / 1000.0;
    let sum = d_m * 1000.0 - thick.hiatus_mm();
    if f <= 0.0 || sum < 4.0 * f {
        return Err(LensError::FocusTooClose {
            requested_m: d_m,
            minimum_m: minimum_m.max(0.0),
        });
    }
    // a + b = sum, 1/a + 1/b = 1/f: the root with the image near f.
    let b = 0.5 * (sum - (sum * sum - 4.0 * f * sum).sqrt());
    let a = sum - b;
    let object_mm = a - thick.front_principal_z_mm;
    if object_mm <= 0.0 {
        return Err(LensError::FocusTooClose {
            requested_m: d_m,
            minimum_m,
        });
    }
    let paraxial_film_distance_mm = b + first.rear_principal_plane_mm;
    // Refine: the lens moves, so the object distance follows the film.
    let total_mm = d_m * 1000.0;
    let mut film = paraxial_film_distance_mm;
    for _ in 0..FOCUS_PASSES {
        let object = total_mm - first.lens_length_mm - film;
        if object <= 0.0 {
            break;
        }
        match best_focus_offset_mm(analyzer, Some(object)) {
            Some(next) if next.is_finite() => {
                let converged = (next - film).abs() < FOCUS_TOLERANCE_MM;
                film = next;
                if converged {
                    break;
                }
            }
            _ => break,
        }
    }
    let object_distance_mm = total_mm - first.lens_length_mm - film;
    Ok(Focus {
        focus_distance_m: Some(d_m),
        object_distance_mm: Some(object_distance_mm),
        film_distance_mm: film,
        paraxial_film_distance_mm,
        magnification: -b / a,
        working_f_number: working_f_number(&analyzer.model, first, object_distance_mm),
    })
}

/// Distance from the last vertex to the plane of least RMS spot for the
/// axial point at `object_mm` in front of the first vertex (None: infinity),
/// with the paraxial entrance pupil filled and real apertures clipping.
///
/// On axis the spot is symmetric, so one meridional ray per ring stands for
/// the ring; the RMS over a plane at offset z is a quadratic in z and its
/// minimum is closed-form.
#[must_use]
pub fn best_focus_offset_mm(analyzer: &Analyzer, object_mm: Option<f64>) -> Option<f64> {
    let first = &analyzer.first;
    let epr = 0.5 * first.entrance_pupil_diameter_mm;
    let z_last = analyzer.system.last_vertex_z_mm();
    let rings = gauss_legendre_unit(FOCUS_RINGS);
    let rays: Vec<Ray> = rings
        .iter()
        .map(|&(s, _)| {
            let h = s.sqrt() * epr;
            match object_mm {
                None => Ray {
                    origin: DVec3::new(0.0, h, -1.0),
                    direction: DVec3::Z,
                },
                Some(o) => {
                    let origin = DVec3::new(0.0, 0.0, -o);
                    Ray::new(origin, DVec3::new(0.0, h, first.entrance_pupil_position_mm) - origin)
                }
            }
        })
        .collect();
    let mut outcomes = Vec::with_capacity(rays.len());
    analyzer.system.trace_batch(
        &rays,
        TraceOptions {
            clip: true,
            fresnel: false,
        },
        &mut outcomes,
    );
    let (mut num, mut den) = (0.0, 0.0);
    for (&(_, w), outcome) in rings.iter().zip(&outcomes) {
        if let Outcome::Passed { ray, .. } = outcome {
            let Some(at_vertex) = ray.at_z(z_last) else { continue };
            let m = ray.direction.y / ray.direction.z;
            num += w * at_vertex.y * m;
            den += w * m * m;
        }
    }
    (den > 0.0).then(|| -num / den)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::medium::Medium;
    use crate::optics::surface::Surface;

    fn singlet() -> Lens {
        let mut front = Surface::spherical(51.68, 4.0, Medium::Constant { index: 1.5168 }, 6.0);
        front.is_stop = true;
        Lens::new("s", vec![front, Surface::spherical(0.0, 0.0, Medium::Air, 6.0)])
    }

    #[test]
    fn infinity_focus_is_near_the_paraxial_focus() {
        let lens = singlet();
        let f = focus(&lens, None, 0.5875618).unwrap();
        // Undercorrected spherical aberration: best focus is a little short.
        assert!(f.film_distance_mm < f.paraxial_film_distance_mm);
        assert!((f.film_distance_mm - f.paraxial_film_distance_mm).abs() < 0.5);
    }

    #[test]
    fn close_focus_moves_the_lens_out_and_keeps_the_distance() {
        let lens = singlet();
        let far = focus(&lens, None, 0.5875618).unwrap();
        let near = focus(&lens, Some(1.0), 0.5875618).unwrap();
        assert!(near.film_distance_mm > far.film_distance_mm + 2.0);
        let total = near.object_distance_mm.unwrap() + lens.length_mm() + near.film_distance_mm;
        assert!((total - 1000.0).abs() < 1e-9);
        assert!(near.magnification < 0.0 && near.working_f_number > far.working_f_number);
    }

    #[test]
    fn too_close_is_a_clear_error() {
        let err = focus(&singlet(), Some(0.1), 0.5875618).unwrap_err();
        assert!(matches!(err, LensError::FocusTooClose { .. }), "{err}");
        assert!(err.to_string().contains("closer than this lens can focus"));
        assert!(matches!(
            focus(&singlet(), Some(-1.0), 0.5875618),
            Err(LensError::BadFocusDistance(_))
        ));
    }
}
