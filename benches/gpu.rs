//! The GPU renderer's speed next to the CPU path's, measured in the same
//! run on the same machine: camera rays through the double Gauss (lens
//! only), spectral samples/s on the default scene and on a backdrop photo,
//! and edit-to-first-preview at 1920 x 1280 (camera set-up, scene, upload,
//! one sample per pixel, the display pass). Without a GPU adapter it
//! prints a skip line and measures nothing.
//!
//! `cargo bench --bench gpu` (LENSBENCH_BENCH_QUICK=1 for one repetition
//! of everything, as on a software adapter).

use std::sync::Arc;
use std::time::Instant;

use glam::DVec2;
use lensbench::io::library::default_lens;
use lensbench::render::camera::{CameraSample, CameraSettings, LensCamera};
use lensbench::render::film::Exposure;
use lensbench::render::gpu::camera_rays::GpuCameraRays;
use lensbench::render::gpu::display::GpuDisplay;
use lensbench::render::gpu::{DeviceChoice, GpuContext, GpuRenderer};
use lensbench::render::renderer::{RenderSettings, Renderer};
use lensbench::render::sampling::{SobolSampler, dims};
use lensbench::render::scene::Scene;
use lensbench::render::scenes::{backdrop, default_scene};
use lensbench::render::texture::ImageTexture;

/// The median of `reps` timings of `f`, s.
fn median_s(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn camera(focus_distance_m: f64) -> LensCamera {
    let settings = CameraSettings {
        focus_distance_m: Some(focus_distance_m),
        ..CameraSettings::default()
    };
    LensCamera::new(&default_lens(), &settings).expect("the default lens is valid")
}

/// A 3000 x 2000 photo-sized test image.
fn photo() -> Arc<ImageTexture> {
    let (w, h) = (3000, 2000);
    let pixels = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            [(x % 97) as f32 / 97.0, (y % 61) as f32 / 61.0, 0.4]
        })
        .collect();
    Arc::new(ImageTexture {
        width: w,
        height: h,
        pixels,
    })
}

fn cpu_rays_per_s(camera: &LensCamera, reps: usize) -> f64 {
    let s = SobolSampler { seed: 5 };
    let film = camera.film();
    let batch: Vec<CameraSample> = (0..1u32 << 18)
        .map(|i| CameraSample {
            film_mm: (s.get_2d(i % 4099, i, dims::FILM) - 0.5) * DVec2::new(film.width_mm, film.height_mm),
            pupil: s.get_2d(i % 4099, i, dims::PUPIL),
            wavelength_um: camera.lens().design_wavelength_um,
        })
        .collect();
    let mut out = Vec::new();
    let t = median_s(reps, || camera.generate_rays_parallel(&batch, &mut out));
    batch.len() as f64 / t
}

fn gpu_rays_per_s(ctx: &Arc<GpuContext>, camera: &LensCamera, reps: usize, software: bool) -> f64 {
    let rays = GpuCameraRays::new(Arc::clone(ctx), camera).expect("lens uploads");
    let design = camera.lens().design_wavelength_um;
    let (threads, per_thread) = if software { (1 << 14, 16) } else { (1 << 20, 64) };
    rays.throughput(threads, 2, design, 1).expect("warm-up");
    let t = median_s(reps, || {
        rays.throughput(threads, per_thread, design, 2).expect("rays");
    });
    f64::from(threads * per_thread) / t
}

/// Spectral samples per second of `spp` samples per pixel at `width`.
fn samples_per_s(
    ctx: Option<&Arc<GpuContext>>,
    camera: &LensCamera,
    scene: &Scene,
    width: usize,
    spp: u32,
    reps: usize,
) -> f64 {
    let settings = RenderSettings::for_film(width, camera);
    let samples = (settings.width * settings.height) as f64 * f64::from(spp);
    let t = match ctx {
        Some(ctx) => {
            let mut r = GpuRenderer::new(Arc::clone(ctx), camera, scene, settings).expect("GPU renderer");
            r.render_pass(1).expect("warm-up pass");
            median_s(reps, || r.render_pass(spp).expect("pass"))
        }
        None => {
            let mut r = Renderer::new(camera.clone(), scene.clone(), settings);
            r.render_pass(1);
            median_s(reps, || r.render_pass(spp))
        }
    };
    samples / t
}

