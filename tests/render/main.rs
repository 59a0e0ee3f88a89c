//! The render suite: the lens camera and its models, the renderer's
//! physics on the CPU and the GPU, and GPU parity, in one test binary.

#[path = "../common/mod.rs"]
mod common;

mod camera;
mod gpu;
mod render_physics;
