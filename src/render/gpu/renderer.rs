//! The progressive render on the GPU: passes of samples per pixel added to
//! an XYZ film in a storage buffer, in dispatches of a few rows so a pass
//! can be abandoned within one dispatch; tiled final frames of any size the
//! GPU can hold; read-back into the CPU's film type.

use std::sync::Arc;
use std::time::Instant;

use glam::DVec3;

use super::GpuError;
use super::context::GpuContext;
use super::layout::RenderParams;
use super::lens_data::{GpuLens, bind_group, uniform};
use super::pipelines::Pipelines;
use super::scene_data::GpuScene;
use crate::render::camera::LensCamera;
use crate::render::film::{Film, LinearImage};
use crate::render::renderer::RenderSettings;
use crate::render::scene::Scene;

/// Bytes per film pixel on the GPU (XYZ sums and a pad, f32).
const PIXEL_BYTES: u64 = 16;
/// How long a dispatch should take, so an edit stops a pass soon and the
/// window's own drawing (on the same queue) is not held up.
const DISPATCH_TARGET_S: f64 = 0.008;
/// The same on a software adapter (lavapipe), where every dispatch costs
/// about 30 ms on top of its work (measured on the 2-core VM): longer
/// dispatches, so that cost stays a small share.
const DISPATCH_TARGET_SOFTWARE_S: f64 = 0.3;
/// Samples in the first dispatch of a renderer, before its speed is known.
const FIRST_DISPATCH_SAMPLES: u64 = 1 << 16;
/// Film tiles hold at most this many bytes.
const TILE_BYTES: u64 = 256 << 20;

/// The part of the image a film holds: first pixel and size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// First column.
    pub x0: usize,
    /// First row.
    pub y0: usize,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

impl Tile {
    fn pixels(&self) -> u64 {
        (self.width * self.height) as u64
    }
}

/// A progressive render of a scene through a lens camera on the GPU.
#[derive(Debug)]
pub struct GpuRenderer {
    ctx: Arc<GpuContext>,
    pipelines: Arc<Pipelines>,
    lens: Arc<GpuLens>,
    scene: Arc<GpuScene>,
    settings: RenderSettings,
    tile: Tile,
    params: wgpu::Buffer,
    accum: wgpu::Buffer,
    film_group: wgpu::BindGroup,
    spp: u32,
    /// Samples per dispatch, tuned to [`DISPATCH_TARGET_S`].
    samples_per_dispatch: u64,
}

impl GpuRenderer {
    /// A renderer of the whole image with an empty film: uploads the lens
    /// and the scene.
    pub fn new(
        ctx: Arc<GpuContext>,
        camera: &LensCamera,
        scene: &Scene,
        settings: RenderSettings,
    ) -> Result<Self, GpuError> {
        let scene = Arc::new(GpuScene::new(&ctx, scene)?);
        Self::with_scene(ctx, camera, scene, settings)
    }

    /// A renderer of the whole image over an uploaded scene (uploads the
    /// lens).
    pub fn with_scene(
        ctx: Arc<GpuContext>,
        camera: &LensCamera,
        scene: Arc<GpuScene>,
        settings: RenderSettings,
    ) -> Result<Self, GpuError> {
        let lens = Arc::new(GpuLens::new(&ctx, camera)?);
        let tile = Tile {
            x0: 0,
            y0: 0,
            width: settings.width,
            height: settings.height,
        };
        Self::with_tile(ctx, lens, scene, settings, tile)
    }

    /// A renderer of `tile` of the image, over an uploaded lens and scene.
    pub fn with_tile(
        ctx: Arc<GpuContext>,
        lens: Arc<GpuLens>,
        scene: Arc<GpuScene>,
        settings: RenderSettings,
        tile: Tile,
    ) -> Result<Self, GpuError> {
        check_size(&ctx, &settings, &tile)?;
        let pipelines = ctx.pipelines()?;
        let (params, accum, film_group) = ctx.scoped(|| {
            let params = uniform(&ctx, "render params", &RenderParams::zeroed_for(&settings), true);
            let accum = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("film"),
                size: tile.pixels() * PIXEL_BYTES,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let group = bind_group(&ctx, "film", &pipelines.film_layout, &[&params, &accum]);
            (params, accum, group)
        })?;
        Ok(Self {
            ctx,
            pipelines,
            lens,
            scene,
            settings,
            tile,
            params,
            accum,
            film_group,
            spp: 0,
            samples_per_dispatch: FIRST_DISPATCH_SAMPLES,
        })
    }

