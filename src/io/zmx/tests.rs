//! Import and export tests of `.zmx` files.

use super::*;
use crate::optics::FirstOrder;

const ZMX: &str = "VERS 240000\nUNIT MM X W X CM MR CPMM\nENPD 10\nWAVM 1 0.5875618 1\nPWAV 1\nGCAT SCHOTT\nYFLN 0 10\n\
    SURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  CURV 0.02\n  DISZ 5\n  GLAS N-BK7 0 0 1.5168 64.17\nSURF 2\n  CURV -0.02\n  DISZ 90\nSURF 3\n";

fn check_err(text: &str, expected: &str) {
    let err = parse_zmx(text, Path::new("l.zmx"))
        .expect_err("should fail")
        .to_string();
    assert!(err.contains(expected), "{err:?} should contain {expected:?}");
}

#[test]
fn reads_a_minimal_lens_with_floating_stop() {
    let z = parse_zmx(ZMX, Path::new("l.zmx")).unwrap();
    assert_eq!(z.lens.surfaces.len(), 2);
    assert_eq!(z.lens.surfaces[0].radius_mm, 50.0);
    assert!(matches!(&z.lens.surfaces[0].medium, Medium::Glass(g) if g.maker == "SCHOTT"));
    let fo = FirstOrder::compute(&z.lens, 0.5875618).unwrap();
    assert!((fo.entrance_pupil_diameter_mm - 10.0).abs() < 1e-12);
    assert!(z.warnings.iter().any(|w| w.contains("no DIAM")));
}

#[test]
fn units_utf16_and_crlf() {
    let cm = ZMX.replace("UNIT MM", "UNIT CM").replace("ENPD 10", "ENPD 1");
    let z = parse_zmx(&cm.replace('\n', "\r\n"), Path::new("l.zmx")).unwrap();
    assert_eq!(z.lens.surfaces[0].radius_mm, 500.0);
    let mut bytes = vec![0xFF, 0xFE];
    bytes.extend(ZMX.encode_utf16().flat_map(u16::to_le_bytes));
    assert_eq!(
        parse_zmx_bytes(&bytes, Path::new("l.zmx")).unwrap().lens,
        parse_zmx(ZMX, Path::new("l.zmx")).unwrap().lens
    );
}

#[test]
fn glass_fallback_and_errors_name_the_surface() {
    let z = parse_zmx(&ZMX.replace("N-BK7", "UNOBTAINIUM"), Path::new("l.zmx")).unwrap();
    assert!(matches!(z.lens.surfaces[0].medium, Medium::Model { nd, .. } if nd == 1.5168));
    assert!(
        z.warnings
            .iter()
            .any(|w| w.contains("surface 1: glass UNOBTAINIUM is in none of SCHOTT nor any other catalog"))
    );
    check_err(
        &ZMX.replace("GLAS N-BK7 0 0 1.5168 64.17", "GLAS UNOBTAINIUM"),
        "surface 1: glass UNOBTAINIUM",
    );
    check_err(
        &ZMX.replace("SURF 2\n", "SURF 2\n  TYPE COORDBRK\n  PARM 1 2.0\n"),
        "surface 2: the coordinate break is not undone before the image surface",
    );
    check_err(
        &ZMX.replace("SURF 2\n", "SURF 2\n  TYPE TOROIDAL\n"),
        "surface type TOROIDAL",
    );
    check_err(
        &ZMX.replace("GLAS N-BK7 0 0 1.5168 64.17", "GLAS MIRROR"),
        "surface 1: thickness 5 mm runs against the light, which travels toward -z",
    );
    check_err(&ZMX.replace("  STOP\n", ""), "no surface is marked STOP");
    check_err(&ZMX.replace("CURV 0.02", "CURV abc"), "l.zmx:12: CURV");
    check_err("SURF 0\n", "at least one surface");
    assert!(decode_text(&[b'V', 0, b'E', 0x01], Path::new("l.zmx")).is_err());
    check_err(
        &ZMX.replace("YFLN 0 10", "FTYP 1 0 2\nYFLN 0 10"),
        "FTYP 1 (object heights)",
    );
    check_err(
        &ZMX.replace("YFLN 0 10", "FTYP 7\nYFLN 0 10"),
        "FTYP 7 is not a known field type",
    );
}

