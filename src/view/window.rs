//! Opening the window: a winit window, a wgpu surface on it, and the device of an
//! adapter that can present to it (the same device then traces).

use crate::gpu::GpuContext;
use anyhow::Context as _;
use std::sync::Arc;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// Open a window of `width` x `height` physical pixels, its surface, and the device
/// that shows it (honouring `WGPU_BACKEND`, `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF` and
/// `STRAHL_SHADER_DIR`). The device lives as long as the program.
pub fn open(
    el: &ActiveEventLoop,
    width: u32,
    height: u32,
) -> anyhow::Result<(Arc<Window>, &'static GpuContext, wgpu::Surface<'static>)> {
    let attributes = Window::default_attributes()
        .with_title("strahl view")
        .with_inner_size(winit::dpi::PhysicalSize::new(width, height));
    let window = Arc::new(
        el.create_window(attributes)
            .context("cannot open a window")?,
    );
    // Keys reach the window even without a window manager (Xvfb).
    window.focus_window();
    let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
    let mut desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
        el.owned_display_handle(),
    ));
    desc.backends = backends;
    desc.flags = crate::gpu::instance_flags(desc.flags);
    let instance = wgpu::Instance::new(desc);
    let surface = instance
        .create_surface(window.clone())
        .context("cannot create a wgpu surface for the window")?;
    let adapter =
        match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) => pollster::block_on(instance.enumerate_adapters(backends))
                .into_iter()
                .find(|a| {
                    a.get_info()
                        .name
                        .to_lowercase()
                        .contains(&wanted.to_lowercase())
                        && a.is_surface_supported(&surface)
                })
                .with_context(|| {
                    format!("no adapter matching WGPU_ADAPTER_NAME={wanted:?} can show the window")
                })?,
            Err(_) => pollster::block_on(
                instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::from_env()
                        .unwrap_or(wgpu::PowerPreference::HighPerformance),
                    compatible_surface: Some(&surface),
                    ..Default::default()
                }),
            )
            .context("no GPU adapter can show the window")?,
        };
    let shaders = crate::gpu::shaders::ShaderDir::from_env()?;
    let ctx: &'static GpuContext = Box::leak(Box::new(GpuContext::from_adapter(adapter, shaders)?));
    Ok((window, ctx, surface))
}
