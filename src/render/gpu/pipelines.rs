//! The compute pipelines and their bind-group layouts, built once per
//! device (shader compilation is the slow part of starting a GPU render).

use super::GpuError;
use super::context::GpuContext;
use super::shaders::{self, Program};

/// Layouts and pipelines of every program.
#[derive(Debug)]
pub struct Pipelines {
    /// Group 0 of the render and camera-ray programs: the lens.
    pub lens_layout: wgpu::BindGroupLayout,
    /// Group 1 of the render program: the scene.
    pub scene_layout: wgpu::BindGroupLayout,
    /// Group 2 of the render program: the dispatch and the film.
    pub film_layout: wgpu::BindGroupLayout,
    /// Group 2 of the camera-ray program: samples in, rays out.
    pub rays_layout: wgpu::BindGroupLayout,
    /// Group 0 of the display program.
    pub display_layout: wgpu::BindGroupLayout,
    /// `render`.
    pub render: wgpu::ComputePipeline,
    /// `camera_rays`.
    pub camera_rays: wgpu::ComputePipeline,
    /// `camera_ray_throughput`.
    pub camera_ray_throughput: wgpu::ComputePipeline,
    /// `sobol_points`.
    pub sobol_points: wgpu::ComputePipeline,
    /// `reduce`, `finalize`, `tonemap`.
    pub reduce: wgpu::ComputePipeline,
    /// See `reduce`.
    pub finalize: wgpu::ComputePipeline,
    /// See `reduce`.
    pub tonemap: wgpu::ComputePipeline,
}

/// A bind-group layout entry: binding `i`, visible to compute.
fn entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

const UNIFORM: wgpu::BufferBindingType = wgpu::BufferBindingType::Uniform;
const READ: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: true };
const WRITE: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: false };

fn layout(device: &wgpu::Device, label: &str, types: &[wgpu::BufferBindingType]) -> wgpu::BindGroupLayout {
    let entries: Vec<_> = types.iter().enumerate().map(|(i, &t)| entry(i as u32, t)).collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
}

fn module(device: &wgpu::Device, program: &Program) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(program.label),
        source: wgpu::ShaderSource::Wgsl(program.source.as_str().into()),
    })
}

fn pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    groups: &[Option<&wgpu::BindGroupLayout>],
    entry_point: &str,
) -> wgpu::ComputePipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(entry_point),
        bind_group_layouts: groups,
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry_point),
        layout: Some(&layout),
        module,
        entry_point: Some(entry_point),
        compilation_options: wgpu::PipelineCompilationOptions::default(),
        cache: None,
    })
}

impl Pipelines {
    /// Compiles every program on `ctx`'s device; a shader the driver
    /// refuses is an error, not a panic.
    pub fn new(ctx: &GpuContext) -> Result<Self, GpuError> {
        let d = &ctx.device;
        ctx.scoped(|| {
            let lens_layout = layout(d, "lens", &[UNIFORM, READ, READ, READ]);
            let scene_layout = layout(d, "scene", &[UNIFORM, READ, READ, READ, READ]);
            let film_layout = layout(d, "film", &[UNIFORM, WRITE]);
            let rays_layout = layout(d, "rays", &[UNIFORM, READ, WRITE]);
            let display_layout = layout(d, "display", &[UNIFORM, READ, WRITE, WRITE, WRITE]);
            let render_module = module(d, &shaders::render());
            let rays_module = module(d, &shaders::camera_rays());
            let display_module = module(d, &shaders::display());
            let render_groups = [Some(&lens_layout), Some(&scene_layout), Some(&film_layout)];
            let rays_groups = [Some(&lens_layout), None, Some(&rays_layout)];
            let display_groups = [Some(&display_layout)];
            Self {
                render: pipeline(d, &render_module, &render_groups, "render"),
                camera_rays: pipeline(d, &rays_module, &rays_groups, "camera_rays"),
                camera_ray_throughput: pipeline(d, &rays_module, &rays_groups, "camera_ray_throughput"),
                sobol_points: pipeline(d, &rays_module, &rays_groups, "sobol_points"),
                reduce: pipeline(d, &display_module, &display_groups, "reduce"),
                finalize: pipeline(d, &display_module, &display_groups, "finalize"),
                tonemap: pipeline(d, &display_module, &display_groups, "tonemap"),
                lens_layout,
                scene_layout,
                film_layout,
                rays_layout,
                display_layout,
            }
        })
        .map_err(|e| GpuError::Shader(e.to_string()))
    }
}
