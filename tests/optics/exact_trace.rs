//! The exact trace against closed-form optics: paraxial limits, a perfect
//! Cartesian (conic) lens, asphere series, Snell/TIR, Fresnel, clipping and
//! reversibility.

use glam::DVec3;
use lensbench::io::library::default_lens;
use lensbench::optics::analysis::{Analyzer, on_axis_rms_spot};
use lensbench::optics::trace::{BlockReason, Outcome, Ray, TraceOptions, TraceSystem};
use lensbench::optics::{Lens, Medium, StopShape, Surface};

const D: f64 = 0.5875618;

/// A single conic surface into glass of index n with k = -1/n^2 (a
/// Cartesian ellipsoid, stigmatic for collimated light) followed by a
/// surface concentric with the focus, which the converging rays cross
/// normally. The pair has no spherical aberration at all.
fn cartesian_lens(n: f64) -> (Lens, f64) {
    let r = 20.0;
    let focus_in_glass = n * r / (n - 1.0);
    let t = 8.0;
    let mut front = Surface::spherical(r, t, Medium::Constant { index: n }, 8.0);
    front.conic = -1.0 / (n * n);
    front.is_stop = true;
    let back = Surface::spherical(focus_in_glass - t, 0.0, Medium::Air, 8.0);
    (Lens::new("cartesian", vec![front, back]), focus_in_glass)
}

#[test]
fn cartesian_conic_lens_is_stigmatic() {
    let (lens, focus_z) = cartesian_lens(1.5);
    let an = Analyzer::new(&lens, D).unwrap();
    assert!(
        (an.paraxial_focus_z_mm() - focus_z).abs() < 1e-9,
        "paraxial focus {}",
        an.paraxial_focus_z_mm()
    );
    let radius = on_axis_rms_spot(&an, focus_z, 16).geometric_radius_mm.unwrap();
    assert!(radius < 1e-10, "geometric radius {radius} mm");
    // The same lens with a plain sphere has plenty of spherical aberration.
    let mut sphere = lens.clone();
    sphere.surfaces[0].conic = 0.0;
    let an = Analyzer::new(&sphere, D).unwrap();
    assert!(on_axis_rms_spot(&an, focus_z, 16).rms_radius_mm.unwrap() > 1e-3);
}

#[test]
fn asphere_series_of_the_conic_is_stigmatic_too() {
    // Expand the conic's departure from its sphere in even powers (r^4 ..
    // r^16) and put it in the asphere terms of a plain sphere: the Newton
    // intersection must then give the same perfect image, to the
    // truncation error of the series.
    let (lens, focus_z) = cartesian_lens(1.5);
    let c = 1.0 / lens.surfaces[0].radius_mm;
    let k = lens.surfaces[0].conic;
    // Sag of a conic: sum_{m>=1} a_m c^(2m-1) r^(2m), a_m = (1+k)^(m-1) binom(1/2, m) (-1)^(m+1) 2 ...
    // computed here by the generating series of c r^2 / (1 + sqrt(1 - q r^2)).
    let series = |kk: f64| -> Vec<f64> {
        // z = (1 - sqrt(1 - q r^2)) / ((1 + kk) c) with q = (1 + kk) c^2
        let q = (1.0 + kk) * c * c;
        let mut coeffs = Vec::new();
        let mut binom = 1.0; // binom(1/2, m) (-1)^m
        for m in 1..=8 {
            binom *= (0.5 - (m as f64 - 1.0)) / m as f64;
            let term = -binom * (-1.0f64).powi(m) * q.powi(m) / ((1.0 + kk) * c);
            coeffs.push(term);
        }
        coeffs
    };
    let conic = series(k);
    let sphere = series(0.0);
    let mut asph = lens.clone();
    asph.surfaces[0].conic = 0.0;
    for m in 1..8 {
        asph.surfaces[0].asphere[m] = conic[m] - sphere[m];
    }
    let an = Analyzer::new(&asph, D).unwrap();
    let radius = on_axis_rms_spot(&an, focus_z, 16).geometric_radius_mm.unwrap();
    assert!(radius < 2e-6, "geometric radius {radius} mm");
}

#[test]
fn small_real_rays_follow_the_paraxial_focus() {
    let lens = default_lens();
    let an = Analyzer::new(&lens, D).unwrap();
    let ray = Ray {
        origin: DVec3::new(0.0, 1e-4, -20.0),
        direction: DVec3::Z,
    };
    let out = an.system.trace(ray, TraceOptions::GEOMETRIC).ray().unwrap();
    let crossing = out.origin.z - out.origin.y * out.direction.z / out.direction.y;
    assert!(
        (crossing - an.paraxial_focus_z_mm()).abs() < 1e-6,
        "{crossing} vs {}",
        an.paraxial_focus_z_mm()
    );
}

