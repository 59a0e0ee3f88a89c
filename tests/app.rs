//! The desktop app through egui_kittest with the wgpu renderer (software
//! Vulkan in CI): panel snapshots on the default lens and interaction.

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use lensbench::app::LensbenchApp;
use lensbench::app::analysis::{ComputeRequest, compute};
use lensbench::app::analysis_panel::Tab;
use lensbench::app::document::ViewSettings;
use lensbench::app::{cross_section, table};
use lensbench::io::library::default_lens;
use lensbench::optics::ghost::Ghost;
use lensbench::optics::optimize::Variable;
use lensbench::render::film::Exposure;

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
        cross_section::cross_section_ui(ui, &lens, Some(&analysis), Some(5), cross_section::RayColour::ByField);
        table::table_ui(ui, &lens, Some(5), None);
    });
    harness.run();
    harness.snapshot("lens_panel");
}

#[test]
fn cross_section_by_wavelength_snapshot() {
    let lens = default_lens();
    let analysis = default_analysis();
    // The same object rays at F and C land apart from the d ones.
    let end = |l: f64| {
        analysis
            .rays
            .iter()
            .filter(|r| r.field == 2 && r.reached_film && (r.wavelength_um - l).abs() < 1e-9)
            .map(|r| r.points.last().unwrap().y)
            .next()
            .unwrap()
    };
    let (f, d) = (
        end(lensbench::optics::medium::F_LINE_UM),
        end(lens.design_wavelength_um),
    );
    assert!((f - d).abs() > 1e-4, "lateral colour at the film: {f} vs {d}");
    let mut harness = Harness::builder().with_size([620.0, 360.0]).wgpu().build_ui(move |ui| {
        cross_section::cross_section_ui(ui, &lens, Some(&analysis), None, cross_section::RayColour::ByWavelength);
    });
    harness.run();
    harness.snapshot("lens_by_wavelength");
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
        (Tab::Mtf, "mtf"),
        (Tab::Psf, "psf"),
        (Tab::Wavefront, "wavefront"),
        (Tab::FieldCurves, "field_curves"),
        (Tab::ColourFocus, "colour_focus"),
        (Tab::ThroughFocus, "through_focus"),
        (Tab::Ghosts, "ghosts"),
    ] {
        let a = analysis.clone();
        let mut t = tab;
        // The quality tabs keep their images in the view between frames.
        let mut view = lensbench::app::quality_plots::QualityView::default();
        let mut harness = Harness::builder()
            .with_size([480.0, 420.0])
            .wgpu()
            .build_ui(move |ui| lensbench::app::analysis_panel::analysis_ui_with(ui, &mut t, Some(&a), &mut view));
        harness.run();
        results.add(harness.try_snapshot(format!("analysis_{name}")));
    }
}

#[test]
fn material_picker_snapshot() {
    let lens = default_lens();
    let mut picker = lensbench::app::picker::MaterialPicker::new(0, &lens.surfaces[0].medium, 0.5876);
    picker.query = "N-SK".into();
    let catalog = lensbench::io::GlassCatalog::builtin();
    let mut harness = Harness::builder().with_size([480.0, 660.0]).wgpu().build_ui(move |ui| {
        picker.ui(ui, catalog, &lens.surfaces[0].medium);
    });
    harness.run();
    harness.snapshot("material_picker");
}

#[test]
fn viewport_snapshot() {
    use lensbench::app::render_worker::ViewportFrame;
    use lensbench::app::viewport::Viewport;
    use lensbench::render::camera::{CameraSettings, LensCamera};
    use lensbench::render::renderer::{RenderSettings, Renderer};
    use lensbench::render::scenes::default_scene;
    // A deterministic frame: 16 passes at 200 px wide.
    let settings = CameraSettings {
        focus_distance_m: Some(2.0),
        ..CameraSettings::default()
    };
    let camera = LensCamera::new(&default_lens(), &settings).unwrap();
    let scene = default_scene(&camera);
    let render = RenderSettings::for_film(200, &camera);
    let mut renderer = Renderer::new(camera, scene, render);
    renderer.render_pass(16);
    let mut frame = ViewportFrame::of(&renderer, 1, Exposure::Auto, 0.1);
    // The thread count is the machine's; the snapshot should not be.
    frame.device = "CPU: 2 threads".into();
    let view = ViewSettings::default();
    let film = default_lens().film;
    let mut viewport = Viewport::new("frame.png");
    let mut harness = Harness::builder().with_size([520.0, 480.0]).wgpu().build_ui(move |ui| {
        viewport.ui(ui, &view, film, Some(&frame));
    });
    harness.run();
    harness.snapshot("viewport");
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

/// The app on `lens` with the dialogs' remembered state `persisted`.
fn app_on(
    lens: lensbench::optics::Lens,
    persisted: lensbench::app::dialogs::Persisted,
) -> Harness<'static, LensbenchApp> {
    Harness::builder()
        .with_size([1440.0, 860.0])
        .wgpu()
        .build_eframe(move |cc| {
            LensbenchApp::with_options(
                &cc.egui_ctx,
                lens.clone(),
                ViewSettings::default(),
                persisted.clone(),
                &lensbench::app::AppOptions::default(),
            )
        })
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
    let fan = harness.state().analysis().unwrap().fans[0].tangential.points.clone();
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
    assert_ne!(new.fans[0].tangential.points, fan, "the ray fan changed");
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
    harness.get_by_label_contains("tessar-100mm").click();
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

#[test]
fn a_panic_in_either_worker_is_shown_and_the_next_edit_recovers() {
    let mut harness = app();
    wait(&mut harness, |a| {
        a.analysis().is_some() && a.frame().is_some_and(|f| f.spp > 0 && f.error.is_none())
    });
    // The render is refining: its next pass panics.
    harness.state().inject_worker_panics(0, 1);
    wait(&mut harness, |a| a.frame().is_some_and(|f| f.error.is_some()));
    let error = harness.state().frame().unwrap().error.clone().unwrap();
    assert!(error.starts_with("render failed: injected fault"), "{error}");
    assert!(
        harness.query_by_label_contains("render failed").is_some(),
        "shown in the viewport"
    );
    // The next edit's analysis panics; the render comes back.
    harness.state().inject_worker_panics(1, 0);
    harness.get_by_label("stop down").click();
    harness.run_steps(2);
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| {
        a.analysis_error().is_some()
            && a.frame()
                .is_some_and(|f| f.revision == revision && f.spp > 0 && f.error.is_none())
    });
    let error = harness.state().analysis_error().unwrap().to_owned();
    assert!(error.starts_with("analysis failed: injected fault"), "{error}");
    assert!(
        harness.query_by_label_contains("analysis failed").is_some(),
        "shown in the panel"
    );
    assert!(harness.state().document().dirty(), "the edit is kept");
    // And the edit after that is analysed again.
    harness.get_by_label("stop down").click();
    harness.run_steps(2);
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| {
        a.analysis_error().is_none() && a.analysis().is_some_and(|x| x.revision == revision)
    });
    assert!(harness.query_by_label_contains("analysis failed").is_none());
}