#[test]
fn a_truncated_file_is_a_clean_error_or_a_valid_lens() {
    let image_surface = ZMX.find("SURF 3").unwrap();
    for n in 0..ZMX.len() {
        match parse_zmx(&ZMX[..n], Path::new("cut.zmx")) {
            Ok(z) => assert!(validate(&z.lens).is_ok(), "cut at {n}"),
            Err(e) => {
                let text = e.to_string();
                assert!(text.contains("cut.zmx"), "cut at {n}: {text}");
                assert!(!text.contains("None"), "cut at {n}: {text}");
            }
        }
    }
    // Cut before the image surface: its last surface becomes the image,
    // which leaves glass behind the lens, and the error says so.
    check_err(
        &ZMX[..image_surface],
        "surface 1: the medium after the last surface must be air",
    );
}

#[test]
fn windows_1252_files_are_read_with_a_warning() {
    let mut bytes = b"NAME AL-X \xD8 18 mm \x96 test\n".to_vec();
    bytes.extend_from_slice(ZMX.as_bytes());
    let z = parse_zmx_bytes(&bytes, Path::new("l.zmx")).unwrap();
    assert_eq!(z.lens.name, "AL-X Ø 18 mm – test");
    assert!(z.warnings[0].contains("Windows-1252"));
    let (text, legacy) = decode_text(ZMX.as_bytes(), Path::new("l.zmx")).unwrap();
    assert!(!legacy && text == ZMX);
}

/// The automatic clear aperture of the last surface, which the chief
/// ray of the largest field widens.
fn auto_aperture(text: &str) -> f64 {
    parse_zmx(text, Path::new("l.zmx")).unwrap().lens.surfaces[1].semi_aperture_mm
}

#[test]
fn field_types_and_xfln_size_the_automatic_apertures() {
    let by_angle = auto_aperture(ZMX);
    // The same field as an X field, and as a radial (X, Y) pair.
    assert!((auto_aperture(&ZMX.replace("YFLN 0 10", "XFLN 0 10")) - by_angle).abs() < 1e-12);
    let diagonal = ZMX.replace("YFLN 0 10", "XFLN 0 6\nYFLN 0 8");
    assert!((auto_aperture(&diagonal) - by_angle).abs() < 1e-9);
    // Field as a paraxial image height f tan(10 deg), in cm too.
    let efl = FirstOrder::compute(&parse_zmx(ZMX, Path::new("l.zmx")).unwrap().lens, 0.5875618)
        .unwrap()
        .efl_mm;
    let h = efl * 10f64.to_radians().tan();
    let paraxial = ZMX.replace("YFLN 0 10", &format!("FTYP 2 0 2\nYFLN 0 {h}"));
    assert!((auto_aperture(&paraxial) - by_angle).abs() < 1e-9);
    // A real image height: the singlet's real chief ray lands at a
    // different height than the paraxial one, so the field differs
    // a little from the paraxial reading, in the right direction.
    let real = auto_aperture(&ZMX.replace("YFLN 0 10", &format!("FTYP 3 0 2\nYFLN 0 {h}")));
    assert!(
        (real - by_angle).abs() > 1e-6 && (real - by_angle).abs() < 0.05 * by_angle,
        "{real} vs {by_angle}"
    );
}

#[test]
fn evenasph_parm_one_adds_paraxial_power() {
    let asph = ZMX.replace("SURF 2\n", "SURF 2\n  TYPE EVENASPH\n  PARM 1 0.001\n  PARM 2 1e-6\n");
    let z = parse_zmx(&asph, Path::new("l.zmx")).unwrap();
    assert_eq!(z.lens.surfaces[1].asphere[0], 0.001);
    let plain = FirstOrder::compute(&parse_zmx(ZMX, Path::new("l.zmx")).unwrap().lens, 0.55).unwrap();
    let with = FirstOrder::compute(&z.lens, 0.55).unwrap();
    assert!((with.efl_mm - plain.efl_mm).abs() > 0.1);
}

