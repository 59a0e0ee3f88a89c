//! Depth of field and angle of view, as a photographer reads them, from
//! the lens's own paraxial data (principal planes and the exit pupil, so
//! pupil magnification and a thick lens's principal-plane gap are in).
//!
//! Distances are object plane to film, in metres (the focus scale's
//! convention). For an object at distance o in front of the front
//! principal plane the image lies i = f o / (o - f) behind the rear one;
//! its blur on the film is the cone from the exit pupil (diameter D',
//! at z') to the image point, cut by the film:
//! c = D' |z_i - z_film| / |z_i - z'|. The near and far limits are where
//! c equals the circle of confusion; the far limit is infinity when even
//! an object at infinity blurs less. The hyperfocal distance is the focus
//! whose far limit just reaches infinity.

use super::paraxial::FirstOrder;

/// Why a depth of field cannot be given.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("no depth of field: {0}")]
pub struct DofError(pub &'static str);

/// The paraxial data the depth of field needs, in the lens frame (z from
/// the first vertex toward the film, mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DofLens {
    /// Effective focal length, mm (positive).
    pub efl_mm: f64,
    /// Front principal plane H, mm.
    pub front_principal_z_mm: f64,
    /// Rear principal plane H', mm.
    pub rear_principal_z_mm: f64,
    /// Exit pupil, mm.
    pub exit_pupil_z_mm: f64,
    /// Exit pupil diameter at the working aperture, mm.
    pub exit_pupil_diameter_mm: f64,
}

impl DofLens {
    /// From first-order data (at the working aperture).
    #[must_use]
    pub fn from_first_order(first: &FirstOrder) -> Self {
        let last = first.lens_length_mm;
        Self {
            efl_mm: first.efl_mm,
            front_principal_z_mm: first.front_principal_plane_mm,
            rear_principal_z_mm: last + first.rear_principal_plane_mm,
            exit_pupil_z_mm: last + first.exit_pupil_position_mm,
            exit_pupil_diameter_mm: first.exit_pupil_diameter_mm,
        }
    }

    /// Where the image of an object `distance_mm` from the film lies, for
    /// the film at `film_z_mm`; None at or inside the focal length.
    fn image_z_mm(&self, film_z_mm: f64, distance_mm: f64) -> Option<f64> {
        let object_z = film_z_mm - distance_mm;
        let o = self.front_principal_z_mm - object_z;
        (o > self.efl_mm).then(|| self.rear_principal_z_mm + self.efl_mm * o / (o - self.efl_mm))
    }

    /// The blur diameter on the film of an object at `distance_mm` (None:
    /// no real image), mm; at infinity for `f64::INFINITY`.
    fn blur_mm(&self, film_z_mm: f64, distance_mm: f64) -> Option<f64> {
        let z_i = if distance_mm.is_infinite() {
            self.rear_principal_z_mm + self.efl_mm
        } else {
            self.image_z_mm(film_z_mm, distance_mm)?
        };
        let d = (z_i - self.exit_pupil_z_mm).abs();
        (d > 0.0).then(|| self.exit_pupil_diameter_mm * (z_i - film_z_mm).abs() / d)
    }

    /// The film position that focuses an object `distance_mm` from the
    /// film: o + i + HH' = distance, i = f o / (o - f), the far root.
    fn film_z_for(&self, distance_mm: f64) -> Option<f64> {
        let gap = self.rear_principal_z_mm - self.front_principal_z_mm;
        let l = distance_mm - gap;
        let f = self.efl_mm;
        let disc = l * l - 4.0 * l * f;
        if !(l > 0.0 && disc >= 0.0) {
            return None;
        }
        let o = 0.5 * (l + disc.sqrt());
        Some(self.rear_principal_z_mm + f * o / (o - f))
    }
}

/// Depth of field at one focus and aperture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthOfField {
    /// The focus distance, object plane to film, m.
    pub focus_distance_m: f64,
    /// The circle of confusion, mm.
    pub coc_mm: f64,
    /// The near limit, m.
    pub near_m: f64,
    /// The far limit, m; None: infinity.
    pub far_m: Option<f64>,
    /// The hyperfocal distance, object plane to film, m.
    pub hyperfocal_m: f64,
}

