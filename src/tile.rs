//! Tiles: the windows a render is cut into, the batches of samples per dispatch, the
//! film a finished tile leaves and the backends' common interface ([`TileRenderer`]).

use crate::error::Result;
use crate::types::{AovPixel, FilmPixel, Tile};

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

pub use crate::film::filter_reach;

/// One dispatch pair: a batch of samples over a tile.
pub fn tile_batch(out: &Window, trace: &Window, sample_first: u32, sample_count: u32) -> Tile {
    Tile {
        trace_origin: [trace.x, trace.y],
        trace_size: [trace.width, trace.height],
        out_origin: [out.x, out.y],
        out_size: [out.width, out.height],
        sample_first,
        sample_count,
        zero: 0,
        film_fresh: 0,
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

/// Ray counts of a dispatch: primary, shadow, secondary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DispatchCounts {
    /// Camera rays.
    pub primary: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Reflected and refracted rays.
    pub secondary: u64,
}

impl DispatchCounts {
    /// All rays.
    pub fn total(&self) -> u64 {
        self.primary + self.shadow + self.secondary
    }
}

impl std::ops::AddAssign for DispatchCounts {
    fn add_assign(&mut self, o: Self) {
        self.primary += o.primary;
        self.shadow += o.shadow;
        self.secondary += o.secondary;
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