#[test]
fn export_reads_back_to_the_same_first_order_data() {
    for shipped in &crate::io::library::SHIPPED {
        let lens = shipped.load().unwrap();
        let back = parse_zmx(&write_zmx(&lens), Path::new("x.zmx")).unwrap().lens;
        let (a, b) = (
            FirstOrder::compute(&lens, 0.55).unwrap(),
            FirstOrder::compute(&back, 0.55).unwrap(),
        );
        for (x, y) in [
            (a.efl_mm, b.efl_mm),
            (a.bfl_mm, b.bfl_mm),
            (a.entrance_pupil_diameter_mm, b.entrance_pupil_diameter_mm),
            (a.exit_pupil_position_mm, b.exit_pupil_position_mm),
        ] {
            assert!((x - y).abs() < 1e-9 * x.abs().max(1.0), "{}: {x} vs {y}", shipped.id);
        }
    }
}

#[test]
fn every_builtin_glass_exports_and_reads_back_as_itself() {
    let mut lens = crate::io::library::default_lens();
    let mut checked = 0;
    for glass in GlassCatalog::builtin().glasses() {
        // A material opaque in part of the visible (ZnSe) cannot hold a
        // lens designed there.
        if !(36..=83).all(|k| glass.dispersion.index_at(f64::from(k) / 100.0).is_finite()) {
            continue;
        }
        lens.surfaces[0].medium = Medium::Glass(Box::new(glass.clone()));
        let text = write_zmx(&lens);
        let back =
            parse_zmx(&text, Path::new("x.zmx")).unwrap_or_else(|e| panic!("{} {}: {e}", glass.maker, glass.name));
        assert!(
            back.warnings.is_empty(),
            "{} {}: {:?}",
            glass.maker,
            glass.name,
            back.warnings
        );
        match &back.lens.surfaces[0].medium {
            Medium::Glass(g) => assert_eq!(
                (g.maker.as_str(), g.name.as_str()),
                (glass.maker.as_str(), glass.name.as_str())
            ),
            other => panic!("{} {} came back as {other:?}", glass.maker, glass.name),
        }
        checked += 1;
    }
    assert!(checked > 900, "{checked} glasses");
    let mut glas = |name: &str| {
        let g = GlassCatalog::builtin().find(Some("OHARA"), name).unwrap().clone();
        lens.surfaces[0].medium = Medium::Glass(Box::new(g));
        write_zmx(&lens)
    };
    assert!(
        glas("S-BSL 7").contains("  GLAS S-BSL7 0 0 "),
        "the vendor's Zemax spelling"
    );
}

#[test]
fn a_name_with_line_breaks_cannot_add_lines_to_an_export() {
    let mut lens = crate::io::library::default_lens();
    lens.name = "Evil\nSURF 99\r\n  DISZ 1\tx".into();
    let text = write_zmx(&lens);
    assert!(text.contains("NAME Evil SURF 99 DISZ 1 x\n"), "{text}");
    assert!(!text.contains("SURF 99\n"));
    let back = parse_zmx(&text, Path::new("x.zmx")).unwrap().lens;
    assert_eq!(back.surfaces.len(), lens.surfaces.len());
    let dat = crate::io::dat::write_dat(&lens, 0.5876).unwrap();
    assert_eq!(dat.lines().next(), Some("# Evil SURF 99 DISZ 1 x"));
    assert_eq!(dat.lines().filter(|l| !l.starts_with('#')).count(), lens.surfaces.len());
}

/// Muller's 16 mm f/4 fisheye (MLD p164, scaled to 10 mm, as pbrt
/// ships it) with no DIAM lines and a 155.8-degree field.
fn fisheye_without_diam() -> String {
    let rows: [(f64, f64, f64); 12] = [
        (30.2249, 0.8335, 1.62),
        (11.3931, 7.4136, 1.0),
        (75.2019, 1.0654, 1.639),
        (8.3349, 11.1549, 1.0),
        (9.5882, 2.0054, 1.654),
        (43.8677, 5.3895, 1.0),
        (0.0, 1.4163, 1.0),
        (29.4541, 2.1934, 1.517),
        (-5.2265, 0.9714, 1.805),
        (-14.2884, 0.0627, 1.0),
        (-22.3726, 0.94, 1.673),
        (-15.0404, 20.0, 1.0),
    ];
    let mut text = "UNIT MM\nENPD 2.5\nYFLN 0 50 77.9\nSURF 0\n  DISZ INFINITY\n".to_owned();
    for (k, (r, t, n)) in rows.iter().enumerate() {
        text += &format!("SURF {}\n", k + 1);
        if *r == 0.0 {
            text += "  STOP\n  CURV 0\n";
        } else {
            text += &format!("  CURV {}\n", 1.0 / r);
        }
        text += &format!("  DISZ {t}\n");
        if *n > 1.0 {
            text += &format!("  GLAS ___BLANK 1 0 {n} 50 0 0 0 0 0 0\n");
        }
    }
    text + "SURF 13\n"
}

