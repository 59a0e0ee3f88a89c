//! Relative illumination against brute-force integration over the whole
//! plane, and geometric vignetting where there is none and where there is.

use glam::{DVec2, DVec3};
use lensbench::io::library::find_shipped;
use lensbench::optics::Lens;
use lensbench::optics::analysis::Analyzer;
use lensbench::optics::focus::focus_with;
use lensbench::optics::illumination::{irradiance, relative_illumination};
use lensbench::optics::pupil::ExitPupil;
use lensbench::optics::trace::{Apertures, Outcome, Ray, TraceOptions};

/// The Cooke triplet on a 24 x 16 mm film with its clear apertures opened
/// so that only the stop limits the beam: nothing vignettes.
fn unvignetted_triplet() -> Lens {
    let mut lens = find_shipped("cooke-triplet-50mm").unwrap().load().unwrap();
    lens.film = lensbench::optics::FilmSize {
        width_mm: 24.0,
        height_mm: 16.0,
    };
    for (s, semi) in lens.surfaces.iter_mut().zip([10.0, 10.0, 6.0, 0.0, 8.0, 9.0]) {
        if !s.is_stop {
            s.semi_aperture_mm = semi;
        }
    }
    lens
}

/// E(h) / L by brute force: a fine grid over the disc that holds every ray
/// through the rear aperture, each passing ray weighted T cos^4 / Z^2.
fn brute_force_irradiance(an: &Analyzer, pupil: &ExitPupil, r: f64, n: usize) -> f64 {
    let (c, radius) = pupil.bounding_disc(&an.system, r);
    let film = DVec3::new(r, 0.0, pupil.film_z_mm);
    let z = (pupil.plane_z_mm - pupil.film_z_mm).abs();
    let cell = (2.0 * radius / n as f64).powi(2);
    let mut sum = 0.0;
    for i in 0..n * n {
        let u = DVec2::new(((i % n) as f64 + 0.5) / n as f64, ((i / n) as f64 + 0.5) / n as f64);
        let p = DVec2::new(c, 0.0) + (u * 2.0 - DVec2::ONE) * radius;
        let ray = Ray::new(film, DVec3::new(p.x, p.y, pupil.plane_z_mm) - film);
        if let Outcome::Passed { transmittance, .. } = an.system.trace_reverse(ray, TraceOptions::PHYSICAL) {
            sum += transmittance * ray.direction.z.powi(4) * cell;
        }
    }
    sum / (z * z)
}

fn setup(lens: &Lens) -> (Analyzer, ExitPupil, ExitPupil, f64) {
    let an = Analyzer::new(lens, lens.design_wavelength_um).unwrap();
    let focus = focus_with(&an, None).unwrap();
    let corner = lens.film.half_diagonal_mm();
    let bounds = |a| {
        ExitPupil::for_film(
            &an.system,
            an.first.exit_pupil_position_mm,
            focus.film_distance_mm,
            corner,
            a,
        )
    };
    let (all, stop) = (bounds(Apertures::All), bounds(Apertures::StopOnly));
    (an, all, stop, corner)
}

#[test]
fn relative_illumination_matches_brute_force_integration() {
    for lens in [
        unvignetted_triplet(),
        find_shipped("dgauss-50mm").unwrap().load().unwrap(),
    ] {
        let (an, pupil, _, corner) = setup(&lens);
        let axis = brute_force_irradiance(&an, &pupil, 0.0, 600);
        let ours = irradiance(&an.system, &pupil, 0.0, 64, true);
        assert!(
            (ours / axis - 1.0).abs() < 0.005,
            "{}: on axis {ours} vs brute force {axis}",
            lens.name
        );
        let curve = relative_illumination(&an.system, &pupil, None, corner, 4, 48, true);
        for p in &curve {
            let brute = brute_force_irradiance(&an, &pupil, p.image_height_mm, 600) / axis;
            assert!(
                (p.relative.unwrap() - brute).abs() < 0.01,
                "{}: at {:.2} mm {} vs brute force {brute}",
                lens.name,
                p.image_height_mm,
                p.relative.unwrap()
            );
        }
    }
}

#[test]
fn without_vignetting_the_falloff_is_near_cos4_and_fraction_is_one() {
    let lens = unvignetted_triplet();
    let (an, pupil, stop, corner) = setup(&lens);
    let curve = relative_illumination(&an.system, &pupil, Some(&stop), corner, 4, 32, false);
    for p in &curve {
        assert!(p.unvignetted_fraction.unwrap() > 0.999, "{p:?}");
        // cos^4 of the angle to the paraxial exit pupil's centre: the real
        // pupil grows and shifts off axis (pupil aberration), which here
        // brightens the corner a little over the plain cos^4 law.
        let theta = (p.image_height_mm / (pupil.film_z_mm - pupil.plane_z_mm)).atan();
        let cos4 = theta.cos().powi(4);
        assert!(
            p.relative.unwrap() >= cos4 - 1e-3 && p.relative.unwrap() < cos4 * 1.1,
            "{p:?} vs cos^4 {cos4}"
        );
    }
    assert!(curve.last().unwrap().relative.unwrap() < 0.95, "the corner is darker");
}

#[test]
fn real_lenses_vignette_toward_the_corner() {
    let lens = find_shipped("wide-22mm").unwrap().load().unwrap();
    let (an, pupil, stop, corner) = setup(&lens);
    let curve = relative_illumination(&an.system, &pupil, Some(&stop), corner, 6, 32, true);
    assert_eq!(curve[0].relative, Some(1.0));
    assert!((curve[0].unvignetted_fraction.unwrap() - 1.0).abs() < 1e-12);
    assert!(
        curve
            .windows(2)
            .all(|w| w[1].relative.unwrap() <= w[0].relative.unwrap() + 1e-3),
        "falls off monotonically: {curve:?}"
    );
    assert!(
        curve.last().unwrap().unvignetted_fraction.unwrap() < 0.5,
        "the wide-angle lens vignettes hard at the corner"
    );
}
