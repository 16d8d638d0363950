//! Rendering a [`Scene`] in memory: a [`Renderer`] on a chosen [`Backend`], with progress
//! as a callback and cancellation through a [`Cancel`] token.

use super::Scene;
use super::image::Image;
use crate::buffers::AccelOptions;
use crate::cpu::Traversal;
use crate::error::Result;
use crate::gpu::GpuContext;
use crate::render::{SceneWatch, render_scene_watched};
use crate::tile::RenderOptions as Tiling;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Where a [`Renderer`] traces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// A GPU when one works, else the CPU twin (what `strahl render` does by default;
    /// on a software Vulkan driver such as lavapipe the CPU twin, which is faster there).
    #[default]
    Auto,
    /// A GPU, or an error when none can be used.
    Gpu,
    /// The CPU twin of the GPU stages: the same algorithm over the same buffers.
    Cpu,
}

/// A token that stops a render between tiles: clone it, hand one copy to
/// [`RenderOptions::cancel`], call [`Cancel::cancel`] on another (from any thread).
#[derive(Clone, Debug, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A token not yet cancelled.
    pub fn new() -> Self {
        Self::default()
    }

    /// Ask every render holding this token to stop; they return [`crate::Error::Cancelled`].
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`cancel`](Self::cancel) was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// How to render besides the scene's own settings.
#[derive(Default)]
pub struct RenderOptions<'a> {
    /// Also compute the depth, normal and albedo AOVs of the first hits.
    pub aovs: bool,
    /// Called with the fraction of samples done (0 to 1) as tiles finish.
    pub progress: Option<&'a mut dyn FnMut(f64)>,
    /// Stops the render between tiles when cancelled.
    pub cancel: Option<Cancel>,
}

/// Renders scenes on one backend; the GPU device is opened once and reused.
pub struct Renderer {
    gpu: Option<GpuContext>,
}

impl Renderer {
    /// A renderer on `backend`. [`Backend::Gpu`] fails without a usable GPU;
    /// [`Backend::Auto`] falls back to the CPU with a warning on standard error.
    pub fn new(backend: Backend) -> Result<Self> {
        let choice = match backend {
            Backend::Auto => crate::job::BackendChoice::Auto,
            Backend::Gpu => crate::job::BackendChoice::Gpu,
            Backend::Cpu => crate::job::BackendChoice::Cpu,
        };
        Ok(Self {
            gpu: choice.open_gpu()?,
        })
    }

    /// The device it renders on, in words (the adapter's name, or the CPU).
    pub fn device(&self) -> String {
        match &self.gpu {
            Some(ctx) => crate::gpu::describe(&ctx.info),
            None => format!("CPU ({} threads)", rayon::current_num_threads()),
        }
    }

    /// Whether it renders on a GPU (rather than the CPU twin).
    pub fn is_gpu(&self) -> bool {
        self.gpu.is_some()
    }

    /// Render the whole scene at its size and sampling.
    pub fn render(&self, scene: &Scene) -> Result<Image> {
        self.render_with(scene, RenderOptions::default())
    }

    /// [`render`](Self::render) with AOVs, progress or cancellation.
    pub fn render_with(&self, scene: &Scene, options: RenderOptions) -> Result<Image> {
        let scene = &scene.inner;
        let mut tiling = Tiling::default();
        let watched = options.progress.is_some() || options.cancel.is_some();
        let cpu_like = self
            .gpu
            .as_ref()
            .is_none_or(|g| g.info.device_type == wgpu::DeviceType::Cpu);
        if watched && cpu_like {
            // Small tiles on the CPU and lavapipe, so progress moves and a cancel is seen
            // within a fraction of a second (the image does not change).
            let batch = tiling.batch_spp.min(scene.sampling.spp.max(1));
            tiling.tile_size = crate::tile::progress_tile(batch);
        }
        let total = (scene.image.width as u64 * scene.image.height as u64)
            .saturating_mul(scene.sampling.spp as u64)
            .max(1) as f64;
        let mut report = options.progress;
        let mut done = 0u64;
        let mut progress = |n: u64| {
            done += n;
            if let Some(report) = report.as_mut() {
                report((done as f64 / total).min(1.0));
            }
        };
        let cancel = options.cancel;
        let stop = || cancel.as_ref().is_some_and(Cancel::is_cancelled);
        let backend = match &self.gpu {
            Some(ctx) => crate::render::Backend::Gpu(ctx),
            None => crate::render::Backend::Cpu(Traversal::Bvh),
        };
        let watch = SceneWatch {
            aovs: options.aovs,
            progress: &mut progress,
            stop: &stop,
        };
        let (film, _, _) =
            render_scene_watched(scene, &AccelOptions::default(), backend, &tiling, watch)?;
        Ok(Image::from_film(
            scene.image.width,
            scene.image.height,
            film,
        ))
    }
}