#[test]
fn a_wide_angle_without_diam_gets_apertures_from_real_rays() {
    let z = parse_zmx(&fisheye_without_diam(), Path::new("fisheye.zmx")).expect("the file opens");
    assert!(z.warnings.iter().all(|w| !w.contains("cross")), "{:?}", z.warnings);
    assert_eq!(z.warnings.iter().filter(|w| w.contains("from real rays")).count(), 11);
    // Every ray of the 77.9-degree beam that fills the stop passes
    // the apertures sized from it.
    let lens = &z.lens;
    let heights = crate::optics::auto_aperture::beam_heights_mm(lens, 77.9f64.to_radians()).unwrap();
    for (i, (s, h)) in lens.surfaces.iter().zip(&heights).enumerate() {
        let h = h.expect("every surface is reached");
        assert!(
            h <= s.semi_aperture_mm * (1.0 + 1e-8),
            "surface {}: {h} > {}",
            i + 1,
            s.semi_aperture_mm
        );
    }
    // The paraxial beam would have made the front element twice as big.
    assert!(
        lens.surfaces[0].semi_aperture_mm < 20.0,
        "{}",
        lens.surfaces[0].semi_aperture_mm
    );
    assert!(
        lens.surfaces[0].semi_aperture_mm > 15.0,
        "{}",
        lens.surfaces[0].semi_aperture_mm
    );
}

#[test]
fn surfaces_that_cross_inside_their_apertures_open_limited_with_a_warning() {
    // A meniscus whose given DIAMs are wider than where its faces meet.
    let text = "UNIT MM\nFLOA\nYFLN 0 5\nSURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  CURV 0.05\n  DISZ 1\n  \
        GLAS ___BLANK 1 0 1.5 60 0 0 0 0 0 0\n  DIAM 6\nSURF 2\n  CURV -0.05\n  DISZ 30\n  DIAM 6\nSURF 3\n";
    let z = parse_zmx(text, Path::new("meniscus.zmx")).expect("opens with a warning");
    let warning = z
        .warnings
        .iter()
        .find(|w| w.contains("cross"))
        .expect("a crossing warning");
    let expected = (400.0f64 - 19.5 * 19.5).sqrt();
    assert!(warning.starts_with("surfaces 1 and 2 cross "), "{warning}");
    assert!(warning.contains(&format!("{expected:.4} mm")), "{warning}");
    for s in &z.lens.surfaces {
        assert!((s.semi_aperture_mm - expected).abs() < 1e-6, "{}", s.semi_aperture_mm);
    }
    crate::optics::validate::validate(&z.lens).expect("the limited lens is valid");
}

#[test]
fn an_entrance_pupil_aperture_exports_as_enpd_and_reads_back() {
    let z = parse_zmx(ZMX, Path::new("l.zmx")).unwrap().lens;
    let pupil = z.current_entrance_pupil().expect("ENPD 10 defines the aperture");
    let text = write_zmx(&z);
    assert!(text.contains("\nENPD 1.00000000000000000E1\n"), "{text}");
    assert!(!text.contains("\nFLOA\n"));
    let back = parse_zmx(&text, Path::new("x.zmx")).unwrap().lens;
    let again = back.current_entrance_pupil().unwrap();
    assert!((again.diameter_mm - pupil.diameter_mm).abs() < 1e-12);
    assert!((again.stop_semi_aperture_mm - pupil.stop_semi_aperture_mm).abs() < 1e-9);
    // A stop edited away from it exports its own size.
    let mut edited = back.clone();
    let stop = edited.stop_index().unwrap();
    edited.surfaces[stop].semi_aperture_mm *= 0.5;
    assert!(write_zmx(&edited).contains("\nFLOA\n"));
}