#[test]
fn the_lens_menu_asks_before_discarding_and_undo_stays_in_the_document() {
    let dir = std::env::temp_dir().join(format!("lensbench-app-undo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("a.ron"), dir.join("b.ron"));
    let mut lens_b = default_lens();
    lens_b.name = "Lens B".into();
    lens_b.surfaces[0].radius_mm = 31.0;
    std::fs::write(&a, lensbench::io::ron_lens::write_ron_lens(&default_lens()).unwrap()).unwrap();
    std::fs::write(&b, lensbench::io::ron_lens::write_ron_lens(&lens_b).unwrap()).unwrap();
    let mut harness = app();
    harness.state_mut().open_path(&a);
    harness.state_mut().open_path(&b);
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens.name, "Lens B");
    // Undo in B does not bring A back, so Save cannot write A over B.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens.name, "Lens B");
    harness.state_mut().save();
    harness.run_steps(1);
    let saved = lensbench::io::load_lens(&b).unwrap();
    assert_eq!(saved.name, "Lens B");
    assert_eq!(saved.surfaces[0].radius_mm, 31.0);
    // With unsaved changes the Lens menu asks first.
    harness.get_by_label("stop down").click();
    harness.run_steps(2);
    assert!(harness.state().document().dirty());
    harness.get_by_label("Lens").click();
    harness.run_steps(3);
    harness.get_by_label_contains("tessar-100mm").click();
    harness.run_steps(2);
    // The menu closes first, then the question opens.
    harness.run_steps(3);
    assert!(harness.query_by_label_contains("unsaved changes").is_some(), "it asks");
    harness.get_by_label("Cancel").click();
    harness.run_steps(2);
    assert_eq!(
        harness.state().document().state().lens.name,
        "Lens B",
        "cancel keeps it"
    );
    assert!(harness.state().document().dirty(), "and its changes");
    harness.get_by_label("Lens").click();
    harness.run_steps(3);
    harness.get_by_label_contains("tessar-100mm").click();
    harness.run_steps(5);
    harness.get_by_label("Discard").click();
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens.name, "Tessar 100mm");
    assert!(!harness.state().document().dirty());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn quitting_with_unsaved_changes_asks_and_cancel_keeps_the_window() {
    let close = |harness: &mut Harness<'_, LensbenchApp>| {
        harness
            .input_mut()
            .viewports
            .entry(egui::ViewportId::ROOT)
            .or_default()
            .events
            .push(egui::ViewportEvent::Close);
        harness.step();
        harness.output().viewport_output[&egui::ViewportId::ROOT]
            .commands
            .clone()
    };
    let mut harness = app();
    harness.run_steps(2);
    // Nothing to lose: the window closes.
    let commands = close(&mut harness);
    assert!(!commands.contains(&egui::ViewportCommand::CancelClose), "{commands:?}");
    harness.run_steps(2);
    harness.get_by_label("stop down").click();
    harness.run_steps(2);
    let commands = close(&mut harness);
    assert!(commands.contains(&egui::ViewportCommand::CancelClose), "{commands:?}");
    harness.run_steps(2);
    assert!(harness.query_by_label_contains("unsaved changes").is_some(), "it asks");
    harness.get_by_label("Cancel").click();
    harness.run_steps(2);
    assert!(harness.query_by_label_contains("unsaved changes").is_none());
    assert!(harness.state().document().dirty(), "the changes are kept");
    // Asked again, Discard closes.
    close(&mut harness);
    harness.run_steps(2);
    harness.get_by_label("Discard").click();
    harness.step();
    let commands = harness.output().viewport_output[&egui::ViewportId::ROOT]
        .commands
        .clone();
    assert!(commands.contains(&egui::ViewportCommand::Close), "{commands:?}");
}

/// Types `text` into the `nth` numeric cell of the table (row by row:
/// radius, thickness, semi-aperture, conic) and presses Enter.
fn type_into_cell(harness: &mut Harness<'_, LensbenchApp>, nth: usize, text: &str) {
    harness
        .get_all_by_role(egui::accesskit::Role::SpinButton)
        .nth(nth)
        .unwrap()
        .click();
    harness.step();
    harness
        .get_all_by_role(egui::accesskit::Role::TextInput)
        .next()
        .unwrap()
        .type_text(text);
    harness.key_press(egui::Key::Enter);
    harness.run_steps(2);
}

/// Selects surface `n` (1-based) by its row number.
fn select_surface(harness: &mut Harness<'_, LensbenchApp>, n: usize) {
    let label = n.to_string();
    let row = harness
        .query_by_role_and_label(egui::accesskit::Role::Button, &label)
        .expect("the row number");
    row.click();
    harness.run_steps(2);
}

#[test]
fn inserting_deleting_and_moving_surfaces_through_the_table() {
    let mut harness = app();
    let count = default_lens().surfaces.len();
    select_surface(&mut harness, 1);
    harness.get_by_label("insert after").click();
    harness.run_steps(2);
    let lens = &harness.state().document().state().lens;
    assert_eq!(lens.surfaces.len(), count + 1);
    assert!(
        lens.surfaces[1].radius_mm.is_infinite(),
        "a flat surface went in after surface 1"
    );
    harness.get_by_label("delete").click();
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens.surfaces.len(), count);
    // The stop cannot go; the refusal is shown and nothing changes.
    let stop = default_lens().stop_index().unwrap();
    select_surface(&mut harness, stop + 1);
    let before = harness.state().document().revision();
    harness.get_by_label("delete").click();
    harness.run_steps(2);
    assert_eq!(harness.state().document().revision(), before);
    assert!(
        harness
            .query_by_label_contains("make another surface the stop first")
            .is_some()
    );
    // Undo twice gets back the lens as loaded.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens, default_lens());
}

#[test]
fn the_material_picker_finds_a_glass_by_name() {
    let mut harness = app();
    harness.get_all_by_label("SCHOTT N-BAF10").next().unwrap().click();
    harness.run_steps(3);
    assert!(
        harness.query_by_label_contains("after surface 1").is_some(),
        "the picker opened"
    );
    harness.get_by_label("search").click();
    harness.run_steps(1);
    harness.get_by_label("search").type_text("n-bk7");
    harness.run_steps(3);
    harness.get_by_label_contains("N-BK7   ").click();
    harness.run_steps(2);
    let lens = &harness.state().document().state().lens;
    assert!(
        matches!(&lens.surfaces[0].medium, lensbench::optics::Medium::Glass(g) if g.name == "N-BK7" && g.maker == "SCHOTT"),
        "{:?}",
        lens.surfaces[0].medium.label()
    );
    // The model glass path: nd/Vd straight from the picker.
    harness.get_by_label("use model nd/Vd").click();
    harness.run_steps(2);
    assert!(matches!(
        harness.state().document().state().lens.surfaces[0].medium,
        lensbench::optics::Medium::Model { .. }
    ));
}