/// An edit to its first 1-spp preview at 1920 x 1280: camera (focus, pupil
/// tables), scene, renderer (upload on the GPU), one pass, the display.
fn preview_s(ctx: Option<&Arc<GpuContext>>, reps: usize) -> f64 {
    let lens = default_lens();
    let mut focus = 2.0;
    median_s(reps, || {
        focus += 0.01;
        let settings = CameraSettings {
            focus_distance_m: Some(focus),
            ..CameraSettings::default()
        };
        let camera = LensCamera::new(&lens, &settings).expect("valid");
        let scene = default_scene(&camera);
        let mut render = RenderSettings::for_film(1920, &camera);
        render.height = 1280;
        match ctx {
            Some(ctx) => {
                let mut r = GpuRenderer::new(Arc::clone(ctx), &camera, &scene, render).expect("renderer");
                r.render_pass(1).expect("pass");
                let display = GpuDisplay::new(&r).expect("display");
                display.update(&r, Exposure::Auto).expect("display pass");
                ctx.wait().expect("done");
            }
            None => {
                let mut r = Renderer::new(camera, scene, render);
                r.render_pass(1);
                let image = r.image();
                std::hint::black_box(Exposure::Auto.scale(&image));
            }
        }
    })
}

fn main() {
    // `cargo bench` passes --bench; nothing else is taken.
    let ctx = match GpuContext::new(DeviceChoice::Gpu) {
        Ok(ctx) => Arc::new(ctx),
        Err(e) => {
            println!("gpu bench: skipped ({e})");
            return;
        }
    };
    let software = ctx.is_software();
    let quick = software || std::env::var_os("LENSBENCH_BENCH_QUICK").is_some();
    let reps = if quick { 1 } else { 7 };
    let cpu = format!("CPU ({} threads)", rayon::current_num_threads());
    println!("gpu bench on {}, beside the {cpu}; median of {reps}", ctx.label());
    ctx.pipelines().expect("shaders compile");
    let cam = camera(2.0);
    let report = |what: &str, gpu: f64, cpu_v: f64, unit: &str, scale: f64| {
        println!(
            "{what:<58} GPU {:>10.3} {unit}   {cpu} {:>10.3} {unit}   GPU/CPU {:.2}x",
            gpu / scale,
            cpu_v / scale,
            gpu / cpu_v
        );
    };
    let (g, c) = (
        gpu_rays_per_s(&ctx, &cam, reps, software),
        cpu_rays_per_s(&cam, reps.max(3)),
    );
    report("camera rays, double Gauss, lens only", g, c, "M rays/s", 1e6);
    let scene = default_scene(&cam);
    let (width, spp) = if software { (480, 1) } else { (1920, 16) };
    let g = samples_per_s(Some(&ctx), &cam, &scene, width, spp, reps);
    let c = samples_per_s(None, &cam, &scene, 480, 1, reps.max(3));
    report(
        &format!("spectral samples, default scene ({width} px, {spp} spp)"),
        g,
        c,
        "M samples/s",
        1e6,
    );
    let photo_scene = backdrop(&cam, photo(), 2.0);
    let g = samples_per_s(Some(&ctx), &cam, &photo_scene, width, spp, reps);
    let c = samples_per_s(None, &cam, &photo_scene, 480, 1, reps.max(3));
    report(
        &format!("spectral samples, backdrop photo ({width} px, {spp} spp)"),
        g,
        c,
        "M samples/s",
        1e6,
    );
    let (g, c) = (preview_s(Some(&ctx), reps), preview_s(None, 1));
    println!(
        "{:<58} GPU {:>10.1} ms         {cpu} {:>10.1} ms         CPU/GPU {:.2}x",
        "edit to first 1-spp preview, 1920 x 1280",
        g * 1e3,
        c * 1e3,
        c / g
    );
}
