//! Rendering: the scene constants, the tile and batch plan, and the loop that runs the
//! trace and reconstruction stages on either backend and hands finished tiles on.

use crate::buffers::SceneBuffers;
use crate::cpu::{self, DispatchCounts, SceneView, Traversal};
use crate::error::Result;
use crate::film::SamplingSettings;
use crate::scene::Scene;
use crate::types::{AovPixel, FilmPixel, PARAMS_AOVS, PARAMS_TRANSPARENT_SHADOWS, Params, Tile};
use std::time::Instant;

/// A rectangle of pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Window {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Window {
    /// The window from (0, 0) of the given size.
    pub fn full(width: u32, height: u32) -> Self {
        Self {
            x: 0,
            y: 0,
            width,
            height,
        }
    }

    /// Number of pixels.
    pub fn pixels(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// This window grown by `by` pixels on every side, clipped to `bounds`.
    pub fn grown(&self, by: u32, bounds: &Window) -> Window {
        let x0 = self.x.saturating_sub(by).max(bounds.x);
        let y0 = self.y.saturating_sub(by).max(bounds.y);
        let x1 = (self.x + self.width + by).min(bounds.x + bounds.width);
        let y1 = (self.y + self.height + by).min(bounds.y + bounds.height);
        Window {
            x: x0,
            y: y0,
            width: x1 - x0,
            height: y1 - y0,
        }
    }

    /// The window split into tiles of at most `size` x `size`, row by row
    /// ([`AUTO_TILE`] means [`GPU_TILE`]).
    pub fn tiles(&self, size: u32) -> Vec<Window> {
        let size = if size == AUTO_TILE { GPU_TILE } else { size };
        let mut out = Vec::new();
        for ty in (0..self.height).step_by(size as usize) {
            for tx in (0..self.width).step_by(size as usize) {
                out.push(Window {
                    x: self.x + tx,
                    y: self.y + ty,
                    width: size.min(self.width - tx),
                    height: size.min(self.height - ty),
                });
            }
        }
        out
    }
}

/// Tile side that `RenderOptions::tile_size` asks for to let the backend choose.
pub const AUTO_TILE: u32 = 0;
/// The tile side chosen for GPUs (short dispatches, below driver watchdogs) and the CPU.
pub const GPU_TILE: u32 = 512;
/// The tile side chosen for CPU adapters such as lavapipe, which have no watchdog and
/// pay per dispatch (Mesa 22.3's lavapipe also leaks about 2 MB per dispatch of the
/// trace stage; see docs/performance.md).
pub const CPU_ADAPTER_TILE: u32 = 2048;

/// Samples per dispatch (tile pixels times batch) when progress is shown on lavapipe or
/// the CPU twin: a few tenths of a second there, so progress moves at least once a second.
pub const PROGRESS_PIECE_SAMPLES: u64 = 1 << 18;

/// The tile side that keeps a dispatch of `batch_spp` samples per pixel within
/// [`PROGRESS_PIECE_SAMPLES`] (a multiple of 8, from 64 to [`GPU_TILE`]). The tile size
/// does not change the image, only how often progress is reported.
pub fn progress_tile(batch_spp: u32) -> u32 {
    let side = ((PROGRESS_PIECE_SAMPLES / batch_spp.max(1) as u64) as f64).sqrt() as u32;
    (side / 8 * 8).clamp(64, GPU_TILE)
}

/// How a render is cut into dispatches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Side of the square output tiles, in pixels ([`AUTO_TILE`]: the backend chooses).
    pub tile_size: u32,
    /// Most samples per pixel in one dispatch.
    pub batch_spp: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            tile_size: AUTO_TILE,
            batch_spp: 16,
        }
    }
}

/// How far (in pixels) the filter reaches beyond a pixel: the trace border of a tile.
pub fn filter_reach(radius: f32) -> u32 {
    (radius - 0.5).ceil().max(0.0) as u32
}

/// Which parts of the trace the scene uses: the twin of the pipeline-overridable
/// constants in `shaders/shared/features.wgsl`. Turning a part off only skips work whose
/// result would not change the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Features {
    /// Walk the top-level BVH (off: the scene is one mesh in world space).
    pub two_level: bool,
    /// Traverse the one mesh's packed BVH (only without `two_level`).
    pub packed_nodes: bool,
    /// Analytic primitives exist.
    pub analytic: bool,
    /// Some triangle has vertex attributes.
    pub vertex_attributes: bool,
    /// Some material has a colour texture.
    pub textures: bool,
    /// Some material has a bump map or a normal map.
    pub bump: bool,
    /// Some material has a specular colour.
    pub specular: bool,
    /// Secondary rays are traced.
    pub ray_tree: bool,
    /// Shadow rays look at every crossing.
    pub transparent_shadows: bool,
    /// AOVs are written.
    pub aovs: bool,
    /// `SamplerKind` as a number.
    pub sampler: u32,
    /// `FilterKind` as a number.
    pub filter: u32,
}

