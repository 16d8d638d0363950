//! The GPU path on wgpu: the device, and one module per compute stage (same names as
//! the WGSL files and the CPU twins).

pub mod disk_cache;
mod forms;
pub mod geometry;
pub mod pipeline;
pub mod quick_compile;
pub mod reconstruct;
pub mod renderer;
mod rules;
pub mod sample_words;
pub mod shaders;
pub mod specialise;
pub mod split;
pub mod trace;
pub mod wavefront;

pub use rules::{
    flat_quads_suit, geometry_textures_suit, instance_lists_suit, packets_fit, reads_storage_textures,
    wavefront_suits,
};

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
    /// The stages' pipelines for each set of features, compiled on first use.
    pipelines: std::sync::Mutex<PipelineCache>,
    /// Shaders read at run time instead of the built-in ones (`STRAHL_SHADER_DIR`).
    shader_dir: Option<shaders::ShaderDir>,
    /// Whether scenes that allow it are traced with row packets (shared/rows.wgsl).
    packets: bool,
    /// Whether flat scenes with mesh instances take the row packets (see
    /// [`GpuContext::instance_lists`]).
    instance_lists: bool,
    /// Whether the trace stage reads the geometry arrays from textures (see
    /// [`GpuContext::geometry_textures`]).
    geometry_textures: bool,
    /// Which scenes the row packets trace in the wavefront form where they trace one
    /// pixel per lane (see [`GpuContext::wavefront`]).
    wavefront: wavefront::WaveUse,
    /// Whether flat scenes that fit them take the row packets' quads (see
    /// [`GpuContext::with_flat_quads`]).
    flat_quads: bool,
    /// The pipeline cache kept on disk, where the device has one.
    disk_cache: Option<disk_cache::DiskCache>,
}

/// Compiled pipelines by the features and buffer split they were specialised to.
type PipelineCache = std::collections::HashMap<
    (crate::frame::Features, split::SplitLayout),
    std::sync::Arc<Pipelines>,
>;

/// The compiled pipelines of every stage.
pub struct Pipelines {
    /// `shaders/trace.wgsl` (in the wavefront form its first kernel, `main_hits`).
    pub trace: pipeline::StagePipeline,
    /// In the wavefront form, its second kernel (`main_shade`).
    pub shade: Option<pipeline::StagePipeline>,
    /// `shaders/reconstruct.wgsl`.
    pub reconstruct: pipeline::StagePipeline,
}

/// The backends to try: `WGPU_BACKEND` when set, else the primary ones (Vulkan, Metal,
/// DX12), then GL when those find nothing.
fn backend_choices() -> Vec<wgpu::Backends> {
    match wgpu::Backends::from_env() {
        Some(b) => vec![b],
        None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL],
    }
}

fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = backends;
    desc.flags = instance_flags(desc.flags);
    wgpu::Instance::new(desc)
}

/// wgpu's instance flags (its defaults and environment, `flags`) without
/// `VALIDATION_INDIRECT_CALL`, unless `WGPU_VALIDATION_INDIRECT_CALL=1` asks for it. That
/// check builds pipelines when a device is created and runs one more compute pass before
/// each indirect dispatch, to clamp counts a shader wrote; the only indirect dispatch here
/// is the wavefront's shade kernel, whose count `main_hits` bounds by the rows of the
/// tile and whose rows past the queue's end do nothing (`WaveBuffers`). On lavapipe the
/// check cost a compile on every cold start (0.03 to 0.1 s; docs/performance.md).
pub fn instance_flags(flags: wgpu::InstanceFlags) -> wgpu::InstanceFlags {
    let asked = std::env::var("WGPU_VALIDATION_INDIRECT_CALL").is_ok_and(|v| v.trim() == "1");
    if asked {
        flags | wgpu::InstanceFlags::VALIDATION_INDIRECT_CALL
    } else {
        flags - wgpu::InstanceFlags::VALIDATION_INDIRECT_CALL
    }
}

/// Every adapter found (honouring `WGPU_BACKEND`), with the instance that found it.
fn all_adapters() -> Vec<wgpu::Adapter> {
    for backends in backend_choices() {
        let found = pollster::block_on(instance(backends).enumerate_adapters(backends));
        if !found.is_empty() {
            return found;
        }
    }
    Vec::new()
}

/// Every adapter wgpu finds (honouring `WGPU_BACKEND`).
pub fn adapters() -> Vec<wgpu::AdapterInfo> {
    all_adapters().iter().map(|a| a.get_info()).collect()
}

