//! Rendering through the real lens: samplers, the lens camera and its
//! models, scenes and camera poses, the spectral path tracer, the film and
//! the progressive renderer, on the CPU and (`gpu`) in wgpu compute. Uses
//! `optics`; knows nothing of the UI.

pub mod camera;
pub mod film;
pub mod gpu;
pub mod integrator;
pub mod limits;
pub mod pick;
pub mod pose;
pub mod renderer;
pub mod sampling;
pub mod scene;
pub mod scenes;
pub mod shot;
pub mod spectrum;
pub mod texture;
