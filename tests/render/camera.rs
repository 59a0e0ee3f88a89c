//! The lens camera: weights that integrate to the film irradiance, rays
//! that focus, deterministic and thread-independent sampling, agreement of
//! the f32 batch path with the exact path, and no light where none falls.

use glam::{DVec2, DVec3};
use lensbench::io::library::{SHIPPED, default_lens, find_shipped};
use lensbench::optics::illumination::irradiance;
use lensbench::optics::pupil_check::coverage;
use lensbench::optics::trace::TraceSystem;
use lensbench::render::camera::{CameraSample, CameraSettings, LensCamera};
use lensbench::render::sampling::{SobolSampler, dims};

fn samples(film_mm: DVec2, count: u32, seed: u32, wavelength_um: f64) -> Vec<CameraSample> {
    let sampler = SobolSampler { seed };
    (0..count)
        .map(|i| CameraSample {
            film_mm,
            pupil: sampler.get_2d(0, i, dims::PUPIL),
            wavelength_um,
        })
        .collect()
}

#[test]
fn mean_weight_is_the_irradiance() {
    let lens = default_lens();
    let camera = LensCamera::new(&lens, &CameraSettings::default()).unwrap();
    let system = TraceSystem::new(camera.lens(), lens.design_wavelength_um);
    for r in [0.0, 9.0, 18.0] {
        let mut out = Vec::new();
        camera.generate_rays(
            &samples(DVec2::new(r, 0.0), 4096, 1, lens.design_wavelength_um),
            &mut out,
        );
        let mean = out.iter().map(|o| o.map_or(0.0, |c| c.weight)).sum::<f64>() / out.len() as f64;
        let e = irradiance(&system, camera.pupil(lens.design_wavelength_um), r, 64, true);
        assert!(
            (mean / e - 1.0).abs() < 0.01,
            "film radius {r}: mean weight {mean} vs irradiance {e}"
        );
    }
}

#[test]
fn almost_every_sampled_ray_gets_through() {
    for shipped in &SHIPPED {
        let lens = shipped.load().unwrap();
        let camera = LensCamera::new(&lens, &CameraSettings::default()).unwrap();
        for f in [0.0, 0.5, 0.9] {
            let film = DVec2::new(0.6, 0.8) * f * lens.film.half_diagonal_mm();
            let mut out = Vec::new();
            camera.generate_rays(&samples(film, 1024, 2, 0.55), &mut out);
            let passed = out.iter().filter(|o| o.is_some()).count();
            if camera.pupil(0.55).region_at(film.length()).is_some() {
                assert!(
                    passed as f64 / 1024.0 > 0.9,
                    "{}: {passed} of 1024 at {film}",
                    shipped.id
                );
            } else {
                assert_eq!(passed, 0);
            }
        }
    }
}

#[test]
fn rays_from_the_film_centre_meet_at_the_focus_distance() {
    let lens = default_lens();
    let settings = CameraSettings {
        focus_distance_m: Some(1.5),
        ..CameraSettings::default()
    };
    let camera = LensCamera::new(&lens, &settings).unwrap();
    let focus = camera.focus();
    let object_m = focus.object_distance_mm.unwrap() * 1e-3;
    let mut out = Vec::new();
    camera.generate_rays(&samples(DVec2::ZERO, 512, 3, lens.design_wavelength_um), &mut out);
    // RMS distance from the axis where the rays cross the plane z (scene
    // space: +z forward from the first vertex).
    let rms = |z: f64| {
        let d2: Vec<f64> = out
            .iter()
            .flatten()
            .map(|c| {
                (c.origin_m + c.direction * ((z - c.origin_m.z) / c.direction.z))
                    .truncate()
                    .length_squared()
            })
            .collect();
        (d2.iter().sum::<f64>() / d2.len() as f64).sqrt()
    };
    let best = (50..=150)
        .map(|k| object_m * f64::from(k) / 100.0)
        .min_by(|a, b| rms(*a).total_cmp(&rms(*b)))
        .unwrap();
    assert!(
        (best / object_m - 1.0).abs() < 0.03,
        "sharpest at {best} m, focused at {object_m} m"
    );
    assert!(rms(2.0 * object_m) > 20.0 * rms(object_m), "and spread away from it");
    assert!(
        out.iter().flatten().all(|c| c.direction.z > 0.0),
        "rays go forward into the scene"
    );
}