#[test]
fn dragging_handles_in_the_drawing_edits_thickness_and_radius_in_one_undo_step() {
    let mut harness = app();
    let lens = default_lens();
    let rect = harness.get_by_label("vertex handle 3").rect();
    harness.drag_at(rect.center());
    harness.run_steps(1);
    for k in 1..=5 {
        harness.hover_at(rect.center() + egui::vec2(4.0 * k as f32, 0.0));
        harness.run_steps(1);
    }
    harness.drop_at(rect.center() + egui::vec2(20.0, 0.0));
    harness.run_steps(2);
    let dragged = harness.state().document().state().lens.clone();
    assert!(
        dragged.surfaces[1].thickness_mm > lens.surfaces[1].thickness_mm + 0.1,
        "the gap before surface 3 grew: {}",
        dragged.surfaces[1].thickness_mm
    );
    assert_eq!(dragged.surfaces[2], lens.surfaces[2]);
    // The rim handle of surface 1 changes its radius.
    let rim = harness.get_by_label("rim handle 1").rect();
    harness.drag_at(rim.center());
    harness.run_steps(1);
    harness.hover_at(rim.center() + egui::vec2(-6.0, 0.0));
    harness.run_steps(1);
    harness.drop_at(rim.center() + egui::vec2(-6.0, 0.0));
    harness.run_steps(2);
    let curved = harness.state().document().state().lens.surfaces[0].radius_mm;
    assert!(curved != lens.surfaces[0].radius_mm, "radius changed");
    // Each drag is one undo step.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run_steps(1);
    assert_eq!(harness.state().document().state().lens, dragged);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run_steps(1);
    assert_eq!(harness.state().document().state().lens, lens);
}

#[test]
fn clicking_the_render_focuses_on_what_is_under_the_cursor() {
    let view = ViewSettings {
        focus_distance_m: 6.0,
        ..ViewSettings::default()
    };
    let mut harness = Harness::builder()
        .with_size([1440.0, 860.0])
        .wgpu()
        .build_eframe(move |cc| LensbenchApp::with(&cc.egui_ctx, default_lens(), view.clone()));
    wait(&mut harness, |a| a.frame().is_some_and(|f| f.picker.is_some()));
    // The floor near the bottom edge is much nearer than the chart.
    let uv = glam::DVec2::new(0.5, 0.95);
    let expected = harness
        .state()
        .frame()
        .and_then(|f| f.picker.as_ref()?.focus_distance_at(uv))
        .expect("the floor is there");
    let rect = harness.get_by_label("rendered frame").rect();
    let at = rect.min + egui::vec2(0.5 * rect.width(), 0.95 * rect.height());
    harness.drag_at(at);
    harness.run_steps(1);
    harness.drop_at(at);
    harness.run_steps(2);
    let focus = harness.state().document().state().view.focus_distance_m;
    assert!((focus - expected).abs() < 0.1, "focus {focus} vs floor {expected}");
    assert!((focus - 6.0).abs() > 1.0, "the focus moved to the floor: {focus}");
}