/// One line describing an adapter: name, backend, type and driver version.
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    let mut s = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
    // The driver's version matters: lavapipe's speed changes a lot between Mesa releases.
    if !info.driver_info.is_empty() {
        s += &format!(" [{}]", info.driver_info);
    }
    if info.name.starts_with("llvmpipe") && quick_compile::in_effect() {
        s += &format!(
            ", unoptimised shaders ({}={})",
            quick_compile::VARIABLE,
            quick_compile::NO_OPT
        );
    }
    s
}

impl GpuContext {
    /// Open the adapter named by `WGPU_ADAPTER_NAME` (a case-insensitive substring), or
    /// the default one, with the adapter's own limits; with `STRAHL_SHADER_DIR` set, its
    /// pipelines use the shaders in that directory.
    pub fn new() -> Result<Self> {
        Self::open(shaders::ShaderDir::from_env()?)
    }

    /// [`new`](Self::new), with the pipelines built from the shaders in `shader_dir`
    /// (`None`: the built-in ones) whatever `STRAHL_SHADER_DIR` says.
    pub fn open(shader_dir: Option<shaders::ShaderDir>) -> Result<Self> {
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) => {
                let all = all_adapters();
                let names: Vec<String> = all.iter().map(|a| a.get_info().name).collect();
                all.into_iter()
                    .find(|a| {
                        a.get_info()
                            .name
                            .to_lowercase()
                            .contains(&wanted.to_lowercase())
                    })
                    .ok_or_else(|| {
                        Error::Gpu(format!(
                            "no adapter matches WGPU_ADAPTER_NAME={wanted:?} (found: {})",
                            if names.is_empty() {
                                "none".to_string()
                            } else {
                                names.join(", ")
                            }
                        ))
                    })?
            }
            Err(_) => {
                let options = wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::from_env()
                        .unwrap_or(wgpu::PowerPreference::HighPerformance),
                    ..Default::default()
                };
                let mut found = None;
                let mut last_error = String::from("no backend available");
                for backends in backend_choices() {
                    match pollster::block_on(instance(backends).request_adapter(&options)) {
                        Ok(a) => {
                            found = Some(a);
                            break;
                        }
                        Err(e) => last_error = e.to_string(),
                    }
                }
                found.ok_or_else(|| Error::Gpu(format!("no GPU adapter found ({last_error})")))?
            }
        };
        Self::from_adapter(adapter, shader_dir)
    }

    /// Open the device of an adapter found elsewhere (the viewer's, compatible with its
    /// window), with the adapter's own limits.
    pub fn from_adapter(
        adapter: wgpu::Adapter,
        shader_dir: Option<shaders::ShaderDir>,
    ) -> Result<Self> {
        let info = adapter.get_info();
        let subgroups = adapter.features() & wgpu::Features::SUBGROUP;
        let packets = !subgroups.is_empty()
            && packets_fit(info.subgroup_min_size, info.subgroup_max_size)
            && std::env::var("STRAHL_PACKETS").map_or(true, |v| v.trim() != "0");
        let cache_feature = adapter.features() & wgpu::Features::PIPELINE_CACHE;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("strahl"),
            required_features: subgroups | cache_feature,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| Error::Gpu(format!("{}: cannot open the device: {e}", info.name)))?;
        let instance_lists = instance_lists_suit(info.device_type);
        let geometry_textures =
            geometry_textures_suit(info.device_type) && reads_storage_textures(&adapter);
        let wavefront = wavefront_suits(info.device_type);
        let flat_quads = flat_quads_suit();
        let disk_cache = disk_cache::directory()
            .and_then(|dir| disk_cache::DiskCache::open(&adapter, &device, &dir));
        Ok(Self {
            adapter,
            device,
            queue,
            info,
            pipelines: Default::default(),
            shader_dir,
            packets,
            instance_lists,
            geometry_textures,
            wavefront,
            flat_quads,
            disk_cache,
        })
    }

    /// Whether one-mesh scenes without secondary rays are traced with row packets: the 8
    /// lanes of a subgroup walking the BVH together (shared/rows.wgsl). On where the
    /// device has subgroups of exactly 8 lanes (lavapipe at its default 256 bits), unless
    /// `STRAHL_PACKETS=0`.
    pub fn packets(&self) -> bool {
        self.packets
    }

    /// This context with the row packets off: every lane walks alone (for comparisons).
    pub fn without_packets(mut self) -> Self {
        self.packets = false;
        self.pipelines = Default::default();
        self
    }

    /// Whether flat scenes with mesh instances take the row packets
    /// ([`instance_lists_suit`]); elsewhere each lane walks their top level alone.
    pub fn instance_lists(&self) -> bool {
        self.instance_lists
    }

    /// Whether the trace stage reads the geometry arrays from textures
    /// ([`geometry_textures_suit`]) where they fit one.
    pub fn geometry_textures(&self) -> bool {
        self.geometry_textures
    }

    /// Whether the reconstruction stage reads the samples from a texture
    /// ([`sample_words`]) for a scene with `features`: with the geometry textures,
    /// where the stage runs.
    pub fn samples_from_texture(&self, features: &crate::frame::Features) -> bool {
        self.geometry_textures && !features.film_in_trace
    }

    /// How a scene's geometry arrays are bound on this device: cut into chunks that fit
    /// one binding, and in textures where [`Self::geometry_textures`] says so. The
    /// pipelines are compiled for this layout, so whoever compiles them ahead of a
    /// renderer (`strahl bench`) must take the same.
    pub fn split_for(&self, buffers: &crate::buffers::SceneBuffers) -> split::SplitLayout {
        let split = split::SplitLayout::for_buffers(buffers, self.max_binding());
        if !self.geometry_textures {
            return split;
        }
        let rows = self.device.limits().max_texture_dimension_2d;
        split.with_textures(split::SplitLayout::lengths(buffers), rows)
    }

    /// This context with the geometry textures on or off (for comparisons).
    pub fn with_geometry_textures(mut self, on: bool) -> Self {
        self.geometry_textures = on;
        self.pipelines = Default::default();
        self
    }

    /// The pipeline cache kept on disk, where there is one (see `disk_cache`).
    pub fn disk_cache(&self) -> Option<&disk_cache::DiskCache> {
        self.disk_cache.as_ref()
    }

    /// This context with its pipeline cache kept in `dir` (`None`: no cache on disk)
    /// instead of where `STRAHL_PIPELINE_CACHE` says.
    pub fn with_pipeline_cache_in(mut self, dir: Option<&std::path::Path>) -> Self {
        self.disk_cache =
            dir.and_then(|d| disk_cache::DiskCache::open(&self.adapter, &self.device, d));
        self.pipelines = Default::default();
        self
    }

    /// The directory the pipelines' shaders come from, when not the built-in ones.
    pub fn shader_dir(&self) -> Option<&shaders::ShaderDir> {
        self.shader_dir.as_ref()
    }

    /// The stages' pipelines specialised to `features` (compiled once per device and
    /// features; lavapipe compiles with LLVM on the first dispatch).
    pub fn pipelines(
        &self,
        features: &crate::frame::Features,
        split: &split::SplitLayout,
    ) -> Result<std::sync::Arc<Pipelines>> {
        let mut cache = self.pipelines.lock().expect("not poisoned");
        if let Some(p) = cache.get(&(*features, *split)) {
            return Ok(p.clone());
        }
        let form = self.form_for(features);
        log::debug!("compiling the pipelines for {features:?} ({form:?})");
        let constants = features.walked_flat(form.packets()).constants();
        let dir = self.shader_dir();
        let device = (&self.device, self.disk_cache.as_ref().map(|c| c.cache()));
        let (trace, shade) =
            trace::pipelines(device, &constants, (split, features.task_stack), form, dir)
                .map_err(Error::Gpu)?;
        let compiled = std::sync::Arc::new(Pipelines {
            trace,
            shade,
            reconstruct: reconstruct::pipeline(
                device,
                &[
                    &constants[..],
                    &[(
                        sample_words::OVERRIDE,
                        f64::from(u8::from(self.samples_from_texture(features))),
                    )],
                ]
                .concat(),
                dir,
            )
            .map_err(Error::Gpu)?,
        });
        if let Some(c) = &self.disk_cache {
            if let Err(e) = c.save() {
                log::warn!("{}: the pipeline cache was not saved: {e}", c.path().display());
            }
        }
        cache.insert((*features, *split), compiled.clone());
        Ok(compiled)
    }

    /// How many sets of pipelines this context has compiled (one per scene features and
    /// layout it was asked for).
    pub fn compiled_pipelines(&self) -> usize {
        self.pipelines.lock().expect("not poisoned").len()
    }

    /// Largest storage buffer binding, in bytes: the device's limit, or less when
    /// `STRAHL_MAX_BINDING_MIB` asks for less (to try out how a scene fits smaller GPUs).
    pub fn max_binding(&self) -> u64 {
        let cap = binding_cap().ok().flatten().unwrap_or(u64::MAX);
        self.device_max_binding().min(cap)
    }

    /// The device's own storage binding limit, in bytes.
    fn device_max_binding(&self) -> u64 {
        let limits = self.device.limits();
        limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size)
    }
}

