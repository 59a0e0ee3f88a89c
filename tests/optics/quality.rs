//! Image quality against independent numbers: the references in
//! tests/data/reference-iq (computed by an established optical-design
//! library, cross-checked by an independent implementation) and closed
//! forms (Airy, defocus, Coddington by parabasal rays, Petzval).

use std::path::{Path, PathBuf};

use glam::DVec2;
use lensbench::io::load_lens;
use lensbench::optics::aim::ObjectPoint;
use lensbench::optics::analysis::Analyzer;
use lensbench::optics::analysis::quality::{
    MtfRule, MtfSampling, PupilSampling, QualitySpec, Wavefront, diffraction_limited_mtf, field_foci, field_quality,
    mtf, mtf_fixed_rule, strehl,
};
use lensbench::optics::trace::{Ray, TraceOptions};
use lensbench::optics::{Lens, Medium, Surface};
use lensbench::report::quality::{QualityOptions, quality};
use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The tolerances of shared/tools/check_iq.py: the larger of abs and rel.
fn close(got: Option<f64>, want: f64, abs: f64, rel: f64) -> bool {
    got.is_some_and(|g| g.is_finite() && (g - want).abs() <= abs.max(rel * want.abs()))
}

/// Every failure of the quality report of `lens` against `reference`.
fn check_reference(reference: &Path, lens: &Path) -> Vec<String> {
    let r: Value = serde_json::from_str(&std::fs::read_to_string(reference).unwrap()).unwrap();
    let fields: Vec<f64> = r["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["field_deg"].as_f64().unwrap())
        .collect();
    let freqs: Vec<f64> = r["fields"][0]["mtf"]["frequencies_lpmm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_f64().unwrap())
        .collect();
    let options = QualityOptions {
        wavelength_um: r["wavelength_um"].as_f64(),
        fields_deg: Some(fields),
        frequencies_lpmm: Some(freqs),
        ..QualityOptions::default()
    };
    let report = quality(&load_lens(lens).unwrap(), &options).unwrap();
    let got = serde_json::to_value(&report).unwrap();
    let mut failures = Vec::new();
    let mut check = |what: String, g: Option<f64>, w: f64, abs: f64, rel: f64| {
        if !close(g, w, abs, rel) {
            failures.push(format!("{what}: {g:?} vs {w}"));
        }
    };
    check(
        "longitudinal colour".into(),
        got["longitudinal_color_mm"].as_f64(),
        r["longitudinal_color_mm"].as_f64().unwrap(),
        2e-4,
        1e-3,
    );
    for (rf, gf) in r["fields"]
        .as_array()
        .unwrap()
        .iter()
        .zip(got["fields"].as_array().unwrap())
    {
        let tag = format!("{} deg", rf["field_deg"]);
        for (key, abs, rel) in [
            ("tangential_focus_mm", 2e-3, 1e-3),
            ("sagittal_focus_mm", 2e-3, 1e-3),
            ("wavefront_rms_waves", 5e-3, 0.03),
            ("wavefront_pv_waves", 5e-3, 0.03),
            ("strehl", 0.02, 0.0),
        ] {
            check(
                format!("{tag} {key}"),
                gf[key].as_f64(),
                rf[key].as_f64().unwrap(),
                abs,
                rel,
            );
        }
        for part in ["tangential", "sagittal"] {
            let want = rf["mtf"][part].as_array().unwrap();
            let have = gf["mtf"][part].as_array().cloned().unwrap_or_default();
            for (i, w) in want.iter().enumerate() {
                check(
                    format!("{tag} mtf {part} [{i}]"),
                    have.get(i).and_then(Value::as_f64),
                    w.as_f64().unwrap(),
                    0.02,
                    0.0,
                );
            }
        }
    }
    failures
}

#[test]
fn dgauss_matches_the_image_quality_reference() {
    let failures = check_reference(
        &root().join("tests/data/reference-iq/dgauss.50mm.json"),
        &root().join("lenses/pbrt/dgauss.50mm.dat"),
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn cooke_triplet_matches_the_image_quality_reference() {
    let failures = check_reference(
        &root().join("tests/data/reference-iq/optiland_cooke_triplet.json"),
        &root().join("tests/data/optiland_cooke_triplet.zmx"),
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_reference_beside_the_checkout_matches_too() {
    let dir = root().join("../shared/reference-iq");
    let Ok(entries) = std::fs::read_dir(&dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        let Some(r) = std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        else {
            continue;
        };
        let (Some(name), Some(format)) = (r["name"].as_str(), r["source_format"].as_str()) else {
            continue;
        };
        let lens = root().join("../shared/lenses").join(format!("{name}.{format}"));
        if lens.exists() {
            let failures = check_reference(&path, &lens);
            assert!(failures.is_empty(), "{}:\n{}", path.display(), failures.join("\n"));
        }
    }
}

/// A single conic surface into glass with k = -1/n^2 (stigmatic for
/// collimated light) and a back surface concentric with the focus: no
/// aberration on axis at all.
fn cartesian_lens(n: f64) -> Lens {
    let r = 20.0;
    let focus_in_glass = n * r / (n - 1.0);
    let t = 8.0;
    let mut front = Surface::spherical(r, t, Medium::Constant { index: n }, 4.0);
    front.conic = -1.0 / (n * n);
    front.is_stop = true;
    let back = Surface::spherical(focus_in_glass - t, 0.0, Medium::Air, 6.0);
    Lens::new("cartesian", vec![front, back])
}

fn spec(an: &Analyzer, frequencies: Vec<f64>) -> QualitySpec {
    QualitySpec {
        object_distance_mm: None,
        image_z_mm: an.paraxial_focus_z_mm(),
        frequencies_lpmm: frequencies,
        stop_radius_mm: 4.0,
        sampling: PupilSampling {
            grid: 128,
            rim_points: 512,
            mtf_nodes: 96,
        },
        mtf_rule: MtfRule::Converged,
    }
}

#[test]
fn an_aberration_free_lens_is_diffraction_limited_with_the_textbook_mtf() {
    let lens = cartesian_lens(1.5);
    let an = Analyzer::new(&lens, 0.55).unwrap();
    let q = field_quality(&an, 0.0, &spec(&an, vec![0.0, 50.0, 150.0, 300.0, 600.0]));
    let w = q.wavefront.as_ref().unwrap();
    assert!(
        w.rms_waves < 1e-4 && w.pv_waves < 1e-3,
        "rms {} pv {}",
        w.rms_waves,
        w.pv_waves
    );
    assert!((q.strehl.as_ref().unwrap() - 1.0).abs() < 1e-6, "{:?}", q.strehl);
    assert_eq!(q.diffraction_limited(), Some(true));
    let m = q.mtf.as_ref().unwrap();
    // Cut-off 2 NA / λ from the real marginal rays.
    let na = (4.0f64 / (an.first.efl_mm)).atan().sin();
    assert!(
        (m.cutoff_lpmm[0] / (2.0 * na / 0.55e-3) - 1.0).abs() < 0.01,
        "{:?}",
        m.cutoff_lpmm
    );
    for (i, f) in m.frequencies_lpmm.iter().enumerate() {
        let want = diffraction_limited_mtf(f / m.cutoff_lpmm[0]);
        assert!(
            (m.tangential[i] - want).abs() < 1e-4,
            "{f} lp/mm: {} vs {want}",
            m.tangential[i]
        );
        assert!((m.sagittal[i] - m.tangential[i]).abs() < 1e-6);
    }
}

#[test]
fn pure_defocus_has_the_closed_form_rms_pv_and_strehl() {
    // W = W020 ρ²: about its mean, RMS W020 / sqrt(12); PV W020; the peak
    // (on axis) |∫ exp(-2πi W020 ρ²) 2ρ dρ|² = sinc²(π W020).
    let w020 = 0.25;
    let sampling = PupilSampling {
        grid: 256,
        rim_points: 512,
        mtf_nodes: 96,
    };
    let w = Wavefront::from_fn(sampling, 0.55, [1000.0, 1000.0], |x, y| w020 * (x * x + y * y));
    assert!((w.rms_waves - w020 / 12f64.sqrt()).abs() < 2e-4, "{}", w.rms_waves);
    // The rim holds the maximum; the grid's point nearest the centre the
    // minimum (an even grid has none at the centre itself).
    assert!((w.pv_waves - w020).abs() < 1e-4, "{}", w.pv_waves);
    let a = std::f64::consts::PI * w020;
    let want = (a.sin() / a).powi(2);
    assert!((strehl(&w) - want).abs() < 2e-3, "{} vs {want}", strehl(&w));
    // Tilt moves the PSF, not its peak or the MTF.
    let tilted = Wavefront::from_fn(sampling, 0.55, [1000.0, 1000.0], |x, y| {
        w020 * (x * x + y * y) + 7.3 * y - 2.1 * x
    });
    assert!((strehl(&tilted) - strehl(&w)).abs() < 1e-3);
    let (m, mt) = (
        mtf(&w, &[100.0, 300.0]).unwrap(),
        mtf(&tilted, &[100.0, 300.0]).unwrap(),
    );
    for i in 0..2 {
        assert!((m.tangential[i] - mt.tangential[i]).abs() < 1e-6);
        assert!(
            m.tangential[i] < diffraction_limited_mtf([0.1, 0.3][i]),
            "defocus lowers the MTF"
        );
    }
}

/// A plano-convex singlet with its stop in front.
fn singlet() -> Lens {
    let mut stop = Surface::spherical(f64::INFINITY, 10.0, Medium::Air, 3.0);
    stop.is_stop = true;
    let front = Surface::spherical(51.68, 5.0, Medium::Constant { index: 1.5168 }, 12.0);
    let back = Surface::spherical(f64::INFINITY, 0.0, Medium::Air, 12.0);
    Lens::new("singlet", vec![stop, front, back])
}

/// Where two image-space rays cross (closest approach along the first), z.
fn crossing_z(a: Ray, b: Ray) -> f64 {
    let w = a.origin - b.origin;
    let (aa, bb, cc) = (
        a.direction.dot(a.direction),
        a.direction.dot(b.direction),
        b.direction.dot(b.direction),
    );
    let (d, e) = (a.direction.dot(w), b.direction.dot(w));
    let t = (bb * e - cc * d) / (aa * cc - bb * bb);
    (a.origin + a.direction * t).z
}

#[test]
fn singlet_field_curves_match_parabasal_rays() {
    // Coddington's equations against the crossing of real rays a hair off
    // the chief ray, meridional pair for the tangential focus, sagittal
    // pair for the sagittal one.
    let lens = singlet();
    let an = Analyzer::new(&lens, 0.5875618).unwrap();
    let image_z = an.paraxial_focus_z_mm();
    for field_deg in [5.0f64, 12.0, 20.0] {
        let object = ObjectPoint::AtInfinity {
            field_rad: field_deg.to_radians(),
        };
        let foci = field_foci(&an, object, image_z).unwrap();
        let aimer = an.aimer();
        let ray = |p: DVec2| {
            let entry = aimer.aim_with_continuation(object, p).unwrap();
            an.system
                .trace(aimer.ray_through(object, entry), TraceOptions::GEOMETRIC)
                .ray()
                .unwrap()
        };
        // 10 µm off the chief ray at the stop: close enough that the
        // pencil's higher orders vanish (they go as d²), far enough that
        // the aiming's 1e-11 mm does not move the crossing.
        let d = 0.01;
        let t = crossing_z(ray(DVec2::new(0.0, d)), ray(DVec2::new(0.0, -d))) - image_z;
        let s = crossing_z(ray(DVec2::new(d, 0.0)), ray(DVec2::new(-d, 0.0))) - image_z;
        assert!(
            (foci.tangential_mm - t).abs() < 2e-4,
            "{field_deg} deg: T {} vs rays {t}",
            foci.tangential_mm
        );
        assert!(
            (foci.sagittal_mm - s).abs() < 2e-4,
            "{field_deg} deg: S {} vs rays {s}",
            foci.sagittal_mm
        );
    }
}

#[test]
fn a_thin_lens_petzval_surface_follows_the_petzval_sum() {
    // Third order: the Petzval surface lies at (3 z_s - z_t) / 2, and
    // z_P = -h² P / 2 with P the Petzval sum (1 / (n f) for a thin lens).
    let n = 1.5168;
    let r = 100.0;
    let mut front = Surface::spherical(r, 0.5, Medium::Constant { index: n }, 4.0);
    front.is_stop = true;
    let back = Surface::spherical(-r, 0.0, Medium::Air, 4.0);
    let lens = Lens::new("thin", vec![front, back]);
    let an = Analyzer::new(&lens, 0.5875618).unwrap();
    let p = an.first.petzval_sum_per_mm;
    for field_deg in [1.0f64, 2.0] {
        let object = ObjectPoint::AtInfinity {
            field_rad: field_deg.to_radians(),
        };
        let f = field_foci(&an, object, an.paraxial_focus_z_mm()).unwrap();
        let h = an.first.efl_mm * field_deg.to_radians().tan();
        let petzval = 0.5 * (3.0 * f.sagittal_mm - f.tangential_mm);
        let want = -0.5 * h * h * p;
        assert!(
            (petzval / want - 1.0).abs() < 0.02,
            "{field_deg} deg: {petzval} vs {want}"
        );
    }
}

#[test]
fn the_aberration_free_psf_is_the_airy_pattern() {
    // A perfect pupil with a cut-off of 500 lp/mm (NA 0.1375 at 0.55 um):
    // the PSF is mapped from stop coordinates to the image by the marginal
    // rays' cut-off, exact for an aplanatic lens.
    let cutoff = 500.0;
    let w = Wavefront::from_fn(
        PupilSampling {
            grid: 128,
            rim_points: 256,
            mtf_nodes: 96,
        },
        0.55,
        [cutoff, cutoff],
        |_, _| 0.0,
    );
    let p = lensbench::optics::analysis::quality::psf(&w, 41);
    let mid = p.size / 2;
    assert!(
        (p.values[mid * p.size + mid] - 1.0).abs() < 1e-6,
        "peak {}",
        p.values[mid * p.size + mid]
    );
    // Along x the image is the Airy pattern [2 J1(v) / v]², v = 2π NA x / λ.
    let na = 0.55e-3 * cutoff / 2.0;
    let j1 = |x: f64| {
        // J1(x) = (1/π) ∫0^π cos(τ - x sin τ) dτ, by the midpoint rule.
        let n = 2000;
        (0..n)
            .map(|i| {
                let t = std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
                (t - x * t.sin()).cos()
            })
            .sum::<f64>()
            / n as f64
    };
    for k in 1..p.size / 2 {
        let x_mm = k as f64 * p.pixel_um[0] * 1e-3;
        let v = std::f64::consts::TAU * na * x_mm / 0.55e-3;
        let airy = (2.0 * j1(v) / v).powi(2);
        let got = p.values[mid * p.size + mid + k];
        assert!((got - airy).abs() < 3e-3, "{k} px ({x_mm} mm): {got} vs Airy {airy}");
    }
    // 1.22 λ N with N = 1 / (2 NA).
    let want = 1.22 * 0.55 / (2.0 * na);
    assert!((p.airy_radius_um / want - 1.0).abs() < 0.01);
    // 83.8 % of the energy lies inside the first dark ring.
    let ee = p.encircled_energy.iter().find(|e| e[0] >= p.airy_radius_um).unwrap()[1];
    assert!((ee - 0.838).abs() < 0.02, "encircled energy at the first zero: {ee}");
}

#[test]
fn refocusing_the_wavefront_matches_tracing_at_the_moved_plane() {
    let lens = singlet();
    let an = Analyzer::new(&lens, 0.5875618).unwrap();
    let z = an.paraxial_focus_z_mm();
    let object = ObjectPoint::AtInfinity {
        field_rad: 8f64.to_radians(),
    };
    let sampling = PupilSampling {
        grid: 64,
        rim_points: 256,
        mtf_nodes: 96,
    };
    let here = Wavefront::compute(&an, object, z, 3.0, sampling).unwrap();
    for shift in [-0.4, 0.3] {
        let traced = Wavefront::compute(&an, object, z + shift, 3.0, sampling).unwrap();
        let moved = here.refocused(shift).unwrap();
        assert!(
            (moved.rms_waves / traced.rms_waves - 1.0).abs() < 0.01,
            "{shift}: {} vs {}",
            moved.rms_waves,
            traced.rms_waves
        );
        let (a, b) = (
            mtf(&moved, &[20.0, 60.0]).unwrap(),
            mtf(&traced, &[20.0, 60.0]).unwrap(),
        );
        for i in 0..2 {
            assert!((a.tangential[i] - b.tangential[i]).abs() < 0.01);
            assert!((a.sagittal[i] - b.sagittal[i]).abs() < 0.01);
        }
    }
    // Through focus, the tangential MTF peaks near the tangential focus.
    let foci = field_foci(&an, object, z).unwrap();
    let shifts: Vec<f64> = (-60..=20).map(|i| f64::from(i) * 0.1).collect();
    let curve = lensbench::optics::analysis::quality::through_focus(&here, 20.0, &shifts).unwrap();
    let best = curve.iter().max_by(|a, b| a[1].total_cmp(&b[1])).unwrap()[0];
    assert!(
        (best - foci.tangential_mm).abs() < 0.3,
        "best T {best} vs focus {}",
        foci.tangential_mm
    );
}

#[test]
fn the_geometric_mtf_approaches_the_diffraction_mtf_where_aberrations_dominate() {
    // The double Gauss at 22 degrees: 19 waves RMS; at low frequency the
    // spot's Fourier transform and the pupil autocorrelation agree.
    let lens = load_lens(&root().join("lenses/pbrt/dgauss.50mm.dat")).unwrap();
    let an = Analyzer::new(&lens, 0.5875618).unwrap();
    let q = field_quality(
        &an,
        22f64.to_radians(),
        &QualitySpec {
            stop_radius_mm: 8.55,
            ..spec(&an, vec![10.0, 20.0])
        },
    );
    let w = q.wavefront.as_ref().unwrap();
    let geo = lensbench::optics::analysis::quality::geometric_mtf(w, &[10.0, 20.0]).unwrap();
    let m = q.mtf.as_ref().unwrap();
    for (part, (g, d)) in [(&geo[0], &m.tangential), (&geo[1], &m.sagittal)]
        .into_iter()
        .enumerate()
    {
        for (a, b) in g.iter().zip(d) {
            assert!((a - b).abs() < 0.04, "{}: {a} vs {b}", ["T", "S"][part]);
        }
    }
}

#[test]
fn chromatic_focal_shift_is_the_paraxial_focus_against_wavelength() {
    let lens = lensbench::io::library::find_shipped("achromat-100mm")
        .unwrap()
        .load()
        .unwrap();
    let shift =
        lensbench::optics::analysis::chromatic_focal_shift(&lens, 0.5875618, &[0.4861327, 0.5875618, 0.6562725]);
    assert_eq!(shift.len(), 3);
    assert!(shift[1][1].abs() < 1e-12);
    let lc = lensbench::optics::analysis::longitudinal_color_mm(&lens).unwrap();
    assert!((shift[0][1] - shift[2][1] - lc).abs() < 1e-12);
    // An achromat brings F and C far closer together than a singlet of the
    // same power and crown glass does.
    // Per unit focal length: the achromat is 100 mm, the BK7 singlet 50.
    let bk7 = lensbench::io::library::find_shipped("singlet-50mm")
        .unwrap()
        .load()
        .unwrap();
    let singlet_lc = lensbench::optics::analysis::longitudinal_color_mm(&bk7).unwrap();
    assert!(
        lc.abs() / 100.0 * 5.0 < singlet_lc.abs() / 50.0,
        "achromat {lc} vs singlet {singlet_lc}"
    );
}

#[test]
fn the_fft_mtf_agrees_with_the_direct_integral() {
    let lens = load_lens(&root().join("lenses/pbrt/dgauss.50mm.dat")).unwrap();
    let an = Analyzer::new(&lens, 0.5875618).unwrap();
    let frequencies = [10.0, 30.0, 60.0, 120.0, 250.0];
    for field in [0.0f64, 15.4, 22.0] {
        let object = ObjectPoint::AtInfinity {
            field_rad: field.to_radians(),
        };
        let sampling = PupilSampling {
            grid: 128,
            rim_points: 256,
            mtf_nodes: 96,
        };
        let w = Wavefront::compute(&an, object, an.paraxial_focus_z_mm(), 8.55, sampling).unwrap();
        let (direct, fft) = (
            mtf(&w, &frequencies).unwrap(),
            lensbench::optics::analysis::quality::mtf_fft(&w, &frequencies),
        );
        for (a, b) in direct
            .tangential
            .iter()
            .chain(&direct.sagittal)
            .zip(fft.tangential.iter().chain(&fft.sagittal))
        {
            // Off axis the PSF outgrows the FFT's field of view and its lags
            // wobble (which is why the CLI integrates at the exact shift):
            // the two agree within the references' MTF tolerance.
            assert!((a - b).abs() < 0.02, "{field} deg: direct {a} vs FFT {b}");
        }
    }
}

/// |∬ P(p + s/2) P*(p - s/2)| / π by the midpoint rule on a `cells` x
/// `cells` square over the pupil (shift `s` along y, or x), W read from
/// `w`: no Gauss-Legendre rule, no overlap parametrisation.
fn brute_force_otf(w: &Wavefront, s: f64, along_y: bool, cells: usize) -> f64 {
    let h = 2.0 / cells as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for j in 0..cells {
        let b = -1.0 + (j as f64 + 0.5) * h;
        for k in 0..cells {
            let a = -1.0 + (k as f64 + 0.5) * h;
            let (x1, y1, x2, y2) = if along_y {
                (a, b + 0.5 * s, a, b - 0.5 * s)
            } else {
                (b + 0.5 * s, a, b - 0.5 * s, a)
            };
            if x1 * x1 + y1 * y1 > 1.0 || x2 * x2 + y2 * y2 > 1.0 {
                continue;
            }
            let p = -std::f64::consts::TAU * (w.at(x1, y1).unwrap() - w.at(x2, y2).unwrap());
            re += p.cos();
            im += p.sin();
        }
    }
    f64::hypot(re, im) * h * h / std::f64::consts::PI
}

#[test]
fn a_strongly_aberrated_mtf_has_no_floor() {
    // An f/3.1 plano-convex singlet (n 1.5168, R 25.84 mm: Thorlabs LA1131
    // with a constant index), the stop 5 mm in front: at the paraxial
    // focus over 10 waves of spherical aberration (PV) on axis, and coma
    // and astigmatism worth tens of waves at 10 degrees. A coarse rule over a
    // pupil phase this steep sums to a floor of hundredths where the MTF
    // is a few thousandths; against a midpoint sum on a 2000 x 2000 square
    // over a wavefront traced twice as finely, the refined integral holds
    // to 2e-3 and says how it sampled.
    let mut stop = Surface::spherical(f64::INFINITY, 5.0, Medium::Air, 8.0);
    stop.is_stop = true;
    let front = Surface::spherical(25.84, 5.3, Medium::Constant { index: 1.5168 }, 12.0);
    let back = Surface::spherical(f64::INFINITY, 0.0, Medium::Air, 12.0);
    let lens = Lens::new("f/4 singlet", vec![stop, front, back]);
    let an = Analyzer::new(&lens, 0.5875618).unwrap();
    let frequencies = [30.0, 50.0, 80.0, 100.0, 150.0];
    let sampling = |grid| PupilSampling {
        grid,
        rim_points: 256,
        mtf_nodes: 96,
    };
    let mut floor = 0.0f64;
    for field in [0.0f64, 10.0] {
        let object = ObjectPoint::AtInfinity {
            field_rad: field.to_radians(),
        };
        let z = an.paraxial_focus_z_mm();
        let w = Wavefront::compute(&an, object, z, 8.0, sampling(256)).unwrap();
        let fine = Wavefront::compute(&an, object, z, 8.0, sampling(512)).unwrap();
        assert!(w.pv_waves > 10.0, "{field} deg: only {} waves PV", w.pv_waves);
        let m = mtf(&w, &frequencies).unwrap();
        let MtfSampling::Direct {
            nodes_across,
            converged,
            last_change,
            ..
        } = m.sampling
        else {
            panic!("the direct integral says how it sampled")
        };
        assert!(
            converged && last_change.is_some_and(|c| c <= 1e-3),
            "{field} deg: {:?}",
            m.sampling
        );
        assert!(nodes_across > 96, "{field} deg: the phase slope asks for more nodes");
        let coarse = mtf_fixed_rule(&w, &frequencies).unwrap();
        for (along_y, got, old, cutoff) in [
            (true, &m.tangential, &coarse.tangential, m.cutoff_lpmm[0]),
            (false, &m.sagittal, &coarse.sagittal, m.cutoff_lpmm[1]),
        ] {
            for ((&f, &v), &o) in frequencies.iter().zip(got).zip(old) {
                let want = brute_force_otf(&fine, 2.0 * f / cutoff, along_y, 2000);
                assert!(
                    (v - want).abs() < 2e-3,
                    "{field} deg, {f} lp/mm, {}: {v} against the brute force's {want}",
                    if along_y { "T" } else { "S" }
                );
                floor = floor.max(o - want);
            }
        }
    }
    // The lens is hard enough to need it: the 96-node rule alone is off.
    assert!(floor > 0.02, "the fixed rule's worst excess is only {floor}");
}

/// O'Neill's MTF of an aberration-free annular pupil of obscuration ratio
/// `e` at normalised frequency `nu` (E. L. O'Neill, J. Opt. Soc. Am. 46,
/// 285 (1956); checked here against a brute-force overlap of two annuli).
fn annular_mtf(nu: f64, e: f64) -> f64 {
    use std::f64::consts::PI;
    let a = if nu < 1.0 {
        2.0 / PI * (nu.acos() - nu * (1.0 - nu * nu).sqrt())
    } else {
        0.0
    };
    let q = nu / e;
    let b = if q <= 1.0 {
        2.0 * e * e / PI * (q.acos() - q * (1.0 - q * q).sqrt())
    } else {
        0.0
    };
    let c = if nu <= 0.5 * (1.0 - e) {
        -2.0 * e * e
    } else if nu < 0.5 * (1.0 + e) {
        let phi = ((1.0 + e * e - 4.0 * nu * nu) / (2.0 * e)).acos();
        -2.0 * e * e + 2.0 * e / PI * phi.sin() + (1.0 + e * e) / PI * phi
            - 2.0 * (1.0 - e * e) / PI * ((1.0 + e) / (1.0 - e) * (0.5 * phi).tan()).atan()
    } else {
        0.0
    };
    (a + b + c) / (1.0 - e * e)
}

#[test]
fn an_annular_pupil_has_o_neills_mtf() {
    // Synthetic: no aberration, an obscuration of 0.4 of the pupil.
    let sampling = PupilSampling {
        grid: 128,
        rim_points: 256,
        mtf_nodes: 160,
    };
    let w = Wavefront::from_fn(sampling, 0.55, [100.0, 100.0], |_, _| 0.0).masked(|x, y| x * x + y * y >= 0.16);
    assert!(w.is_annular());
    let frequencies: Vec<f64> = [0.05, 0.15, 0.25, 0.35, 0.5, 0.65, 0.8, 0.95]
        .iter()
        .map(|v| v * 100.0)
        .collect();
    let m = mtf(&w, &frequencies).unwrap();
    for (i, f) in frequencies.iter().enumerate() {
        let want = annular_mtf(f / 100.0, 0.4);
        for (what, got) in [
            ("T", m.tangential[i]),
            ("S", m.sagittal[i]),
            ("limit", m.diffraction_limit[0][i]),
        ] {
            assert!(
                (got - want).abs() < 5e-3,
                "{what} at nu {}: {got} vs O'Neill {want}",
                f / 100.0
            );
        }
    }
    // The mid frequencies lose contrast to the obscuration; the highest
    // gain a little (the classic annular curve).
    assert!(m.tangential[3] < diffraction_limited_mtf(0.35) - 0.1);
    assert!(m.tangential[6] > diffraction_limited_mtf(0.8));
    assert!(
        (strehl(&w) - 1.0).abs() < 1e-6,
        "an annulus without aberration peaks at its own limit"
    );
}

#[test]
fn a_traced_obscuration_darkens_the_pupil_and_sets_the_mtf() {
    // The stigmatic Cartesian lens with a central obscuration on its stop
    // of 0.4 of its radius: the traced mask is the annulus.
    let mut lens = cartesian_lens(1.5);
    lens.surfaces[0].obscuration_radius_mm = 1.6;
    let an = Analyzer::new(&lens, 0.55).unwrap();
    let mut s = spec(&an, vec![30.0, 100.0, 200.0, 300.0, 450.0]);
    s.sampling.mtf_nodes = 160;
    let q = field_quality(&an, 0.0, &s);
    let w = q.wavefront.as_ref().unwrap();
    assert!(w.is_annular());
    assert!(w.rms_waves < 1e-4, "rms {}", w.rms_waves);
    assert!((q.strehl.as_ref().unwrap() - 1.0).abs() < 1e-6, "{:?}", q.strehl);
    let m = q.mtf.as_ref().unwrap();
    for (i, f) in m.frequencies_lpmm.iter().enumerate() {
        let want = annular_mtf(f / m.cutoff_lpmm[0], 0.4);
        assert!(
            (m.tangential[i] - want).abs() < 5e-3,
            "{f} lp/mm: {} vs O'Neill {want}",
            m.tangential[i]
        );
        assert!((m.diffraction_limit[0][i] - want).abs() < 5e-3);
    }
    // The grid's dark points: the annulus's share of the disc's.
    let n = w.grid;
    let (mut lit, mut disc) = (0, 0);
    for j in 0..n {
        for k in 0..n {
            let (x, y) = (
                -1.0 + 2.0 * k as f64 / (n - 1) as f64,
                -1.0 + 2.0 * j as f64 / (n - 1) as f64,
            );
            if x * x + y * y <= 1.0 {
                disc += 1;
                lit += usize::from(w.in_disc(k, j).is_some());
            }
        }
    }
    let share = lit as f64 / disc as f64;
    assert!((share - 0.84).abs() < 0.01, "lit share {share}");
}
