//! Rendering: the loop that runs the trace and reconstruction stages of a [`Job`] on
//! either backend, tile by tile or pass by pass, and hands finished tiles on.

use crate::buffers::SceneBuffers;
use crate::cpu::Traversal;
use crate::error::Result;
use crate::film::SamplingSettings;
use crate::scene::Scene;
use std::time::Instant;

use crate::cpu::CpuRenderer;
use crate::frame::frame_with_aovs;
use crate::tile::{Film, RenderOptions, RenderStats, TileFilm, TileRenderer, Window, batches, filter_reach};

/// What to render: the image size, the window of it, the sampling and the samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The pixels to render (the whole image, a crop or a farm tile).
    pub window: Window,
    /// Sampling and reconstruction.
    pub sampling: SamplingSettings,
    /// Index of the first sample (sample shards of several machines start at different
    /// offsets).
    pub sample_first: u32,
    /// Tiles and batches.
    pub options: RenderOptions,
}

impl Job {
    /// The whole image with its own sampling.
    pub fn whole(
        width: u32,
        height: u32,
        sampling: &SamplingSettings,
        options: &RenderOptions,
    ) -> Self {
        Self {
            width,
            height,
            window: Window::full(width, height),
            sampling: sampling.clone(),
            sample_first: 0,
            options: *options,
        }
    }

    /// Samples in the whole job.
    pub fn total_samples(&self) -> u64 {
        self.window.pixels() * self.sampling.spp as u64
    }
}

/// Render a job tile by tile, all samples of a tile at once; each finished tile goes to
/// `sink` with its window, in row-major tile order.
pub fn render(
    renderer: &mut dyn TileRenderer,
    job: &Job,
    progress: &mut dyn FnMut(u64),
    sink: &mut dyn FnMut(&Window, &TileFilm) -> Result<()>,
) -> Result<RenderStats> {
    let start = Instant::now();
    let image = Window::full(job.width, job.height);
    let reach = filter_reach(job.sampling.radius);
    let plan = batches(job.sample_first, job.sampling.spp, job.options.batch_spp);
    let mut stats = RenderStats::default();
    for out in job.window.tiles(job.options.tile_size) {
        let trace = out.grown(reach, &image);
        let (film, counts) = renderer.render_tile(&out, &trace, &plan, progress)?;
        stats.rays += counts;
        stats.samples += out.pixels() * job.sampling.spp as u64;
        sink(&out, &film)?;
    }
    stats.seconds = start.elapsed().as_secs_f64();
    Ok(stats)
}

/// Share of the time left that the next pass of a time-limited render is sized to fill,
/// leaving room for a pass slower than the last.
pub const PASS_TIME_SHARE: f64 = 0.8;

/// The samples per pixel of the next pass of a time-limited render: as many as fit
/// [`PASS_TIME_SHARE`] of the time `left` at `seconds_per_spp`, at most `max`; zero when
/// not even one fits (the render stops).
pub fn pass_size(left: f64, seconds_per_spp: f64, max: u32) -> u32 {
    if left <= 0.0 {
        return 0;
    }
    let fit = (PASS_TIME_SHARE * left / seconds_per_spp.max(1e-9)).floor();
    fit.min(max as f64) as u32
}