/// The glass surface 1 resolves to for GLAS `glas` under GCAT `gcat`
/// (none for ""), and the import's warnings about it.
fn resolve(gcat: &str, glas: &str) -> (Medium, Vec<String>) {
    let gcat_line = if gcat.is_empty() {
        String::new()
    } else {
        format!("GCAT {gcat}\n")
    };
    let text = ZMX
        .replace("GCAT SCHOTT\n", &gcat_line)
        .replace("GLAS N-BK7 0 0 1.5168 64.17", &format!("GLAS {glas}"));
    let z = parse_zmx(&text, Path::new("l.zmx")).unwrap_or_else(|e| panic!("{glas}: {e}"));
    let w = z
        .warnings
        .into_iter()
        .filter(|w| w.starts_with("surface 1: glass"))
        .collect();
    (z.lens.surfaces[0].medium.clone(), w)
}

fn glass_of(m: &Medium) -> (String, String) {
    match m {
        Medium::Glass(g) => (g.maker.clone(), g.name.clone()),
        other => panic!("not a catalog glass: {other:?}"),
    }
}

#[test]
fn every_glass_lookup_decision() {
    // Where the file says: silent.
    let (m, w) = resolve("SCHOTT", "N-BK7");
    assert_eq!(glass_of(&m), ("SCHOTT".into(), "N-BK7".into()));
    assert!(w.is_empty(), "{w:?}");
    let (m, w) = resolve("CDGM SCHOTT", "F2");
    assert_eq!(glass_of(&m).0, "CDGM", "the first GCAT maker that has it");
    assert!(w.is_empty());
    // In a catalog the file does not name: found, and said where.
    let (m, w) = resolve("SCHOTT HOYA", "S-BSL7 0 0 1.5 40");
    assert_eq!(glass_of(&m), ("OHARA".into(), "S-BSL 7".into()));
    assert!(
        w[0].contains("is in none of SCHOTT, HOYA; found in the OHARA catalog"),
        "{w:?}"
    );
    // No GCAT, several makers: the first in lensbench's order, the others named.
    let (m, w) = resolve("", "F2");
    assert_eq!(glass_of(&m).0, "SCHOTT");
    assert!(w[0].contains("also made by CDGM"), "{w:?}");
    // Zemax's molded variant: the annealed glass, wherever it is.
    let (m, w) = resolve("SCHOTT HOYA", "L-TIM28_MOLD 0 0 1.5 40");
    assert_eq!(glass_of(&m), ("OHARA".into(), "L-TIM28".into()));
    assert!(
        w[0].contains("placeholder") && w[0].contains("molded variant, OHARA L-TIM28"),
        "{w:?}"
    );
    // Legacy names: the maker's successor, both named.
    let (m, w) = resolve("SCHOTT", "BK7");
    assert_eq!(glass_of(&m), ("SCHOTT".into(), "N-BK7".into()));
    assert!(w[0].contains("successor of this legacy name, SCHOTT N-BK7"), "{w:?}");
    // With real model columns (the glass the file was designed in) those
    // are used, the relative named.
    let (m, w) = resolve("SCHOTT", "SK16 0 0 1.6204088870 60.2808737584");
    assert_eq!(
        m,
        Medium::Model {
            nd: 1.620408887,
            vd: 60.2808737584
        }
    );
    assert!(
        w[0].contains("model nd 1.620409") && w[0].contains("SCHOTT N-SK16"),
        "{w:?}"
    );
    let (m, _) = resolve("OHARA", "BSL7");
    assert_eq!(glass_of(&m), ("OHARA".into(), "S-BSL 7".into()));
    let (m, _) = resolve("CDGM", "K9L");
    assert_eq!(glass_of(&m), ("CDGM".into(), "H-K9L".into()));
    // A legacy name that is still sold is the glass itself.
    let (m, w) = resolve("SCHOTT", "SF5");
    assert_eq!(glass_of(&m), ("SCHOTT".into(), "SF5".into()));
    assert!(w.is_empty());
    // A legacy glass Schott no longer lists: its own data (refractiveindex.info).
    let (m, w) = resolve("SCHOTT", "LASFN9");
    assert_eq!(glass_of(&m), ("SCHOTT".into(), "LASFN9".into()));
    assert!(w.is_empty(), "{w:?}");
    // MISC materials, and fused silica under Corning's name.
    let (m, w) = resolve("MISC", "CAF2");
    assert_eq!(glass_of(&m), ("MISC".into(), "CAF2".into()));
    assert!(w.is_empty(), "{w:?}");
    let (m, w) = resolve("CORNING SCHOTT", "C79-80 0 0 0 0");
    assert_eq!(glass_of(&m), ("MISC".into(), "SILICA".into()));
    assert!(
        w[0].contains("C79-80") && w[0].contains("same material, MISC SILICA"),
        "{w:?}"
    );
    // Nowhere: the model columns, never silently; a placeholder says so.
    let (m, w) = resolve("SCHOTT", "MYSTERY 0 0 1.5 40");
    assert_eq!(m, Medium::Model { nd: 1.5, vd: 40.0 });
    assert!(w[0].contains("placeholder"), "{w:?}");
    let (m, w) = resolve("SCHOTT", "MYSTERY 0 0 1.61 44");
    assert_eq!(m, Medium::Model { nd: 1.61, vd: 44.0 });
    assert!(w[0].contains("using its model nd 1.610000"), "{w:?}");
    check_err(
        &ZMX.replace("GLAS N-BK7 0 0 1.5168 64.17", "GLAS MYSTERY"),
        "surface 1: glass MYSTERY is in none of SCHOTT nor any other catalog lensbench has, and the file gives no model",
    );
}

