//! Progressive refinement: sample passes over the whole film through the same trace
//! and reconstruction stages as `strahl render` (same frame, sampler, filter, seed), on
//! the GPU or the CPU twin, restarted whenever the camera, the settings or the size
//! change.

use crate::buffers::{AccelOptions, SceneBuffers};
use crate::cpu::{DispatchCounts, Traversal};
use crate::film::{FilterKind, SamplerKind, SamplingSettings};
use crate::gpu::{GpuContext, GpuRenderer};
use crate::output::{Aovs, ImageWriter, OutputSpec};
use crate::cpu::CpuRenderer;
use crate::frame::Frame;
use crate::tile::{Film, RenderOptions, TileRenderer, Window, batches, filter_reach};
use crate::scene::{Camera, Scene};
use std::path::Path;
use std::time::{Duration, Instant};

/// Time one frame's sample pass aims at, so that the window stays responsive.
const FRAME_BUDGET: Duration = Duration::from_millis(100);
/// Time a one-sample frame may take while the camera moves (the film shrinks to keep it).
const MOVING_BUDGET: Duration = Duration::from_millis(50);
/// The filter radii `R` steps through.
pub const RADII: [f32; 5] = [0.5, 1.0, 1.5, 2.0, 3.0];
/// The largest `max_depth` that `M` steps to before going back to 0.
pub const MAX_DEPTH_CYCLE: u32 = 8;

/// What the window shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shown {
    /// The rendered image.
    Image,
    /// The depth AOV (inverse depth, the nearest point white).
    Depth,
    /// The normal AOV (0.5 + n / 2).
    Normal,
    /// The albedo AOV.
    Albedo,
}

impl Shown {
    /// The next in the cycle of `V`.
    pub fn next(self) -> Self {
        match self {
            Shown::Image => Shown::Depth,
            Shown::Depth => Shown::Normal,
            Shown::Normal => Shown::Albedo,
            Shown::Albedo => Shown::Image,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Shown::Image => "image",
            Shown::Depth => "depth",
            Shown::Normal => "normal",
            Shown::Albedo => "albedo",
        }
    }
}

/// The settings the keys change: sampling, depth bound and what is shown.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Sampler, filter, radius, seed; `spp` is the number refinement stops at.
    pub sampling: SamplingSettings,
    /// Bound on the ray tree's depth.
    pub max_depth: u32,
    /// What the window shows.
    pub shown: Shown,
}

impl Settings {
    /// The scene's settings, refining to `spp` samples per pixel.
    pub fn of(scene: &Scene, spp: u32) -> Self {
        Self {
            sampling: SamplingSettings {
                spp,
                ..scene.sampling.clone()
            },
            max_depth: scene.image.max_depth,
            shown: Shown::Image,
        }
    }

    /// The next sampler.
    pub fn next_sampler(&mut self) {
        let names = SamplerKind::NAMES;
        let at = names
            .iter()
            .position(|n| *n == self.sampling.sampler.name())
            .unwrap_or(0);
        let next = names[(at + 1) % names.len()];
        self.sampling.sampler = SamplerKind::from_name(next).expect("a listed name");
    }

    /// The next filter.
    pub fn next_filter(&mut self) {
        let names = FilterKind::NAMES;
        let at = names
            .iter()
            .position(|n| *n == self.sampling.filter.name())
            .unwrap_or(0);
        let next = names[(at + 1) % names.len()];
        self.sampling.filter = FilterKind::from_name(next).expect("a listed name");
    }

    /// The next radius of [`RADII`] above the current one (the smallest after the last).
    pub fn next_radius(&mut self) {
        self.sampling.radius = RADII
            .iter()
            .copied()
            .find(|&r| r > self.sampling.radius + 1e-3)
            .unwrap_or(RADII[0]);
    }