/// Render a job progressively: pass after pass over the whole window. Without a
/// `deadline` the passes are `batch_spp` samples each, until every sample is done. With
/// one, the first pass is a single sample per pixel, and each later pass is sized from
/// the speed measured so far to end before the deadline ([`pass_size`]): the render stops
/// within the budget plus at most that first small pass. Returns the film and the stats
/// (with the samples per pixel done).
pub fn render_progressive(
    renderer: &mut dyn TileRenderer,
    job: &Job,
    deadline: Option<Instant>,
    aovs: bool,
    progress: &mut dyn FnMut(u64),
) -> Result<(Film, RenderStats)> {
    let start = Instant::now();
    let image = Window::full(job.width, job.height);
    let reach = filter_reach(job.sampling.radius);
    let mut film = Film::new(job.window, aovs);
    let mut stats = RenderStats::default();
    let spp = job.sampling.spp;
    let batch = job.options.batch_spp.max(1);
    let mut done = 0u32;
    let mut traced_seconds = 0.0f64;
    while done < spp {
        let count = match deadline {
            None => batch.min(spp - done),
            Some(_) if done == 0 => 1,
            Some(deadline) => {
                let left = deadline.saturating_duration_since(Instant::now());
                pass_size(
                    left.as_secs_f64(),
                    traced_seconds / done as f64,
                    batch.min(spp - done),
                )
            }
        };
        if count == 0 {
            break;
        }
        let first = job.sample_first + done;
        let pass_start = Instant::now();
        for out in job.window.tiles(job.options.tile_size) {
            let trace = out.grown(reach, &image);
            let (tile, counts) = renderer.render_tile(&out, &trace, &[(first, count)], progress)?;
            stats.rays += counts;
            stats.samples += out.pixels() * count as u64;
            film.add(&out, &tile);
        }
        traced_seconds += pass_start.elapsed().as_secs_f64();
        done += count;
    }
    stats.spp_done = done;
    stats.seconds = start.elapsed().as_secs_f64();
    Ok((film, stats))
}

/// Where a render runs.
#[derive(Clone, Copy)]
pub enum Backend<'a> {
    /// On a GPU device.
    Gpu(&'a crate::gpu::GpuContext),
    /// On the CPU twin.
    Cpu(Traversal),
}

/// Render a whole scene at its own size and sampling: build the buffers, run every tile
/// and return the film, the stats and the device's name.
pub fn render_scene(
    scene: &Scene,
    accel: &crate::buffers::AccelOptions,
    backend: Backend,
    options: &RenderOptions,
) -> Result<(Film, RenderStats, String)> {
    render_scene_with_progress(scene, accel, backend, options, &mut |_| {})
}

/// [`render_scene`], calling `progress` with the number of samples finished as they finish.
pub fn render_scene_with_progress(
    scene: &Scene,
    accel: &crate::buffers::AccelOptions,
    backend: Backend,
    options: &RenderOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<(Film, RenderStats, String)> {
    let watch = SceneWatch {
        aovs: false,
        progress,
        stop: &|| false,
    };
    render_scene_watched(scene, accel, backend, options, watch)
}

/// What a caller of [`render_scene_watched`] watches and decides.
pub struct SceneWatch<'a> {
    /// Compute the AOVs too.
    pub aovs: bool,
    /// Called with the number of samples finished as they finish.
    pub progress: &'a mut dyn FnMut(u64),
    /// Asked after every tile; true stops the render with [`crate::Error::Cancelled`].
    pub stop: &'a dyn Fn() -> bool,
}

/// [`render_scene`] with AOVs, progress and a way to stop between tiles.
pub fn render_scene_watched(
    scene: &Scene,
    accel: &crate::buffers::AccelOptions,
    backend: Backend,
    options: &RenderOptions,
    watch: SceneWatch,
) -> Result<(Film, RenderStats, String)> {
    let buffers = SceneBuffers::build(scene, accel)?;
    let (width, height) = (scene.image.width, scene.image.height);
    let frame = frame_with_aovs(
        scene,
        &buffers,
        width,
        height,
        scene.image.max_depth,
        &scene.sampling,
        watch.aovs,
    );
    let job = Job::whole(width, height, &scene.sampling, options);
    let mut film = Film::new(job.window, watch.aovs);
    let stop = watch.stop;
    let mut sink = |tile: &Window, pixels: &TileFilm| {
        film.put(tile, pixels);
        match stop() {
            true => Err(crate::Error::Cancelled),
            false => Ok(()),
        }
    };
    if stop() {
        return Err(crate::Error::Cancelled);
    }
    let progress = watch.progress;
    let (stats, device) = match backend {
        Backend::Gpu(ctx) => {
            let (mut r, options) = crate::gpu::GpuRenderer::new(ctx, &buffers, &frame, options)?;
            let job = Job { options, ..job };
            let stats = render(&mut r, &job, progress, &mut sink)?;
            (stats, r.device_name())
        }
        Backend::Cpu(traversal) => {
            let mut r = CpuRenderer::new(&buffers, &frame, traversal);
            let stats = render(&mut r, &job, progress, &mut sink)?;
            (stats, r.device_name())
        }
    };
    Ok((film, stats, device))
}
