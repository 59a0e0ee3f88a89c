//! The throughput path of the exact f64 trace: rays in lanes of
//! structure-of-arrays data, surface by surface.
//!
//! A single ray is a chain of dependent divisions and square roots, so the
//! scalar trace waits on latency. Here every step is a loop over `LANES`
//! independent rays with no branches inside, which the compiler turns into
//! SIMD (SSE2 always, AVX2 through a runtime-detected copy of the same code).
//! Blocked lanes keep computing garbage that is never read. No fused
//! multiply-adds are formed, so both copies give identical bits.
//!
//! Geometry per surface, in its local frame: move to the vertex plane
//! (t0 = -z/dz), then the conic c (x^2 + y^2) + c (1 + k) z^2 - 2 z = 0 gives
//! the vertex-sheet root t = -C / (B + sign(B) sqrt(B^2 - A C)). Aspheres
//! refine it per lane with Newton's method (the scalar code).

// Index loops over lanes are the point here: they vectorise.
#![allow(clippy::needless_range_loop)]

use glam::DVec3;

use super::trace::{BlockReason, Outcome, Prepared, Ray, StopEdges, TraceOptions, TraceSystem};

/// Rays per lane group.
const LANES: usize = 8;

/// Lane state: positions (lens frame) and directions.
#[derive(Clone, Copy)]
struct Lanes {
    x: [f64; LANES],
    y: [f64; LANES],
    z: [f64; LANES],
    dx: [f64; LANES],
    dy: [f64; LANES],
    dz: [f64; LANES],
    transmittance: [f64; LANES],
}

impl Lanes {
    /// Loads up to `LANES` rays; missing lanes repeat the first ray.
    fn load(rays: &[Ray]) -> Self {
        let get = |l: usize| rays.get(l).unwrap_or(&rays[0]);
        let f = |pick: fn(&Ray) -> f64| std::array::from_fn(|l| pick(get(l)));
        Self {
            x: f(|r| r.origin.x),
            y: f(|r| r.origin.y),
            z: f(|r| r.origin.z),
            dx: f(|r| r.direction.x),
            dy: f(|r| r.direction.y),
            dz: f(|r| r.direction.z),
            transmittance: [1.0; LANES],
        }
    }

    fn ray(&self, l: usize) -> Ray {
        Ray {
            origin: DVec3::new(self.x[l], self.y[l], self.z[l]),
            direction: DVec3::new(self.dx[l], self.dy[l], self.dz[l]),
        }
    }
}

/// Where each lane stopped: surface number (0 = still going) and why.
struct Fate {
    surface: [usize; LANES],
    reason: [BlockReason; LANES],
}

impl Fate {
    fn block(&mut self, l: usize, surface: usize, reason: BlockReason) {
        if self.surface[l] == 0 {
            self.surface[l] = surface;
            self.reason[l] = reason;
        }
    }

    fn all_blocked(&self) -> bool {
        self.surface.iter().all(|&s| s != 0)
    }
}

