//! Camera-ray throughput: film point + pupil sample -> weighted ray into the
//! scene through the double Gauss, f32 lane path, one core and all cores;
//! and the exact f64 single-ray call for comparison.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{DVec2, DVec3};
use lensbench::io::library::default_lens;
use lensbench::optics::fast_lens::{FastLens, Ray32};
use lensbench::optics::trace::{Direction, TraceOptions};
use lensbench::render::camera::{CameraSample, CameraSettings, LensCamera};
use lensbench::render::sampling::{SobolSampler, dims};
use rayon::prelude::*;

const RAYS: usize = 1 << 16;

fn samples() -> Vec<CameraSample> {
    let s = SobolSampler { seed: 5 };
    (0..RAYS as u32)
        .map(|i| {
            let pixel = i % 4099;
            CameraSample {
                film_mm: (s.get_2d(pixel, i, dims::FILM) - 0.5) * DVec2::new(36.0, 24.0),
                pupil: s.get_2d(pixel, i, dims::PUPIL),
                wavelength_um: 0.38 + 0.4 * s.get(pixel, i, dims::WAVELENGTH),
            }
        })
        .collect()
}

/// How many of `batch` pass, one `generate_ray` at a time.
fn passing(camera: &LensCamera, batch: &[CameraSample]) -> usize {
    batch
        .iter()
        .filter(|s| camera.generate_ray(s.film_mm, s.pupil, s.wavelength_um).is_some())
        .count()
}

fn camera_rays(c: &mut Criterion) {
    let camera = LensCamera::new(&default_lens(), &CameraSettings::default()).expect("valid");
    let batch = samples();
    let mut out = Vec::with_capacity(RAYS);
    let mut group = c.benchmark_group("camera_rays");
    group.throughput(Throughput::Elements(RAYS as u64));
    group.bench_function("dgauss_f32_one_core", |b| {
        b.iter(|| {
            camera.generate_rays(black_box(&batch), &mut out);
            black_box(out.len())
        });
    });
    group.bench_function("dgauss_f32_all_cores", |b| {
        b.iter(|| {
            camera.generate_rays_parallel(black_box(&batch), &mut out);
            black_box(out.len())
        });
    });
    group.bench_function("dgauss_f64_exact_one_core", |b| {
        b.iter(|| black_box(passing(&camera, &batch)));
    });
    group.finish();
}

/// The f32 lens trace alone (film to object, clipping and Fresnel on), on
/// rays already aimed into the pupil bounds: what the lane kernel does.
fn fast_trace(c: &mut Criterion) {
    let camera = LensCamera::new(&default_lens(), &CameraSettings::default()).expect("valid");
    let fast = FastLens::new(camera.lens());
    let rays: Vec<Ray32> = samples()
        .iter()
        .filter_map(|s| {
            let bounds = camera.pupil(s.wavelength_um);
            let p = bounds.sample(s.film_mm, s.pupil)?;
            let film = DVec3::new(s.film_mm.x, s.film_mm.y, bounds.film_z_mm);
            let d = (p.point_mm - film).normalize();
            Some(Ray32 {
                origin: film.as_vec3(),
                direction: d.as_vec3(),
                wavelength_um: s.wavelength_um as f32,
            })
        })
        .collect();
    let mut group = c.benchmark_group("fast_lens_trace_f32");
    group.throughput(Throughput::Elements(rays.len() as u64));
    group.bench_function("dgauss_one_core", |b| {
        let mut out = Vec::with_capacity(rays.len());
        b.iter(|| {
            fast.trace(
                black_box(&rays),
                Direction::FilmToObject,
                TraceOptions::PHYSICAL,
                &mut out,
            );
            black_box(out.len())
        });
    });
    group.bench_function("dgauss_all_cores", |b| {
        b.iter(|| {
            let n: usize = rays
                .par_chunks(1024)
                .map(|chunk| {
                    let mut out = Vec::with_capacity(chunk.len());
                    fast.trace(chunk, Direction::FilmToObject, TraceOptions::PHYSICAL, &mut out);
                    out.len()
                })
                .sum();
            black_box(n)
        });
    });
    group.finish();
}

/// The lens models side by side: the same samples through the exact f64
/// trace, the ray table (trilinear and Catmull-Rom) and the thick lens,
/// one ray at a time on one core; and the table's build per edit.
fn lens_models(c: &mut Criterion) {
    use lensbench::render::camera::LensModel;
    use lensbench::render::camera::table::TableInterpolation;
    let batch = samples();
    let mut group = c.benchmark_group("lens_models");
    group.throughput(Throughput::Elements(RAYS as u64));
    let models = [
        ("exact", LensModel::Exact),
        ("table", LensModel::RayTable(TableInterpolation::Linear)),
        ("table_cubic", LensModel::RayTable(TableInterpolation::Cubic)),
        ("thick", LensModel::ThickLens),
    ];
    for (name, model) in models {
        let settings = CameraSettings {
            focus_distance_m: Some(2.0),
            model,
            ..CameraSettings::default()
        };
        let camera = LensCamera::new(&default_lens(), &settings).expect("valid");
        group.bench_function(format!("dgauss_{name}_one_core"), |b| {
            b.iter(|| black_box(passing(&camera, &batch)));
        });
    }
    group.finish();
    let settings = CameraSettings {
        focus_distance_m: Some(2.0),
        model: LensModel::RayTable(TableInterpolation::Linear),
        ..CameraSettings::default()
    };
    let camera = LensCamera::new(&default_lens(), &settings).expect("valid");
    c.bench_function("ray_table_build_dgauss_one_core", |b| {
        b.iter(|| black_box(camera.rebuild_model()))
    });
}

criterion_group!(benches, camera_rays, fast_trace, lens_models);
criterion_main!(benches);