impl DepthOfField {
    /// True when an object at `distance_m` (object plane to film) lies
    /// between the near and far limits.
    #[must_use]
    pub fn contains(&self, distance_m: f64) -> bool {
        distance_m >= self.near_m && self.far_m.is_none_or(|far| distance_m <= far)
    }
}

/// Depth of field of `lens` focused at `focus_distance_m` (object plane to film)
/// with circle of confusion `coc_mm`.
pub fn depth_of_field(lens: &DofLens, focus_distance_m: f64, coc_mm: f64) -> Result<DepthOfField, DofError> {
    if !(lens.efl_mm > 0.0 && lens.exit_pupil_diameter_mm > 0.0) {
        return Err(DofError(
            "the lens does not form a real image (EFL or exit pupil not positive)",
        ));
    }
    if !(coc_mm.is_finite() && coc_mm > 0.0) {
        return Err(DofError("the circle of confusion must be above 0"));
    }
    if focus_distance_m.is_nan() || focus_distance_m <= 0.0 {
        return Err(DofError("the focus distance must be above 0"));
    }
    let focus_mm = focus_distance_m * 1e3;
    let film_z = if focus_mm.is_infinite() {
        lens.rear_principal_z_mm + lens.efl_mm
    } else {
        lens.film_z_for(focus_mm)
            .ok_or(DofError("the focus is closer than the lens can image (under 4 f)"))?
    };
    let blur = |d: f64| lens.blur_mm(film_z, d);
    let blurred = |d: f64| blur(d).is_none_or(|c| c > coc_mm);
    // The closest distance with a real image, where blur grows without
    // bound: the near search starts there and ends at a sharp distance
    // (the focus, or for infinity the first doubling that is sharp).
    let closest = film_z - lens.front_principal_z_mm + lens.efl_mm * (1.0 + 1e-9);
    let sharp = if focus_mm.is_finite() {
        focus_mm
    } else {
        let mut d = closest * 2.0;
        while blurred(d) && d < 1e15 {
            d *= 2.0;
        }
        d
    };
    let near = bisect(closest, sharp, blurred);
    let far = match blur(f64::INFINITY) {
        Some(c) if c <= coc_mm => None,
        _ => {
            // Grow the bracket until the blur passes the circle.
            let mut hi = sharp * 2.0;
            while !blurred(hi) {
                hi *= 2.0;
            }
            Some(bisect(hi, sharp, blurred))
        }
    };
    // Hyperfocal: the film just behind the infinity focus by the blur
    // cone's similar triangles, then the distance that film focuses.
    let z_inf = lens.rear_principal_z_mm + lens.efl_mm;
    let hyper_film = z_inf + coc_mm * (z_inf - lens.exit_pupil_z_mm).abs() / lens.exit_pupil_diameter_mm;
    let i = hyper_film - lens.rear_principal_z_mm;
    let o = lens.efl_mm * i / (i - lens.efl_mm);
    let hyperfocal_mm = hyper_film - (lens.front_principal_z_mm - o);
    Ok(DepthOfField {
        focus_distance_m,
        coc_mm,
        near_m: near * 1e-3,
        far_m: far.map(|d| d * 1e-3),
        hyperfocal_m: hyperfocal_mm * 1e-3,
    })
}

/// The boundary between `outside` (where `blurred` holds) and `focus`
/// (where it does not), by bisection in the logarithm of the distance.
fn bisect(outside: f64, focus: f64, blurred: impl Fn(f64) -> bool) -> f64 {
    let (mut a, mut b) = (outside.ln(), focus.ln());
    for _ in 0..80 {
        let mid = 0.5 * (a + b);
        if blurred(mid.exp()) {
            a = mid;
        } else {
            b = mid;
        }
    }
    (0.5 * (a + b)).exp()
}

