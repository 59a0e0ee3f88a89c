//! Camera rays alone on the GPU: the parity tests compare them with the
//! CPU's, ray for ray, and the benchmark measures the lens path's speed.

use std::sync::Arc;

use glam::Vec3;

use super::GpuError;
use super::context::GpuContext;
use super::layout::{RayJob, RayResult, RaySample};
use super::lens_data::{GpuLens, bind_group, storage, uniform};
use super::renderer::read_buffer;
use crate::render::camera::{CameraRay, CameraSample, LensCamera};

/// One GPU camera ray with what the parity report needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpuRay {
    /// The ray, None when blocked or when no light reaches the film point.
    pub ray: Option<CameraRay>,
    /// The surface (1-based) that blocked it, 0 when it passed.
    pub blocked_at: u32,
    /// Whether the pupil table had light for the film point.
    pub lit: bool,
}

/// The lens of a camera uploaded for ray jobs.
#[derive(Debug)]
pub struct GpuCameraRays {
    ctx: Arc<GpuContext>,
    lens: GpuLens,
    film_mm: [f32; 2],
}

/// Samples per job, so the buffers stay well inside binding limits.
const JOB: usize = 1 << 18;

impl GpuCameraRays {
    /// Uploads `camera`'s lens.
    pub fn new(ctx: Arc<GpuContext>, camera: &LensCamera) -> Result<Self, GpuError> {
        let film = camera.film();
        Ok(Self {
            lens: GpuLens::new(&ctx, camera)?,
            ctx,
            film_mm: [film.width_mm as f32, film.height_mm as f32],
        })
    }

    /// The rays of `samples`, one each, in order.
    pub fn trace(&self, samples: &[CameraSample]) -> Result<Vec<GpuRay>, GpuError> {
        let mut out = Vec::with_capacity(samples.len());
        for chunk in samples.chunks(JOB) {
            let input: Vec<RaySample> = chunk
                .iter()
                .map(|s| RaySample {
                    film_mm: s.film_mm.as_vec2().to_array(),
                    pupil: s.pupil.as_vec2().to_array(),
                    wavelength_um: s.wavelength_um as f32,
                    pad: [0.0; 3],
                })
                .collect();
            let results = self.run(Kernel::Rays, &input, chunk.len() as u32, 1, 0.0, 0)?;
            out.extend(chunk.iter().zip(results).map(|(s, r)| decode(s.wavelength_um, &r)));
        }
        Ok(out)
    }

    /// Makes `threads` x `rays_per_thread` camera rays over the whole film
    /// at `wavelength_um` (Sobol film and pupil points) and returns the sum
    /// of their weights and how many passed: the benchmark's workload.
    pub fn throughput(
        &self,
        threads: u32,
        rays_per_thread: u32,
        wavelength_um: f64,
        seed: u32,
    ) -> Result<(f64, u64), GpuError> {
        let results = self.run(
            Kernel::Throughput,
            &[],
            threads,
            rays_per_thread,
            wavelength_um as f32,
            seed,
        )?;
        Ok(results
            .iter()
            .fold((0.0, 0), |(w, n), r| (w + f64::from(r.weight), n + u64::from(r.status))))
    }

    /// The GPU sampler's Sobol points for `(pixel, index, purpose)` under
    /// `seed` (pixel and index below 2^24): the 2-D point and the 1-D
    /// value, as the CPU's `SobolSampler` gives them.
    pub fn sobol_points(&self, seed: u32, queries: &[(u32, u32, u32)]) -> Result<Vec<([f32; 2], f32)>, GpuError> {
        let input: Vec<RaySample> = queries
            .iter()
            .map(|&(pixel, index, purpose)| RaySample {
                film_mm: [pixel as f32, index as f32],
                pupil: [purpose as f32, 0.0],
                wavelength_um: 0.0,
                pad: [0.0; 3],
            })
            .collect();
        let results = self.run(Kernel::Sobol, &input, queries.len() as u32, 1, 0.0, seed)?;
        Ok(results
            .iter()
            .map(|r| ([r.origin_m[0], r.origin_m[1]], r.origin_m[2]))
            .collect())
    }

    fn run(
        &self,
        kernel: Kernel,
        input: &[RaySample],
        count: u32,
        rays_per_thread: u32,
        wavelength_um: f32,
        seed: u32,
    ) -> Result<Vec<RayResult>, GpuError> {
        let ctx = &self.ctx;
        let pipelines = ctx.pipelines()?;
        let job = RayJob {
            count,
            seed,
            rays_per_thread,
            pad: 0,
            film_mm: self.film_mm,
            wavelength_um,
            pad2: 0.0,
        };
        let (group, results) = ctx.scoped(|| {
            let job = uniform(ctx, "ray job", &job, false);
            let samples = storage(ctx, "ray samples", input);
            let results = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ray results"),
                size: u64::from(count.max(1)) * size_of::<RayResult>() as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (
                bind_group(ctx, "rays", &pipelines.rays_layout, &[&job, &samples, &results]),
                results,
            )
        })?;
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("camera rays"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("camera rays"),
                timestamp_writes: None,
            });
            pass.set_pipeline(match kernel {
                Kernel::Rays => &pipelines.camera_rays,
                Kernel::Throughput => &pipelines.camera_ray_throughput,
                Kernel::Sobol => &pipelines.sobol_points,
            });
            pass.set_bind_group(0, &self.lens.bind_group, &[]);
            pass.set_bind_group(2, &group, &[]);
            pass.dispatch_workgroups(count.div_ceil(64), 1, 1);
        }
        ctx.queue.submit([encoder.finish()]);
        ctx.wait()?;
        let mut out: Vec<RayResult> = read_buffer(ctx, &results)?;
        out.truncate(count as usize);
        Ok(out)
    }
}

/// The entry points of the camera-ray program.
#[derive(Clone, Copy, Debug)]
enum Kernel {
    Rays,
    Throughput,
    Sobol,
}

fn decode(wavelength_um: f64, r: &RayResult) -> GpuRay {
    let blocked_at = r.status & 0xffff;
    let lit = r.status & 0x8000_0000 != 0;
    let ray = (lit && blocked_at == 0).then(|| CameraRay {
        origin_m: Vec3::from_array(r.origin_m).as_dvec3(),
        direction: Vec3::from_array(r.direction).as_dvec3(),
        weight: f64::from(r.weight),
        wavelength_um,
    });
    GpuRay { ray, blocked_at, lit }
}
