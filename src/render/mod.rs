//! Rendering through the real lens: samplers and the lens camera (the scene,
//! film and integrator come later). Uses `optics`; knows nothing of the UI.

pub mod camera;
pub mod sampling;
