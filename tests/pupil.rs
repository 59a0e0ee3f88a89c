//! Exit-pupil bounds against brute force, for every shipped lens and the
//! four pbrt lenses: at least 99.9 % of the light that passes lies inside
//! the bounds (coverage), and at least 90 % of the rays sampled from the
//! bounds pass (efficiency), at film radii between the table's entries.

use lensbench::io::library::SHIPPED;
use lensbench::io::load_lens;
use lensbench::optics::Lens;
use lensbench::optics::analysis::Analyzer;
use lensbench::optics::focus::focus_with;
use lensbench::optics::pupil::ExitPupil;
use lensbench::optics::pupil_check::{coverage, survival};
use lensbench::optics::trace::Apertures;

/// Radii to check, as fractions of the film corner: off the table's grid.
const FRACTIONS: [f64; 9] = [0.0, 0.13, 0.29, 0.41, 0.57, 0.63, 0.77, 0.91, 0.997];

fn check(name: &str, lens: &Lens) {
    let an = Analyzer::new(lens, lens.design_wavelength_um).unwrap();
    let focus = focus_with(&an, None).unwrap();
    let corner = lens.film.half_diagonal_mm();
    let pupil = ExitPupil::for_film(
        &an.system,
        an.first.exit_pupil_position_mm,
        focus.film_distance_mm,
        corner,
        Apertures::All,
    );
    let mut lit = 0;
    for f in FRACTIONS {
        let r = f * corner;
        let s = survival(&an.system, &pupil, r, 24);
        let c = coverage(&an.system, &pupil, r, 160);
        if let Some(c) = c {
            assert!(c >= 0.999, "{name}: coverage {c} at film radius {r:.3} mm");
            let s = s.unwrap_or_else(|| panic!("{name}: light passes at {r:.3} mm but the bounds are empty"));
            assert!(
                s >= 0.90,
                "{name}: only {s} of sampled rays pass at film radius {r:.3} mm"
            );
            lit += 1;
        } else if let Some(s) = s {
            // The bounds may hold a sliver the brute-force grid missed, but
            // then some rays must get through.
            assert!(s > 0.0, "{name}: bounds at {r:.3} mm but no ray passes");
        }
    }
    assert!(lit >= 4, "{name}: light reaches too few of the test radii ({lit})");
}

#[test]
fn bounds_cover_and_fit_every_shipped_lens() {
    for shipped in &SHIPPED {
        check(shipped.id, &shipped.load().unwrap());
    }
}

#[test]
fn bounds_cover_and_fit_the_pbrt_lenses() {
    for file in [
        "dgauss.50mm.dat",
        "wide.22mm.dat",
        "fisheye.10mm.dat",
        "telephoto.250mm.dat",
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("lenses/pbrt")
            .join(file);
        check(file, &load_lens(&path).unwrap());
    }
}

#[test]
fn no_light_past_the_fisheye_image_circle() {
    // The fisheye's image circle ends inside the full-frame film: there the
    // bounds are empty and sampling says so.
    let lens = SHIPPED.iter().find(|l| l.id == "fisheye-10mm").unwrap().load().unwrap();
    let an = Analyzer::new(&lens, lens.design_wavelength_um).unwrap();
    let focus = focus_with(&an, None).unwrap();
    let pupil = ExitPupil::for_film(
        &an.system,
        an.first.exit_pupil_position_mm,
        focus.film_distance_mm,
        21.6,
        Apertures::All,
    );
    assert!(pupil.region_at(20.0).is_none());
    assert!(
        pupil
            .sample(glam::DVec2::new(0.0, 20.0), glam::DVec2::splat(0.5))
            .is_none()
    );
    assert!(
        coverage(&an.system, &pupil, 20.0, 100).is_none(),
        "brute force agrees: nothing passes"
    );
    assert!(pupil.region_at(5.0).is_some());
}