/// See [`TraceSystem::trace_batch`].
pub(crate) fn trace_batch(system: &TraceSystem, rays: &[Ray], options: TraceOptions, out: &mut Vec<Outcome>) {
    out.clear();
    out.reserve(rays.len());
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { trace_avx2(system, rays, options, out) };
            return;
        }
    }
    trace_all(system, rays, options, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn trace_avx2(system: &TraceSystem, rays: &[Ray], options: TraceOptions, out: &mut Vec<Outcome>) {
    trace_all(system, rays, options, out);
}

#[inline(always)]
fn trace_all(system: &TraceSystem, rays: &[Ray], options: TraceOptions, out: &mut Vec<Outcome>) {
    let edges = system.stop_edges.as_ref();
    for chunk in rays.chunks(LANES) {
        let mut lanes = Lanes::load(chunk);
        let mut fate = Fate {
            surface: [0; LANES],
            reason: [BlockReason::Missed; LANES],
        };
        for (i, s) in system.surfaces.iter().enumerate() {
            surface_step(s, i + 1, &mut lanes, &mut fate, options, edges);
            if fate.all_blocked() {
                break;
            }
        }
        out.extend((0..chunk.len()).map(|l| match fate.surface[l] {
            0 => Outcome::Passed {
                ray: lanes.ray(l),
                transmittance: lanes.transmittance[l],
            },
            surface => Outcome::Blocked {
                surface,
                reason: fate.reason[l],
            },
        }));
    }
}

/// Intersect, clip and refract all lanes at one surface (object to film).
#[inline(always)]
fn surface_step(
    s: &Prepared,
    number: usize,
    l: &mut Lanes,
    fate: &mut Fate,
    options: TraceOptions,
    edges: Option<&StopEdges>,
) {
    let shape = &s.shape;
    let (c, ck) = (shape.c, shape.c * (1.0 + shape.k));
    let mut hx = [0.0; LANES];
    let mut hy = [0.0; LANES];
    let mut hz = [0.0; LANES];
    let mut hit = [false; LANES];
    for i in 0..LANES {
        let t0 = -(l.z[i] - s.vertex_z_mm) / l.dz[i];
        let qx = l.x[i] + t0 * l.dx[i];
        let qy = l.y[i] + t0 * l.dy[i];
        let a = c * (l.dx[i] * l.dx[i] + l.dy[i] * l.dy[i]) + ck * l.dz[i] * l.dz[i];
        let b = c * (qx * l.dx[i] + qy * l.dy[i]) - l.dz[i];
        let cc = c * (qx * qx + qy * qy);
        let disc = b * b - a * cc;
        let t = -cc / (b + disc.max(0.0).sqrt().copysign(b));
        hx[i] = qx + t * l.dx[i];
        hy[i] = qy + t * l.dy[i];
        hz[i] = t * l.dz[i];
        // NaN anywhere (dz = 0, degenerate root) fails these comparisons.
        hit[i] = disc >= 0.0 && 1.0 - ck * hz[i] > 0.0 && hx[i].is_finite() && hy[i].is_finite();
    }
    if shape.has_asphere {
        refine_asphere(s, l, &mut hx, &mut hy, &mut hz, &mut hit, fate, number);
    }
    for i in 0..LANES {
        if !hit[i] {
            fate.block(i, number, BlockReason::Missed);
        }
    }
    if options.clip {
        clip(s, number, &hx, &hy, fate, edges);
    }
    let (mut nx, mut ny, mut nz) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    if shape.has_asphere {
        for i in 0..LANES {
            let n = shape.normal(DVec3::new(hx[i], hy[i], hz[i]));
            (nx[i], ny[i], nz[i]) = (n.x, n.y, n.z);
        }
    } else {
        for i in 0..LANES {
            (nx[i], ny[i], nz[i]) = (c * hx[i], c * hy[i], ck * hz[i] - 1.0);
        }
        if shape.k != 0.0 {
            for i in 0..LANES {
                let inv = 1.0 / (nx[i] * nx[i] + ny[i] * ny[i] + nz[i] * nz[i]).sqrt();
                (nx[i], ny[i], nz[i]) = (nx[i] * inv, ny[i] * inv, nz[i] * inv);
            }
        }
    }
    refract(s, number, l, (&nx, &ny, &nz), fate, options.fresnel);
    for i in 0..LANES {
        l.x[i] = hx[i];
        l.y[i] = hy[i];
        l.z[i] = hz[i] + s.vertex_z_mm;
    }
}

/// Newton refinement for aspheric surfaces, lane by lane.
#[allow(clippy::too_many_arguments)]
fn refine_asphere(
    s: &Prepared,
    l: &Lanes,
    hx: &mut [f64; LANES],
    hy: &mut [f64; LANES],
    hz: &mut [f64; LANES],
    hit: &mut [bool; LANES],
    fate: &mut Fate,
    number: usize,
) {
    for i in 0..LANES {
        if !hit[i] || fate.surface[i] != 0 {
            continue;
        }
        let d = DVec3::new(l.dx[i], l.dy[i], l.dz[i]);
        match s.shape.newton(DVec3::new(hx[i], hy[i], hz[i]), d) {
            Ok(p) => (hx[i], hy[i], hz[i]) = (p.x, p.y, p.z),
            Err(super::intersect::Miss::NoConvergence) => fate.block(i, number, BlockReason::NoConvergence),
            Err(super::intersect::Miss::NoHit) => hit[i] = false,
        }
    }
}

/// Clear-aperture and stop clipping.
#[inline(always)]
fn clip(s: &Prepared, number: usize, hx: &[f64; LANES], hy: &[f64; LANES], fate: &mut Fate, edges: Option<&StopEdges>) {
    let mut inside = [true; LANES];
    match (s.is_stop, edges) {
        (true, Some(edges)) => {
            for &(cos, sin) in &edges.edges {
                for i in 0..LANES {
                    inside[i] &= hx[i] * cos + hy[i] * sin <= edges.apothem_mm;
                }
            }
        }
        _ => {
            for i in 0..LANES {
                inside[i] = hx[i] * hx[i] + hy[i] * hy[i] <= s.semi_aperture2;
            }
        }
    }
    let reason = if s.is_stop {
        BlockReason::Stop
    } else {
        BlockReason::Aperture
    };
    for (i, &ok) in inside.iter().enumerate() {
        if !ok {
            fate.block(i, number, reason);
        }
    }
}

/// Snell refraction (and Fresnel transmittance) of every lane.
#[inline(always)]
fn refract(
    s: &Prepared,
    number: usize,
    l: &mut Lanes,
    (nx, ny, nz): (&[f64; LANES], &[f64; LANES], &[f64; LANES]),
    fate: &mut Fate,
    fresnel: bool,
) {
    let (n1, n2, eta) = (s.n_before, s.n_after, s.eta_forward);
    let mut tir = [false; LANES];
    let mut cos_i_all = [0.0; LANES];
    let mut cos_t_all = [0.0; LANES];
    for i in 0..LANES {
        let dot = nx[i] * l.dx[i] + ny[i] * l.dy[i] + nz[i] * l.dz[i];
        // Face the normal against the ray.
        let sign = -(1.0f64.copysign(dot));
        let cos_i = dot.abs();
        let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
        tir[i] = sin2_t > 1.0;
        let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
        let k = (eta * cos_i - cos_t) * sign;
        l.dx[i] = eta * l.dx[i] + k * nx[i];
        l.dy[i] = eta * l.dy[i] + k * ny[i];
        l.dz[i] = eta * l.dz[i] + k * nz[i];
        cos_i_all[i] = cos_i;
        cos_t_all[i] = cos_t;
    }
    if fresnel && n1 != n2 {
        for i in 0..LANES {
            let (a, b) = (n1 * cos_i_all[i], n2 * cos_t_all[i]);
            let (c, d) = (n2 * cos_i_all[i], n1 * cos_t_all[i]);
            let (sp, sm) = (a + b, a - b);
            let (pp, pm) = (c + d, c - d);
            let den = sp * pp;
            l.transmittance[i] *= 1.0 - 0.5 * ((sm * pp) * (sm * pp) + (pm * sp) * (pm * sp)) / (den * den);
        }
    }
    for (i, &t) in tir.iter().enumerate() {
        if t {
            fate.block(i, number, BlockReason::TotalInternalReflection);
        }
    }
}