#[test]
fn sampling_is_deterministic_and_thread_independent() {
    let camera = LensCamera::new(&default_lens(), &CameraSettings::default()).unwrap();
    let batch: Vec<CameraSample> = (0..5000u32)
        .map(|i| {
            let s = SobolSampler { seed: 11 };
            let film = (s.get_2d(i % 97, i, dims::FILM) - 0.5) * DVec2::new(36.0, 24.0);
            CameraSample {
                film_mm: film,
                pupil: s.get_2d(i % 97, i, dims::PUPIL),
                wavelength_um: 0.4 + 0.3 * s.get(i % 97, i, dims::WAVELENGTH),
            }
        })
        .collect();
    let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
    camera.generate_rays(&batch, &mut a);
    camera.generate_rays(&batch, &mut b);
    camera.generate_rays_parallel(&batch, &mut c);
    assert_eq!(a, b);
    assert_eq!(a, c);
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut d = Vec::new();
    one_thread.install(|| camera.generate_rays_parallel(&batch, &mut d));
    assert_eq!(a, d);
}

#[test]
fn batch_f32_rays_agree_with_the_exact_generate_ray() {
    let camera = LensCamera::new(
        &find_shipped("tessar-100mm").unwrap().load().unwrap(),
        &CameraSettings::default(),
    )
    .unwrap();
    let mut compared = 0;
    for (i, s) in samples(DVec2::new(8.0, -5.0), 300, 4, 0.47).iter().enumerate() {
        let mut out = Vec::new();
        camera.generate_rays(std::slice::from_ref(s), &mut out);
        let exact = camera.generate_ray(s.film_mm, s.pupil, s.wavelength_um);
        match (exact, out[0]) {
            (Some(e), Some(f)) => {
                assert!((e.origin_m - f.origin_m).length() < 1e-7, "sample {i}");
                assert!((e.direction - f.direction).length() < 1e-5, "sample {i}");
                assert!((e.weight / f.weight - 1.0).abs() < 1e-5);
                compared += 1;
            }
            (None, None) => {}
            _ => {} // a ray grazing a rim may fall either side in f32
        }
    }
    assert!(compared > 250);
}

#[test]
fn design_wavelength_bounds_hold_the_light_of_every_wavelength() {
    for id in ["dgauss-50mm", "wide-22mm", "petzval-85mm"] {
        let lens = find_shipped(id).unwrap().load().unwrap();
        let camera = LensCamera::new(&lens, &CameraSettings::default()).unwrap();
        for wavelength in [0.38, 0.43, 0.479, 0.55, 0.65, 0.78] {
            let system = TraceSystem::new(camera.lens(), wavelength);
            for r in [0.0, 10.0, 20.0] {
                if let Some(c) = coverage(&system, camera.pupil(wavelength), r, 160) {
                    assert!(c >= 0.999, "{id} at {wavelength} um, film radius {r}: coverage {c}");
                }
            }
        }
    }
}

#[test]
fn settings_set_film_focus_and_aperture() {
    let lens = default_lens();
    let small = lensbench::optics::FilmSize {
        width_mm: 24.0,
        height_mm: 16.0,
    };
    let settings = CameraSettings {
        f_stop: Some(8.0),
        film: Some(small),
        focus_distance_m: Some(3.0),
        fresnel: false,
        model: lensbench::render::camera::LensModel::Exact,
        split: None,
        pupil_importance: false,
    };
    let camera = LensCamera::new(&lens, &settings).unwrap();
    assert_eq!(camera.film(), small);
    assert_eq!(camera.lens().f_stop, Some(8.0));
    assert_eq!(camera.focus().focus_distance_m, Some(3.0));
    let wide = LensCamera::new(&lens, &CameraSettings::default()).unwrap();
    // f/2.03 to f/8: (2.03 / 8)^2 = 0.064 of the light by paraxial pupil
    // area; without Fresnel losses (ten uncoated surfaces pass about 0.67)
    // that is about 0.096; the real f/2 pupil's aberration and the closer
    // focus move it by some percent.
    let mean = |c: &LensCamera| {
        let mut out = Vec::new();
        c.generate_rays(&samples(DVec2::ZERO, 2048, 9, 0.55), &mut out);
        out.iter().map(|o| o.map_or(0.0, |r| r.weight)).sum::<f64>() / 2048.0
    };
    let ratio = mean(&camera) / mean(&wide);
    assert!(
        ratio > 0.08 && ratio < 0.12,
        "f/8 over f/2.03 at 3 m without losses: {ratio}"
    );
    assert!(
        LensCamera::new(
            &lens,
            &CameraSettings {
                f_stop: Some(1.2),
                ..CameraSettings::default()
            }
        )
        .is_err()
    );
    assert!(
        LensCamera::new(
            &lens,
            &CameraSettings {
                focus_distance_m: Some(0.05),
                ..CameraSettings::default()
            }
        )
        .is_err()
    );
}