#[test]
fn save_writes_the_opened_ron_file_and_remembers_it() {
    let dir = std::env::temp_dir().join(format!("lensbench-app-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mine.ron");
    std::fs::write(&path, lensbench::io::ron_lens::write_ron_lens(&default_lens()).unwrap()).unwrap();
    let mut harness = app();
    harness.state_mut().open_path(&path);
    harness.run_steps(2);
    assert_eq!(harness.state().path(), Some(path.as_path()));
    assert_eq!(harness.state().persisted().recent[0], path);
    harness.get_by_label("stop down").click();
    harness.run_steps(2);
    let mut lens = harness.state().document().state().lens.clone();
    lens.name = "Mine".into();
    // An edit through the table, then Ctrl+S.
    type_into_cell(&mut harness, 1, "4");
    assert!(harness.state().document().dirty());
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    harness.run_steps(2);
    assert!(
        !harness.state().document().dirty(),
        "{:?}",
        harness.state().file_message()
    );
    let saved = lensbench::io::load_lens(&path).unwrap();
    assert_eq!(saved, harness.state().document().state().lens);
    assert_eq!(saved.surfaces[0].thickness_mm, 4.0);
    // The recent-files menu lists it.
    harness.get_by_label("File").click();
    harness.run_steps(2);
    harness.get_by_label("Open Recent").hover();
    harness.run_steps(2);
    assert!(harness.query_by_label("mine.ron").is_some());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_invalid_edit_is_refused_at_its_row_and_the_lens_kept() {
    let mut harness = app();
    // Surface 1's clear semi-aperture: the third spin button of row 1.
    type_into_cell(&mut harness, 2, "100");
    assert_eq!(harness.state().document().state().lens, default_lens());
    assert!(harness.query_by_label("! refused").is_some());
    assert!(harness.query_by_label_contains("edit of surface 1 refused").is_some());
    assert!(!harness.state().document().dirty());
}

#[test]
fn a_users_agf_catalog_joins_the_picker_and_file_resolution() {
    let dir = std::env::temp_dir().join(format!("lensbench-app-agf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let agf = "NM ACME-CROWN 2 1.5168 64.17 0 0 0\n\
        CD 1.03961212 0.00600069867 0.231792344 0.0200179144 1.01046945 103.560653 0 0 0 0\nLD 0.3 2.5\n";
    std::fs::write(dir.join("acme.agf"), agf).unwrap();
    let zmx = "UNIT MM\nENPD 10\nGCAT ACME\nYFLN 0 5\nSURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  CURV 0.02\n  \
        DISZ 5\n  GLAS ACME-CROWN\nSURF 2\n  CURV -0.02\n  DISZ 90\nSURF 3\n";
    std::fs::write(dir.join("acme.zmx"), zmx).unwrap();
    let mut harness = app();
    // Without the catalog the file names the glass it cannot find.
    harness.state_mut().open_path(&dir.join("acme.zmx"));
    harness.run_steps(2);
    assert!(harness.state().file_message().unwrap().contains("ACME-CROWN"));
    harness.state_mut().add_glass_catalog(&dir.join("acme.agf"));
    harness.run_steps(1);
    assert_eq!(harness.state().persisted().glass_catalogs, vec![dir.join("acme.agf")]);
    harness.state_mut().open_path(&dir.join("acme.zmx"));
    harness.run_steps(2);
    let lens = &harness.state().document().state().lens;
    assert!(matches!(&lens.surfaces[0].medium, lensbench::optics::Medium::Glass(g) if g.maker == "ACME"));
    // The picker finds it by name.
    harness.get_by_label("ACME ACME-CROWN").click();
    harness.run_steps(3);
    harness.get_by_label("search").click();
    harness.run_steps(1);
    harness.get_by_label("search").type_text("acme");
    harness.run_steps(3);
    assert!(harness.query_by_label_contains("ACME-CROWN     ").is_some());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_catalog_or_recent_file_that_fails_today_is_kept_for_tomorrow() {
    let dir = std::env::temp_dir().join(format!("lensbench-app-persist-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let agf = "NM ACME-CROWN 2 1.5168 64.17 0 0 0\n\
        CD 1.03961212 0.00600069867 0.231792344 0.0200179144 1.01046945 103.560653 0 0 0 0\nLD 0.3 2.5\n";
    std::fs::write(dir.join("acme.agf"), agf).unwrap();
    std::fs::write(dir.join("broken.agf"), "NM oops\n").unwrap();
    let unmounted = std::path::PathBuf::from("/media/no-such-drive/SUMITA.agf");
    let persisted = lensbench::app::dialogs::Persisted {
        recent: vec![
            std::path::PathBuf::from("/media/no-such-drive/lens.ron"),
            dir.join("deleted.ron"),
        ],
        glass_catalogs: vec![unmounted.clone(), dir.join("acme.agf"), dir.join("broken.agf")],
    };
    let start = persisted.clone();
    let mut harness = app_on(default_lens(), start);
    harness.run_steps(2);
    // The good catalog is used, the others are named and still listed.
    let message = harness.state().file_message().unwrap().to_owned();
    assert!(
        message.contains("no-such-drive/SUMITA.agf") && message.contains("broken.agf"),
        "{message}"
    );
    assert!(!message.contains("acme.agf"), "{message}");
    assert_eq!(harness.state().persisted().glass_catalogs, persisted.glass_catalogs);
    // Removing one leaves the rest as they were.
    let catalogs_menu = |h: &mut Harness<'_, LensbenchApp>| {
        h.get_by_label("File").click();
        h.run_steps(2);
        h.get_by_label("Glass Catalogs").hover();
        h.run_steps(3);
    };
    catalogs_menu(&mut harness);
    harness.get_all_by_label("remove").next().unwrap().click();
    harness.run_steps(2);
    assert_eq!(
        harness.state().persisted().glass_catalogs,
        vec![dir.join("acme.agf"), dir.join("broken.agf")]
    );
    // A broken catalog is not added.
    harness.state_mut().add_glass_catalog(&dir.join("broken.agf"));
    harness.state_mut().add_glass_catalog(&dir.join("nothing.agf"));
    assert!(harness.state().file_message().unwrap().contains("not added"));
    assert_eq!(harness.state().persisted().glass_catalogs.len(), 2);
    // A recent file on a drive not mounted stays; a deleted one goes.
    for recent in persisted.recent.clone() {
        harness.state_mut().open_path(&recent);
        harness.run_steps(1);
    }
    assert_eq!(
        harness.state().persisted().recent,
        vec![std::path::PathBuf::from("/media/no-such-drive/lens.ron")]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn toggling_the_stop_moves_it_and_undo_moves_it_back() {
    let mut harness = app();
    wait(&mut harness, |a| a.analysis().is_some());
    let old_stop = default_lens().stop_index().unwrap();
    // The table's radio buttons come after the two "rays by" ones.
    let radios: Vec<_> = harness.get_all_by_role(egui::accesskit::Role::RadioButton).collect();
    assert_eq!(radios.len(), 2 + default_lens().surfaces.len());
    radios[2 + old_stop + 1].click();
    harness.run_steps(2);
    let lens = harness.state().document().state().lens.clone();
    assert_eq!(lens.stop_index(), Some(old_stop + 1));
    assert_eq!(lens.surfaces.iter().filter(|s| s.is_stop).count(), 1);
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.revision == revision));
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().lens.stop_index(), Some(old_stop));
}

#[test]
fn exporting_the_lens_to_zemax_keeps_the_document_and_reads_back() {
    let dir = std::env::temp_dir().join(format!("lensbench-app-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut harness = app();
    let path = dir.join("dgauss.zmx");
    harness.state_mut().export_lens_to(&path);
    harness.run_steps(1);
    assert!(harness.state().file_message().unwrap().contains("exported"));
    assert_eq!(harness.state().path(), None, "an export is not the document's file");
    let back = lensbench::io::load_lens(&path).unwrap();
    let fo = |l: &lensbench::optics::Lens| lensbench::optics::FirstOrder::compute(l, 0.55).unwrap().efl_mm;
    assert!((fo(&back) - fo(&default_lens())).abs() < 1e-9);
    harness.state_mut().export_lens_to(&dir.join("dgauss.txt"));
    assert!(harness.state().file_message().unwrap().contains("export failed"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_shipped_lens_gets_fans_spots_and_rays_for_all_three_fields() {
    for shipped in &lensbench::io::library::SHIPPED {
        let lens = shipped.load().unwrap();
        // As opening it in the viewer does: the default 2 m, or beyond the
        // nearest focus of a lens that cannot focus so close.
        let view = ViewSettings {
            focus_distance_m: lensbench::render::shot::reachable_focus_m(
                &lens,
                ViewSettings::default().focus_distance_m,
            ),
            ..ViewSettings::default()
        };
        let a = compute(&ComputeRequest {
            revision: 1,
            lens,
            view,
        })
        .unwrap_or_else(|e| panic!("{}: {e}", shipped.id));
        for k in 0..3 {
            let fans = a.fans.iter().filter(|f| f.field == k).count();
            assert_eq!(fans, 3, "{}: field {k} has fans at F, d and C", shipped.id);
            let traced = a
                .fans
                .iter()
                .filter(|f| f.field == k)
                .map(|f| f.tangential.points.iter().filter(|p| p.error_mm.is_some()).count())
                .min()
                .unwrap();
            assert!(traced >= 5, "{}: field {k}: {traced} rays pass", shipped.id);
            assert!(!a.spots[k].points_um.is_empty(), "{}: field {k} spot", shipped.id);
            assert!(
                a.rays.iter().any(|r| r.field == k && r.reached_film),
                "{}: field {k} drawn rays",
                shipped.id
            );
        }
        assert!(a.complete && !a.illumination.is_empty());
    }
}

/// The app rendering its viewport on the harness's wgpu device (lavapipe
/// in CI), as `lensbench` does on eframe's.
/// The app on the default lens, `size` points, started with the options
/// `options` gives for eframe's creation context.
fn app_with(
    size: [f32; 2],
    options: impl Fn(&eframe::CreationContext<'_>) -> lensbench::app::AppOptions + 'static,
) -> Harness<'static, LensbenchApp> {
    Harness::builder().with_size(size).wgpu().build_eframe(move |cc| {
        LensbenchApp::with_options(
            &cc.egui_ctx,
            default_lens(),
            ViewSettings::default(),
            lensbench::app::dialogs::Persisted::default(),
            &options(cc),
        )
    })
}

fn gpu_app() -> Option<Harness<'static, LensbenchApp>> {
    let harness = app_with([1100.0, 700.0], |cc| lensbench::app::AppOptions {
        gpu: lensbench::app::GpuViewport::of(cc),
        ..Default::default()
    });
    let on_gpu = harness.state().frame().is_none_or(|f| !f.device.starts_with("CPU"));
    (on_gpu || std::env::var("LENSBENCH_REQUIRE_GPU").as_deref() == Ok("1")).then_some(harness)
}

#[test]
fn the_gpu_viewport_renders_at_the_panels_pixel_size_and_exports() {
    let Some(mut harness) = gpu_app() else { return };
    wait(&mut harness, |a| a.frame().is_some_and(|f| f.spp >= 1));
    let frame = harness.state().frame().unwrap();
    assert!(frame.device.starts_with("GPU"), "{}", frame.device);
    assert!(frame.texture.is_some(), "drawn from the GPU texture");
    let rect = harness.get_by_label("rendered frame").rect();
    let ppp = harness.ctx.pixels_per_point();
    assert!(
        (rect.width() * ppp - frame.width as f32).abs() <= 1.0,
        "rendered {} px across for a {} px image",
        frame.width,
        rect.width() * ppp
    );
    assert!(
        harness.query_by_label_contains("GPU").is_some(),
        "the status line names the device"
    );
    // Export reads the film back from the GPU.
    let dir = std::env::temp_dir().join(format!("lensbench-gpu-app-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("frame.exr");
    harness.state_mut().export_to(&path);
    let img = lensbench::io::image_io::load_texture(&path).expect("the exported frame reads back");
    assert_eq!((img.width, img.height), (frame.width, frame.height));
    assert!(img.pixels.iter().any(|p| p[1] > 0.0), "not black");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_mtf_tab_says_whether_each_field_is_diffraction_limited() {
    let mut harness = app();
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.quality.is_some()));
    harness.get_by_label("MTF").click();
    harness.run_steps(2);
    let verdicts = harness.query_all_by_label_contains("diffraction-limited").count();
    assert_eq!(verdicts, 3, "one verdict per field");
    // Stopped down to f/16 the double Gauss is diffraction-limited on axis.
    let mut view = harness.state().document().state().view.clone();
    view.f_stop = Some(16.0);
    let revision = harness.state().document().revision();
    harness.state_mut().edit_view(view);
    wait(&mut harness, |a| {
        a.analysis()
            .is_some_and(|x| x.revision > revision && x.quality.is_some())
    });
    harness.run_steps(2);
    assert!(
        harness.query_all_by_label_contains(", diffraction-limited").count() >= 1,
        "the axis is diffraction-limited at f/16"
    );
}

#[test]
fn the_viewport_says_what_is_in_focus_and_stopping_down_deepens_it() {
    let mut harness = app();
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.depth_of_field.is_ok()));
    let wide = harness.state().analysis().unwrap().depth_of_field.clone().unwrap();
    assert!(wide.near_m < 2.0 && wide.far_m.is_some_and(|f| f > 2.0), "{wide:?}");
    let (text, reason) = lensbench::app::photo::photo_text(harness.state().analysis().unwrap());
    assert!(reason.is_none());
    assert!(harness.query_by_label_contains(&text).is_some(), "shown: {text}");
    assert!(text.contains("hyperfocal") && text.contains("angle of view"), "{text}");
    assert!(
        text.contains("at this focus (breathing -"),
        "focused at 2 m the view narrows: {text}"
    );
    // Stop down: the depth of field grows on both sides.
    harness.get_by_label("stop down").click();
    harness.run_steps(2);
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.revision == revision));
    let stopped = harness.state().analysis().unwrap().depth_of_field.clone().unwrap();
    assert!(stopped.near_m < wide.near_m, "{stopped:?} vs {wide:?}");
    assert!(stopped.far_m.is_none_or(|f| f > wide.far_m.unwrap()));
    assert!(stopped.hyperfocal_m < wide.hyperfocal_m);
    // A larger circle of confusion (a smaller print) deepens it too; the
    // film default comes back with its button.
    let mut view = harness.state().document().state().view.clone();
    view.coc_mm = Some(0.06);
    let revision = harness.state().document().revision();
    harness.state_mut().edit_view(view);
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.revision > revision));
    harness.run_steps(2);
    let loose = harness.state().analysis().unwrap().depth_of_field.clone().unwrap();
    assert_eq!(loose.coc_mm, 0.06);
    assert!(loose.hyperfocal_m < stopped.hyperfocal_m);
    assert!(harness.query_by_label_contains("(CoC 0.060 mm)").is_some());
    harness.get_by_label("film default").click();
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().view.coc_mm, None);
}

#[test]
fn the_ghosts_tab_ranks_ghosts_draws_the_selected_one_and_coating_dims_them() {
    let mut harness = app();
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.ghosts.is_some()));
    let ghosts = harness.state().analysis().unwrap().ghosts.clone().unwrap();
    let bare = ghosts.bare.as_ref().unwrap();
    let coated = ghosts.coated.as_ref().unwrap();
    assert_eq!(bare.len(), 12, "the twelve strongest");
    assert!(
        bare.windows(2)
            .all(|w| Ghost::stronger_first(&w[0].ghost, &w[1].ghost).is_le())
    );
    assert!(bare[0].ghost.real.is_ok(), "real rays carry the strongest");
    assert!(
        coated[0].ghost.rank() < 0.5 * bare[0].ghost.rank(),
        "MgF2 dims the strongest ghost"
    );
    harness.get_by_label("Ghosts").click();
    harness.run_steps(2);
    let first = &bare[0].ghost;
    let name = format!("ghost {}-{}", first.later_surface + 1, first.earlier_surface + 1);
    harness.get_by_label(&name).click();
    harness.run_steps(2);
    assert!(
        harness.query_by_label_contains("drawn in the cross-section").is_some(),
        "the selection is said"
    );
    assert!(!bare[0].paths.is_empty(), "its rays reach the film");
    // The coated lens's rows replace the bare ones.
    harness.get_by_label("MgF₂ on every air face").click();
    harness.run_steps(2);
    let first_coated = &coated[0].ghost;
    let energy = format!("{:.2e}", first_coated.real.unwrap().energy_fraction);
    assert!(
        harness.query_by_label(&energy).is_some(),
        "coated energy {energy} shown"
    );
}

#[test]
fn cross_section_with_a_ghost_snapshot() {
    let lens = default_lens();
    let analysis = default_analysis();
    let ghosts = analysis.ghosts.clone().unwrap();
    let paths = ghosts.bare.as_ref().unwrap()[0].paths.clone();
    assert!(paths.len() >= 3, "{} rays", paths.len());
    let mut harness = Harness::builder().with_size([620.0, 360.0]).wgpu().build_ui(move |ui| {
        cross_section::cross_section_ui_with(
            ui,
            &lens,
            Some(&analysis),
            None,
            cross_section::RayColour::ByField,
            Some(&paths),
        );
    });
    harness.run();
    harness.snapshot("cross_section_ghost");
}

/// The share of the frame focus peaking marks, from its line.
fn peaking_percent(harness: &Harness<'_, LensbenchApp>) -> f64 {
    let node = harness.get_by_label_contains("focus peaking: ");
    // A label keeps its text in the AccessKit value.
    let text = node.value().unwrap_or_default();
    let number = text.trim_start_matches("focus peaking: ").split('%').next().unwrap();
    number.parse().unwrap()
}

/// Steps until focus peaking's depth map of the frame shown is made (its
/// line gives a share instead of "measuring").
fn wait_for_peaking(harness: &mut Harness<'_, LensbenchApp>) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while harness.query_by_label_contains("% of the frame in focus").is_none() {
        assert!(Instant::now() < deadline, "the depth map never came");
        harness.step();
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn focus_peaking_marks_more_of_the_frame_when_stopped_down() {
    let mut harness = app();
    wait(&mut harness, |a| {
        a.frame().is_some_and(|f| f.picker.is_some()) && a.analysis().is_some_and(|x| x.depth_of_field.is_ok())
    });
    assert!(
        harness.query_by_label_contains("focus peaking: ").is_none(),
        "off by default"
    );
    harness.get_by_label("focus peaking").click();
    harness.step();
    assert!(
        harness.query_by_label("focus peaking (measuring depth…)").is_some(),
        "the depth map is made off the UI thread: the first frame says so"
    );
    wait_for_peaking(&mut harness);
    let wide = peaking_percent(&harness);
    assert!(
        wide > 0.0 && wide < 100.0,
        "focused at 2 m on the default scene: {wide}%"
    );
    let mut view = harness.state().document().state().view.clone();
    view.f_stop = Some(16.0);
    harness.state_mut().edit_view(view);
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| {
        a.analysis().is_some_and(|x| x.revision == revision)
            && a.frame().is_some_and(|f| f.revision == revision && f.picker.is_some())
    });
    wait_for_peaking(&mut harness);
    let stopped = peaking_percent(&harness);
    assert!(stopped > wide, "f/16 deepens the sharp zone: {stopped}% vs {wide}%");
}

#[test]
fn comparing_two_lenses_renders_b_beside_a_and_swapping_is_one_undo_step() {
    let mut harness = app();
    wait(&mut harness, |a| a.analysis().is_some());
    let a_lens = harness.state().document().state().lens.clone();
    let wide = lensbench::io::library::find_shipped("wide-22mm")
        .unwrap()
        .load()
        .unwrap();
    harness.state_mut().compare_with(wide.clone(), "wide-22mm".into());
    wait(&mut harness, |a| {
        a.frame().is_some_and(|f| f.picker.is_some())
            && a.compared().is_some_and(|c| {
                c.analysis().is_some_and(|x| x.complete) && c.frame().is_some_and(|f| f.spp >= 1 && f.picker.is_some())
            })
    });
    harness.run_steps(2);
    assert!(
        harness.query_by_label(&format!("B: {}", wide.name)).is_some(),
        "B's column"
    );
    assert!(harness.query_by_label("A").is_some(), "A's column");
    let b = harness.state().compared().unwrap().analysis().unwrap();
    let a = harness.state().analysis().unwrap();
    assert!(
        b.first.efl_mm < 0.6 * a.first.efl_mm,
        "B is the wide angle: {}",
        b.first.efl_mm
    );
    assert!(b.angle_of_view.as_ref().unwrap().diagonal_deg > a.angle_of_view.as_ref().unwrap().diagonal_deg);
    // One scene, focus and film for both.
    assert_eq!(b.focus.focus_distance_m, a.focus.focus_distance_m);
    let b_frame = harness.state().compared().unwrap().frame().unwrap();
    let a_frame = harness.state().frame().unwrap();
    assert_eq!(
        b_frame.width as f64 / b_frame.height as f64,
        a_frame.width as f64 / a_frame.height as f64
    );
    // The scene is framed for A: A's chart fills the middle of A's frame,
    // the wide angle sees past its edge at the same image point.
    let uv = glam::DVec2::new(0.5, 0.25);
    let on_chart = a_frame.picker.as_ref().unwrap().focus_distance_at(uv).unwrap();
    let b_sees = b_frame.picker.as_ref().unwrap().focus_distance_at(uv);
    assert!(
        b_sees.is_none_or(|d| (d - on_chart).abs() > 0.1 * on_chart),
        "B sees the chart at the same point: {b_sees:?} vs {on_chart}"
    );
    // An edit of A re-renders B with the new view.
    let mut view = harness.state().document().state().view.clone();
    view.focus_distance_m = 5.0;
    harness.state_mut().edit_view(view);
    wait(&mut harness, |a| {
        a.compared()
            .is_some_and(|c| c.analysis().is_some_and(|x| x.focus.focus_distance_m == Some(5.0)))
    });
    // Swap: B is the document's lens, A is B; undo brings A back.
    harness.state_mut().swap_compared();
    assert_eq!(harness.state().document().state().lens.name, wide.name);
    assert_eq!(harness.state().compared().unwrap().lens.name, a_lens.name);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.run_steps(1);
    assert_eq!(harness.state().document().state().lens.name, a_lens.name);
    harness.state_mut().stop_comparing();
    harness.run_steps(2);
    assert!(harness.query_by_label(&format!("B: {}", wide.name)).is_none());
}

#[test]
fn ab_overlay_snapshot() {
    let a = default_analysis();
    let b = compute(&ComputeRequest {
        revision: 1,
        lens: lensbench::io::library::find_shipped("wide-22mm")
            .unwrap()
            .load()
            .unwrap(),
        view: ViewSettings::default(),
    })
    .unwrap();
    let mut results = egui_kittest::SnapshotResults::new();
    for (tab, name) in [
        (Tab::Fans, "fans"),
        (Tab::Distortion, "distortion"),
        (Tab::Illumination, "illumination"),
        (Tab::Mtf, "mtf"),
    ] {
        let (a, b) = (a.clone(), b.clone());
        let mut t = tab;
        let mut view = lensbench::app::quality_plots::QualityView::default();
        let mut harness = Harness::builder().with_size([480.0, 360.0]).wgpu().build_ui(move |ui| {
            lensbench::app::analysis_panel::analysis_ui_ab(ui, &mut t, Some(&a), Some(&b), &mut view)
        });
        harness.run();
        results.add(harness.try_snapshot(format!("ab_{name}")));
    }
}

#[test]
fn the_lens_menu_groups_the_library_by_family_and_searches_it() {
    let mut harness = app();
    harness.run_steps(2);
    harness.get_by_label("Lens").click();
    harness.run_steps(3);
    for family in ["Double Gauss", "Fisheye", "Telephoto", "Tessar"] {
        assert!(harness.query_by_label(family).is_some(), "{family} heading");
    }
    harness.get_by_label("search").focus();
    harness.run_steps(1);
    harness.get_by_label("search").type_text("tele");
    harness.run_steps(3);
    assert!(harness.query_by_label_contains("telephoto-250mm").is_some());
    assert!(
        harness.query_by_label_contains("tessar-100mm").is_none(),
        "filtered out"
    );
    harness.get_by_label_contains("telephoto-250mm").click();
    harness.run_steps(3);
    assert!(harness.state().document().state().lens.name.contains("Telephoto"));
}

#[test]
fn the_sampler_menu_switches_the_render_to_stratified_points() {
    use lensbench::render::sampling::SamplerKind;
    let mut harness = app();
    wait(&mut harness, |a| a.frame().is_some_and(|f| f.spp > 0));
    harness.get_by_label("sampler").click();
    harness.run_steps(2);
    harness.get_by_label("stratified").click();
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().view.sampler, SamplerKind::Stratified);
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| {
        a.frame().is_some_and(|f| f.revision == revision && f.spp > 0)
    });
    let frame = harness.state().frame().unwrap();
    assert!(frame.linear.pixels.iter().all(|p| p.is_finite()));
    assert!(
        frame
            .linear
            .pixels
            .iter()
            .any(|p| lensbench::render::film::luminance(*p) > 0.0)
    );
    // One undo step brings Sobol back.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.step();
    assert_eq!(harness.state().document().state().view.sampler, SamplerKind::Sobol);
    // Pupil importance sampling renders on the CPU, with a notice.
    harness.get_by_label("pupil importance").click();
    harness.run_steps(2);
    assert!(harness.state().document().state().view.pupil_importance);
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| {
        a.frame().is_some_and(|f| f.revision == revision && f.spp > 0)
    });
    assert!(harness.state().frame().unwrap().device.starts_with("CPU"));
}