/// The binding cap `STRAHL_MAX_BINDING_MIB` asks for, in bytes (`None` when unset), or
/// why its value is not a whole number of MiB from 0 to 1048576.
pub fn binding_cap() -> std::result::Result<Option<u64>, String> {
    let Ok(value) = std::env::var("STRAHL_MAX_BINDING_MIB") else {
        return Ok(None);
    };
    match value.trim().parse::<u64>() {
        Ok(mib @ 0..=1_048_576) => Ok(Some(mib << 20)),
        _ => Err(format!(
            "STRAHL_MAX_BINDING_MIB={value:?} is not a whole number of MiB from 0 to 1048576"
        )),
    }
}

/// Why `WGPU_BACKEND`, when set, is not a comma list of backends wgpu knows (wgpu itself
/// would ignore unknown names and report that no adapter was found).
pub fn check_backend_env() -> std::result::Result<(), String> {
    const KNOWN: [&str; 11] = [
        "vulkan", "vk", "dx12", "d3d12", "metal", "mtl", "opengl", "gles", "gl", "webgpu", "noop",
    ];
    let Ok(value) = std::env::var("WGPU_BACKEND") else {
        return Ok(());
    };
    let lower = value.to_lowercase();
    match lower.split(',').map(str::trim).find(|b| !KNOWN.contains(b)) {
        None => Ok(()),
        Some(bad) => Err(format!(
            "WGPU_BACKEND={value:?}: unknown backend `{bad}` (use vulkan, metal, dx12, gl, webgpu or noop, comma-separated)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use wgpu::DeviceType::{Cpu, DiscreteGpu, IntegratedGpu};

    #[test]
    fn instances_check_no_indirect_call_unless_asked() {
        use wgpu::InstanceFlags as F;
        if std::env::var_os("WGPU_VALIDATION_INDIRECT_CALL").is_some() {
            return; // decided by the variable
        }
        let flags = super::instance_flags(F::VALIDATION | F::VALIDATION_INDIRECT_CALL);
        assert_eq!(flags, F::VALIDATION);
        assert_eq!(super::instance_flags(F::empty()), F::empty());
    }

    #[test]
    fn instance_lists_suit_lavapipe_only() {
        if std::env::var_os("STRAHL_INSTANCE_LISTS").is_some() {
            return; // decided by the variable, not the device
        }
        use super::instance_lists_suit as suit;
        assert!(suit(Cpu));
        assert!(!suit(DiscreteGpu));
        assert!(!suit(IntegratedGpu));
    }

    #[test]
    fn the_wavefront_suits_heavy_shading_on_lavapipe_only() {
        if std::env::var_os("STRAHL_WAVEFRONT").is_some() {
            return; // decided by the variable, not the driver
        }
        use super::wavefront::WaveUse;
        use super::wavefront_suits as suit;
        assert_eq!(suit(Cpu), WaveUse::HeavyShading);
        assert_eq!(suit(DiscreteGpu), WaveUse::None);
        assert_eq!(suit(IntegratedGpu), WaveUse::None);
        let with = |ray_tree, textures, bump| crate::frame::Features {
            ray_tree,
            textures,
            bump,
            ..crate::frame::Features::all(0, 0)
        };
        let some = WaveUse::HeavyShading;
        assert!(some.takes(&with(true, true, false)) && some.takes(&with(false, false, true)));
        assert!(!some.takes(&with(true, false, false)) && !some.takes(&with(false, true, false)));
        assert!(WaveUse::All.takes(&with(false, false, false)));
        assert!(!WaveUse::None.takes(&with(true, true, true)));
    }

    #[test]
    fn geometry_textures_suit_lavapipe_only() {
        if std::env::var_os("STRAHL_GEOMETRY_TEXTURES").is_some() {
            return; // decided by the variable, not the device
        }
        use super::geometry_textures_suit as suit;
        assert!(suit(Cpu));
        assert!(!suit(IntegratedGpu) && !suit(DiscreteGpu));
    }
}