#[test]
fn no_light_beyond_the_fisheye_image_circle() {
    let camera = LensCamera::new(
        &find_shipped("fisheye-10mm").unwrap().load().unwrap(),
        &CameraSettings::default(),
    )
    .unwrap();
    assert!(
        camera
            .generate_ray(DVec2::new(17.0, 11.0), DVec2::splat(0.5), 0.55)
            .is_none()
    );
    assert!(camera.generate_ray(DVec2::ZERO, DVec2::splat(0.5), 0.55).is_some());
}

#[test]
fn the_ray_table_lands_within_half_a_pixel_of_the_exact_trace() {
    use lensbench::render::camera::LensModel;
    use lensbench::render::camera::accuracy::model_accuracy;
    use lensbench::render::camera::table::TableInterpolation;
    let settings = CameraSettings {
        focus_distance_m: Some(2.0),
        ..CameraSettings::default()
    };
    for (id, rms_px) in [("dgauss-50mm", 0.5), ("wide-22mm", 0.5), ("telephoto-250mm", 0.5)] {
        let lens = find_shipped(id).unwrap().load().unwrap();
        for interpolation in [TableInterpolation::Linear, TableInterpolation::Cubic] {
            let a = model_accuracy(&lens, &settings, LensModel::RayTable(interpolation)).unwrap();
            let rms = a.rms_error_px_1920.unwrap();
            assert!(rms < rms_px, "{id} {interpolation:?}: rms {rms} px at 1920 wide");
            assert!(a.max_error_px_1920.unwrap() < 4.0, "{id}: {a:?}");
            assert!(a.misclassified_fraction < 0.06, "{id}: {a:?}");
            assert!(a.rays_compared > a.samples / 2, "{id}: {a:?}");
        }
    }
    // The thick lens, with no aberrations and no vignetting, is far off.
    let thick = model_accuracy(&default_lens(), &settings, LensModel::ThickLens).unwrap();
    assert!(thick.rms_error_px_1920.unwrap() > 2.0, "{thick:?}");
}

#[test]
fn the_thick_lens_model_images_a_point_where_the_thick_lens_formula_says() {
    use lensbench::render::camera::{LensModel, camera_from_lens};
    let settings = CameraSettings {
        focus_distance_m: Some(2.0),
        model: LensModel::ThickLens,
        ..CameraSettings::default()
    };
    let camera = LensCamera::new(&default_lens(), &settings).unwrap();
    let thick = camera.thick();
    // A point of the focused object plane, off axis.
    let object_z_mm = -camera.focus().object_distance_mm.unwrap();
    let object = DVec3::new(120.0, -80.0, object_z_mm);
    let image = thick.thick.image_of(object).unwrap();
    assert!(
        (image.z - thick.film_z_mm).abs() < 1e-6,
        "the film is where the formula images the plane"
    );
    let target = camera_from_lens(object);
    let s = SobolSampler { seed: 2 };
    for i in 0..64 {
        let ray = camera
            .generate_ray(image.truncate(), s.get_2d(0, i, dims::PUPIL), 0.55)
            .expect("the ideal lens passes every pupil point");
        // Every ray from the image point passes through the object point.
        let miss = (target - ray.origin_m).cross(ray.direction).length();
        assert!(miss < 1e-7, "sample {i}: misses by {miss} m");
        assert!(ray.direction.z > 0.0, "into the scene");
    }
}