    /// The device.
    #[must_use]
    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
    }

    /// The render's settings.
    #[must_use]
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The part of the image this film holds.
    #[must_use]
    pub fn tile(&self) -> Tile {
        self.tile
    }

    /// Samples per pixel so far.
    #[must_use]
    pub fn samples_per_pixel(&self) -> u32 {
        self.spp
    }

    /// The uploaded scene (to reuse its texels for the next one).
    #[must_use]
    pub fn scene(&self) -> &Arc<GpuScene> {
        &self.scene
    }

    /// The film's XYZ sums on the GPU (one vec4 per pixel of the tile).
    #[must_use]
    pub fn film_buffer(&self) -> &wgpu::Buffer {
        &self.accum
    }

    /// Adds `spp` samples per pixel.
    pub fn render_pass(&mut self, spp: u32) -> Result<(), GpuError> {
        self.render_pass_unless(spp, &|| false).map(|_| ())
    }

    /// Adds `spp` samples per pixel unless `cancel` turns true (polled
    /// before each dispatch). A cancelled pass clears the film (it was
    /// partly added) and returns false. Two dispatches are kept in flight,
    /// so the device never waits for the next one to be queued.
    pub fn render_pass_unless(&mut self, spp: u32, cancel: &dyn Fn() -> bool) -> Result<bool, GpuError> {
        let width = self.tile.width as u64;
        let start = Instant::now();
        let mut in_flight = std::collections::VecDeque::new();
        let mut y = 0;
        while y < self.tile.height {
            if cancel() {
                self.ctx.wait()?;
                self.reset()?;
                return Ok(false);
            }
            let rows = (self.samples_per_dispatch / (width * u64::from(spp)).max(1)).max(1) as usize;
            let rows = rows.min(self.tile.height - y);
            in_flight.push_back(self.dispatch(y, rows, spp));
            if in_flight.len() > 2
                && let Some(oldest) = in_flight.pop_front()
            {
                self.wait_for(oldest)?;
            }
            y += rows;
        }
        self.ctx.wait()?;
        self.tune(start.elapsed().as_secs_f64(), self.tile.pixels() * u64::from(spp));
        self.spp += spp;
        Ok(true)
    }

    /// Queues one dispatch: `rows` rows of the tile from its row `y`.
    fn dispatch(&self, y: usize, rows: usize, spp: u32) -> wgpu::SubmissionIndex {
        let s = &self.settings;
        let params = RenderParams {
            tile_x0: self.tile.x0 as u32,
            tile_y0: self.tile.y0 as u32,
            tile_width: self.tile.width as u32,
            tile_height: self.tile.height as u32,
            y0: (self.tile.y0 + y) as u32,
            rows: rows as u32,
            first_sample: s.first_sample + self.spp,
            spp,
            film_mm: self.lens.film_mm,
            ..RenderParams::zeroed_for(s)
        };
        // Queued writes land between submissions, so each dispatch reads
        // its own parameters.
        self.ctx
            .queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        let mut encoder = self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("render pass"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("render"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipelines.render);
            pass.set_bind_group(0, &self.lens.bind_group, &[]);
            pass.set_bind_group(1, &self.scene.bind_group, &[]);
            pass.set_bind_group(2, &self.film_group, &[]);
            pass.dispatch_workgroups(self.tile.width.div_ceil(8) as u32, rows.div_ceil(8) as u32, 1);
        }
        self.ctx.queue.submit([encoder.finish()])
    }

    fn wait_for(&self, index: wgpu::SubmissionIndex) -> Result<(), GpuError> {
        self.ctx
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| GpuError::Device(e.to_string()))?;
        self.ctx.check()
    }

    /// Sizes the next dispatches from the speed of this pass.
    fn tune(&mut self, seconds: f64, samples: u64) {
        if seconds <= 0.0 {
            return;
        }
        let target = if self.ctx.is_software() {
            DISPATCH_TARGET_SOFTWARE_S
        } else {
            DISPATCH_TARGET_S
        };
        let ideal = samples as f64 / seconds * target;
        let limited = ideal.clamp(
            self.samples_per_dispatch as f64 / 8.0,
            self.samples_per_dispatch as f64 * 8.0,
        );
        let floor = if self.ctx.is_software() { 1 << 15 } else { 1 << 12 };
        self.samples_per_dispatch = (limited as u64).max(floor);
    }

    /// Clears the film.
    pub fn reset(&mut self) -> Result<(), GpuError> {
        let mut encoder = self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("clear film"),
        });
        encoder.clear_buffer(&self.accum, 0, None);
        self.ctx.queue.submit([encoder.finish()]);
        self.spp = 0;
        self.ctx.wait()
    }

    /// The film's XYZ sums, read back (row-major over the tile).
    pub fn sums(&self) -> Result<Vec<DVec3>, GpuError> {
        let raw: Vec<[f32; 4]> = read_buffer(&self.ctx, &self.accum)?;
        let sums: Vec<DVec3> = raw
            .iter()
            .map(|v| DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
            .collect();
        if let Some(i) = sums.iter().position(|s| !s.is_finite()) {
            return Err(GpuError::BadResult(format!(
                "pixel ({}, {}) is not a number",
                self.tile.x0 + i % self.tile.width,
                self.tile.y0 + i / self.tile.width
            )));
        }
        Ok(sums)
    }

    /// The current estimate of the tile, as the CPU film computes it.
    pub fn image(&self) -> Result<LinearImage, GpuError> {
        let film = Film::from_sums(self.tile.width, self.tile.height, self.sums()?, self.spp);
        Ok(film.image())
    }
}

