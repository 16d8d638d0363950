//! Rendering: the scene constants, the tile and batch plan, and the loop that runs the
//! trace and reconstruction stages on either backend and hands finished tiles on.

use crate::buffers::SceneBuffers;
use crate::cpu::{self, DispatchCounts, SceneView, Traversal};
use crate::error::Result;
use crate::film::SamplingSettings;
use crate::scene::Scene;
use crate::types::{FilmPixel, PARAMS_TRANSPARENT_SHADOWS, Params, Tile};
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

    /// The window split into tiles of at most `size` x `size`, row by row.
    pub fn tiles(&self, size: u32) -> Vec<Window> {
        let size = size.max(1);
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

/// How a render is cut into dispatches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Side of the square output tiles, in pixels.
    pub tile_size: u32,
    /// Most samples per pixel in one dispatch.
    pub batch_spp: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            tile_size: 512,
            batch_spp: 16,
        }
    }
}

/// How far (in pixels) the filter reaches beyond a pixel: the trace border of a tile.
pub fn filter_reach(radius: f32) -> u32 {
    (radius - 0.5).ceil().max(0.0) as u32
}

/// What a render needs besides the scene's buffers: its constants and sample tables.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The scene constants.
    pub params: Params,
    /// Poisson disk patterns (one point when the sampler needs none).
    pub sample_table: Vec<[f32; 2]>,
}

/// The frame of a render at `width` x `height` with the given sampling.
pub fn frame(
    scene: &Scene,
    buffers: &SceneBuffers,
    width: u32,
    height: u32,
    max_depth: u32,
    sampling: &SamplingSettings,
) -> Frame {
    let mut params = params(scene, buffers, width, height, max_depth, sampling);
    let (sample_table, points, patterns) = crate::film::sample_table(sampling);
    params.table_points = points;
    params.table_patterns = patterns;
    Frame {
        params,
        sample_table,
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
        pad0: 0,
        pad1: 0,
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

/// A backend that renders one output tile: every batch through trace and reconstruct.
pub trait TileRenderer {
    /// Render the tile; returns its film pixels (row-major over `out`) and ray counts.
    /// `progress` is called with the number of samples finished, as they finish.
    fn render_tile(
        &mut self,
        out: &Window,
        trace: &Window,
        batches: &[(u32, u32)],
        progress: &mut dyn FnMut(u64),
    ) -> Result<(Vec<FilmPixel>, DispatchCounts)>;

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
    ) -> Result<(Vec<FilmPixel>, DispatchCounts)> {
        let mut film = vec![FilmPixel::default(); out.pixels() as usize];
        let mut total = DispatchCounts::default();
        for &(first, count) in batches {
            let tile = tile_batch(out, trace, first, count);
            let (samples, counts) = cpu::trace_tile(&self.view, &tile);
            cpu::reconstruct_tile(self.view.params, &tile, &samples, &mut film);
            total.primary += counts.primary;
            total.shadow += counts.shadow;
            total.secondary += counts.secondary;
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

/// Render `window` tile by tile; each finished tile goes to `sink` with its window.
#[expect(
    clippy::too_many_arguments,
    reason = "the render loop's inputs are all distinct"
)]
pub fn render(
    renderer: &mut dyn TileRenderer,
    width: u32,
    height: u32,
    window: &Window,
    sampling: &SamplingSettings,
    sample_first: u32,
    options: &RenderOptions,
    progress: &mut dyn FnMut(u64),
    sink: &mut dyn FnMut(&Window, &[FilmPixel]) -> Result<()>,
) -> Result<RenderStats> {
    let start = Instant::now();
    let image = Window::full(width, height);
    let reach = filter_reach(sampling.radius);
    let plan = batches(sample_first, sampling.spp, options.batch_spp);
    let mut stats = RenderStats::default();
    for out in window.tiles(options.tile_size) {
        let trace = out.grown(reach, &image);
        let (film, counts) = renderer.render_tile(&out, &trace, &plan, progress)?;
        stats.rays.primary += counts.primary;
        stats.rays.shadow += counts.shadow;
        stats.rays.secondary += counts.secondary;
        sink(&out, &film)?;
    }
    stats.seconds = start.elapsed().as_secs_f64();
    Ok(stats)
}

/// A whole image of film pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Which pixels of the image it holds.
    pub window: Window,
    /// Row-major pixels of the window.
    pub pixels: Vec<FilmPixel>,
}

impl Film {
    /// An empty film over a window.
    pub fn new(window: Window) -> Self {
        Self {
            window,
            pixels: vec![FilmPixel::default(); window.pixels() as usize],
        }
    }

    /// Copy a finished tile in.
    pub fn put(&mut self, tile: &Window, pixels: &[FilmPixel]) {
        for row in 0..tile.height {
            let src = (row * tile.width) as usize;
            let dst = ((tile.y - self.window.y + row) * self.window.width
                + (tile.x - self.window.x)) as usize;
            self.pixels[dst..dst + tile.width as usize]
                .copy_from_slice(&pixels[src..src + tile.width as usize]);
        }
    }

    /// Add another film's sums pixel by pixel (sample shards of the same window).
    pub fn accumulate(&mut self, other: &Film) {
        for (a, b) in self.pixels.iter_mut().zip(&other.pixels) {
            a.r += b.r;
            a.g += b.g;
            a.b += b.b;
            a.weight += b.weight;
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
    let image = Window::full(width, height);
    let mut film = Film::new(image);
    let mut sink = |tile: &Window, pixels: &[FilmPixel]| {
        film.put(tile, pixels);
        Ok(())
    };
    let (stats, device) = match backend {
        Backend::Gpu(ctx) => {
            let (mut r, options) = crate::gpu::GpuRenderer::new(ctx, &buffers, &frame, options)?;
            let stats = render(
                &mut r,
                width,
                height,
                &image,
                &scene.sampling,
                0,
                &options,
                &mut |_| {},
                &mut sink,
            )?;
            (stats, r.device_name())
        }
        Backend::Cpu(traversal) => {
            let mut r = CpuRenderer::new(&buffers, &frame, traversal);
            let stats = render(
                &mut r,
                width,
                height,
                &image,
                &scene.sampling,
                0,
                options,
                &mut |_| {},
                &mut sink,
            )?;
            (stats, r.device_name())
        }
    };
    Ok((film, stats, device))
}
