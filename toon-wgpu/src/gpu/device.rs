//! Opening an adapter and a device without a window or display.

use std::sync::OnceLock;

use super::error::{error_chain, GpuError};

/// Optional features that toon modules may use; requested only where the adapter has
/// them, so that opening a device never fails on a smaller adapter.
const WANTED_FEATURES: wgpu::Features = wgpu::Features::SHADER_F16
    .union(wgpu::Features::FLOAT32_FILTERABLE)
    .union(wgpu::Features::ADDRESS_MODE_CLAMP_TO_BORDER)
    .union(wgpu::Features::DEPTH_CLIP_CONTROL);

/// The environment variable that turns "no GPU" from a skipped test into a failure.
pub const REQUIRE_GPU_VAR: &str = "TOON_REQUIRE_GPU";

/// An adapter with its device and queue.
///
/// Cloning is cheap (the wgpu handles are reference counted) and clones share the one
/// device, which is how tests share a device instead of opening one each.
#[derive(Clone, Debug)]
pub struct Gpu {
    adapter: wgpu::Adapter,
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
}

impl Gpu {
    /// Opens the best adapter with no surface: Vulkan first, GL if Vulkan has none.
    ///
    /// Software adapters (lavapipe, llvmpipe) are accepted, because they are what CI
    /// and machines without a GPU have. `WGPU_BACKEND` (e.g. `gl`) overrides the order.
    /// The device gets all of the adapter's limits, and of the optional features toon
    /// modules may use (f16, float32 filtering, clamp-to-border, depth-clip control)
    /// those the adapter has.
    pub fn new() -> Result<Gpu, GpuError> {
        let order = match wgpu::Backends::from_env() {
            Some(backends) => vec![backends],
            None => vec![wgpu::Backends::VULKAN, wgpu::Backends::GL],
        };
        let mut tried = Vec::new();
        for backends in order {
            match request_adapter(backends) {
                Ok(adapter) => return open_device(adapter),
                Err(why) => tried.push(format!("{backends:?}: {why}")),
            }
        }
        Err(GpuError::NoAdapter {
            tried: tried.join("; "),
        })
    }

    /// Which adapter, driver and backend this is, e.g. to report with timings or to
    /// recognise a software rasterizer.
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// The adapter the device was opened on.
    pub fn adapter(&self) -> &wgpu::Adapter {
        &self.adapter
    }

    /// The device, for callers that build their own pipelines.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The device's queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }
}

fn request_adapter(backends: wgpu::Backends) -> Result<wgpu::Adapter, String> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle().with_env();
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    let options = wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        ..Default::default()
    };
    pollster::block_on(instance.request_adapter(&options)).map_err(|e| error_chain(&e))
}

fn open_device(adapter: wgpu::Adapter) -> Result<Gpu, GpuError> {
    let info = adapter.get_info();
    let desc = wgpu::DeviceDescriptor {
        label: Some("toon"),
        required_features: adapter.features() & WANTED_FEATURES,
        required_limits: adapter.limits(),
        ..Default::default()
    };
    let (device, queue) =
        pollster::block_on(adapter.request_device(&desc)).map_err(|e| GpuError::RequestDevice {
            adapter: info.name.clone(),
            message: error_chain(&e),
        })?;
    Ok(Gpu {
        adapter,
        device,
        queue,
        info,
    })
}

/// The GPU for a test, shared by all tests of the process; `None` means "skip".
///
/// Every GPU test in the workspace calls this so that one policy decides what a
/// missing adapter means: with `TOON_REQUIRE_GPU=1` (set by the test script) it is a
/// failure and this panics with the reason and what to install; without it the test
/// prints a notice and should return early. The device is opened once per process
/// because opening a Vulkan instance is the slow part of a short GPU test.
pub fn test_gpu() -> Option<Gpu> {
    static SHARED: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match SHARED.get_or_init(|| Gpu::new().map_err(|e| e.to_string())) {
        Ok(gpu) => Some(gpu.clone()),
        Err(why) if gpu_required() => {
            panic!("{REQUIRE_GPU_VAR}=1 is set, so this GPU test may not be skipped: {why}")
        }
        Err(why) => {
            eprintln!("skipping GPU test ({REQUIRE_GPU_VAR}=1 makes this a failure): {why}");
            None
        }
    }
}

fn gpu_required() -> bool {
    std::env::var(REQUIRE_GPU_VAR).is_ok_and(|value| value.trim() == "1")
}
