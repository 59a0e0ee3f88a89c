//! The renderer on the GPU through wgpu compute shaders (WGSL): the whole
//! per-sample path of the CPU renderer, with the CPU path as the reference
//! it is tested against and the fallback it returns to.
//!
//! - `shaders/`: the WGSL modules, composed into programs by [`shaders`]:
//!   Sobol sampling (bit for bit the CPU's), the lens camera (pupil tables,
//!   f32 lens trace, weight), the spectrum, the scene, the path tracer, the
//!   render kernel, camera rays alone, and the display passes.
//! - [`layout`]: the buffer structs shared with WGSL.
//! - [`context`]: the device (ours or eframe's) and fault handling.
//! - [`lens_data`], [`scene_data`]: a `LensCamera` and a `Scene` as GPU
//!   buffers, rebuilt only when they change.
//! - [`renderer`]: progressive, abandonable passes into an XYZ film, tiled
//!   final frames, read-back. [`display`]: exposure and tone curve into a
//!   texture egui draws without a read-back. [`camera_rays`]: rays alone.

pub mod camera_rays;
pub mod context;
pub mod display;
pub mod layout;
pub mod lens_data;
pub mod pipelines;
pub mod renderer;
pub mod scene_data;
pub mod shaders;

pub use context::{DeviceChoice, GpuContext};
pub use renderer::GpuRenderer;

/// Why the GPU could not do what was asked; the caller falls back to the
/// CPU path and says why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GpuError {
    /// No usable adapter.
    #[error("no GPU: {0}")]
    NoAdapter(String),
    /// The device refused work, was lost, or reported an error.
    #[error("{0}")]
    Device(String),
    /// An allocation failed on the device.
    #[error("GPU out of memory: {0}")]
    OutOfMemory(String),
    /// The driver did not accept the shaders.
    #[error("the GPU shaders did not compile: {0}")]
    Shader(String),
    /// Something this GPU path does not handle (the CPU path does).
    #[error("not on the GPU: {0}")]
    Unsupported(String),
    /// The device answered, but with numbers that cannot be an image.
    #[error("the GPU result is unusable: {0}")]
    BadResult(String),
}