    /// The next `max_depth`, back to 0 after [`MAX_DEPTH_CYCLE`].
    pub fn next_max_depth(&mut self) {
        self.max_depth = if self.max_depth >= MAX_DEPTH_CYCLE {
            0
        } else {
            self.max_depth + 1
        };
    }

    /// A one-line summary for the title bar.
    pub fn line(&self) -> String {
        format!(
            "{} / {} r{} / depth {} / {}",
            self.sampling.sampler.name(),
            self.sampling.filter.name(),
            self.sampling.radius,
            self.max_depth,
            self.shown.name()
        )
    }
}

/// Where the passes run.
#[derive(Clone, Copy)]
pub enum Tracer {
    /// On the GPU that also shows the window.
    Gpu(&'static GpuContext),
    /// On the CPU twin.
    Cpu,
}

/// One refinement: a frame at one size and camera, and the film it fills.
struct Run {
    frame: Frame,
    /// The frame and size the GPU renderer was built for (it takes smaller images and
    /// other cameras of the same frame).
    built: (Frame, u32, u32),
    gpu: Option<GpuRenderer<'static>>,
    options: RenderOptions,
    film: Film,
    /// Image size of this run (the window's, or smaller while moving).
    width: u32,
    height: u32,
    spp_done: u32,
    /// Samples this run stops at.
    spp_target: u32,
}

/// The scene on its backend, and the run in progress.
pub struct Refiner {
    tracer: Tracer,
    scene: Scene,
    buffers: SceneBuffers,
    run: Option<Run>,
    /// Seconds per sample per pixel of the last pass, for sizing the next.
    seconds_per_sample: f64,
    rays: DispatchCounts,
    ray_seconds: f64,
}

impl Refiner {
    /// Build a scene's buffers for the tracer.
    pub fn new(tracer: Tracer, scene: Scene) -> crate::error::Result<Self> {
        let buffers = SceneBuffers::build(&scene, &AccelOptions::default())?;
        Ok(Self {
            tracer,
            scene,
            buffers,
            run: None,
            seconds_per_sample: 0.0,
            rays: DispatchCounts::default(),
            ray_seconds: 0.0,
        })
    }

    /// Swap in a reloaded scene (the buffers are built before anything changes).
    pub fn replace_scene(&mut self, scene: Scene) -> crate::error::Result<()> {
        self.buffers = SceneBuffers::build(&scene, &AccelOptions::default())?;
        self.scene = scene;
        self.run = None;
        Ok(())
    }

    /// Whether the passes run on the CPU twin.
    pub fn on_cpu(&self) -> bool {
        matches!(self.tracer, Tracer::Cpu)
    }

