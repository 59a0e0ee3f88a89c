// Camera rays alone, for the parity tests against the CPU and for the
// lens-only benchmark.

struct RayJob {
    count: u32,
    seed: u32,
    rays_per_thread: u32,
    pad: u32,
    film_mm: vec2<f32>,
    wavelength_um: f32,
    pad2: f32,
}

struct RaySample {
    film_mm: vec2<f32>,
    pupil: vec2<f32>,
    wavelength_um: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
}

// status: blocking surface (bits 0-15), reason (16-23), bit 31 when the
// pupil table had light for the film point.
struct RayResult {
    origin_m: vec3<f32>,
    weight: f32,
    direction: vec3<f32>,
    status: u32,
}

@group(2) @binding(0) var<uniform> job: RayJob;
@group(2) @binding(1) var<storage, read> ray_samples: array<RaySample>;
@group(2) @binding(2) var<storage, read_write> ray_results: array<RayResult>;

// One given sample each (parity with LensCamera::generate_ray).
@compute @workgroup_size(64)
fn camera_rays(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= job.count) {
        return;
    }
    let s = ray_samples[gid.x];
    let ray = generate_ray(s.film_mm, s.pupil, s.wavelength_um);
    var status = ray.blocked_at | (ray.reason << 16u);
    if (ray.lit) {
        status |= 0x80000000u;
    }
    ray_results[gid.x] = RayResult(ray.origin_m, ray.weight, ray.direction, status);
}

// Throughput: each thread makes `rays_per_thread` camera rays over the
// whole film (Sobol film and pupil points) and keeps only their summed
// weight, so memory traffic does not hide the lens trace.
@compute @workgroup_size(64)
fn camera_ray_throughput(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= job.count) {
        return;
    }
    var total = 0.0;
    var passed = 0u;
    for (var i = 0u; i < job.rays_per_thread; i++) {
        let f = sobol_2d(job.seed, gid.x, i, DIM_FILM) - vec2<f32>(0.5);
        let u = sobol_2d(job.seed, gid.x, i, DIM_PUPIL);
        let ray = generate_ray(f * job.film_mm, u, job.wavelength_um);
        total += ray.weight;
        passed += u32(ray.weight > 0.0);
    }
    ray_results[gid.x] = RayResult(vec3<f32>(0.0), total, vec3<f32>(0.0), passed);
}

// The sampler alone: for sample k, film_mm holds (pixel, index) and
// pupil.x the purpose, as whole numbers below 2^24; out: (2-D point,
// 1-D value).
@compute @workgroup_size(64)
fn sobol_points(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= job.count) {
        return;
    }
    let s = ray_samples[gid.x];
    let pixel = u32(s.film_mm.x);
    let index = u32(s.film_mm.y);
    let purpose = u32(s.pupil.x);
    let p = sobol_2d(job.seed, pixel, index, purpose);
    let v = sobol_1d(job.seed, pixel, index, purpose);
    ray_results[gid.x] = RayResult(vec3<f32>(p, v), 0.0, vec3<f32>(0.0), 0u);
}