#[test]
fn tracing_back_from_the_film_retraces_the_ray() {
    let lens = default_lens();
    let system = TraceSystem::new(&lens, 0.486);
    let start = Ray::new(DVec3::new(1.0, 3.0, -30.0), DVec3::new(-0.01, 0.12, 1.0));
    let out = system.trace(start, TraceOptions::PHYSICAL).ray().unwrap();
    let film = out.at_z(system.last_vertex_z_mm() + 40.0).unwrap();
    let back = Ray {
        origin: film,
        direction: -out.direction,
    };
    let Outcome::Passed { ray, .. } = system.trace_reverse(back, TraceOptions::PHYSICAL) else {
        panic!("blocked")
    };
    let at_start = ray.at_z(-30.0).unwrap();
    assert!((at_start - start.origin).length() < 1e-9, "{at_start}");
    assert!((ray.direction + start.direction).length() < 1e-12);
}

#[test]
fn fresnel_losses_of_an_axial_ray_are_the_normal_incidence_product() {
    let lens = default_lens();
    let system = TraceSystem::new(&lens, D);
    let Outcome::Passed { transmittance, .. } = system.trace(
        Ray {
            origin: DVec3::new(0.0, 0.0, -5.0),
            direction: DVec3::Z,
        },
        TraceOptions::PHYSICAL,
    ) else {
        panic!("axial ray blocked")
    };
    let n = lens.indices_at(D);
    let expected: f64 = n
        .windows(2)
        .map(|w| 1.0 - ((w[1] - w[0]) / (w[1] + w[0])).powi(2))
        .product();
    assert!(
        (transmittance - expected).abs() < 1e-12,
        "{transmittance} vs {expected}"
    );
    assert!(
        transmittance < 0.75 && transmittance > 0.5,
        "ten uncoated glass-air surfaces lose about a third"
    );
}

fn block(lens: &Lens, ray: Ray) -> (usize, BlockReason) {
    match TraceSystem::new(lens, D).trace(ray, TraceOptions::PHYSICAL) {
        Outcome::Blocked { surface, reason } => (surface, reason),
        Outcome::Passed { .. } => panic!("ray should be blocked"),
    }
}

#[test]
fn blocked_rays_name_surface_and_reason() {
    let lens = default_lens();
    let high = Ray {
        origin: DVec3::new(0.0, 12.7, -5.0),
        direction: DVec3::Z,
    };
    assert_eq!(block(&lens, high), (1, BlockReason::Aperture));
    // Just in front of the stop (surface 6), outside its opening.
    let system = TraceSystem::new(&lens, D);
    let p = DVec3::new(0.0, 8.6, system.vertex_z_mm(5) - 0.5);
    let at_stop = system.trace_range(
        Ray {
            origin: p,
            direction: DVec3::Z,
        },
        TraceOptions::PHYSICAL,
        5,
        11,
    );
    assert_eq!(
        at_stop,
        Outcome::Blocked {
            surface: 6,
            reason: BlockReason::Stop
        }
    );
    // With clipping off, the same ray passes.
    assert!(matches!(
        system.trace_range(
            Ray {
                origin: p,
                direction: DVec3::Z
            },
            TraceOptions::GEOMETRIC,
            5,
            11
        ),
        Outcome::Passed { .. }
    ));
}

#[test]
fn total_internal_reflection_blocks_at_the_exit_face() {
    let mut entry = Surface::spherical(0.0, 10.0, Medium::Constant { index: 1.8 }, 50.0);
    entry.is_stop = true;
    let lens = Lens::new("block", vec![entry, Surface::spherical(-12.0, 0.0, Medium::Air, 11.0)]);
    // Steep ray that refracts into the glass and meets the strongly curved
    // exit face beyond the critical angle.
    let ray = Ray::new(DVec3::new(0.0, 10.0, -1.0), DVec3::new(0.0, 0.2, 1.0));
    assert_eq!(block(&lens, ray), (2, BlockReason::TotalInternalReflection));
}