/// The angle of view across a film, degrees, from real chief rays at the
/// infinity focus (distortion included: a fisheye's is not 2 atan(w/2f)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleOfView {
    /// Across the film's width.
    pub horizontal_deg: f64,
    /// Across its height.
    pub vertical_deg: f64,
    /// Across its diagonal.
    pub diagonal_deg: f64,
}

/// The angle of view of `an`'s lens over a `width_mm` x `height_mm` film:
/// twice the field angle whose real chief ray lands at half the width,
/// height and diagonal (up to 89.9 degrees each side); the reason where no
/// real chief ray off the axis reaches the image plane.
pub fn angle_of_view(an: &super::analysis::Analyzer, width_mm: f64, height_mm: f64) -> Result<AngleOfView, String> {
    let full = |half_mm: f64| -> Result<f64, String> {
        Ok(2.0 * super::analysis::chief::covered_field_rad(an, half_mm)?.to_degrees())
    };
    Ok(AngleOfView {
        horizontal_deg: full(0.5 * width_mm)?,
        vertical_deg: full(0.5 * height_mm)?,
        diagonal_deg: full(0.5 * width_mm.hypot(height_mm))?,
    })
}

/// Focus breathing: how the angle of view changes as the lens focuses
/// closer (the whole lens moves out, so the film sees a narrower field).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Breathing {
    /// Diagonal angle of view for objects on the focused plane, degrees:
    /// twice the field (its angle at the entrance pupil, as
    /// [`super::analysis::object_point`] defines it) whose real chief ray
    /// lands on the focused film's corner.
    pub diagonal_at_focus_deg: f64,
    /// The same at infinity focus, degrees.
    pub diagonal_at_infinity_deg: f64,
    /// 100 (at focus / at infinity - 1).
    pub change_percent: f64,
}

/// Focus breathing over a film of diagonal `diagonal_mm` for the object
/// plane `object_distance_mm` in front of the first vertex (None:
/// infinity, no breathing) and the film at `film_z_mm`; the infinity
/// angle is `an`'s own (film at the paraxial focus).
pub fn focus_breathing(
    an: &super::analysis::Analyzer,
    diagonal_mm: f64,
    object_distance_mm: Option<f64>,
    film_z_mm: f64,
) -> Result<Breathing, DofError> {
    let at_infinity = 2.0 * super::analysis::max_field_rad(an, 0.5 * diagonal_mm).to_degrees();
    let at_focus = match object_distance_mm {
        None => at_infinity,
        Some(d) => 2.0 * field_reaching_rad(an, 0.5 * diagonal_mm, d, film_z_mm)?.to_degrees(),
    };
    if at_infinity <= 0.0 {
        return Err(DofError("no real chief ray reaches the film"));
    }
    Ok(Breathing {
        diagonal_at_focus_deg: at_focus,
        diagonal_at_infinity_deg: at_infinity,
        change_percent: 100.0 * (at_focus / at_infinity - 1.0),
    })
}

/// The field whose chief ray from the object plane `object_mm` in front
/// lands at `height_mm` on the plane `film_z_mm` (bisection to 1e-6 rad,
/// up to 89.9 degrees; the widest field with a chief ray where the film's
/// corner lies outside the lens's coverage).
fn field_reaching_rad(
    an: &super::analysis::Analyzer,
    height_mm: f64,
    object_mm: f64,
    film_z_mm: f64,
) -> Result<f64, DofError> {
    let reaches = |field: f64| {
        super::analysis::chief_of(an, field, Some(object_mm), film_z_mm).is_ok_and(|(_, h)| h.abs() < height_mm)
    };
    if !reaches(1e-6) {
        return Err(DofError("no chief ray from the focused plane reaches the film"));
    }
    let (mut lo, mut hi) = (0.0, 89.9f64.to_radians());
    if reaches(hi) {
        return Ok(hi);
    }
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if reaches(mid) { lo = mid } else { hi = mid }
    }
    Ok(lo)
}