#[test]
fn the_split_view_sets_a_second_lens_model_beside_the_first_with_a_draggable_divider() {
    use lensbench::render::camera::LensModel;
    let mut harness = app();
    wait(&mut harness, |a| a.frame().is_some_and(|f| f.spp > 0));
    harness.get_by_label("split view").click();
    harness.run_steps(2);
    let split = harness.state().document().state().view.split.expect("split on");
    assert_eq!(
        split.right,
        LensModel::ThickLens,
        "exact on the left, the thick lens on the right"
    );
    assert_eq!(split.divider, 0.5);
    let revision = harness.state().document().revision();
    wait(&mut harness, |a| {
        a.frame().is_some_and(|f| f.revision == revision && f.spp > 0)
    });
    // Drag the divider from the middle to about three quarters.
    let image = harness.get_by_label("rendered frame").rect();
    let middle = image.center();
    let to = egui::pos2(image.left() + 0.75 * image.width(), middle.y);
    harness.hover_at(middle);
    harness.step();
    harness.drag_at(middle);
    harness.step();
    for t in [0.25, 0.5, 0.75, 1.0] {
        harness.hover_at(middle + (to - middle) * t);
        harness.step();
    }
    harness.drop_at(to);
    harness.run_steps(2);
    let moved = harness.state().document().state().view.split.unwrap();
    assert!((moved.divider - 0.75).abs() < 0.02, "{moved:?}");
    assert!(harness.state().document().revision() > revision, "the drop is one edit");
    // The other model on the right can be chosen; split off keeps the
    // left's model.
    harness.get_by_label("split view").click();
    harness.run_steps(2);
    assert_eq!(harness.state().document().state().view.split, None);
    assert_eq!(harness.state().document().state().view.lens_model, LensModel::Exact);
}

