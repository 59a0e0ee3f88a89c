//! Ghosts of a plano-convex singlet against their closed form, and the
//! analysis on shipped lenses.

use super::*;
use crate::optics::{Lens, Medium, Surface};

const R_MM: f64 = 50.0;
const N: f64 = 1.5;
const T_MM: f64 = 5.0;

/// A stop 2 mm in front of a plano-convex lens (convex side to the
/// object).
fn plano_convex(stop_semi_mm: f64) -> Lens {
    Lens::new(
        "plano-convex",
        vec![
            Surface::stop(2.0, stop_semi_mm),
            Surface::spherical(R_MM, T_MM, Medium::Constant { index: N }, 12.0),
            Surface::spherical(0.0, 90.0, Medium::Air, 12.0),
        ],
    )
}

fn options(analyzer: &Analyzer, film_z_mm: Option<f64>) -> GhostOptions {
    GhostOptions {
        field_rad: 0.0,
        object_distance_mm: None,
        film_z_mm: film_z_mm.unwrap_or_else(|| analyzer.paraxial_focus_z_mm()),
        coatings: Vec::new(),
        rays_across: 64,
        coc_mm: 0.03,
    }
}

/// The ghost of the singlet by Gaussian imaging, surface by surface: the
/// front surface images infinity to s1 = n R / (n - 1); the flat back face
/// mirrors that point to 2t - s1; the front face, a concave mirror of
/// focal length R / 2 for the returning light, images that virtual object
/// to s' with 1/s' = 2/R + 1/(s1 - 2t); the flat face refracts the
/// converging beam out, shortening the remaining distance by n. Returns
/// (ghost focus z, ghost beam height at the back face per unit entry
/// height), z from the lens's front vertex.
fn closed_form() -> (f64, f64) {
    let s1 = N * R_MM / (N - 1.0);
    let s_mirror = 1.0 / (2.0 / R_MM + 1.0 / (s1 - 2.0 * T_MM));
    let focus = T_MM + (s_mirror - T_MM) / N;
    let height = (s1 - 2.0 * T_MM) / s1 * (s_mirror - T_MM) / s_mirror;
    (focus, height)
}

#[test]
fn the_singlets_ghost_focuses_where_gaussian_imaging_says() {
    let lens = plano_convex(5.0);
    let a = Analyzer::new(&lens, 0.55).unwrap();
    let o = options(&a, None);
    let result = ghost_analysis(&a, &o).unwrap();
    assert_eq!(result.ghosts.len(), 1, "one pair: the stop reflects nothing");
    let g = result.ghosts[0];
    assert_eq!((g.later_surface, g.earlier_surface), (2, 1));
    let (focus_lens_mm, height) = closed_form();
    // Lens frame: the front vertex sits 2 mm behind the stop.
    let focus_z = 2.0 + focus_lens_mm;
    let from_film = g.paraxial.focus_from_film_mm.unwrap();
    assert!((from_film - (focus_z - o.film_z_mm)).abs() < 1e-9, "{from_film}");
    // The disk on the film: the cone from the back face (height h2) to
    // the ghost focus, continued to the film.
    let back_z = 2.0 + T_MM;
    let h2 = 5.0 * height;
    let expected_radius = h2 * (o.film_z_mm - focus_z) / (focus_z - back_z);
    assert!(
        (g.paraxial.spot_radius_mm - expected_radius).abs() < 1e-9,
        "{} vs {expected_radius}",
        g.paraxial.spot_radius_mm
    );
    // Two bare faces of n = 1.5: 0.04 each.
    assert!((g.paraxial.reflectance_product - 0.0016).abs() < 1e-15);
}