#[test]
fn a_split_camera_uses_each_model_on_its_side_with_the_same_samples() {
    use lensbench::render::camera::{LensModel, ModelSplit};
    let base = CameraSettings {
        focus_distance_m: Some(2.0),
        ..CameraSettings::default()
    };
    let lens = default_lens();
    let exact = LensCamera::new(&lens, &base).unwrap();
    let thick = LensCamera::new(
        &lens,
        &CameraSettings {
            model: LensModel::ThickLens,
            ..base
        },
    )
    .unwrap();
    let split = LensCamera::new(
        &lens,
        &CameraSettings {
            split: Some(ModelSplit {
                right: LensModel::ThickLens,
                divider_film_x_mm: 2.0,
            }),
            ..base
        },
    )
    .unwrap();
    assert!(!split.is_exact());
    let u = DVec2::new(0.3, 0.6);
    for film in [DVec2::new(5.0, 3.0), DVec2::new(-5.0, 3.0), DVec2::new(1.0, -8.0)] {
        let expected = if film.x < 2.0 { &thick } else { &exact };
        assert_eq!(
            split.generate_ray(film, u, 0.55),
            expected.generate_ray(film, u, 0.55),
            "{film}"
        );
    }
    // The batch path follows the split too.
    let samples = [CameraSample {
        film_mm: DVec2::new(-5.0, 3.0),
        pupil: u,
        wavelength_um: 0.55,
    }];
    let mut out = Vec::new();
    split.generate_rays(&samples, &mut out);
    assert_eq!(out[0], thick.generate_ray(samples[0].film_mm, u, 0.55));
}

#[test]
fn pupil_importance_sampling_is_unbiased_and_quieter_at_the_wide_angles_corner() {
    use lensbench::render::sampling::{PixelSampler, SamplerKind};
    let lens = find_shipped("wide-22mm").unwrap().load().unwrap();
    let uniform = LensCamera::new(&lens, &CameraSettings::default()).unwrap();
    let importance = LensCamera::new(
        &lens,
        &CameraSettings {
            pupil_importance: true,
            ..CameraSettings::default()
        },
    )
    .unwrap();
    let design = lens.design_wavelength_um;
    let system = TraceSystem::new(uniform.lens(), design);
    let corner = uniform.film().half_diagonal_mm();
    let estimate = |camera: &LensCamera, r: f64, kind: SamplerKind, seed: u32, n: u32| {
        let s = PixelSampler { kind, seed, strata: 8 };
        (0..n)
            .map(|i| {
                camera
                    .generate_ray(DVec2::new(r, 0.0), s.get_2d(0, i, dims::PUPIL), design)
                    .map_or(0.0, |c| c.weight)
            })
            .sum::<f64>()
            / f64::from(n)
    };
    // Unbiased: many samples give the irradiance, on the axis, halfway
    // and at the corner.
    for f in [0.0, 0.6, 0.95] {
        let r = f * corner;
        let e = irradiance(&system, uniform.pupil(design), r, 64, true);
        let long = estimate(&importance, r, SamplerKind::Sobol, 3, 16_384);
        assert!((long / e - 1.0).abs() < 0.01, "at {r:.2} mm: {long} vs irradiance {e}");
    }
    // The spread of 64-sample estimates over 64 seeds at 0.95 of the
    // corner.
    let r = 0.95 * corner;
    let spread = |camera: &LensCamera, kind: SamplerKind| {
        let e: Vec<f64> = (0..64).map(|seed| estimate(camera, r, kind, seed + 10, 64)).collect();
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (e.len() - 1) as f64).sqrt() / mean
    };
    let mut lines = Vec::new();
    for kind in [SamplerKind::Random, SamplerKind::Stratified, SamplerKind::Sobol] {
        let (u, i) = (spread(&uniform, kind), spread(&importance, kind));
        lines.push(format!("{}: uniform {u:.4} importance {i:.4}", kind.name()));
        if kind == SamplerKind::Random {
            // Independent points: fewer land where the bounds' margin or a
            // second aperture blocks them. (Stratified and Sobol points
            // already spread evenly over a nearly constant integrand; the
            // density's steps cost them more than it saves: measured, in
            // README.)
            assert!(i < 0.85 * u, "{}: importance {i} vs uniform {u}", kind.name());
        }
    }
    eprintln!(
        "relative spread of 64-sample estimates at the wide angle's corner: {}",
        lines.join("; ")
    );
}