/// The film that sees `to_diagonal_deg` through a lens that covers
/// `from_diagonal_deg` on `film`: the same shape, scaled by
/// tan(to / 2) / tan(from / 2) (a crop, as a camera's crop mode; the lens's
/// distortion changes the match by its difference between the two
/// diagonals). None when the angles are not between 0 and 180 degrees.
#[must_use]
pub fn crop_to_angle(film: super::FilmSize, from_diagonal_deg: f64, to_diagonal_deg: f64) -> Option<super::FilmSize> {
    let ok = |d: f64| d > 0.0 && d < 180.0;
    if !(ok(from_diagonal_deg) && ok(to_diagonal_deg)) {
        return None;
    }
    let half_tan = |deg: f64| (0.5 * deg).to_radians().tan();
    let k = half_tan(to_diagonal_deg) / half_tan(from_diagonal_deg);
    Some(super::FilmSize {
        width_mm: film.width_mm * k,
        height_mm: film.height_mm * k,
    })
}

/// The circle of confusion photographers use by default for a film:
/// its diagonal over 1500 (0.029 mm for 36 x 24 mm).
#[must_use]
pub fn default_coc_mm(film_width_mm: f64, film_height_mm: f64) -> f64 {
    film_width_mm.hypot(film_height_mm) / 1500.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A thin lens: principal planes and pupils at the lens.
    fn thin(f: f64, n: f64) -> DofLens {
        DofLens {
            efl_mm: f,
            front_principal_z_mm: 0.0,
            rear_principal_z_mm: 0.0,
            exit_pupil_z_mm: 0.0,
            exit_pupil_diameter_mm: f / n,
        }
    }

    #[test]
    fn a_thin_lens_matches_the_textbook_formulas() {
        // H = f^2 / (N c) + f; with s the object distance from the lens,
        // near = s (H - f) / (H + s - 2 f), far = s (H - f) / (H - s).
        let (f, n, c) = (50.0, 4.0, 0.03);
        let lens = thin(f, n);
        let h = f * f / (n * c) + f;
        for s in [1000.0, 3000.0, 8000.0] {
            // Object to film: the object distance plus the film's, which
            // stays where it focuses s.
            let film = f * s / (s - f);
            let dof = depth_of_field(&lens, (s + film) * 1e-3, c).unwrap();
            let near = s * (h - f) / (h + s - 2.0 * f);
            let far = s * (h - f) / (h - s);
            let (got_near, got_far) = (dof.near_m * 1e3 - film, dof.far_m.unwrap() * 1e3 - film);
            assert!(
                (got_near - near).abs() < 1e-6 * near,
                "near at {s}: {got_near} vs {near}"
            );
            assert!((got_far - far).abs() < 1e-6 * far, "far at {s}: {got_far} vs {far}");
        }
        // Focused at the hyperfocal distance the far limit is infinity and
        // the near one half of it.
        let dof = depth_of_field(&lens, 10.0, c).unwrap();
        let hyper = dof.hyperfocal_m * 1e3;
        assert!((hyper - (h + f * h / (h - f))).abs() < 1e-6 * hyper, "{hyper} vs {h}");
        let at_h = depth_of_field(&lens, dof.hyperfocal_m, c).unwrap();
        assert!(at_h.far_m.is_none() || at_h.far_m.unwrap() > 1e4);
        // Beyond the hyperfocal distance the far limit is infinity; at
        // infinity focus the near limit is the hyperfocal distance.
        assert!(
            depth_of_field(&lens, dof.hyperfocal_m * 1.5, c)
                .unwrap()
                .far_m
                .is_none()
        );
        let at_inf = depth_of_field(&lens, f64::INFINITY, c).unwrap();
        assert!(at_inf.far_m.is_none());
        // There the near limit is H - f from the lens, H from the film
        // (the film f behind it).
        assert!((at_inf.near_m * 1e3 - h).abs() < 1e-6 * h, "{} vs {h}", at_inf.near_m);
    }

    #[test]
    fn pupil_magnification_moves_the_limits_and_bad_input_is_refused() {
        // The same f and aperture, the exit pupil pushed toward the film:
        // the blur cone narrows, so the depth of field grows.
        let base = thin(50.0, 2.8);
        let retro = DofLens {
            exit_pupil_z_mm: 30.0,
            exit_pupil_diameter_mm: base.exit_pupil_diameter_mm * 0.4,
            ..base
        };
        let (a, b) = (
            depth_of_field(&base, 2.0, 0.03).unwrap(),
            depth_of_field(&retro, 2.0, 0.03).unwrap(),
        );
        assert!(b.near_m < a.near_m && b.far_m.unwrap() > a.far_m.unwrap());
        assert!(depth_of_field(&base, 0.1, 0.03).is_err(), "closer than 4 f");
        assert!(depth_of_field(&base, 2.0, 0.0).is_err());
        assert!((default_coc_mm(36.0, 24.0) - 0.028844).abs() < 1e-5);
    }

    #[test]
    fn the_double_gauss_sees_about_a_normal_lens_angle() {
        let lens = crate::io::library::default_lens();
        let an = crate::optics::analysis::Analyzer::new(&lens, lens.design_wavelength_um).unwrap();
        let aov = angle_of_view(&an, 36.0, 24.0).unwrap();
        // 2 atan(21.63 / 50), less a little barrel... within a degree.
        let paraxial = 2.0 * (0.5 * 36f64.hypot(24.0) / an.first.efl_mm).atan().to_degrees();
        assert!((aov.diagonal_deg - paraxial).abs() < 1.5, "{aov:?} vs {paraxial}");
        assert!(aov.horizontal_deg > aov.vertical_deg && aov.diagonal_deg > aov.horizontal_deg);
    }

    #[test]
    fn focusing_closer_narrows_the_view_by_the_thin_lens_ratio() {
        // Unit focusing: at magnification m the film sits f (1 + m) behind
        // the rear principal plane, so tan(half angle) shrinks by 1 / (1 + m)
        // to first order (the pupils of the double Gauss are near its
        // principal planes; 3% slack covers the difference and distortion).
        let lens = crate::io::library::default_lens();
        let an = crate::optics::analysis::Analyzer::new(&lens, lens.design_wavelength_um).unwrap();
        let diagonal = lens.film.half_diagonal_mm() * 2.0;
        let inf = focus_breathing(&an, diagonal, None, an.paraxial_focus_z_mm()).unwrap();
        assert_eq!(inf.change_percent, 0.0);
        let focus = crate::optics::focus::focus_with(&an, Some(0.5)).unwrap();
        let film_z = an.system.last_vertex_z_mm() + focus.film_distance_mm;
        let close = focus_breathing(&an, diagonal, focus.object_distance_mm, film_z).unwrap();
        assert!(close.change_percent < -5.0, "{close:?}");
        let half = |deg: f64| (0.5 * deg).to_radians().tan();
        let ratio = half(close.diagonal_at_focus_deg) / half(close.diagonal_at_infinity_deg);
        let expected = 1.0 / (1.0 + focus.magnification.abs());
        assert!((ratio / expected - 1.0).abs() < 0.03, "{ratio} vs {expected}");
    }

    #[test]
    fn a_crop_narrows_the_diagonal_angle_to_the_target() {
        let film = crate::optics::FilmSize::FULL_FRAME;
        let crop = crop_to_angle(film, 84.0, 47.0).unwrap();
        let diag = crop.width_mm.hypot(crop.height_mm);
        let full = film.width_mm.hypot(film.height_mm);
        // An ideal (f tan θ) lens: the crop's diagonal subtends 47 degrees.
        let f = 0.5 * full / 42f64.to_radians().tan();
        assert!((2.0 * (0.5 * diag / f).atan().to_degrees() - 47.0).abs() < 1e-9);
        assert!((crop.width_mm / crop.height_mm - 1.5).abs() < 1e-12);
        assert_eq!(crop_to_angle(film, 0.0, 47.0), None);
    }
}