    /// Go on on the CPU twin (after a GPU failure); the run starts again.
    pub fn use_cpu(&mut self) {
        self.tracer = Tracer::Cpu;
        self.run = None;
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The device the passes run on.
    pub fn device_name(&self) -> String {
        match self.tracer {
            Tracer::Gpu(ctx) => crate::gpu::describe(&ctx.info),
            Tracer::Cpu => format!("CPU ({} threads)", rayon::current_num_threads()),
        }
    }

    /// Start a new run of the image at `width` x `height` (shrunk by `scale` in each
    /// direction) with this camera and settings, refining to `spp` samples.
    pub fn restart(
        &mut self,
        camera: &Camera,
        settings: &Settings,
        width: u32,
        height: u32,
        scale: u32,
        spp: u32,
    ) -> crate::error::Result<()> {
        let (w, h) = ((width / scale).max(1), (height / scale).max(1));
        let mut scene = self.scene.clone();
        scene.camera = camera.clone();
        let frame = crate::frame::frame_with_aovs(
            &scene,
            &self.buffers,
            w,
            h,
            settings.max_depth,
            &settings.sampling,
            settings.shown != Shown::Image,
        );
        let mut options = RenderOptions::default();
        let mut built = (frame.clone(), w, h);
        // A moved camera or a smaller film reuses the GPU renderer: no new upload.
        let reuse = self.run.take().filter(|r| {
            r.gpu.is_some() && w <= r.built.1 && h <= r.built.2 && same_but_view(&r.built.0, &frame)
        });
        let gpu = match (self.tracer, reuse) {
            (Tracer::Gpu(_), Some(old)) => {
                options = old.options;
                built = old.built;
                let mut r = old.gpu.expect("filtered");
                r.set_params(&frame.params);
                Some(r)
            }
            (Tracer::Gpu(ctx), None) => {
                let (r, o) = GpuRenderer::new(ctx, &self.buffers, &frame, &options)?;
                options = o;
                Some(r)
            }
            (Tracer::Cpu, _) => None,
        };
        self.run = Some(Run {
            built,
            film: Film::new(Window::full(w, h), settings.shown != Shown::Image),
            frame,
            gpu,
            options,
            width: w,
            height: h,
            spp_done: 0,
            spp_target: spp.max(1),
        });
        Ok(())
    }

    /// The scale that keeps a one-sample pass of `width` x `height` within the moving
    /// budget, by the last pass's speed.
    pub fn moving_scale(&self, width: u32, height: u32) -> u32 {
        let pixels = width as f64 * height as f64;
        let mut scale = 1;
        while scale < 8
            && self.seconds_per_sample * pixels / (scale * scale) as f64
                > MOVING_BUDGET.as_secs_f64()
        {
            scale *= 2;
        }
        scale
    }

    /// Samples per pixel done and targeted by the run, and its size.
    pub fn progress(&self) -> Option<(u32, u32, u32, u32)> {
        self.run
            .as_ref()
            .map(|r| (r.spp_done, r.spp_target, r.width, r.height))
    }

    /// Whether the run has all its samples.
    pub fn done(&self) -> bool {
        self.run.as_ref().is_none_or(|r| r.spp_done >= r.spp_target)
    }

    /// Millions of rays per second over the passes so far.
    pub fn mrays_per_second(&self) -> f64 {
        let rays = self.rays.primary + self.rays.shadow + self.rays.secondary;
        rays as f64 / self.ray_seconds.max(1e-9) / 1e6
    }

    /// Add one pass of samples, as many as fit the frame budget (at least one).
    pub fn pass(&mut self) -> crate::error::Result<()> {
        let Some(run) = self.run.as_mut() else {
            return Ok(());
        };
        if run.spp_done >= run.spp_target {
            return Ok(());
        }
        let remaining = run.spp_target - run.spp_done;
        let per_sample = self.seconds_per_sample * run.film.window.pixels() as f64;
        let fit = if per_sample > 0.0 {
            (FRAME_BUDGET.as_secs_f64() / per_sample).floor() as u32
        } else {
            1
        };
        let count = fit.clamp(1, remaining);
        let start = Instant::now();
        let image = run.film.window;
        let reach = filter_reach(run.frame.params.filter_radius);
        let plan = batches(run.spp_done, count, run.options.batch_spp);
        let tiles = image.tiles(run.options.tile_size);
        let mut cpu;
        let renderer: &mut dyn TileRenderer = match &mut run.gpu {
            Some(r) => r,
            None => {
                cpu = CpuRenderer::new(&self.buffers, &run.frame, Traversal::Bvh);
                &mut cpu
            }
        };
        for out in tiles {
            let trace = out.grown(reach, &image);
            let (tile, counts) = renderer.render_tile(&out, &trace, &plan, &mut |_| {})?;
            run.film.add(&out, &tile);
            self.rays += counts;
        }
        let seconds = start.elapsed().as_secs_f64();
        self.ray_seconds += seconds;
        self.seconds_per_sample = seconds / count as f64 / image.pixels().max(1) as f64;
        run.spp_done += count;
        Ok(())
    }

    /// The film as 8-bit sRGB RGBA, (width, height, bytes): the image encoded as
    /// `strahl render` writes PNGs, or an AOV as its sibling PNGs show it.
    pub fn rgba(&self, shown: Shown) -> Option<(u32, u32, Vec<u8>)> {
        let run = self.run.as_ref()?;
        let film = &run.film;
        let rgb: Vec<[u8; 3]> = match shown {
            Shown::Image => crate::output::to_srgb8(&film.radiance())
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
            _ if film.aovs.is_empty() => vec![[0; 3]; film.pixels.len()],
            _ => aov_rgb(film, shown),
        };
        let bytes = rgb.iter().flat_map(|p| [p[0], p[1], p[2], 255]).collect();
        Some((run.width, run.height, bytes))
    }

    /// Save the film with `strahl render`'s writer (atomic; PNG, EXR or HDR by the
    /// extension; with AOVs shown, every AOV as EXR channels or sibling PNGs).
    pub fn save(&self, path: &Path) -> crate::error::Result<()> {
        let Some(run) = self.run.as_ref() else {
            return Ok(());
        };
        let aovs = !run.film.aovs.is_empty();
        let mut writer = ImageWriter::create(&OutputSpec {
            path: path.to_path_buf(),
            image: (run.width, run.height),
            window: run.film.window,
            film: false,
            aovs: Aovs {
                depth: aovs,
                normal: aovs,
                albedo: aovs,
            },
            identity: None,
        })?;
        writer.push_film(&run.film)?;
        writer.finish()
    }
}

/// Whether two frames differ at most in the camera and the image size.
fn same_but_view(a: &Frame, b: &Frame) -> bool {
    let strip = |f: &Frame| {
        let mut p = f.params;
        p.camera_origin = [0.0; 3];
        p.camera_forward = [0.0; 3];
        p.camera_right = [0.0; 3];
        p.camera_up = [0.0; 3];
        p.width = 0;
        p.height = 0;
        p
    };
    bytemuck::bytes_of(&strip(a)) == bytemuck::bytes_of(&strip(b))
        && a.features == b.features
        && a.sample_table == b.sample_table
}

/// An AOV as 8-bit RGB, as `strahl render` writes its sibling PNGs.
fn aov_rgb(film: &Film, shown: Shown) -> Vec<[u8; 3]> {
    let resolved: Vec<_> = film
        .pixels
        .iter()
        .zip(&film.aovs)
        .map(|(p, a)| a.resolve(p.weight))
        .collect();
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    let near = resolved
        .iter()
        .map(|r| r.0)
        .filter(|d| d.is_finite() && *d > 0.0)
        .fold(f32::INFINITY, f32::min);
    resolved
        .iter()
        .map(|r| match shown {
            Shown::Depth => {
                let g = if r.0.is_finite() && r.0 > 0.0 {
                    byte(near / r.0)
                } else {
                    0
                };
                [g; 3]
            }
            Shown::Normal => r.1.map(|n| byte(0.5 + 0.5 * n)),
            _ => r.2.map(crate::film::linear_to_srgb8),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_setting_keys_cycle_through_every_choice() {
        let mut s = Settings {
            sampling: SamplingSettings::default(),
            max_depth: 7,
            shown: Shown::Image,
        };
        let mut seen = Vec::new();
        for _ in 0..SamplerKind::NAMES.len() {
            s.next_sampler();
            seen.push(s.sampling.sampler.name());
        }
        assert_eq!(seen.len(), SamplerKind::NAMES.len());
        assert!(SamplerKind::NAMES.iter().all(|n| seen.contains(n)));
        s.sampling.radius = 1.5;
        s.next_radius();
        assert_eq!(s.sampling.radius, 2.0);
        s.sampling.radius = 3.0;
        s.next_radius();
        assert_eq!(s.sampling.radius, 0.5);
        s.next_max_depth();
        s.next_max_depth();
        assert_eq!(s.max_depth, 0);
        assert_eq!(Shown::Albedo.next(), Shown::Image);
    }
}
