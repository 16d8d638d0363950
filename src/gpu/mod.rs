//! The GPU path on wgpu: the device, and one module per compute stage (same names as
//! the WGSL files and the CPU twins).

pub mod pipeline;
pub mod reconstruct;
pub mod renderer;
pub mod shaders;
pub mod trace;

use crate::error::{Error, Result};
pub use renderer::GpuRenderer;

/// A wgpu device with the adapter's own limits.
pub struct GpuContext {
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is.
    pub info: wgpu::AdapterInfo,
}

/// The instance, honouring `WGPU_BACKEND` (and wgpu's other environment variables).
fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// Every adapter the instance finds (honouring `WGPU_BACKEND`).
pub fn adapters() -> Vec<wgpu::AdapterInfo> {
    let instance = instance();
    let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
    pollster::block_on(instance.enumerate_adapters(backends))
        .iter()
        .map(|a| a.get_info())
        .collect()
}

/// One line describing an adapter: name, backend, type.
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

impl GpuContext {
    /// Open the adapter named by `WGPU_ADAPTER_NAME` (a case-insensitive substring), or
    /// the default one, with the adapter's own limits.
    pub fn new() -> Result<Self> {
        let instance = instance();
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) => {
                let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
                let all = pollster::block_on(instance.enumerate_adapters(backends));
                let names: Vec<String> = all.iter().map(|a| a.get_info().name).collect();
                all.into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&wanted.to_lowercase()))
                    .ok_or_else(|| {
                        Error::Gpu(format!(
                            "no adapter matches WGPU_ADAPTER_NAME={wanted:?} (found: {})",
                            if names.is_empty() { "none".to_string() } else { names.join(", ") }
                        ))
                    })?
            }
            Err(_) => pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance),
                ..Default::default()
            }))
            .map_err(|e| Error::Gpu(format!("no GPU adapter found ({e})")))?,
        };
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("strahl"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| Error::Gpu(format!("{}: cannot open the device: {e}", info.name)))?;
        Ok(Self {
            adapter,
            device,
            queue,
            info,
        })
    }

    /// Largest storage buffer binding, in bytes.
    pub fn max_binding(&self) -> u64 {
        (self.device.limits().max_storage_buffer_binding_size as u64).min(self.device.limits().max_buffer_size)
    }
}