#[test]
fn an_infrared_design_opens_and_analyses_at_its_wavelength() {
    let z = parse_zmx(&ZMX.replace("WAVM 1 0.5875618 1", "WAVM 1 1.55 1"), Path::new("ir.zmx")).unwrap();
    assert_eq!(z.lens.design_wavelength_um, 1.55);
    assert!(z.lens.designed_outside_visible());
    // The thick-lens power of the N-BK7 singlet at 1.55 um, exactly.
    let n = z.lens.surfaces[0].medium.index_at(1.55);
    assert!((n - 1.5007).abs() < 5e-4, "N-BK7 at 1.55 um: {n}");
    let (c1, c2, t) = (0.02, -0.02, 5.0);
    let power = (n - 1.0) * (c1 - c2) + (n - 1.0).powi(2) * t * c1 * c2 / n;
    let fo = FirstOrder::compute(&z.lens, 1.55).unwrap();
    assert!(
        (fo.efl_mm - 1.0 / power).abs() < 1e-9,
        "{} vs {}",
        fo.efl_mm,
        1.0 / power
    );
    // Outside what any glass formula covers: refused, naming the setting.
    check_err(
        &ZMX.replace("WAVM 1 0.5875618 1", "WAVM 1 31 1"),
        "a design wavelength must lie in 0.2-30 um",
    );
}

#[test]
fn a_lens_opaque_in_the_visible_opens_analyses_and_is_not_rendered() {
    // A ZnSe singlet for CO2-laser light, 10.6 um: ZnSe passes no light
    // below about 0.5 um.
    let text = ZMX
        .replace("WAVM 1 0.5875618 1", "WAVM 1 10.6 1")
        .replace("GCAT SCHOTT", "GCAT MISC")
        .replace("GLAS N-BK7 0 0 1.5168 64.17", "GLAS ZNSE");
    let z = parse_zmx(&text, Path::new("co2.zmx")).unwrap();
    let n = z.lens.surfaces[0].medium.index_at(10.6);
    assert!((n - 2.4028).abs() < 2e-3, "ZnSe at 10.6 um: {n}");
    let (c1, c2, t) = (0.02, -0.02, 5.0);
    let power = (n - 1.0) * (c1 - c2) + (n - 1.0).powi(2) * t * c1 * c2 / n;
    let fo = FirstOrder::compute(&z.lens, 10.6).unwrap();
    assert!(
        (fo.efl_mm - 1.0 / power).abs() < 1e-9,
        "{} vs {}",
        fo.efl_mm,
        1.0 / power
    );
    // The renderer traces the visible: refused, saying why.
    let Err(e) = crate::render::camera::LensCamera::new(&z.lens, &Default::default()) else {
        panic!("a lens with no visible index rendered")
    };
    let e = e.to_string();
    assert!(e.contains("ZNSE") && e.contains("not rendered"), "{e}");
    // Designed in the visible, the same lens is refused when read.
    check_err(
        &text.replace("WAVM 1 10.6 1", "WAVM 1 0.5875618 1"),
        "(MISC ZNSE) has index NaN at 0.3800 um",
    );
}