#[test]
fn real_rays_of_a_slow_singlet_agree_with_the_closed_form() {
    // A small stop keeps the real rays paraxial.
    let lens = plano_convex(1.0);
    let a = Analyzer::new(&lens, 0.55).unwrap();
    let o = options(&a, None);
    let g = ghost_analysis(&a, &o).unwrap().ghosts[0];
    let real = g.real.unwrap();
    // A uniformly lit disk of radius r has RMS radius r / sqrt 2.
    let disk = real.rms_radius_mm * std::f64::consts::SQRT_2;
    let rel = (disk - g.paraxial.spot_radius_mm).abs() / g.paraxial.spot_radius_mm;
    assert!(rel < 0.01, "real disk {disk} vs paraxial {}", g.paraxial.spot_radius_mm);
    assert!(real.centroid_mm.length() < 1e-9, "on axis: {:?}", real.centroid_mm);
    // R^2 of the two faces (the entry and exit transmittances cancel
    // against the direct image's).
    assert!(
        (real.energy_fraction - 0.0016).abs() < 0.0016 * 1e-3,
        "{}",
        real.energy_fraction
    );
    // The ranking number from the definition.
    let expected = real.energy_fraction * (0.5 * o.coc_mm).powi(2) / disk.powi(2);
    assert!((real.irradiance_ratio - expected).abs() < 1e-12 * expected);
}

#[test]
fn a_ghost_focused_on_the_film_is_limited_by_diffraction_not_infinite() {
    let lens = plano_convex(5.0);
    let a = Analyzer::new(&lens, 0.55).unwrap();
    let (focus_lens_mm, _) = closed_form();
    let o = options(&a, Some(2.0 + focus_lens_mm));
    let result = ghost_analysis(&a, &o).unwrap();
    let g = result.ghosts[0];
    assert!(g.paraxial.spot_radius_mm < 1e-9);
    let cap = g.paraxial.reflectance_product * (0.5 * o.coc_mm).powi(2) / result.diffraction_radius_mm.powi(2);
    assert!((g.paraxial.irradiance_ratio - cap).abs() < 1e-12 * cap);
    assert!(g.real.unwrap().irradiance_ratio.is_finite());
}

#[test]
fn coating_both_faces_dims_the_ghost_by_the_coatings_reflectance() {
    let lens = plano_convex(1.0);
    let a = Analyzer::new(&lens, 0.55).unwrap();
    let mut o = options(&a, None);
    o.coatings = vec![Coating::Uncoated, Coating::MGF2, Coating::MGF2];
    let g = ghost_analysis(&a, &o).unwrap().ghosts[0];
    let nc2 = coating::MGF2_INDEX.powi(2);
    let r = ((N - nc2) / (N + nc2)).powi(2);
    assert!((g.paraxial.reflectance_product - r * r).abs() < 1e-15);
    let real = g.real.unwrap();
    assert!(
        (real.energy_fraction - r * r).abs() < r * r * 2e-3,
        "{} vs {}",
        real.energy_fraction,
        r * r
    );
}

#[test]
fn the_folded_path_visits_the_surfaces_in_order() {
    let steps = ghost_steps(3, 1, 5);
    let order: Vec<(usize, bool, bool)> = steps.iter().map(|s| (s.surface, s.forward, s.reflect)).collect();
    assert_eq!(
        order,
        vec![
            (0, true, false),
            (1, true, false),
            (2, true, false),
            (3, true, true),
            (2, false, false),
            (1, false, true),
            (2, true, false),
            (3, true, false),
            (4, true, false),
        ]
    );
}

#[test]
fn bad_options_and_dark_fields_are_refused() {
    let lens = plano_convex(5.0);
    let a = Analyzer::new(&lens, 0.55).unwrap();
    let mut o = options(&a, None);
    o.field_rad = 95f64.to_radians();
    assert_eq!(ghost_analysis(&a, &o), Err(GhostError::FieldBehind));
    let mut o = options(&a, None);
    o.coc_mm = 0.0;
    assert!(matches!(ghost_analysis(&a, &o), Err(GhostError::Options(_))));
    let mut o = options(&a, None);
    o.field_rad = 80f64.to_radians();
    assert_eq!(ghost_analysis(&a, &o), Err(GhostError::NoLight));
}