#[test]
fn polygon_stop_clips_between_the_blades() {
    let mut lens = default_lens();
    lens.stop_shape = StopShape::Polygon {
        blades: 6,
        rotation_rad: 0.0,
    };
    let system = TraceSystem::new(&lens, D);
    let stop_z = system.vertex_z_mm(5);
    let semi = lens.surfaces[5].semi_aperture_mm;
    // Rays that start just before the stop, parallel to the axis, at 0.95 of
    // the stop radius: toward a vertex (angle 0) they pass, toward an edge
    // midpoint (30 deg, where the apothem is cos 30 = 0.866) they are cut.
    let from_stop = |angle: f64| {
        let p = DVec3::new(0.95 * semi * angle.cos(), 0.95 * semi * angle.sin(), stop_z - 0.5);
        system.trace_range(
            Ray {
                origin: p,
                direction: DVec3::Z,
            },
            TraceOptions::PHYSICAL,
            5,
            6,
        )
    };
    assert!(matches!(from_stop(0.0), Outcome::Passed { .. }));
    assert!(matches!(
        from_stop(30f64.to_radians()),
        Outcome::Blocked {
            surface: 6,
            reason: BlockReason::Stop
        }
    ));
    assert!(
        (StopShape::Polygon {
            blades: 6,
            rotation_rad: 0.0
        }
        .area_fraction()
            - 0.826_993)
            .abs()
            < 1e-6
    );
}

/// The batch path agrees with one-by-one tracing: the same rays blocked at
/// the same surfaces for the same reasons, the rest equal to rounding.
fn check_batch(lens: &Lens, rays: &[Ray]) {
    let system = TraceSystem::new(lens, D);
    let mut out = Vec::new();
    system.trace_batch(rays, TraceOptions::PHYSICAL, &mut out);
    assert_eq!(out.len(), rays.len());
    for (ray, batch) in rays.iter().zip(&out) {
        match (system.trace(*ray, TraceOptions::PHYSICAL), *batch) {
            (
                Outcome::Passed {
                    ray: a,
                    transmittance: ta,
                },
                Outcome::Passed {
                    ray: b,
                    transmittance: tb,
                },
            ) => {
                assert!((a.origin - b.origin).length() < 1e-9 && (a.direction - b.direction).length() < 1e-12);
                assert!((ta - tb).abs() < 1e-12);
            }
            (one, many) => assert_eq!(one, many),
        }
    }
}

fn fan_of_rays(count: usize, height: f64) -> Vec<Ray> {
    (0..count)
        .map(|i| {
            let f = i as f64;
            let y = 2.0 * height * (f / count as f64) - height;
            Ray::new(
                DVec3::new(0.3 * (f * 0.7).sin(), y, -20.0),
                DVec3::new(0.0, 0.01 * f - 0.2, 1.0),
            )
        })
        .collect()
}

#[test]
fn batch_trace_gives_the_same_outcomes_as_one_by_one() {
    let rays = fan_of_rays(37, 6.5);
    check_batch(&default_lens(), &rays);
    let mut out = Vec::new();
    TraceSystem::new(&default_lens(), D).trace_batch(&rays, TraceOptions::PHYSICAL, &mut out);
    assert!(
        out.iter().any(|o| matches!(o, Outcome::Blocked { .. }))
            && out.iter().any(|o| matches!(o, Outcome::Passed { .. }))
    );
}

#[test]
fn batch_trace_handles_conics_aspheres_polygons_and_tir() {
    let mut lens = default_lens();
    lens.surfaces[0].conic = -0.6;
    lens.surfaces[9].asphere[1] = 2e-6;
    lens.stop_shape = StopShape::Polygon {
        blades: 5,
        rotation_rad: 0.2,
    };
    check_batch(&lens, &fan_of_rays(53, 12.0));
    let mut entry = Surface::spherical(0.0, 10.0, Medium::Constant { index: 1.8 }, 50.0);
    entry.is_stop = true;
    let block = Lens::new("block", vec![entry, Surface::spherical(-12.0, 0.0, Medium::Air, 11.0)]);
    check_batch(&block, &fan_of_rays(29, 11.0));
}

#[test]
#[should_panic(expected = "one index per medium")]
fn tracing_with_too_few_indices_is_refused_not_half_done() {
    use lensbench::optics::trace::Direction;
    let lens = default_lens();
    let system = TraceSystem::new(&lens, D);
    let ray = Ray::new(DVec3::new(0.0, 0.0, -10.0), DVec3::Z);
    let options = TraceOptions {
        clip: true,
        fresnel: false,
    };
    let _ = system.trace_with_indices(ray, options, Direction::ObjectToFilm, &[1.0, 1.5]);
}