/// `app --material-picker 1 --ghost 9-5 --focus-peaking --tab ghosts`:
/// the views a screenshot script would otherwise have to click open.
#[test]
fn start_options_open_the_picker_draw_a_ghost_and_turn_on_peaking() {
    let mut harness = app_with([1440.0, 860.0], |_| lensbench::app::AppOptions {
        material_picker: Some(0),
        ghost: Some((8, 4)),
        focus_peaking: true,
        tab: Some(Tab::Ghosts),
        ..Default::default()
    });
    wait(&mut harness, |a| a.analysis().is_some_and(|x| x.ghosts.is_some()));
    assert!(
        harness.query_by_label("Material").is_some(),
        "the picker window is open"
    );
    assert!(
        harness
            .query_by_label_contains("ghost 9-5 drawn in the cross-section")
            .is_some(),
        "ghost 9-5 (the strongest) is drawn"
    );
    // The checkbox is "focus peaking"; its line ("focus peaking: N% …",
    // or "focus peaking —" without a depth of field) shows only while it
    // is on: two labels then.
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        if harness.query_all_by_label_contains("focus peaking").count() == 2 {
            break;
        }
        assert!(Instant::now() < deadline, "the peaking line shows");
        harness.step();
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn optimize_panel_snapshot() {
    let lens = default_lens();
    let mut optimizer = lensbench::app::optimizer::Optimizer::new(&lens);
    optimizer.evaluate(&lens, None);
    assert!(optimizer.evaluation.is_some(), "{:?}", optimizer.message);
    let mut add = lensbench::app::optimize_panel::AddRow::default();
    let mut harness = Harness::builder().with_size([620.0, 760.0]).wgpu().build_ui(move |ui| {
        lensbench::app::optimize_panel::optimize_ui(ui, &mut optimizer, &mut add);
    });
    harness.run();
    harness.snapshot("optimize_panel");
}

#[test]
fn optimising_marks_variables_runs_stops_and_undoes_as_one_step() {
    let mut harness = app();
    wait(&mut harness, |a| a.analysis().is_some());
    let start = harness.state().document().state().lens.clone();
    harness.state_mut().open_optimizer();
    harness.run_steps(3);
    let merit_start = harness
        .state()
        .optimizer()
        .evaluation
        .as_ref()
        .expect("evaluated")
        .merit;
    // The V toggles come radius then thickness, row by row: surface 5's
    // thickness is the tenth.
    assert!(
        !harness
            .state()
            .optimizer()
            .merit
            .variables
            .contains(&Variable::Thickness(5))
    );
    harness.get_all_by_label("V").nth(9).expect("a V toggle").click();
    harness.run_steps(2);
    assert!(
        harness
            .state()
            .optimizer()
            .merit
            .variables
            .contains(&Variable::Thickness(5))
    );
    harness.get_by_label("Run").click();
    harness.run_steps(2);
    assert!(harness.state().optimizer().is_running());
    wait(&mut harness, |a| {
        a.optimizer().history.len() >= 3 || !a.optimizer().is_running()
    });
    if harness.state().optimizer().is_running() {
        harness.get_by_label("Stop").click();
    }
    wait(&mut harness, |a| !a.optimizer().is_running());
    let optimised = harness.state().document().state().lens.clone();
    assert_ne!(optimised, start, "the run changed the lens");
    let merit_end = harness.state().optimizer().evaluation.as_ref().unwrap().merit;
    assert!(merit_end < merit_start, "{merit_end} < {merit_start}");
    // The whole run is one undo step.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    harness.step();
    assert_eq!(harness.state().document().state().lens, start);
    harness.key_press_modifiers(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z);
    harness.step();
    assert_eq!(harness.state().document().state().lens, optimised);
}

#[test]
fn holding_the_focal_length_while_editing_a_radius_by_hand() {
    let mut harness = app();
    harness.state_mut().open_optimizer();
    harness.run_steps(2);
    harness.get_by_label("hold the focal length").click();
    harness.run_steps(2);
    let efl = |a: &LensbenchApp| {
        let l = &a.document().state().lens;
        lensbench::optics::FirstOrder::compute(l, l.design_wavelength_um)
            .unwrap()
            .efl_mm
    };
    let before = efl(harness.state());
    type_into_cell(&mut harness, 0, "35");
    let lens = &harness.state().document().state().lens;
    assert_eq!(lens.surfaces[0].radius_mm, 35.0);
    assert_ne!(
        lens.surfaces[10].radius_mm,
        default_lens().surfaces[10].radius_mm,
        "the last radius was solved"
    );
    assert!((efl(harness.state()) - before).abs() < 1e-9 * before, "EFL held");
}

#[test]
fn the_merit_is_saved_beside_the_lens_and_reopens_with_it() {
    let dir = std::env::temp_dir().join(format!("lensbench-app-merit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mine.ron");
    let mut harness = app();
    harness.state_mut().open_optimizer();
    harness.run_steps(2);
    // Drop the first operands (EFL, the axial spots): a merit unlike the
    // default.
    let count = harness.state().optimizer().merit.operands.len();
    for _ in 0..20 {
        if harness.state().optimizer().merit.operands.len() == count - 4 {
            break;
        }
        harness.get_all_by_label("×").next().expect("a remove button").click();
        harness.run_steps(3);
    }
    assert_eq!(harness.state().optimizer().merit.operands.len(), count - 4);
    harness.state_mut().save_to(&path);
    let beside = dir.join("mine.merit.ron");
    assert!(beside.is_file(), "{:?}", harness.state().file_message());
    let mut reopened = app();
    reopened.state_mut().open_path(&path);
    reopened.run_steps(2);
    let merit = &reopened.state().optimizer().merit;
    assert_eq!(merit.operands, harness.state().optimizer().merit.operands);
    assert_eq!(merit.operands.len(), count - 4);
}

#[test]
fn a_tilted_lens_opens_and_says_why_it_is_not_analysed_or_rendered() {
    use lensbench::optics::placement::{ElementPlacement, Placement};
    let mut lens = default_lens();
    lens.placements = vec![ElementPlacement {
        first: 2,
        last: 4,
        placement: Placement {
            tilt_x_deg: 3.0,
            ..Placement::default()
        },
    }];
    let mut harness = app_on(lens, lensbench::app::dialogs::Persisted::default());
    wait(&mut harness, |a| {
        a.analysis_error().is_some() && a.frame().is_some_and(|f| f.error.is_some())
    });
    let error = harness.state().analysis_error().unwrap().to_owned();
    assert!(error.contains("surfaces 3-5 are decentred or tilted"), "{error}");
    assert!(
        harness.query_by_label_contains("computing").is_none(),
        "no analysis that never comes"
    );
    assert_eq!(harness.state().document().state().lens.placements.len(), 1);
}

/// A tolerancer with a finished run of `job` on the double Gauss.
fn finished(
    t: &mut lensbench::app::tolerancer::Tolerancer,
    job: impl FnOnce(&mut lensbench::app::tolerancer::Tolerancer),
) {
    job(t);
    let deadline = Instant::now() + Duration::from_secs(300);
    while t.is_running() {
        assert!(Instant::now() < deadline, "the tolerance run ends");
        std::thread::sleep(Duration::from_millis(20));
        t.poll();
    }
}

#[test]
fn tolerance_panel_snapshot() {
    let lens = lensbench::io::library::find_shipped("dgauss-50mm")
        .unwrap()
        .load()
        .unwrap();
    let mut t = lensbench::app::tolerancer::Tolerancer::default();
    t.criterion = 0; // RMS spot: quick
    t.use_grade(lensbench::optics::tolerance::Grade::Precision);
    t.trials = 120;
    finished(&mut t, |t| t.start_sensitivity(&lens));
    assert!(t.sensitivity.is_some(), "{:?}", t.message);
    finished(&mut t, |t| t.start_monte_carlo(&lens));
    let mc = &t.monte_carlo.as_ref().expect("the Monte Carlo run's result").1;
    assert_eq!(mc.measured(), 120);
    let mut harness = Harness::builder().with_size([580.0, 900.0]).wgpu().build_ui(move |ui| {
        lensbench::app::tolerance_panel::tolerance_ui(ui, &mut t);
    });
    harness.run();
    assert!(harness.query_by_label_contains("show worst copy").is_some());
    harness.snapshot("tolerance_panel");
}

#[test]
fn monte_carlo_in_the_viewer_opens_the_worst_copy_beside_the_nominal() {
    let mut harness = app();
    wait(&mut harness, |a| a.analysis().is_some());
    harness.state_mut().open_tolerancer();
    {
        let t = harness.state_mut().tolerancer_mut();
        t.criterion = 0;
        t.trials = 24;
    }
    // A new window takes a frame to size itself before it shows.
    for _ in 0..3 {
        harness.step();
    }
    harness.get_by_label("Monte Carlo").click();
    harness.step();
    assert!(harness.state().tolerancer().is_running() || harness.state().tolerancer().monte_carlo.is_some());
    wait(&mut harness, |a| !a.tolerancer().is_running());
    let worst = harness
        .state()
        .tolerancer()
        .monte_carlo
        .as_ref()
        .unwrap()
        .1
        .worst
        .unwrap();
    harness.get_by_label(&format!("show worst copy ({worst})")).click();
    harness.step();
    wait(&mut harness, |a| a.compared().is_some());
    let b = harness.state().compared().unwrap();
    assert_eq!(b.source, format!("as-built copy {worst}"));
    assert_ne!(
        b.lens,
        harness.state().document().state().lens,
        "B is the copy, not the nominal"
    );
    assert!(b.lens.name.contains("as-built copy"));
}