#[test]
fn every_aperture_definition_opens_or_says_why_not() {
    // Paraxial working F/# (FNUM's flag 1): at infinity, EFL / EPD.
    let z = parse_zmx(&ZMX.replace("ENPD 10", "FNUM 5 1"), Path::new("l.zmx")).unwrap();
    let fo = FirstOrder::compute(&z.lens, 0.5875618).unwrap();
    assert!((fo.f_number - 5.0).abs() < 1e-9, "{}", fo.f_number);
    // The stop's own size.
    let z = parse_zmx(
        &ZMX.replace("ENPD 10", "FLOA").replace("  STOP\n", "  STOP\n  DIAM 4\n"),
        Path::new("l.zmx"),
    )
    .unwrap();
    assert_eq!(z.lens.surfaces[0].semi_aperture_mm, 4.0);
    // Object-space apertures need a finite object.
    check_err(
        &ZMX.replace("ENPD 10", "OBNA 0.1 0"),
        "an object-space NA aperture needs a finite object",
    );
    check_err(
        &ZMX.replace("ENPD 10", "OBNA 10 1"),
        "an object cone angle aperture needs a finite object",
    );
}

#[test]
fn aperture_lines_set_clear_apertures_and_obscurations() {
    // CLAP min max: a hard aperture (and an inner obscuration); OBSC 0 r a
    // central obscuration; units apply.
    let z = parse_zmx(
        &ZMX.replace("  DISZ 5\n", "  DISZ 5\n  OBSC 0 2.5 0\n")
            .replace("  CURV -0.02\n", "  CURV -0.02\n  CLAP 1 4 0\n"),
        Path::new("l.zmx"),
    )
    .unwrap();
    assert_eq!(z.lens.surfaces[1].semi_aperture_mm, 4.0);
    assert!(!z.lens.surfaces[1].automatic_aperture);
    assert_eq!(z.lens.surfaces[1].obscuration_radius_mm, 1.0);
    assert_eq!(z.lens.surfaces[0].obscuration_radius_mm, 2.5);
    check_err(
        &ZMX.replace("  CURV -0.02\n", "  CURV -0.02\n  OBSC 1 2.5 0\n"),
        "surface 2: an annular obscuration (OBSC 1 2.5",
    );
    check_err(
        &ZMX.replace("  CURV -0.02\n", "  CURV -0.02\n  SQAP 3 2 0\n"),
        "surface 2: a SQAP aperture (not circular) is not supported",
    );
    check_err(
        &ZMX.replace("  CURV -0.02\n", "  CURV -0.02\n  OBDC 0 1.5\n"),
        "surface 2: a decentred aperture (OBDC 0 1.5)",
    );
}

#[test]
fn the_entrance_pupil_is_in_file_units() {
    let inch = ZMX.replace("UNIT MM", "UNIT IN").replace("ENPD 10", "ENPD 0.5");
    let z = parse_zmx(&inch, Path::new("l.zmx")).unwrap();
    let fo = FirstOrder::compute(&z.lens, 0.5875618).unwrap();
    assert!(
        (fo.entrance_pupil_diameter_mm - 12.7).abs() < 1e-12,
        "{}",
        fo.entrance_pupil_diameter_mm
    );
}

#[test]
fn a_floating_stop_without_a_size_is_no_aperture() {
    check_err(
        &ZMX.replace("ENPD 10", "FLOA"),
        "the stop, surface 1, has no size (DIAM)",
    );
}

#[test]
fn a_renamed_glass_series_is_found_under_its_present_name() {
    let z = parse_zmx(
        &ZMX.replace("GLAS N-BK7 0 0 1.5168 64.17", "GLAS E-LAFH3 0 0 1.5 40"),
        Path::new("l.zmx"),
    )
    .unwrap();
    assert!(matches!(&z.lens.surfaces[0].medium, Medium::Glass(g) if g.name == "J-LAFH3"));
    assert!(
        z.warnings
            .iter()
            .any(|w| w.contains("present name of this renamed glass, HIKARI J-LAFH3"))
    );
}

