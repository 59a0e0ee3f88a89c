//! The fields every analysis shows by default, defined once: the viewer's
//! fans, spots and quality panels, `lensbench quality` and `lensbench
//! analyze` all take fractions of the same full field.

use super::{Analyzer, max_field_rad, widest_unvignetted_field_rad};

/// Fractions of the full field the fans, spots and image-quality analyses
/// show: the axis, 0.7 (the classic zone) and the full field.
pub const FIELD_FRACTIONS: [f64; 3] = [0.0, 0.7, 1.0];
/// Fractions of the full field of the chief-ray table (distortion): the
/// axis is left out, where distortion is 0 / 0; 0.7 and 1 are shared with
/// [`FIELD_FRACTIONS`].
pub const CHIEF_RAY_FRACTIONS: [f64; 3] = [0.3, 0.7, 1.0];

/// The full field, rad: the field whose chief ray reaches the film corner
/// (`film_half_diagonal_mm` from the axis) at the paraxial focus, or the
/// edge of the lens's coverage for an object `object_distance_mm` in
/// front of the first vertex (None: infinity) where that is nearer (a
/// circular fisheye).
#[must_use]
pub fn full_field_rad(analyzer: &Analyzer, film_half_diagonal_mm: f64, object_distance_mm: Option<f64>) -> f64 {
    widest_unvignetted_field_rad(
        analyzer,
        max_field_rad(analyzer, film_half_diagonal_mm),
        object_distance_mm,
    )
}

/// `fractions` of the full field ([`full_field_rad`]), degrees.
#[must_use]
pub fn fields_deg(
    analyzer: &Analyzer,
    film_half_diagonal_mm: f64,
    object_distance_mm: Option<f64>,
    fractions: &[f64],
) -> Vec<f64> {
    let full = full_field_rad(analyzer, film_half_diagonal_mm, object_distance_mm).to_degrees();
    fractions.iter().map(|f| f * full).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::library::{default_lens, find_shipped};
    use crate::report::quality::{QualityOptions, quality};

    #[test]
    fn the_full_field_is_the_film_corner_or_the_coverage_edge() {
        let lens = default_lens();
        let an = Analyzer::new(&lens, lens.design_wavelength_um).unwrap();
        let corner = max_field_rad(&an, lens.film.half_diagonal_mm());
        assert!((full_field_rad(&an, lens.film.half_diagonal_mm(), None) - corner).abs() < 1e-9);
        let fisheye = find_shipped("fisheye-10mm").unwrap().load().unwrap();
        let an = Analyzer::new(&fisheye, fisheye.design_wavelength_um).unwrap();
        let corner = max_field_rad(&an, fisheye.film.half_diagonal_mm());
        let full = full_field_rad(&an, fisheye.film.half_diagonal_mm(), None);
        assert!(full < corner - 1e-3, "{full} vs {corner}");
    }

    #[test]
    fn quality_reports_the_viewers_fields() {
        let lens = default_lens();
        let an = Analyzer::new(&lens, lens.design_wavelength_um).unwrap();
        let want = fields_deg(&an, lens.film.half_diagonal_mm(), None, &FIELD_FRACTIONS);
        let report = quality(&lens, &QualityOptions::default()).unwrap();
        let got: Vec<f64> = report.fields.iter().map(|f| f.field_deg).collect();
        assert_eq!(got, want);
    }
}