impl Features {
    /// Every part on (the general shader), with the given sampler and filter.
    pub fn all(sampler: u32, filter: u32) -> Self {
        Self {
            two_level: true,
            packed_nodes: false,
            analytic: true,
            vertex_attributes: true,
            textures: true,
            bump: true,
            specular: true,
            ray_tree: true,
            transparent_shadows: true,
            aovs: true,
            sampler,
            filter,
        }
    }

    /// Whether the trace stage may take the row packets (shared/rows.wgsl): one mesh in
    /// world space over packed nodes, no secondary rays.
    pub fn allows_packets(&self) -> bool {
        !self.two_level && self.packed_nodes && !self.ray_tree
    }

    /// What a scene's buffers and constants need.
    pub fn of(buffers: &SceneBuffers, params: &Params) -> Self {
        use crate::types::{NO_MATERIAL, NO_TEXTURE, OBJECT_MESH};
        let one_world_mesh = buffers.objects.len() == 1
            && buffers.unbounded_count == 0
            && buffers.objects[0].kind == OBJECT_MESH
            && buffers.objects[0].material == NO_MATERIAL
            && buffers.objects[0].world_to_object
                == crate::scene::transform::affine_rows(&glam::Mat4::IDENTITY);
        let m = &buffers.materials;
        Self {
            two_level: !one_world_mesh,
            packed_nodes: one_world_mesh && !buffers.packed_nodes.is_empty(),
            analytic: buffers.objects.iter().any(|o| o.kind != OBJECT_MESH),
            vertex_attributes: !buffers.vertices.is_empty(),
            textures: m.iter().any(|m| m.texture != NO_TEXTURE),
            bump: m
                .iter()
                .any(|m| m.bump != NO_TEXTURE || m.normal_map != NO_TEXTURE),
            specular: m.iter().any(|m| m.specular.iter().any(|&c| c > 0.0)),
            ray_tree: params.max_depth > 0
                && m.iter()
                    .any(|m| m.reflectivity > 0.0 || m.transparency > 0.0),
            transparent_shadows: params.flags & PARAMS_TRANSPARENT_SHADOWS != 0,
            aovs: params.flags & PARAMS_AOVS != 0,
            sampler: params.sampler_kind,
            filter: params.filter_kind,
        }
    }

    /// The pipeline constants of `shaders/shared/features.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        vec![
            ("TWO_LEVEL", b(self.two_level)),
            ("PACKED_NODES", b(self.packed_nodes)),
            ("ANALYTIC", b(self.analytic)),
            ("VERTEX_ATTRIBUTES", b(self.vertex_attributes)),
            ("TEXTURES", b(self.textures)),
            ("BUMP", b(self.bump)),
            ("SPECULAR", b(self.specular)),
            ("RAY_TREE", b(self.ray_tree)),
            ("TRANSPARENT_SHADOWS", b(self.transparent_shadows)),
            ("AOVS", b(self.aovs)),
            ("SAMPLER", self.sampler as f64),
            ("FILTER", self.filter as f64),
        ]
    }
}

/// What a render needs besides the scene's buffers: its constants, sample tables and
/// the parts of the trace it uses.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The scene constants.
    pub params: Params,
    /// Poisson disk patterns (one point when the sampler needs none).
    pub sample_table: Vec<[f32; 2]>,
    /// The parts of the trace the scene uses.
    pub features: Features,
}

/// The frame of a render at `width` x `height` with the given sampling (AOVs off).
pub fn frame(
    scene: &Scene,
    buffers: &SceneBuffers,
    width: u32,
    height: u32,
    max_depth: u32,
    sampling: &SamplingSettings,
) -> Frame {
    frame_with_aovs(scene, buffers, width, height, max_depth, sampling, false)
}

/// [`frame`], with the depth, normal and albedo AOVs on or off.
pub fn frame_with_aovs(
    scene: &Scene,
    buffers: &SceneBuffers,
    width: u32,
    height: u32,
    max_depth: u32,
    sampling: &SamplingSettings,
    aovs: bool,
) -> Frame {
    let mut params = params(scene, buffers, width, height, max_depth, sampling);
    if aovs {
        params.flags |= PARAMS_AOVS;
    }
    let (sample_table, points, patterns) = crate::film::sample_table(sampling);
    params.table_points = points;
    params.table_patterns = patterns;
    let features = Features::of(buffers, &params);
    Frame {
        params,
        sample_table,
        features,
    }
}