#[test]
fn a_primary_wavelength_is_one_the_file_lists() {
    // PWAV naming a slot no WAVM fills is refused at its line, not read
    // as the d line.
    let bad = ZMX.replace("PWAV 1", "PWAV 3");
    check_err(&bad, "l.zmx:5");
    check_err(&bad, "PWAV 3 names no listed wavelength (the file lists slots 1)");
    // No PWAV: slot 1.
    let z = parse_zmx(
        &ZMX.replace("WAVM 1 0.5875618 1\nPWAV 1\n", "WAVM 1 0.55 1\n"),
        Path::new("l.zmx"),
    )
    .unwrap();
    assert_eq!(z.lens.design_wavelength_um, 0.55);
    // No wavelength at all: the d line, and a warning that says so.
    let z = parse_zmx(&ZMX.replace("WAVM 1 0.5875618 1\nPWAV 1\n", ""), Path::new("l.zmx")).unwrap();
    assert_eq!(z.lens.design_wavelength_um, 0.5875618);
    assert!(
        z.warnings
            .iter()
            .any(|w| w.contains("lists no wavelength") && w.contains("d line")),
        "{:?}",
        z.warnings
    );
}

#[test]
fn a_floating_stop_without_a_size_opens_to_the_beam_the_other_apertures_pass() {
    // FLOA with no DIAM on the stop: the axial beam is as wide as the lens
    // lets it be (a parallel beam meets the front element at the stop's
    // height, so its 4 mm DIAM sets it), and a warning says so.
    let text = "VERS 240000\nUNIT MM X W X CM MR CPMM\nFLOA\nWAVM 1 0.5875618 1\nPWAV 1\nGCAT SCHOTT\n\
        SURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  DISZ 5\nSURF 2\n  CURV 0.02\n  DISZ 5\n  GLAS N-BK7 0 0 1.5168 64.17\n  DIAM 4\n\
        SURF 3\n  CURV -0.02\n  DISZ 90\n  DIAM 6\nSURF 4\n";
    let z = parse_zmx(text, Path::new("l.zmx")).unwrap();
    let stop = z.lens.surfaces[0].semi_aperture_mm;
    assert!((stop - 4.0).abs() < 1e-6, "stop {stop}");
    assert!(
        z.warnings.iter().any(
            |w| w.contains("has no size (DIAM): it is opened to the widest axial beam")
                && w.contains("surface 2 limits it")
        ),
        "{:?}",
        z.warnings
    );
    // With another surface unsized too there is nothing to size it by.
    check_err(
        &text.replace("  DIAM 6\n", ""),
        "surface 3 has none either, so nothing sizes the stop",
    );
}

#[test]
fn a_damaged_file_says_what_is_wrong_where() {
    // Two stops: named, not "no surface is marked STOP".
    let two = ZMX.replace("SURF 2\n  CURV -0.02", "SURF 2\n  STOP\n  CURV -0.02");
    check_err(&two, "surfaces 1 (line 10) and 2 are both marked STOP");
    // A negative or NaN DIAM is refused at its line, not read as "no DIAM".
    let negative = ZMX.replace("  DISZ 5\n", "  DISZ 5\n  DIAM -3\n");
    check_err(&negative, "DIAM -3: a semi-diameter is a finite number");
    check_err(&ZMX.replace("CURV 0.02", "CURV NaN"), "CURV: \"NaN\" is not a number");
    // Cut inside a surface: the last block, taken for the image, has glass
    // (the Heliar cut just after its third element's glass line).
    let heliar = include_str!("../../../lenses/heliar-135mm.zmx");
    let at = heliar.match_indices("GLAS").nth(2).unwrap().0;
    let cut = &heliar[..at + heliar[at..].find('\n').unwrap() + 1];
    check_err(cut, "the file looks cut off inside a surface");
    // Cut mid-line at the end: a warning.
    let z = parse_zmx(ZMX.trim_end(), Path::new("l.zmx")).unwrap();
    assert!(
        z.warnings.iter().any(|w| w.contains("may be cut off")),
        "{:?}",
        z.warnings
    );
    assert!(
        parse_zmx(ZMX, Path::new("l.zmx"))
            .unwrap()
            .warnings
            .iter()
            .all(|w| !w.contains("cut off"))
    );
}
