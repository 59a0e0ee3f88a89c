//! lensbench: a physical camera-lens model (Kolb, Mitchell and Hanrahan's
//! realistic camera) with first-order and real-ray analyses.
//!
//! Layers: [`optics`] (pure math) is used by everything else; [`io`] reads
//! and writes lens files and glass catalogs.

pub mod app;
pub mod io;
pub mod optics;
pub mod render;
pub mod report;