/// The scene constants of a render at `width` x `height` with the given sampling.
fn params(
    scene: &Scene,
    buffers: &SceneBuffers,
    width: u32,
    height: u32,
    max_depth: u32,
    sampling: &SamplingSettings,
) -> Params {
    let cam = &scene.camera;
    let tan = (cam.fov.to_radians() * 0.5).tan();
    let aspect = width as f32 / height as f32;
    let transparent = buffers.materials.iter().any(|m| m.transparency > 0.0);
    Params {
        camera_origin: cam.position.to_array(),
        width,
        camera_forward: cam.forward.to_array(),
        height,
        camera_right: (cam.right() * tan * aspect).to_array(),
        max_depth,
        camera_up: (cam.up * tan).to_array(),
        light_count: buffers.lights.len() as u32,
        background: scene.image.background.to_array(),
        unbounded_first: buffers.unbounded_first,
        ambient: scene.image.ambient.to_array(),
        unbounded_count: buffers.unbounded_count,
        tlas_size: buffers.tlas_size,
        spp: sampling.spp,
        sampler_kind: sampling.sampler as u32,
        seed: sampling.seed,
        halton_bases: sampling.halton_bases,
        filter_kind: sampling.filter as u32,
        flags: if transparent {
            PARAMS_TRANSPARENT_SHADOWS
        } else {
            0
        },
        filter_radius: sampling.radius,
        filter_sigma: sampling.sigma,
        table_points: 1,
        table_patterns: 1,
        strata: crate::film::strata(sampling.spp),
        packed_root: buffers.packed_root,
        pixel_spread: crate::scene::mip::pixel_spread(cam.fov, height),
    }
}

/// One dispatch pair: a batch of samples over a tile.
pub fn tile_batch(out: &Window, trace: &Window, sample_first: u32, sample_count: u32) -> Tile {
    Tile {
        trace_origin: [trace.x, trace.y],
        trace_size: [trace.width, trace.height],
        out_origin: [out.x, out.y],
        out_size: [out.width, out.height],
        sample_first,
        sample_count,
        pad0: 0,
        pad1: 0,
    }
}

/// Split `spp` samples (from `first` on) into batches of at most `batch`.
pub fn batches(first: u32, spp: u32, batch: u32) -> Vec<(u32, u32)> {
    let batch = batch.max(1);
    (0..spp)
        .step_by(batch as usize)
        .map(|s| (first + s, batch.min(spp - s)))
        .collect()
}

/// A finished tile's film: pixel sums and, with AOVs on, AOV sums (row-major).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TileFilm {
    /// Radiance and weight sums.
    pub pixels: Vec<FilmPixel>,
    /// AOV sums (empty without AOVs).
    pub aovs: Vec<AovPixel>,
}

/// A backend that renders one output tile: every batch through trace and reconstruct.
pub trait TileRenderer {
    /// Render the tile; returns its film (row-major over `out`) and ray counts.
    /// `progress` is called with the number of samples finished, as they finish.
    fn render_tile(
        &mut self,
        out: &Window,
        trace: &Window,
        batches: &[(u32, u32)],
        progress: &mut dyn FnMut(u64),
    ) -> Result<(TileFilm, DispatchCounts)>;

    /// A one-line description of the device (adapter name, or the CPU).
    fn device_name(&self) -> String;
}

/// The CPU backend: the CPU twins of both stages, rows in parallel.
pub struct CpuRenderer<'a> {
    view: SceneView<'a>,
}

impl<'a> CpuRenderer<'a> {
    /// A CPU renderer over a scene's buffers.
    pub fn new(buffers: &'a SceneBuffers, frame: &'a Frame, traversal: Traversal) -> Self {
        Self {
            view: SceneView::new(buffers, frame, traversal),
        }
    }
}

impl TileRenderer for CpuRenderer<'_> {
    fn render_tile(
        &mut self,
        out: &Window,
        trace: &Window,
        batches: &[(u32, u32)],
        progress: &mut dyn FnMut(u64),
    ) -> Result<(TileFilm, DispatchCounts)> {
        let aovs = self.view.params.flags & PARAMS_AOVS != 0;
        let mut film = TileFilm {
            pixels: vec![FilmPixel::default(); out.pixels() as usize],
            aovs: vec![AovPixel::default(); if aovs { out.pixels() as usize } else { 0 }],
        };
        let mut total = DispatchCounts::default();
        for &(first, count) in batches {
            let tile = tile_batch(out, trace, first, count);
            let (traced, counts) = cpu::trace_tile(&self.view, &tile);
            cpu::reconstruct_tile(
                self.view.params,
                &tile,
                &traced,
                &mut film.pixels,
                &mut film.aovs,
            );
            total += counts;
            progress(out.pixels() * count as u64);
        }
        Ok((film, total))
    }

    fn device_name(&self) -> String {
        format!("CPU ({} threads)", rayon::current_num_threads())
    }
}

