//! Rendering through the real lens: samplers and the lens camera (the scene,
//! film and integrator come later). Uses `optics`; knows nothing of the UI.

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
pub mod spectrum;
pub mod texture;
