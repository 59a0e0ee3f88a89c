//! The GPU the tests run on: whatever adapter wgpu finds (lavapipe in CI).
//! With LENSBENCH_REQUIRE_GPU=1 a missing adapter fails the test instead
//! of skipping it, so CI cannot pass without running the GPU tests.

use std::sync::{Arc, OnceLock};

use lensbench::render::gpu::{DeviceChoice, GpuContext};

/// The shared device, or None (skip) when there is none and none is
/// required.
pub fn gpu() -> Option<Arc<GpuContext>> {
    static CTX: OnceLock<Option<Arc<GpuContext>>> = OnceLock::new();
    CTX.get_or_init(|| match GpuContext::new(DeviceChoice::Gpu) {
        Ok(ctx) => {
            eprintln!("GPU tests on {}", ctx.label());
            Some(Arc::new(ctx))
        }
        Err(e) => {
            assert!(
                std::env::var("LENSBENCH_REQUIRE_GPU").as_deref() != Ok("1"),
                "LENSBENCH_REQUIRE_GPU=1 but {e}"
            );
            eprintln!("skipping the GPU tests: {e}");
            None
        }
    })
    .clone()
}