impl RenderParams {
    /// The fields that come from the settings alone.
    fn zeroed_for(s: &RenderSettings) -> Self {
        Self {
            width: s.width as u32,
            height: s.height as u32,
            seed: s.seed,
            dispersion: u32::from(s.dispersion),
            max_bounces: s.path.max_bounces,
            ..bytemuck::Zeroable::zeroed()
        }
    }
}

/// Refuses sizes the GPU cannot address or hold.
fn check_size(ctx: &GpuContext, s: &RenderSettings, tile: &Tile) -> Result<(), GpuError> {
    let too_big = |what: String| Err(GpuError::Unsupported(what));
    if s.sampler != crate::render::sampling::SamplerKind::Sobol {
        return too_big(format!("the {} sampler (the GPU draws Sobol points)", s.sampler.name()));
    }
    if s.width == 0 || s.height == 0 || tile.width == 0 || tile.height == 0 {
        return too_big("an empty image".into());
    }
    if (s.width * s.height) as u64 >= u64::from(u32::MAX) {
        return too_big(format!("{} x {} pixels (pixel numbers are 32-bit)", s.width, s.height));
    }
    let groups = u64::from(ctx.limits.max_compute_workgroups_per_dimension) * 8;
    if tile.width as u64 > groups {
        return too_big(format!("{} pixels across a tile (at most {groups})", tile.width));
    }
    let bytes = tile.pixels() * PIXEL_BYTES;
    if bytes > ctx.max_binding_bytes() {
        return too_big(format!(
            "a film of {} MiB (one binding holds {} MiB)",
            bytes >> 20,
            ctx.max_binding_bytes() >> 20
        ));
    }
    Ok(())
}

/// Reads a whole buffer back as `T`s (it must have COPY_SRC).
pub fn read_buffer<T: bytemuck::Pod>(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<T>, GpuError> {
    let size = buffer.size();
    let staging = ctx.scoped(|| {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read-back"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    })?;
    let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("read-back"),
    });
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    ctx.queue.submit([encoder.finish()]);
    let (sender, receiver) = std::sync::mpsc::channel();
    staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        sender.send(r).ok();
    });
    ctx.wait()?;
    receiver
        .recv()
        .map_err(|e| GpuError::Device(e.to_string()))?
        .map_err(|e| GpuError::Device(format!("read-back failed: {e}")))?;
    let data = {
        let view = staging
            .get_mapped_range(..)
            .map_err(|e| GpuError::Device(format!("read-back failed: {e}")))?;
        bytemuck::pod_collect_to_vec(&view)
    };
    staging.unmap();
    Ok(data)
}

/// How long the parts of a frame took, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameTimings {
    /// Uploading the lens and the scene (pipelines built before).
    pub upload_s: f64,
    /// The first tile's first pass (1 spp): with the upload, what a
    /// preview costs.
    pub first_pass_s: f64,
    /// Everything.
    pub total_s: f64,
}

/// Renders a whole frame of `spp` samples per pixel in tiles (rows of the
/// image, each film at most `tile_bytes`, and at most what one binding
/// holds), calling `progress` with the samples done and the total; returns
/// the image as the CPU film computes it from the sums.
pub fn render_frame(
    ctx: &Arc<GpuContext>,
    camera: &LensCamera,
    scene: &Scene,
    settings: RenderSettings,
    spp: u32,
    tile_bytes: Option<u64>,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<(LinearImage, FrameTimings), GpuError> {
    ctx.pipelines()?;
    let start = Instant::now();
    let lens = Arc::new(GpuLens::new(ctx, camera)?);
    let scene = Arc::new(GpuScene::new(ctx, scene)?);
    let mut timings = FrameTimings {
        upload_s: start.elapsed().as_secs_f64(),
        ..FrameTimings::default()
    };
    let budget = tile_bytes.unwrap_or(TILE_BYTES).min(ctx.max_binding_bytes()) / PIXEL_BYTES;
    let rows_per_tile = ((budget / settings.width.max(1) as u64).max(1) as usize).min(settings.height);
    let total = (settings.width * settings.height) as u64 * u64::from(spp);
    let mut done = 0;
    let mut sums = Vec::with_capacity(settings.width * settings.height);
    let mut y0 = 0;
    while y0 < settings.height {
        let tile = Tile {
            x0: 0,
            y0,
            width: settings.width,
            height: rows_per_tile.min(settings.height - y0),
        };
        let mut r = GpuRenderer::with_tile(Arc::clone(ctx), Arc::clone(&lens), Arc::clone(&scene), settings, tile)?;
        let mut left = spp;
        while left > 0 {
            // Small passes first, so progress moves early.
            let pass = r.samples_per_pixel().max(1).min(left).min(64);
            let pass_start = Instant::now();
            r.render_pass(pass)?;
            if timings.first_pass_s == 0.0 {
                timings.first_pass_s = pass_start.elapsed().as_secs_f64();
            }
            left -= pass;
            done += tile.pixels() * u64::from(pass);
            progress(done, total);
        }
        sums.extend(r.sums()?);
        y0 += tile.height;
    }
    timings.total_s = start.elapsed().as_secs_f64();
    Ok((
        Film::from_sums(settings.width, settings.height, sums, spp).image(),
        timings,
    ))
}
