//! The command line as a user runs it.

use std::process::{Command, Output};

fn lensbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lensbench"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn analyze_without_a_lens_analyses_the_default_lens() {
    let out = lensbench(&["analyze"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("Double Gauss 50mm f/2"));
    assert!(stdout(&out).contains("EFL"));
}

#[test]
fn analyze_json_has_the_documented_keys() {
    let dat = concat!(env!("CARGO_MANIFEST_DIR"), "/lenses/pbrt/wide.22mm.dat");
    let out = lensbench(&[
        "analyze",
        dat,
        "--json",
        "--wavelength-um",
        "0.55",
        "--fields-deg",
        "5,10.5",
        "--focus-m",
        "2",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).expect("one JSON object");
    for key in [
        "name",
        "wavelength_um",
        "efl_mm",
        "bfl_mm",
        "ffl_mm",
        "entrance_pupil_position_mm",
        "entrance_pupil_diameter_mm",
        "exit_pupil_position_mm",
        "exit_pupil_diameter_mm",
        "front_principal_plane_mm",
        "rear_principal_plane_mm",
        "f_number",
        "chief_rays",
        "rms_spot_um_on_axis",
    ] {
        assert!(!json[key].is_null(), "missing {key}");
    }
    assert_eq!(json["wavelength_um"], 0.55);
    let fields: Vec<f64> = json["chief_rays"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["field_deg"].as_f64().unwrap())
        .collect();
    assert_eq!(fields, [5.0, 10.5]);
    assert_eq!(json["focus"]["distance_m"], 2.0);
    // Focused at 2 m the whole lens has moved out: the view narrows.
    let breathing = json["angle_of_view"]["breathing_percent"].as_f64().unwrap();
    assert!(breathing < 0.0 && breathing > -5.0, "{breathing}");
}

#[test]
fn f_stop_sets_the_working_aperture() {
    let out = lensbench(&["analyze", "dgauss-50mm", "--json", "--f-stop", "5.6"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert!((json["f_number"].as_f64().unwrap() - 5.6).abs() < 1e-9);
}

#[test]
fn shipped_lens_ids_and_the_lens_list() {
    let out = lensbench(&["lenses"]);
    assert!(stdout(&out).contains("tessar-100mm"));
    let out = lensbench(&["analyze", "telephoto-250mm", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn bad_input_names_file_and_line_and_fails() {
    let dir = std::env::temp_dir().join(format!("lensbench-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.dat");
    std::fs::write(&bad, "50 5 1.5 20\n0 2 zero 10\n").unwrap();
    let out = lensbench(&["analyze", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("bad.dat:2: index \"zero\""), "{}", stderr(&out));

    let out = lensbench(&["analyze", "no-such-lens"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("not a shipped lens"), "{}", stderr(&out));

    let out = lensbench(&["analyze", "dgauss-50mm", "--focus-m", "0.05"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("closer than this lens can focus"),
        "{}",
        stderr(&out)
    );

    let out = lensbench(&["analyze", "dgauss-50mm", "--f-stop", "1.4"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("f-number 1.4 is not reachable"),
        "{}",
        stderr(&out)
    );

    // Beyond what lenses are analysed at (an infrared 1.5 um is fine).
    let out = lensbench(&["analyze", "dgauss-50mm", "--wavelength-um", "31"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("outside 0.2-30"), "{}", stderr(&out));
    let out = lensbench(&["analyze", "dgauss-50mm", "--wavelength-um", "1.5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn pupil_json_reports_segments_and_verification() {
    let out = lensbench(&["pupil", "cooke-triplet-50mm", "--json", "--verify"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert!(json["recompute_ms"].as_f64().unwrap() > 0.0);
    let segments = json["segments"].as_array().unwrap();
    assert!(segments.len() >= 24);
    for s in segments {
        let survival = s["survival"].as_f64().unwrap();
        assert!((0.9..=1.0).contains(&survival), "{s}");
        assert!(s["coverage"].as_f64().unwrap() >= 0.999, "{s}");
        assert!(s["area_mm2"].as_f64().unwrap() > 0.0);
    }
    let out = lensbench(&["pupil", "fisheye-10mm", "--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let dark = json["segments"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["survival"].is_null())
        .collect::<Vec<_>>();
    assert!(!dark.is_empty(), "the fisheye's image circle ends inside the film");
    assert!(dark.iter().all(|s| s["area_mm2"] == 0.0));
}

#[test]
fn analyze_reports_relative_illumination_to_the_corner() {
    let out = lensbench(&["analyze", "dgauss-50mm", "--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let ri = json["relative_illumination"].as_array().unwrap();
    assert_eq!(ri[0]["image_height_mm"], 0.0);
    assert_eq!(ri[0]["relative"], 1.0);
    let last = ri.last().unwrap();
    assert!((last["image_height_mm"].as_f64().unwrap() - 21.6333).abs() < 1e-3);
    assert!(last["relative"].as_f64().unwrap() < 1.0);
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("lensbench-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn render_writes_png_and_exr_frames_and_reports_stats() {
    let dir = temp_dir("render");
    let png = dir.join("frame.png");
    let out = lensbench(&["render", "--out", png.to_str().unwrap(), "--width", "48", "--spp", "2"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("samples/s"), "{}", stderr(&out));
    let img = lensbench::io::image_io::load_texture(&png).unwrap();
    assert_eq!((img.width, img.height), (48, 32));
    let exr = dir.join("frame.exr");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/spheres.ron");
    let out = lensbench(&[
        "render",
        "--scene",
        scene,
        "--out",
        exr.to_str().unwrap(),
        "--width",
        "24",
        "--spp",
        "1",
        "--no-dispersion",
        "--exposure-ev",
        "-1",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(lensbench::io::image_io::load_texture(&exr).unwrap().width, 24);
    // A photo on a backdrop.
    let photo = dir.join("photo.png");
    image::RgbImage::from_fn(8, 6, |x, y| image::Rgb([(x * 30) as u8, (y * 40) as u8, 128]))
        .save(&photo)
        .unwrap();
    let out = lensbench(&[
        "render",
        "--backdrop",
        photo.to_str().unwrap(),
        "--backdrop-distance-m",
        "3",
        "--out",
        png.to_str().unwrap(),
        "--width",
        "24",
        "--spp",
        "1",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_closed_pipe_ends_quietly_and_errors_say_each_cause_once() {
    // `lensbench quality --json | head -c 1`: the reader goes away early.
    let mut child = Command::new(env!("CARGO_BIN_EXE_lensbench"))
        .args(["quality", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    let dir = temp_dir("cross");
    let lens = dir.join("x.ron");
    let mut bad = lensbench::io::library::default_lens();
    bad.surfaces[0].thickness_mm = 0.1;
    std::fs::write(&lens, lensbench::io::ron_lens::write_ron_lens(&bad).unwrap()).unwrap();
    let out = lensbench(&["analyze", lens.to_str().unwrap()]);
    let text = stderr(&out);
    assert!(text.contains("cross each other"), "{text}");
    assert_eq!(text.matches("cross each other").count(), 1, "said once: {text}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn absurd_render_sizes_are_refused_at_once_naming_the_setting() {
    let dir = temp_dir("render-absurd");
    let out_png = dir.join("f.png");
    let out_png = out_png.to_str().unwrap();
    let refusals: [(&[&str], &str); 4] = [
        (&["--width", "1000000"], "width 1000000 pixels"),
        (&["--width", "64", "--height", "0"], "height 0 pixels"),
        (&["--spp", "0"], "0 samples per pixel"),
        (&["--spp", "4294967295"], "4294967295 samples per pixel"),
    ];
    for (extra, said) in refusals {
        let mut args = vec!["render", "--device", "cpu", "--out", out_png];
        args.extend_from_slice(extra);
        let out = lensbench(&args);
        assert!(!out.status.success(), "{extra:?} was accepted");
        assert!(stderr(&out).contains(said), "{extra:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    }
    // A missing folder is found before the render, not after it.
    let missing = dir.join("gone").join("f.png");
    let out = lensbench(&["render", "--spp", "100000", "--out", missing.to_str().unwrap()]);
    assert!(stderr(&out).contains("does not exist"), "{}", stderr(&out));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "nothing written");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_refuses_bad_output_and_scenes_without_leaving_files() {
    let dir = temp_dir("render-bad");
    let missing = dir.join("no-such-folder").join("frame.png");
    let out = lensbench(&[
        "render",
        "--out",
        missing.to_str().unwrap(),
        "--width",
        "16",
        "--spp",
        "1",
    ]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("frame.png"), "{}", stderr(&out));
    assert!(!missing.parent().unwrap().exists());
    let out = lensbench(&["render", "--out", dir.join("frame.tiff").to_str().unwrap()]);
    assert!(stderr(&out).contains(".png or .exr"), "{}", stderr(&out));
    let out = lensbench(&[
        "render",
        "--scene",
        "nowhere",
        "--out",
        dir.join("f.png").to_str().unwrap(),
    ]);
    assert!(stderr(&out).contains("unknown scene"), "{}", stderr(&out));
    let out = lensbench(&[
        "render",
        "--focus-m",
        "0.04",
        "--out",
        dir.join("f.png").to_str().unwrap(),
    ]);
    assert!(
        stderr(&out).contains("closer than this lens can focus"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "nothing written");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn glass_catalog_adds_a_users_agf_to_lens_and_zmx_resolution() {
    let dir = temp_dir("agf");
    // ACME's only glass: N-BK7's Sellmeier terms under another name.
    let agf = "CC ACME test catalog\nNM ACME-CROWN 2 1.5168 64.17 0 0 0\n\
        CD 1.03961212 0.00600069867 0.231792344 0.0200179144 1.01046945 103.560653 0 0 0 0\nLD 0.3 2.5\n";
    std::fs::write(dir.join("acme.agf"), agf).unwrap();
    let zmx = "UNIT MM\nENPD 10\nGCAT ACME SCHOTT\nYFLN 0 5\nSURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  CURV 0.02\n  \
        DISZ 5\n  GLAS ACME-CROWN\nSURF 2\n  CURV -0.02\n  DISZ 90\nSURF 3\n";
    let lens = dir.join("acme.zmx");
    std::fs::write(&lens, zmx).unwrap();
    let catalog = dir.join("acme.agf");
    let lens = lens.to_str().unwrap();
    let without = lensbench(&["analyze", lens]);
    assert!(!without.status.success());
    assert!(stderr(&without).contains("ACME-CROWN"), "{}", stderr(&without));
    let with = lensbench(&["analyze", lens, "--json", "--glass-catalog", catalog.to_str().unwrap()]);
    assert!(with.status.success(), "{}", stderr(&with));
    let report: serde_json::Value = serde_json::from_str(&stdout(&with)).unwrap();
    // R = 50 mm both sides, 5 mm of N-BK7: the thick-lens EFL.
    let n = 1.516_8_f64;
    let efl = 1.0 / ((n - 1.0) * (2.0 / 50.0 - (n - 1.0) * 5.0 / (n * 50.0 * 50.0)));
    let got = report["efl_mm"].as_f64().unwrap();
    assert!((got - efl).abs() < 0.05, "{got} vs {efl}");
    let missing = lensbench(&["analyze", lens, "--glass-catalog", "/nonexistent/x.agf"]);
    assert!(!missing.status.success() && stderr(&missing).contains("x.agf"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn convert_writes_zemax_and_pbrt_files_that_read_back() {
    let dir = temp_dir("convert");
    let zmx = dir.join("tessar.zmx");
    let out = lensbench(&["convert", "tessar-100mm", zmx.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let analysed = lensbench(&["analyze", zmx.to_str().unwrap(), "--json"]);
    assert!(analysed.status.success(), "{}", stderr(&analysed));
    assert!(
        stderr(&analysed).is_empty(),
        "model glasses re-import silently: {}",
        stderr(&analysed)
    );
    let report: serde_json::Value = serde_json::from_str(&stdout(&analysed)).unwrap();
    assert!((report["efl_mm"].as_f64().unwrap() - 100.0).abs() < 0.01);
    // pbrt cannot hold the singlet's flat back: refused, nothing written.
    let dat = dir.join("singlet.dat");
    let refused = lensbench(&["convert", "singlet-50mm", dat.to_str().unwrap()]);
    assert!(!refused.status.success());
    assert!(stderr(&refused).contains("surface 3"), "{}", stderr(&refused));
    assert!(!dat.exists());
    let dg = dir.join("dgauss.dat");
    let ok = lensbench(&["convert", "lenses/pbrt/dgauss.50mm.dat", dg.to_str().unwrap()]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    std::fs::remove_dir_all(&dir).ok();
}

#[cfg(feature = "app")]
#[test]
fn app_refuses_a_missing_backdrop_before_opening_a_window() {
    let out = lensbench(&["app", "--backdrop", "/nonexistent/photo.jpg"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("/nonexistent/photo.jpg"), "{}", stderr(&out));
}

/// The headless build (`--no-default-features`) says how to get the viewer.
#[cfg(not(feature = "app"))]
#[test]
fn a_build_without_the_app_feature_says_how_to_get_the_viewer() {
    for args in [&["app"][..], &[]] {
        let out = lensbench(args);
        assert!(!out.status.success(), "{args:?}");
        assert!(
            stderr(&out).contains("cargo feature `app`"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
}

#[test]
fn render_on_each_device_says_where_it_ran_and_falls_back_to_the_cpu() {
    let dir = temp_dir("render-device");
    let png = dir.join("frame.png");
    let run = |device: &str| {
        lensbench(&[
            "render",
            "--device",
            device,
            "--stats",
            "--out",
            png.to_str().unwrap(),
            "--width",
            "32",
            "--spp",
            "1",
        ])
    };
    let cpu = run("cpu");
    assert!(cpu.status.success(), "{}", stderr(&cpu));
    assert!(stderr(&cpu).contains("on CPU: "), "{}", stderr(&cpu));
    assert!(stderr(&cpu).contains("camera_rays_per_s="), "{}", stderr(&cpu));
    let gpu = run("gpu");
    assert!(gpu.status.success(), "{}", stderr(&gpu));
    let text = stderr(&gpu);
    if std::env::var("LENSBENCH_REQUIRE_GPU").as_deref() == Ok("1") {
        assert!(text.contains("on GPU"), "{text}");
        assert!(text.contains("first_preview_ms="), "{text}");
    } else {
        assert!(
            text.contains("on GPU") || text.contains("rendering on the CPU"),
            "{text}"
        );
    }
    assert_eq!(lensbench::io::image_io::load_texture(&png).unwrap().width, 32);
    let bad = run("tpu");
    assert!(!bad.status.success());
    assert!(stderr(&bad).contains("auto, gpu or cpu"), "{}", stderr(&bad));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn quality_prints_the_documented_keys_and_null_with_a_reason_for_what_it_cannot_compute() {
    let out = lensbench(&[
        "quality",
        "fisheye-10mm",
        "--json",
        "--fields-deg",
        "0,60,120",
        "--frequencies-lpmm",
        "10,40",
        "--pupil-grid",
        "48",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    for key in [
        "name",
        "wavelength_um",
        "fields",
        "longitudinal_color_mm",
        "stop_radius_mm",
        "image_plane",
    ] {
        assert!(!v[key].is_null(), "{key} missing");
    }
    let fields = v["fields"].as_array().unwrap();
    assert_eq!(fields.len(), 3);
    for f in &fields[..2] {
        for key in [
            "tangential_focus_mm",
            "sagittal_focus_mm",
            "wavefront_rms_waves",
            "wavefront_pv_waves",
            "strehl",
        ] {
            assert!(f[key].as_f64().is_some(), "{key}: {f}");
        }
        assert_eq!(f["mtf"]["tangential"].as_array().unwrap().len(), 2);
    }
    // 120 degrees is past what the fisheye takes in: nulls, each with why.
    let far = &fields[2];
    for (key, reason) in [
        ("strehl", "strehl_reason"),
        ("wavefront_rms_waves", "wavefront_reason"),
        ("mtf", "mtf_reason"),
    ] {
        assert!(far[key].is_null(), "{key}: {far}");
        assert!(far[reason].as_str().is_some_and(|r| !r.is_empty()), "{reason}: {far}");
    }
    let table = lensbench(&["quality", "fisheye-10mm", "--fields-deg", "0,120", "--pupil-grid", "32"]);
    assert!(table.status.success(), "{}", stderr(&table));
    assert!(stdout(&table).contains('—'), "{}", stdout(&table));
}

#[test]
fn analyze_keeps_the_longitudinal_colour_when_the_lateral_colour_fails() {
    // The fisheye's full-field chief ray cannot be aimed at F and C; that
    // must not turn its longitudinal colour (0.217 mm) into 0.
    let out = lensbench(&["analyze", "fisheye-10mm", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let longitudinal = v["longitudinal_color_mm"].as_f64().unwrap();
    assert!((longitudinal - 0.217).abs() < 0.002, "{longitudinal}");
    if v["lateral_color_mm"].is_null() {
        assert!(v["lateral_color_reason"].as_str().is_some_and(|r| !r.is_empty()));
    }
}

#[test]
fn impossible_lens_settings_are_refused_naming_the_setting() {
    // Each used to panic or abort: a zero film width (capacity overflow in
    // the film), four billion blades (64 GB of blade edges), and more.
    let dir = temp_dir("bad-settings");
    type Change = fn(&mut lensbench::optics::Lens);
    let cases: [(&str, Change, &str); 7] = [
        ("film0", |l| l.film.width_mm = 0.0, "film width_mm"),
        ("film-huge", |l| l.film.height_mm = 5e6, "film height_mm"),
        (
            "blades",
            |l| {
                l.stop_shape = lensbench::optics::StopShape::Polygon {
                    blades: 4_000_000_000,
                    rotation_rad: 0.0,
                }
            },
            "blades",
        ),
        ("fstop", |l| l.f_stop = Some(-2.0), "f_stop"),
        ("focus", |l| l.focus_distance_m = Some(0.0), "focus_distance_m"),
        ("wavelength", |l| l.design_wavelength_um = 31.0, "design_wavelength_um"),
        (
            "index",
            |l| l.surfaces[0].medium = lensbench::optics::Medium::Constant { index: 0.7 },
            "index",
        ),
    ];
    for (name, change, field) in cases {
        let mut lens = lensbench::io::library::default_lens();
        change(&mut lens);
        let path = dir.join(format!("{name}.ron"));
        std::fs::write(&path, lensbench::io::ron_lens::write_ron_lens(&lens).unwrap()).unwrap();
        for command in [
            vec!["analyze", path.to_str().unwrap()],
            vec![
                "render",
                "--lens",
                path.to_str().unwrap(),
                "--width",
                "16",
                "--spp",
                "1",
                "--out",
                dir.join("x.png").to_str().unwrap(),
            ],
        ] {
            let out = lensbench(&command);
            let text = stderr(&out);
            assert_eq!(out.status.code(), Some(1), "{name} {command:?}: {text}");
            assert!(
                text.contains(field) && text.contains(&format!("{name}.ron")),
                "{name}: {text}"
            );
            assert!(!text.contains("panicked"), "{name}: {text}");
        }
    }
    assert!(!dir.join("x.png").exists(), "nothing written");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_nodes_parts_merge_into_the_frame_of_all_their_samples() {
    let dir = temp_dir("parts");
    let path = |name: &str| dir.join(name).to_str().unwrap().to_owned();
    let render = |device: &str, extra: &[&str], out: &str| {
        let mut args = vec!["render", "--device", device, "--width", "40", "--out", out];
        args.extend_from_slice(extra);
        let o = lensbench(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        stderr(&o)
    };
    let mut devices = vec!["cpu"];
    let gpu_note = render("gpu", &["--spp", "1"], &path("probe.exr"));
    if gpu_note.contains("on GPU") {
        devices.push("gpu");
    }
    for device in devices {
        render(device, &["--samples", "0..3"], &path("p0.exr"));
        render(device, &["--samples", "3..8"], &path("p1.exr"));
        render(device, &["--spp", "8"], &path("whole.exr"));
        let merged = lensbench(&["merge", &path("p1.exr"), &path("p0.exr"), "--out", &path("merged.exr")]);
        assert!(merged.status.success(), "{}", stderr(&merged));
        assert!(
            stderr(&merged).contains("samples 0..3, 3..8 (8 spp)"),
            "{}",
            stderr(&merged)
        );
        let (a, b) = (
            lensbench::io::image_io::load_texture(&dir.join("merged.exr")).unwrap(),
            lensbench::io::image_io::load_texture(&dir.join("whole.exr")).unwrap(),
        );
        assert_eq!((a.width, a.height), (b.width, b.height));
        let peak = b.pixels.iter().flatten().fold(0.0f32, |m, v| m.max(*v));
        assert!(peak > 0.0, "{device}: a lit frame");
        for (p, q) in a.pixels.iter().flatten().zip(b.pixels.iter().flatten()) {
            assert!((p - q).abs() <= 2e-5 * peak, "{device}: merged {p} vs one render {q}");
        }
    }
    // Parts of another shot, or the same samples twice, are refused by name.
    render("cpu", &["--samples", "8..9", "--seed", "5"], &path("other.exr"));
    let mixed = lensbench(&["merge", &path("p0.exr"), &path("other.exr"), "--out", &path("x.png")]);
    assert!(!mixed.status.success());
    assert!(
        stderr(&mixed).contains("other.exr: its seed differs from"),
        "{}",
        stderr(&mixed)
    );
    let twice = lensbench(&["merge", &path("p0.exr"), &path("p0.exr"), "--out", &path("x.png")]);
    assert!(stderr(&twice).contains("overlap"), "{}", stderr(&twice));
    let lens = lensbench(&[
        "render",
        "--lens",
        "tessar-100mm",
        "--width",
        "40",
        "--samples",
        "8..9",
        "--device",
        "cpu",
        "--out",
        &path("tessar.exr"),
    ]);
    assert!(lens.status.success(), "{}", stderr(&lens));
    let mixed = lensbench(&["merge", &path("p0.exr"), &path("tessar.exr"), "--out", &path("x.png")]);
    assert!(stderr(&mixed).contains("its lens differs"), "{}", stderr(&mixed));
    // A part is an EXR; a plain frame is not a part.
    let png = lensbench(&["render", "--samples", "0..2", "--out", &path("part.png")]);
    assert!(stderr(&png).contains("written as .exr"), "{}", stderr(&png));
    let frame = lensbench(&["merge", &path("whole.exr"), "--out", &path("x.png")]);
    assert!(stderr(&frame).contains("not a lensbench part"), "{}", stderr(&frame));
    assert!(!dir.join("x.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

fn ghost_json(extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["analyze", "dgauss-50mm", "--json", "--ghosts", "--ghost-rays", "24"];
    args.extend_from_slice(extra);
    let out = lensbench(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    json["ghosts"].clone()
}

#[test]
fn analyze_ghosts_ranks_every_pair_and_a_coating_dims_them() {
    let bare = ghost_json(&["--ghost-field-deg", "10"]);
    assert_eq!(bare["field_deg"], 10.0);
    assert!(bare["coated_surfaces"].as_array().unwrap().is_empty());
    let rows = bare["ghosts"].as_array().unwrap();
    // The double Gauss: 10 glass faces and the stop, so 10 * 9 / 2 pairs.
    assert_eq!(rows.len(), 45);
    // Strongest first: those real rays carry by their irradiance, then
    // those the apertures stop by the paraxial estimate.
    let rank = |r: &serde_json::Value| match r["irradiance_ratio"].as_f64() {
        Some(v) => (1, v),
        None => (0, r["paraxial_irradiance_ratio"].as_f64().unwrap()),
    };
    assert!(rows.windows(2).all(|w| rank(&w[0]) >= rank(&w[1])), "strongest first");
    for r in rows {
        let s = r["surfaces"].as_array().unwrap();
        assert!(s[0].as_u64() > s[1].as_u64(), "later surface first: {r}");
        assert!(r["irradiance_ratio"].is_number() || r["real_reason"].is_string(), "{r}");
    }
    let energy = |g: &serde_json::Value| -> f64 {
        g["ghosts"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|r| r["energy_fraction"].as_f64())
            .sum()
    };
    let coated = ghost_json(&["--ghost-field-deg", "10", "--coated", "all"]);
    assert_eq!(
        coated["coated_surfaces"].as_array().unwrap().len(),
        8,
        "cemented faces stay bare"
    );
    assert!(
        energy(&coated) < 0.5 * energy(&bare),
        "{} vs {}",
        energy(&coated),
        energy(&bare)
    );

    let table = lensbench(&["analyze", "dgauss-50mm", "--ghosts", "--ghost-rays", "16"]);
    assert!(table.status.success());
    assert!(stdout(&table).contains("ghosts of a point source at 0 deg"));
    assert!(stdout(&table).contains("35 weaker ghosts"));
    let bad = lensbench(&["analyze", "dgauss-50mm", "--ghosts", "--coated", "3,99"]);
    assert!(!bad.status.success());
    assert!(stderr(&bad).contains("surface 99 does not exist"), "{}", stderr(&bad));
}

#[test]
fn render_compare_puts_two_lenses_side_by_side_exposed_alike() {
    let dir = temp_dir("compare");
    let run = |b: &str, extra: &[&str], name: &str| {
        let out = dir.join(name);
        let out_s = out.to_str().unwrap().to_owned();
        let mut args = vec![
            "render",
            "--lens",
            "dgauss-50mm",
            "--compare",
            b,
            "--width",
            "64",
            "--spp",
            "2",
            "--device",
            "cpu",
            "--out",
            &out_s,
        ];
        args.extend_from_slice(extra);
        let o = lensbench(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        image::open(&out).unwrap().to_rgb8()
    };
    // The same lens twice: the same samples, scene and exposure, so the
    // halves are equal pixel for pixel.
    let same = run("dgauss-50mm", &[], "same.png");
    assert_eq!((same.width(), same.height()), (128, 43));
    for y in 0..same.height() {
        for x in 0..64 {
            assert_eq!(same.get_pixel(x, y), same.get_pixel(x + 64, y), "({x}, {y})");
        }
    }
    // A wide angle beside it frames more of the scene; cropped to the
    // normal lens's angle of view it frames about the same.
    let half_diff = |img: &image::RgbImage| {
        let mut d = 0.0;
        for y in 0..img.height() {
            for x in 0..64 {
                let (p, q) = (img.get_pixel(x, y), img.get_pixel(x + 64, y));
                d += (0..3).map(|c| (f64::from(p[c]) - f64::from(q[c])).abs()).sum::<f64>();
            }
        }
        d / f64::from(64 * img.height())
    };
    let wide = run("wide-22mm", &[], "wide.png");
    let cropped = run("wide-22mm", &["--match-fov"], "cropped.png");
    assert!(
        half_diff(&cropped) < 0.6 * half_diff(&wide),
        "cropped {} vs uncropped {}",
        half_diff(&cropped),
        half_diff(&wide)
    );
    let json = lensbench(&["analyze", "dgauss-50mm", "--compare", "telephoto-250mm", "--json"]);
    assert!(json.status.success(), "{}", stderr(&json));
    let v: serde_json::Value = serde_json::from_str(&stdout(&json)).unwrap();
    assert_eq!(v["a"]["name"], "Double Gauss 50mm f/2");
    assert!(v["b"]["efl_mm"].as_f64().unwrap() > 200.0);
    let table = lensbench(&["analyze", "dgauss-50mm", "--compare", "telephoto-250mm"]);
    assert!(stdout(&table).contains("angle of view, diagonal deg"));
    let lonely = lensbench(&["render", "--match-fov", "--out", "x.png"]);
    assert!(!lonely.status.success(), "--match-fov needs --compare");
}

#[test]
fn render_takes_a_sampler_and_names_the_choices_when_it_is_unknown() {
    let dir = temp_dir("sampler");
    for kind in ["stratified", "random"] {
        let out = dir.join(format!("{kind}.png"));
        let o = lensbench(&[
            "render",
            "--sampler",
            kind,
            "--width",
            "32",
            "--spp",
            "4",
            "--device",
            "cpu",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{kind}: {}", stderr(&o));
        assert!(out.exists());
    }
    let o = lensbench(&[
        "render",
        "--sampler",
        "halton",
        "--out",
        dir.join("h.png").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("sobol, stratified or random"), "{}", stderr(&o));
    assert!(!dir.join("h.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lens_model_reports_what_each_model_costs() {
    let o = lensbench(&["lens-model", "dgauss-50mm", "--model", "table", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in [
        "model",
        "rms_error_mm",
        "max_error_mm",
        "rms_error_px_1920",
        "misclassified_fraction",
        "rays_per_s",
        "exact_rays_per_s",
        "build_ms",
    ] {
        assert!(v.get(key).is_some(), "{key} in {v}");
    }
    assert_eq!(v["model"], "table");
    assert!(v["rms_error_px_1920"].as_f64().unwrap() < 0.5);
    // Every model in a table, and at infinity the millimetres are absent
    // with a reason.
    let o = lensbench(&["lens-model", "--focus-m", "inf", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let models = v["models"].as_array().unwrap();
    assert_eq!(models.len(), 3);
    for m in models {
        assert!(m["rms_error_mm"].is_null(), "{m}");
        assert!(m["rms_error_px_1920"].as_f64().is_some(), "{m}");
        assert!(m["note"].as_str().unwrap().contains("infinity"), "{m}");
    }
    let o = lensbench(&["lens-model", "--model", "exact"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("reference"), "{}", stderr(&o));
    // A model the GPU does not trace renders on the CPU, saying so.
    let dir = temp_dir("lens-model");
    let out = dir.join("thick.png");
    let o = lensbench(&[
        "render",
        "--lens-model",
        "thick",
        "--device",
        "gpu",
        "--width",
        "32",
        "--spp",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.exists());
    assert!(stderr(&o).contains("on CPU"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
    let o = lensbench(&["render", "--lens-model", "pinhole", "--out", "x.png"]);
    assert!(
        stderr(&o).contains("exact, table, table-cubic or thick"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn optimize_writes_the_lens_and_reports_the_documented_keys() {
    let dir = temp_dir("optimize");
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/optimize");
    let out = dir.join("best.zmx");
    let run = lensbench(&[
        "optimize",
        &format!("{data}/triplet-start.zmx"),
        "--merit",
        &format!("{data}/triplet.merit.ron"),
        "--out",
        out.to_str().unwrap(),
        "--max-iterations",
        "15",
        "--json",
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let json: serde_json::Value = serde_json::from_str(&stdout(&run)).expect("one JSON object");
    for key in [
        "merit_start",
        "merit_final",
        "iterations",
        "evaluations",
        "seconds",
        "operands",
    ] {
        assert!(!json[key].is_null(), "{key} missing");
    }
    assert!(json["merit_final"].as_f64().unwrap() < json["merit_start"].as_f64().unwrap());
    let first = &json["operands"][0];
    for key in ["quantity", "target", "weight", "start", "final"] {
        assert!(!first[key].is_null(), "operands[].{key} missing");
    }
    assert_eq!(first["quantity"], "Efl");
    // The written lens opens and carries the design's fields.
    let back = lensbench(&["analyze", out.to_str().unwrap(), "--json"]);
    assert!(back.status.success(), "{}", stderr(&back));
    assert!(std::fs::read_to_string(&out).unwrap().contains("YFLN"));
    // The table form names the operands.
    let table = lensbench(&[
        "optimize",
        &format!("{data}/triplet-start.zmx"),
        "--merit",
        &format!("{data}/triplet.merit.ron"),
        "--out",
        dir.join("t.ron").to_str().unwrap(),
        "--max-iterations",
        "2",
    ]);
    assert!(table.status.success(), "{}", stderr(&table));
    assert!(stdout(&table).contains("RmsSpot(field_deg: 14.0"), "{}", stdout(&table));
}

#[test]
fn optimize_refuses_a_merit_that_does_not_fit_naming_the_line() {
    let dir = temp_dir("optimize-bad");
    let merit = dir.join("bad.merit.ron");
    std::fs::write(
        &merit,
        "(\n    version: 1,\n    variables: [Radius(1), Radius(14)],\n    operands: [(quantity: Efl, target: 50.0, weight: 1.0)],\n)\n",
    )
    .unwrap();
    let out = dir.join("never.ron");
    let run = lensbench(&[
        "optimize",
        "cooke-triplet-50mm",
        "--merit",
        merit.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    let e = stderr(&run);
    assert!(e.contains("bad.merit.ron:3:") && e.contains("Radius(14)"), "{e}");
    assert!(!out.exists(), "nothing written");
    // The output may not be an input.
    let lens = dir.join("lens.ron");
    assert!(
        lensbench(&["convert", "cooke-triplet-50mm", lens.to_str().unwrap()])
            .status
            .success()
    );
    let before = std::fs::read(&lens).unwrap();
    let same = lensbench(&["optimize", lens.to_str().unwrap(), "--out", lens.to_str().unwrap()]);
    assert!(!same.status.success());
    assert!(stderr(&same).contains("is also an input"), "{}", stderr(&same));
    assert_eq!(std::fs::read(&lens).unwrap(), before, "the input is untouched");
}

#[test]
fn an_infrared_design_analyses_at_its_wavelength_and_renders_in_visible_light() {
    let dir = temp_dir("infrared");
    let zmx = dir.join("ir.zmx");
    std::fs::write(
        &zmx,
        "UNIT MM X W X CM MR CPMM\nENPD 10\nWAVM 1 1.55 1\nPWAV 1\nGCAT SCHOTT\nYFLN 0 5\n\
         SURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  CURV 0.02\n  DISZ 5\n  GLAS N-BK7\nSURF 2\n  CURV -0.02\n  DISZ 95\nSURF 3\n",
    )
    .unwrap();
    let out = lensbench(&["analyze", zmx.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(json["wavelength_um"], 1.55);
    let png = dir.join("ir.png");
    let out = lensbench(&[
        "render",
        "--lens",
        zmx.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "--spp",
        "1",
        "--device",
        "cpu",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("outside the visible spectrum"),
        "{}",
        stderr(&out)
    );
    assert!(png.is_file());
}

#[test]
fn tolerance_reports_the_documented_keys_and_keeps_loadable_copies() {
    let dir = temp_dir("tolerance");
    let copies = dir.join("copies");
    let out = lensbench(&[
        "tolerance",
        "cooke-triplet-50mm",
        "--grade",
        "precision",
        "--criterion",
        "rms-spot",
        "--fields-deg",
        "0,10",
        "--monte-carlo",
        "40",
        "--seed",
        "3",
        "--threshold",
        "1",
        "--json",
        "--keep-copies",
        copies.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let rows = v["sensitivity"].as_array().unwrap();
    assert!(!rows.is_empty());
    for key in [
        "parameter",
        "kind",
        "surface",
        "element",
        "limit",
        "minus_change",
        "plus_change",
        "minus_compensators",
        "plus_compensators",
    ] {
        assert!(rows[0].get(key).is_some(), "sensitivity row lacks {key}");
    }
    let mc = &v["monte_carlo"];
    for key in [
        "trials",
        "seed",
        "mean",
        "standard_deviation",
        "level_50",
        "level_90",
        "level_98",
        "yield",
    ] {
        assert!(mc.get(key).is_some(), "monte_carlo lacks {key}");
    }
    assert_eq!(mc["trials"], 40);
    assert_eq!(mc["seed"], 3);
    assert_eq!(v["compensators"][0], "FilmDistance");
    assert!(v["rss"]["estimated_standard_deviation"].is_f64());
    // The worst copy is a lens file that opens, and its criterion is the
    // run's worst.
    let worst = mc["worst_trial"].as_u64().unwrap();
    let path = copies.join(format!("worst-copy-{worst}.ron"));
    let reopened = lensbench(&["analyze", path.to_str().unwrap()]);
    assert!(reopened.status.success(), "{}", stderr(&reopened));
    assert!(stdout(&reopened).contains("as-built copy"));
}

#[test]
fn tolerance_refuses_bad_requests_naming_them() {
    let cases: [(&[&str], &str); 4] = [
        (&["--criterion", "strehl"], "unknown criterion"),
        (
            &["--criterion", "mtf:30", "--grade", "cheap"],
            "commercial, precision or high",
        ),
        (&["--criterion", "efl", "--monte-carlo", "0"], "1 to"),
        (
            &["--criterion", "efl", "--compensator", "Thickness(99)"],
            "surfaces 1 to",
        ),
    ];
    for (args, says) in cases {
        let mut all = vec!["tolerance", "dgauss-50mm"];
        all.extend_from_slice(args);
        let out = lensbench(&all);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
    let dir = temp_dir("tolerance-bad");
    let file = dir.join("bad.ron");
    std::fs::write(
        &file,
        "(version: 1,\n grade: Commercial,\n overrides: [(parameter: Index(2), limit: 0.001)])",
    )
    .unwrap();
    let out = lensbench(&[
        "tolerance",
        "dgauss-50mm",
        "--criterion",
        "efl",
        "--tolerances",
        file.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("bad.ron:3") && stderr(&out).contains("air"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn tolerance_takes_a_merit_files_operands_as_its_criterion() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/optimize");
    let lens = format!("{data}/triplet-start.zmx");
    let merit = format!("{data}/triplet.merit.ron");
    let out = lensbench(&[
        "tolerance",
        &lens,
        "--grade",
        "high",
        "--criterion",
        "merit",
        "--merit",
        &merit,
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["criterion"], "merit");
    assert_eq!(v["sense"], "lower_is_better");
    assert!(v["nominal"]["value"].as_f64().unwrap() > 0.0);
    let without = lensbench(&["tolerance", &lens, "--criterion", "merit"]);
    assert!(!without.status.success() && stderr(&without).contains("--merit FILE.ron"));
}

#[test]
fn an_output_that_is_an_input_or_read_only_is_refused_and_nothing_is_lost() {
    let dir = temp_dir("data-loss");
    let lenses = concat!(env!("CARGO_MANIFEST_DIR"), "/lenses");
    let zmx = dir.join("heliar.zmx");
    std::fs::copy(format!("{lenses}/heliar-135mm.zmx"), &zmx).unwrap();
    let original = std::fs::read(&zmx).unwrap();
    let path = |p: &std::path::Path| p.to_str().unwrap().to_owned();
    let refused = |args: &[&str], want: &str| {
        let out = lensbench(args);
        assert!(!out.status.success(), "{args:?} should be refused");
        assert!(stderr(&out).contains(want), "{args:?}: {}", stderr(&out));
    };
    // convert X.zmx X.zmx, also through another spelling of the same file.
    refused(&["convert", &path(&zmx), &path(&zmx)], "also an input");
    let dotted = dir.join(".").join("heliar.zmx");
    refused(&["convert", &path(&zmx), &path(&dotted)], "also an input");
    // render's backdrop photo as its own output.
    let photo = dir.join("photo.png");
    // Its bytes need not be a PNG: the check runs before anything is read.
    std::fs::write(&photo, b"a photo").unwrap();
    let photo_bytes = std::fs::read(&photo).unwrap();
    refused(
        &[
            "render",
            "--backdrop",
            &path(&photo),
            "--out",
            &path(&photo),
            "--spp",
            "1",
        ],
        "also an input",
    );
    // merge a part into itself.
    let part = dir.join("a.exr");
    std::fs::write(&part, b"a part").unwrap();
    refused(
        &["merge", &path(&part), &path(&dir.join("b.exr")), "--out", &path(&part)],
        "also an input",
    );
    // A read-only target is refused, not replaced.
    let locked = dir.join("locked.ron");
    std::fs::write(&locked, b"keep me").unwrap();
    let mut perms = std::fs::metadata(&locked).unwrap().permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&locked, perms).unwrap();
    refused(&["convert", "dgauss-50mm", &path(&locked)], "read-only");
    // A missing output folder is named before any work.
    refused(
        &["convert", "dgauss-50mm", &path(&dir.join("nowhere").join("x.ron"))],
        "does not exist",
    );
    assert_eq!(
        std::fs::read(&zmx).unwrap(),
        original,
        "the Zemax original is untouched"
    );
    assert_eq!(std::fs::read(&photo).unwrap(), photo_bytes);
    assert_eq!(std::fs::read(&part).unwrap(), b"a part");
    assert_eq!(std::fs::read(&locked).unwrap(), b"keep me");
    // A different output is written as before.
    let out = lensbench(&["convert", &path(&zmx), &path(&dir.join("heliar.ron"))]);
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).ok();
}

#[cfg(unix)]
#[test]
fn inputs_that_are_not_regular_files_or_too_big_are_refused_unread() {
    let dir = temp_dir("inputs");
    let path = |p: &std::path::Path| p.to_str().unwrap().to_owned();
    // A FIFO would block the reader forever; /dev/zero would never end.
    let fifo = dir.join("lens.zmx");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let zero = dir.join("zero.ron");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    // 20 MiB of lens file (sparse): over the 16 MiB a lens may be.
    let huge = dir.join("huge.zmx");
    std::fs::File::create(&huge).unwrap().set_len(20 << 20).unwrap();
    let scene_fifo = dir.join("scene.ron");
    assert!(Command::new("mkfifo").arg(&scene_fifo).status().unwrap().success());
    let part_fifo = dir.join("part.exr");
    assert!(Command::new("mkfifo").arg(&part_fifo).status().unwrap().success());
    let out = dir.join("out.exr");
    for (args, want) in [
        (
            vec!["analyze".to_owned(), path(&fifo)],
            "only a regular file is read as a lens file",
        ),
        (
            vec!["analyze".to_owned(), path(&zero)],
            "only a regular file is read as a lens file",
        ),
        (
            vec!["analyze".to_owned(), path(&huge)],
            "a lens file may be at most 16 MiB",
        ),
        (
            vec![
                "render".into(),
                "--scene".into(),
                path(&scene_fifo),
                "--out".into(),
                path(&out),
                "--spp".into(),
                "1".into(),
            ],
            "only a regular file is read as a scene file",
        ),
        (
            vec!["merge".into(), path(&part_fifo), "--out".into(), path(&out)],
            "only a regular file is read as a render part",
        ),
    ] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = lensbench(&args);
        assert!(!run.status.success(), "{args:?}");
        assert!(stderr(&run).contains(want), "{args:?}: {}", stderr(&run));
    }
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[cfg(target_os = "linux")]
#[test]
fn a_render_is_refused_within_a_lowered_address_space_limit() {
    // Under `ulimit -v` (as a container's limit would be) a frame the
    // system's free memory could hold, but the process may not, is
    // refused before anything is allocated, naming the memory.
    let dir = temp_dir("ulimit");
    let out = dir.join("big.exr");
    let script = format!(
        "ulimit -v 1500000 && exec {} render --width 8192 --height 8192 --spp 1 --device cpu --out {}",
        env!("CARGO_BIN_EXE_lensbench"),
        out.display()
    );
    let run = Command::new("sh").arg("-c").arg(&script).output().unwrap();
    let e = stderr(&run);
    assert!(!run.status.success(), "{e}");
    // The budget quoted is the address space's (under 1500000 KiB), not
    // the system's free memory.
    let available: u64 = e
        .split(" MiB is available")
        .next()
        .and_then(|head| head.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no budget in {e:?}"));
    assert!(available < 1465, "{available} MiB: {e}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_number_that_is_not_one_is_refused_by_every_command_alike() {
    // NaN and -inf meant infinity in some commands; now each says what a
    // distance is. `inf` still means infinity.
    let dir = temp_dir("numbers");
    let out = dir.join("x.exr");
    let out = out.to_str().unwrap();
    for focus in ["nan", "-inf", "-2", "0"] {
        for cmd in [
            vec!["analyze", "--focus-m", focus],
            vec!["quality", "--focus-m", focus],
            vec!["lens-model", "--focus-m", focus],
            vec!["render", "--focus-m", focus, "--spp", "1", "--out", out],
        ] {
            let run = lensbench(&cmd);
            assert!(!run.status.success(), "{cmd:?}");
            assert!(stderr(&run).contains("is not a distance"), "{cmd:?}: {}", stderr(&run));
        }
    }
    let run = lensbench(&["render", "--exposure-ev", "nan", "--spp", "1", "--out", out]);
    assert!(stderr(&run).contains("is not an exposure"), "{}", stderr(&run));
    let run = lensbench(&["analyze", "--f-stop", "nan"]);
    assert!(
        stderr(&run).contains("is not a finite number above 0"),
        "{}",
        stderr(&run)
    );
    let run = lensbench(&["analyze", "--focus-m", "inf", "--json"]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(!std::path::Path::new(out).exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_folder_named_like_a_shipped_lens_is_not_read_as_a_file() {
    let dir = temp_dir("folder-id");
    std::fs::create_dir_all(dir.join("dgauss-50mm")).unwrap();
    std::fs::create_dir_all(dir.join("my-lenses")).unwrap();
    let run = |lens: &str| {
        Command::new(env!("CARGO_BIN_EXE_lensbench"))
            .args(["analyze", lens])
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let shipped = run("dgauss-50mm");
    assert!(shipped.status.success(), "{}", stderr(&shipped));
    assert!(
        stderr(&shipped).contains("is a folder here; reading the shipped lens"),
        "{}",
        stderr(&shipped)
    );
    let folder = run("my-lenses");
    assert!(!folder.status.success());
    assert!(
        stderr(&folder).contains("my-lenses is a folder, not a lens file"),
        "{}",
        stderr(&folder)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn converting_to_a_format_that_cannot_hold_everything_says_what_is_left_out() {
    let dir = temp_dir("convert-losses");
    // A lens with a stop-down setting, a focus, a 6-blade iris and notes.
    let ron = dir.join("lens.ron");
    assert!(
        lensbench(&["convert", "dgauss-50mm", ron.to_str().unwrap()])
            .status
            .success()
    );
    let text = std::fs::read_to_string(&ron).unwrap();
    assert!(!text.contains("f_stop"), "the default lens has no stop-down setting");
    let text = text.replacen("    surfaces: [", "    f_stop: Some(4.0),\n    surfaces: [", 1);
    std::fs::write(&ron, &text).unwrap();
    let zmx = dir.join("lens.zmx");
    let run = lensbench(&["convert", ron.to_str().unwrap(), zmx.to_str().unwrap()]);
    assert!(run.status.success(), "{}", stderr(&run));
    let e = stderr(&run);
    assert!(
        e.contains("cannot hold") && e.contains("the working f-number f/4"),
        "{e}"
    );
    // Notes travel as NOTE lines and come back.
    let back = lensbench(&["convert", zmx.to_str().unwrap(), dir.join("back.ron").to_str().unwrap()]);
    assert!(back.status.success(), "{}", stderr(&back));
    let original = lensbench::io::load_lens(&ron).unwrap();
    let again = lensbench::io::load_lens(&dir.join("back.ron")).unwrap();
    assert_eq!(again.notes, original.notes);
    // RON holds everything: no warning.
    let run = lensbench(&[
        "convert",
        zmx.to_str().unwrap(),
        dir.join("again.ron").to_str().unwrap(),
    ]);
    assert!(!stderr(&run).contains("cannot hold"), "{}", stderr(&run));
    std::fs::remove_dir_all(&dir).ok();
}
