//! Every shipped lens loads, validates, round-trips through RON exactly and
//! has sane first-order data.

use lensbench::io::library::{SHIPPED, default_lens};
use lensbench::io::ron_lens::{parse_ron_lens, write_ron_lens};
use lensbench::optics::FirstOrder;
use std::path::Path;

#[test]
fn every_shipped_lens_loads_and_round_trips() {
    for shipped in &SHIPPED {
        let lens = shipped.load().unwrap_or_else(|e| panic!("{}: {e}", shipped.id));
        let text = write_ron_lens(&lens).unwrap();
        let again = parse_ron_lens(&text, Path::new("again.ron")).unwrap_or_else(|e| panic!("{}: {e}", shipped.id));
        assert_eq!(again, lens, "{} does not round-trip", shipped.id);
        assert_eq!(write_ron_lens(&again).unwrap(), text);
    }
}

#[test]
fn shipped_lenses_have_their_nominal_focal_lengths() {
    // (id, nominal EFL mm, nominal f-number): names and sources state them.
    let cases = [
        ("dgauss-50mm", 50.0, 2.0),
        ("wide-22mm", 22.0, 2.7),
        ("fisheye-10mm", 10.0, 4.0),
        ("telephoto-250mm", 250.0, 5.6),
        ("cooke-triplet-50mm", 50.0, 5.0),
        ("tessar-100mm", 100.0, 3.5),
        ("petzval-85mm", 85.0, 3.4),
        ("achromat-100mm", 100.0, 8.0),
        ("singlet-50mm", 50.0, 8.0),
    ];
    for (id, efl, fno) in cases {
        let lens = SHIPPED.iter().find(|l| l.id == id).unwrap().load().unwrap();
        let fo = FirstOrder::compute(&lens, lens.design_wavelength_um).unwrap();
        assert!((fo.efl_mm / efl - 1.0).abs() < 0.03, "{id}: EFL {}", fo.efl_mm);
        assert!((fo.f_number / fno - 1.0).abs() < 0.05, "{id}: f/{}", fo.f_number);
    }
}

#[test]
fn the_default_lens_is_the_double_gauss() {
    assert_eq!(default_lens().name, "Double Gauss 50mm f/2");
}

#[test]
fn zmx_library_lenses_match_the_vendors_focal_data() {
    // The vendors' drawings state f and the back focal length (BFL), both
    // rounded to 0.1 mm: Thorlabs LA1131 f 50.0, BFL 46.5; AC254-100-A
    // f 100.0, BFL 97.1.
    for (id, efl, bfl) in [("singlet-50mm", 50.0, 46.5), ("achromat-100mm", 100.0, 97.1)] {
        let shipped = SHIPPED.iter().find(|l| l.id == id).unwrap();
        assert_eq!(shipped.format, lensbench::io::library::ShippedFormat::Zmx);
        let lens = shipped.load().unwrap();
        let fo = FirstOrder::compute(&lens, lens.design_wavelength_um).unwrap();
        assert!((fo.efl_mm - efl).abs() < 0.15, "{id}: EFL {}", fo.efl_mm);
        assert!((fo.bfl_mm - bfl).abs() < 0.15, "{id}: BFL {}", fo.bfl_mm);
    }
}

/// The focal length in a shipped lens's id ("…-85mm") and the f-number in
/// its name ("… f/1.9"), where the name gives one.
fn nominal(id: &str, name: &str) -> (f64, Option<f64>) {
    let mm = id.rsplit('-').next().unwrap().trim_end_matches("mm").parse().unwrap();
    let f = name
        .split_once("f/")
        .map(|(_, rest)| rest.split_whitespace().next().unwrap().parse().unwrap());
    (mm, f)
}

#[test]
fn every_library_lens_has_the_focal_length_of_its_id_and_the_f_number_of_its_name() {
    for shipped in &SHIPPED {
        let lens = shipped.load().unwrap();
        let (efl, fno) = nominal(shipped.id, &lens.name);
        let working = lensbench::optics::aperture::working_lens(&lens).unwrap();
        let fo = FirstOrder::compute(&working, lens.design_wavelength_um).unwrap();
        assert!(
            (fo.efl_mm / efl - 1.0).abs() < 0.03,
            "{}: EFL {}",
            shipped.id,
            fo.efl_mm
        );
        if let Some(fno) = fno {
            assert!(
                (fo.f_number / fno - 1.0).abs() < 0.05,
                "{}: f/{}",
                shipped.id,
                fo.f_number
            );
        }
        assert!(!lens.notes.is_empty(), "{}: its source is cited", shipped.id);
    }
}

#[test]
fn every_library_lens_renders_a_lit_frame_without_nan() {
    use lensbench::render::camera::{CameraSettings, LensCamera};
    use lensbench::render::renderer::{RenderSettings, Renderer};
    for shipped in &SHIPPED {
        let lens = shipped.load().unwrap();
        let camera = LensCamera::new(&lens, &CameraSettings::default()).unwrap();
        let scene = lensbench::render::scenes::default_scene(&camera);
        let settings = RenderSettings::for_film(24, &camera);
        let mut renderer = Renderer::new(camera, scene, settings);
        renderer.render_pass(2);
        let image = renderer.image();
        assert!(
            image.pixels.iter().all(|p| p.is_finite()),
            "{}: NaN or infinity",
            shipped.id
        );
        let lit = image
            .pixels
            .iter()
            .filter(|p| lensbench::render::film::luminance(**p) > 0.0)
            .count();
        assert!(
            lit * 2 > image.pixels.len(),
            "{}: {lit} of {} pixels lit",
            shipped.id,
            image.pixels.len()
        );
    }
}