/// Numbers about a finished render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderStats {
    /// Rays traced.
    pub rays: DispatchCounts,
    /// Samples traced.
    pub samples: u64,
    /// Progressive renders: samples per pixel done.
    pub spp_done: u32,
    /// Wall time of tracing and reconstruction, in seconds.
    pub seconds: f64,
}

impl RenderStats {
    /// Millions of rays (all kinds) per second.
    pub fn mrays_per_second(&self) -> f64 {
        let rays = self.rays.primary + self.rays.shadow + self.rays.secondary;
        rays as f64 / self.seconds.max(1e-9) / 1e6
    }
}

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

/// A window of film pixels (and AOV sums).
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Which pixels of the image it holds.
    pub window: Window,
    /// Row-major sums of the window.
    pub pixels: Vec<FilmPixel>,
    /// Row-major AOV sums (empty without AOVs).
    pub aovs: Vec<AovPixel>,
}

impl Film {
    /// An empty film over a window.
    pub fn new(window: Window, aovs: bool) -> Self {
        let n = window.pixels() as usize;
        Self {
            window,
            pixels: vec![FilmPixel::default(); n],
            aovs: vec![AovPixel::default(); if aovs { n } else { 0 }],
        }
    }

    /// The offset of pixel (x, y) of the image in this film's arrays.
    fn index(&self, x: u32, y: u32) -> usize {
        ((y - self.window.y) * self.window.width + (x - self.window.x)) as usize
    }

    /// Copy a finished tile in.
    pub fn put(&mut self, tile: &Window, film: &TileFilm) {
        for row in 0..tile.height {
            let src = (row * tile.width) as usize;
            let dst = self.index(tile.x, tile.y + row);
            let n = tile.width as usize;
            self.pixels[dst..dst + n].copy_from_slice(&film.pixels[src..src + n]);
            if !self.aovs.is_empty() && !film.aovs.is_empty() {
                self.aovs[dst..dst + n].copy_from_slice(&film.aovs[src..src + n]);
            }
        }
    }

    /// Add a tile's sums to the sums here (sample batches and shards).
    pub fn add(&mut self, tile: &Window, film: &TileFilm) {
        for row in 0..tile.height {
            let src = (row * tile.width) as usize;
            let dst = self.index(tile.x, tile.y + row);
            for k in 0..tile.width as usize {
                self.pixels[dst + k].add(&film.pixels[src + k]);
                if !self.aovs.is_empty() && !film.aovs.is_empty() {
                    self.aovs[dst + k].add(&film.aovs[src + k]);
                }
            }
        }
    }

    /// Normalised linear RGB of every pixel.
    pub fn radiance(&self) -> Vec<[f32; 3]> {
        self.pixels.iter().map(FilmPixel::radiance).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_the_window_once() {
        let w = Window {
            x: 3,
            y: 5,
            width: 1000,
            height: 77,
        };
        let tiles = w.tiles(256);
        assert_eq!(tiles.iter().map(Window::pixels).sum::<u64>(), w.pixels());
        assert_eq!(tiles.len(), 4);
        assert_eq!(tiles[3].width, 1000 - 3 * 256);
    }

    #[test]
    fn grown_windows_stay_in_bounds() {
        let image = Window::full(100, 50);
        let t = Window {
            x: 0,
            y: 40,
            width: 10,
            height: 10,
        };
        assert_eq!(
            t.grown(2, &image),
            Window {
                x: 0,
                y: 38,
                width: 12,
                height: 12
            }
        );
    }

    #[test]
    fn batches_split_the_samples() {
        assert_eq!(batches(0, 40, 16), vec![(0, 16), (16, 16), (32, 8)]);
        assert_eq!(batches(7, 1, 16), vec![(7, 1)]);
    }

    #[test]
    fn reach_matches_the_report() {
        assert_eq!(filter_reach(0.5), 0);
        assert_eq!(filter_reach(1.5), 1);
        assert_eq!(filter_reach(2.0), 2);
    }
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
    let buffers = SceneBuffers::build(scene, accel)?;
    let (width, height) = (scene.image.width, scene.image.height);
    let frame = frame(
        scene,
        &buffers,
        width,
        height,
        scene.image.max_depth,
        &scene.sampling,
    );
    let job = Job::whole(width, height, &scene.sampling, options);
    let mut film = Film::new(job.window, false);
    let mut sink = |tile: &Window, pixels: &TileFilm| {
        film.put(tile, pixels);
        Ok(())
    };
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
