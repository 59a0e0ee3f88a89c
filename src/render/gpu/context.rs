//! The GPU device the renderer runs on: our own (headless, for the CLI,
//! tests and benchmarks) or the one eframe draws the window with, and how
//! faults are caught so they become errors instead of panics.

use std::sync::{Arc, Mutex, OnceLock};

use super::GpuError;
use super::pipelines::Pipelines;

/// Which device a render runs on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DeviceChoice {
    /// A hardware GPU adapter when there is one, else the CPU path (a
    /// software adapter such as lavapipe counts as no GPU here).
    #[default]
    Auto,
    /// A GPU adapter, software ones included.
    Gpu,
    /// The CPU path.
    Cpu,
}

impl std::str::FromStr for DeviceChoice {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(Self::Auto),
            "gpu" => Ok(Self::Gpu),
            "cpu" => Ok(Self::Cpu),
            other => Err(format!("unknown device {other:?} (auto, gpu or cpu)")),
        }
    }
}

/// A wgpu device and queue with what the renderer needs to know of them.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, type and backend.
    pub info: wgpu::AdapterInfo,
    /// The limits the device was created with.
    pub limits: wgpu::Limits,
    /// The first fault the device reported by itself (lost, or an error
    /// outside any error scope).
    fault: Arc<Mutex<Option<String>>>,
    pipelines: OnceLock<Result<Arc<Pipelines>, GpuError>>,
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuContext")
            .field("info", &self.info)
            .finish_non_exhaustive()
    }
}

/// True for an adapter that is a real GPU (not a CPU rasteriser).
#[must_use]
pub fn is_hardware(info: &wgpu::AdapterInfo) -> bool {
    matches!(
        info.device_type,
        wgpu::DeviceType::DiscreteGpu | wgpu::DeviceType::IntegratedGpu | wgpu::DeviceType::VirtualGpu
    )
}

impl GpuContext {
    /// A device of our own: with `Auto` a hardware adapter only, with
    /// `Gpu` the best adapter there is (hardware first). `Cpu` is an error
    /// here (the caller renders on the CPU).
    pub fn new(choice: DeviceChoice) -> Result<Self, GpuError> {
        if choice == DeviceChoice::Cpu {
            return Err(GpuError::NoAdapter("the CPU path was chosen".into()));
        }
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        // Hardware first, then Vulkan before GL (compute is first-class there).
        adapters.sort_by_key(|a| {
            let info = a.get_info();
            (!is_hardware(&info), info.backend != wgpu::Backend::Vulkan)
        });
        let names: Vec<String> = adapters
            .iter()
            .map(|a| {
                let i = a.get_info();
                format!("{} ({:?}, {:?})", i.name, i.device_type, i.backend)
            })
            .collect();
        let adapter = adapters
            .into_iter()
            .find(|a| choice == DeviceChoice::Gpu || is_hardware(&a.get_info()))
            .ok_or_else(|| {
                GpuError::NoAdapter(if names.is_empty() {
                    "no GPU adapter found".into()
                } else {
                    format!("no hardware GPU adapter (found {})", names.join(", "))
                })
            })?;
        let limits = adapter.limits();
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("lensbench compute"),
            required_limits: limits.clone(),
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&descriptor)).map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Self::from_device(device, queue, adapter.get_info()))
    }

    /// Wraps an existing device (eframe's, so the viewport needs no
    /// read-back). Installs handlers that record faults instead of
    /// panicking.
    #[must_use]
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> Self {
        let fault = Arc::new(Mutex::new(None));
        let (lost, uncaptured) = (Arc::clone(&fault), Arc::clone(&fault));
        device.set_device_lost_callback(move |reason, message| {
            record(&lost, format!("GPU device lost ({reason:?}): {message}"));
        });
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            record(&uncaptured, format!("GPU error: {error}"));
        }));
        let limits = device.limits();
        Self {
            device,
            queue,
            info,
            limits,
            fault,
            pipelines: OnceLock::new(),
        }
    }

    /// True for a software adapter (lavapipe, llvmpipe, WARP).
    #[must_use]
    pub fn is_software(&self) -> bool {
        !is_hardware(&self.info)
    }

    /// "GPU: name (backend)" for status lines.
    #[must_use]
    pub fn label(&self) -> String {
        let kind = if self.is_software() { "GPU (software)" } else { "GPU" };
        format!("{kind}: {} ({:?})", self.info.name, self.info.backend)
    }

    /// The compute pipelines, built on first use (shader compilation).
    pub fn pipelines(&self) -> Result<Arc<Pipelines>, GpuError> {
        self.pipelines
            .get_or_init(|| Pipelines::new(self).map(Arc::new))
            .clone()
    }

    /// Err once the device has reported a fault by itself.
    pub fn check(&self) -> Result<(), GpuError> {
        match self.fault.lock().ok().and_then(|f| f.clone()) {
            Some(message) => Err(GpuError::Device(message)),
            None => Ok(()),
        }
    }

    /// Runs `work` inside validation and out-of-memory error scopes and
    /// returns what it made, or the first error either scope caught.
    pub fn scoped<T>(&self, work: impl FnOnce() -> T) -> Result<T, GpuError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = work();
        let v = pollster::block_on(validation.pop());
        let o = pollster::block_on(oom.pop());
        if let Some(e) = o {
            return Err(GpuError::OutOfMemory(e.to_string()));
        }
        if let Some(e) = v {
            return Err(GpuError::Device(e.to_string()));
        }
        self.check()?;
        Ok(value)
    }

    /// Waits until the queue has finished everything submitted.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(e.to_string()))?;
        self.check()
    }

    /// The largest storage buffer one binding may hold, bytes.
    #[must_use]
    pub fn max_binding_bytes(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }
}

fn record(slot: &Mutex<Option<String>>, message: String) {
    if let Ok(mut f) = slot.lock()
        && f.is_none()
    {
        *f = Some(message);
    }
}
