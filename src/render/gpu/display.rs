//! The film on screen without a read-back: exposure (auto: log-average
//! luminance to middle grey, a GPU reduction), the soft-shoulder tone curve
//! and sRGB encoding into packed 8-bit rows, copied into a texture egui
//! draws (egui takes sRGB-encoded `Rgba8Unorm` texels, as its own).

use std::sync::Arc;

use bytemuck::Zeroable;

use super::GpuError;
use super::context::GpuContext;
use super::layout::DisplayParams;
use super::lens_data::{bind_group, uniform};
use super::renderer::{GpuRenderer, read_buffer};
use crate::render::film::Exposure;
use crate::render::spectrum::{flat_xyz, xyz_to_linear_srgb};

/// Pixels a packed row is padded to (texture copies need 256-byte rows).
const ROW_ALIGN_PIXELS: usize = 64;

/// The display texture of one film and the buffers that fill it.
#[derive(Debug)]
pub struct GpuDisplay {
    ctx: Arc<GpuContext>,
    width: usize,
    height: usize,
    row_stride: usize,
    params: wgpu::Buffer,
    exposure: wgpu::Buffer,
    rgba: wgpu::Buffer,
    group: wgpu::BindGroup,
    partial_count: u32,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

impl GpuDisplay {
    /// A display of `renderer`'s film.
    pub fn new(renderer: &GpuRenderer) -> Result<Self, GpuError> {
        let ctx = Arc::clone(renderer.context());
        let tile = renderer.tile();
        let (width, height) = (tile.width, tile.height);
        let max = ctx.limits.max_texture_dimension_2d as usize;
        if width > max || height > max {
            return Err(GpuError::Unsupported(format!(
                "a {width} x {height} display texture (this GPU draws at most {max} a side)"
            )));
        }
        let row_stride = width.div_ceil(ROW_ALIGN_PIXELS) * ROW_ALIGN_PIXELS;
        let partial_count = (width * height).div_ceil(256) as u32;
        let pipelines = ctx.pipelines()?;
        let built = ctx.scoped(|| {
            let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: wgpu::BufferUsages::STORAGE | usage,
                    mapped_at_creation: false,
                })
            };
            let params = uniform(&ctx, "display params", &DisplayParams::zeroed(), true);
            let partials = buffer(
                "exposure partials",
                u64::from(partial_count) * 8,
                wgpu::BufferUsages::empty(),
            );
            let exposure = buffer("exposure", 16, wgpu::BufferUsages::COPY_SRC);
            let rgba = buffer(
                "display rows",
                (row_stride * height * 4) as u64,
                wgpu::BufferUsages::COPY_SRC,
            );
            let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("render display"),
                size: wgpu::Extent3d {
                    width: width as u32,
                    height: height as u32,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let group = bind_group(
                &ctx,
                "display",
                &pipelines.display_layout,
                &[&params, renderer.film_buffer(), &partials, &exposure, &rgba],
            );
            (params, exposure, rgba, texture, view, group)
        })?;
        let (params, exposure, rgba, texture, view, group) = built;
        Ok(Self {
            ctx,
            width,
            height,
            row_stride,
            params,
            exposure,
            rgba,
            group,
            partial_count,
            texture,
            view,
        })
    }

    /// Width and height, pixels.
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The texture to draw.
    #[must_use]
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Draws `renderer`'s current film into the texture with `exposure`
    /// (queued; the window's next frame shows it).
    pub fn update(&self, renderer: &GpuRenderer, exposure: Exposure) -> Result<(), GpuError> {
        let pipelines = self.ctx.pipelines()?;
        let white = xyz_to_linear_srgb(flat_xyz());
        let params = DisplayParams {
            width: self.width as u32,
            height: self.height as u32,
            row_stride: self.row_stride as u32,
            partial_count: self.partial_count,
            inv_spp: 1.0 / renderer.samples_per_pixel().max(1) as f32,
            manual_scale: exposure.manual_scale().unwrap_or(0.0) as f32,
            auto_exposure: u32::from(exposure.manual_scale().is_none()),
            pad: 0,
            white: [white.x as f32, white.y as f32, white.z as f32, 1.0],
        };
        self.ctx
            .queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        let mut encoder = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("display") });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("display"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.group, &[]);
            pass.set_pipeline(&pipelines.reduce);
            pass.dispatch_workgroups(self.partial_count, 1, 1);
            pass.set_pipeline(&pipelines.finalize);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(&pipelines.tonemap);
            pass.dispatch_workgroups(self.width.div_ceil(16) as u32, self.height.div_ceil(16) as u32, 1);
        }
        encoder.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: &self.rgba,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some((self.row_stride * 4) as u32),
                    rows_per_image: Some(self.height as u32),
                },
            },
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: self.width as u32,
                height: self.height as u32,
                depth_or_array_layers: 1,
            },
        );
        self.ctx.queue.submit([encoder.finish()]);
        self.ctx.check()
    }

    /// The displayed pixels as 8-bit sRGB RGBA rows (read back; for tests
    /// and exports of what is on screen).
    pub fn rgba(&self) -> Result<Vec<u8>, GpuError> {
        let packed: Vec<u32> = read_buffer(&self.ctx, &self.rgba)?;
        let mut out = Vec::with_capacity(self.width * self.height * 4);
        for row in packed.chunks(self.row_stride).take(self.height) {
            for p in &row[..self.width] {
                out.extend(p.to_le_bytes());
            }
        }
        Ok(out)
    }

    /// The exposure scale the last update used (read back).
    pub fn exposure_scale(&self) -> Result<f64, GpuError> {
        let v: Vec<f32> = read_buffer(&self.ctx, &self.exposure)?;
        Ok(f64::from(v[0]))
    }
}
