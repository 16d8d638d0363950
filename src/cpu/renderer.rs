//! The CPU backend: the CPU twins of both stages behind [`TileRenderer`].

use super::{SceneView, Traversal};
use crate::buffers::SceneBuffers;
use crate::error::Result;
use crate::frame::Frame;
use crate::tile::{DispatchCounts, TileFilm, TileRenderer, Window, tile_batch};
use crate::types::{AovPixel, FilmPixel, PARAMS_AOVS};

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
            let (traced, counts) = super::trace_tile(&self.view, &tile);
            super::reconstruct_tile(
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
