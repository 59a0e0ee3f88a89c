//! The viewer's speed on the UI thread: one UI frame (egui pass plus
//! tessellation) of the whole window at 1280 x 800 with the progressive
//! render running on its worker, and the time from a lens edit to its ray
//! fans and analyses, and to its first 1-spp preview frame, being ready for
//! the screen. (First-order data are computed in the frame of the edit.)

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use egui_kittest::Harness;
use lensbench::app::LensbenchApp;
use lensbench::io::library::default_lens;

fn app() -> Harness<'static, LensbenchApp> {
    Harness::builder()
        .with_size([1280.0, 800.0])
        .build_eframe(|cc| LensbenchApp::new(&cc.egui_ctx))
}

/// Waits until the newest revision has a frame with at least one sample,
/// then draws the frame that shows it. The UI thread idles meanwhile, as
/// the app does between the wake-ups its workers send (polling every
/// 0.5 ms adds at most that to the figure).
fn until_preview(harness: &mut Harness<'_, LensbenchApp>) {
    let revision = harness.state().document().revision();
    let deadline = Instant::now() + Duration::from_secs(60);
    while !harness
        .state()
        .frame()
        .is_some_and(|f| f.revision == revision && f.spp >= 1)
    {
        assert!(Instant::now() < deadline, "no preview");
        std::thread::sleep(Duration::from_micros(500));
    }
    harness.step();
}

fn ui_frame(c: &mut Criterion) {
    let mut harness = app();
    until_preview(&mut harness);
    let mut frames = 0u64;
    c.bench_function("ui frame 1280x800 while rendering", |b| {
        b.iter(|| {
            frames += 1;
            harness.step();
            let shapes = harness.output().shapes.clone();
            std::hint::black_box(harness.ctx.tessellate(shapes, 1.0));
        });
    });
    let spp = harness.state().frame().map_or(0, |f| f.spp);
    assert!(
        frames == 0 || spp > 1,
        "the render kept refining during the benchmark ({spp} spp)"
    );
}

/// Times `iters` radius edits (each toggles surface 1's radius, so each
/// is a new revision) from the edit to `arrived`.
fn time_edits(
    harness: &mut Harness<'_, LensbenchApp>,
    iters: u64,
    arrived: impl Fn(&mut Harness<'_, LensbenchApp>),
) -> Duration {
    let base = default_lens();
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        let mut lens = base.clone();
        let now = harness.state().document().state().lens.surfaces[0].radius_mm;
        if now == base.surfaces[0].radius_mm {
            lens.surfaces[0].radius_mm += 0.5;
        }
        let start = Instant::now();
        harness.state_mut().edit_lens(lens).expect("a valid edit");
        harness.step();
        arrived(harness);
        total += start.elapsed();
    }
    total
}

/// Steps until the analysis of the newest revision is in: the app reads
/// it from a channel each frame, so step every 0.5 ms (the figure is the
/// worker's time plus at most one frame).
fn until_analysis(harness: &mut Harness<'_, LensbenchApp>) {
    let revision = harness.state().document().revision();
    while harness.state().analysis().is_none_or(|a| a.revision != revision) {
        std::thread::sleep(Duration::from_micros(500));
        harness.step();
    }
}

fn edit_to_preview(c: &mut Criterion) {
    let mut harness = app();
    until_preview(&mut harness);
    let mut group = c.benchmark_group("edit to 1-spp preview (default lens, 360 px wide)");
    group.sample_size(20);
    group.bench_function("radius edit", |b| {
        b.iter_custom(|iters| time_edits(&mut harness, iters, until_preview));
    });
    group.finish();
}

fn edit_to_analysis(c: &mut Criterion) {
    let mut harness = app();
    until_preview(&mut harness);
    let mut group = c.benchmark_group("edit to ray fans and analyses (default lens)");
    group.sample_size(20);
    group.bench_function("radius edit", |b| {
        b.iter_custom(|iters| time_edits(&mut harness, iters, until_analysis));
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(8)).warm_up_time(Duration::from_secs(2));
    targets = ui_frame, edit_to_analysis, edit_to_preview
}
criterion_main!(benches);
