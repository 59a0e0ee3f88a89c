//! The desktop app through egui_kittest with the wgpu renderer (software
//! Vulkan in CI): panel snapshots on the default lens and interaction.

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use lensbench::app::LensbenchApp;
use lensbench::app::analysis::{ComputeRequest, compute};
use lensbench::app::document::ViewSettings;
use lensbench::app::plots::{Tab, analysis_ui};
use lensbench::app::{cross_section, table};
use lensbench::io::library::default_lens;

fn default_analysis() -> lensbench::app::analysis::Analysis {
    compute(&ComputeRequest {
        revision: 1,
        lens: default_lens(),
        view: ViewSettings::default(),
    })
    .unwrap()
}

#[test]
fn cross_section_and_table_snapshot() {
    let lens = default_lens();
    let analysis = default_analysis();
    let mut harness = Harness::builder().with_size([620.0, 640.0]).wgpu().build_ui(move |ui| {
        cross_section::cross_section_ui(ui, &lens, Some(&analysis), Some(5));
        table::table_ui(ui, &lens, Some(5), None);
    });
    harness.run();
    harness.snapshot("lens_panel");
}

#[test]
fn analysis_panel_snapshots() {
    let analysis = default_analysis();
    let mut results = egui_kittest::SnapshotResults::new();
    for (tab, name) in [
        (Tab::Fans, "fans"),
        (Tab::Spots, "spots"),
        (Tab::Distortion, "distortion"),
        (Tab::Illumination, "illumination"),
        (Tab::FirstOrder, "first_order"),
    ] {
        let a = analysis.clone();
        let mut t = tab;
        let mut harness = Harness::builder()
            .with_size([480.0, 420.0])
            .wgpu()
            .build_ui(move |ui| analysis_ui(ui, &mut t, Some(&a)));
        harness.run();
        results.add(harness.try_snapshot(format!("analysis_{name}")));
    }
}

/// Steps the app until `done` holds (workers run on their own threads).
fn wait(harness: &mut Harness<'_, LensbenchApp>, done: impl Fn(&LensbenchApp) -> bool) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while !done(harness.state()) {
        assert!(Instant::now() < deadline, "timed out");
        harness.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    harness.step();
}

fn app() -> Harness<'static, LensbenchApp> {
    Harness::builder()
        .with_size([1440.0, 860.0])
        .wgpu()
        .build_eframe(|cc| LensbenchApp::new(&cc.egui_ctx))
}

#[test]
fn editing_a_radius_updates_efl_and_fans_and_undo_restores_it() {
    let mut harness = app();
    wait(&mut harness, |a| a.analysis().is_some());
    let efl = harness.state().analysis().unwrap().first.efl_mm;
    let fan = harness.state().analysis().unwrap().fans[0].2.points.clone();
    assert!(harness.query_by_label_contains(&format!("EFL {efl:.3} mm")).is_some());
    // Edit surface 1's radius through the table: the first spin button.
    harness
        .get_all_by_role(egui::accesskit::Role::SpinButton)
        .next()
        .expect("a radius cell")
        .click();
    harness.step();
    harness
        .get_all_by_role(egui::accesskit::Role::TextInput)
        .next()
        .expect("the cell edits as text")
        .type_text("35");
    harness.key_press(egui::Key::Enter);
    harness.step();
    let revision = harness.state().document().revision();
    assert!(revision > 1, "the edit made a new revision");
    assert_eq!(harness.state().document().state().lens.surfaces[0].radius_mm, 35.0);
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.revision == revision));
    let new = harness.state().analysis().unwrap();
    assert!(
        (new.first.efl_mm - efl).abs() > 0.1,
        "EFL changed: {efl} -> {}",
        new.first.efl_mm
    );
    assert_ne!(new.fans[0].2.points, fan, "the ray fan changed");
    let label = format!("EFL {:.3} mm", new.first.efl_mm);
    assert!(
        harness.query_by_label_contains(&label).is_some(),
        "the label shows {label}"
    );
    // Undo with the keyboard.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.step();
    assert_eq!(harness.state().document().state().lens, default_lens());
    harness.key_press_modifiers(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z);
    harness.step();
    assert_eq!(harness.state().document().state().lens.surfaces[0].radius_mm, 35.0);
}

#[test]
fn loading_a_lens_from_the_library_and_exporting_a_frame() {
    let mut harness = app();
    harness.get_by_label("Lens").click();
    harness.run_steps(3);
    harness.get_by_label("tessar-100mm").click();
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens.name, "Tessar 100mm");
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.revision == revision));
    assert!((harness.state().analysis().unwrap().first.efl_mm - 100.0).abs() < 0.01);
    // Export once a frame of this revision is up.
    let dir = std::env::temp_dir().join(format!("lensbench-app-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("frame.png");
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        harness.step();
        if harness.query_by_label_contains(" spp ").is_some() {
            break;
        }
        assert!(Instant::now() < deadline, "no frame rendered");
        std::thread::sleep(Duration::from_millis(50));
    }
    let field = harness
        .get_all_by_role(egui::accesskit::Role::TextInput)
        .last()
        .unwrap();
    field.click();
    harness.step();
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness
        .get_all_by_role(egui::accesskit::Role::TextInput)
        .last()
        .unwrap()
        .type_text(path.to_str().unwrap());
    harness.step();
    harness.get_by_label("Export frame").click();
    harness.step();
    let img = lensbench::io::image_io::load_texture(&path).expect("the exported frame reads back");
    assert!(img.width > 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn opening_a_file_over_unsaved_changes_asks_first() {
    let mut harness = app();
    // Make a change: stop down through the viewport's checkbox.
    harness.get_by_label("stop down").click();
    harness.run_steps(2);
    assert!(harness.state().document().dirty());
    let dat = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lenses/pbrt/wide.22mm.dat");
    harness.state_mut().open_path(&dat);
    harness.run_steps(2);
    harness.get_by_label("Cancel").click();
    harness.run_steps(2);
    assert_eq!(
        harness.state().document().state().lens.name,
        "Double Gauss 50mm f/2",
        "cancel keeps the document"
    );
    harness.state_mut().open_path(&dat);
    harness.run_steps(2);
    harness.get_by_label("Discard").click();
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens.name, "wide.22mm");
    assert!(!harness.state().document().dirty());
    // A broken file is a message, not a change.
    harness.state_mut().open_path(std::path::Path::new("no-such-lens.ron"));
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens.name, "wide.22mm");
    assert!(harness.query_by_label_contains("no-such-lens.ron").is_some());
}
