//! The CPU twin of every GPU stage: the same algorithms over the same flat buffers,
//! written shader-style so that each module reads side by side with its WGSL file.

pub mod bvh;
pub mod packet;
pub mod camera;
pub mod intersect;
pub mod reconstruct;
mod renderer;
pub mod sampling;
pub mod shade;
pub mod texture;
pub mod trace;

use crate::buffers::SceneBuffers;
use crate::types::*;
use glam::Vec3;
use rayon::prelude::*;
use shade::RayCounts;

pub use crate::tile::DispatchCounts;
pub use renderer::CpuRenderer;

/// How the CPU finds intersections.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Traversal {
    /// Through the BVH (the default).
    #[default]
    Bvh,
    /// Every primitive tested for every ray (for tests and comparisons).
    BruteForce,
}

/// The CPU's view of the GPU bindings: the same buffers, borrowed.
pub struct SceneView<'a> {
    /// Scene constants.
    pub params: &'a Params,
    /// BVH nodes.
    pub nodes: &'a [BvhNode],
    /// Triangles.
    pub triangles: &'a [Triangle],
    /// Triangle shading data.
    pub shading: &'a [TriangleShading],
    /// Vertex attributes.
    pub vertices: &'a [Vertex],
    /// Objects.
    pub objects: &'a [Object],
    /// Materials.
    pub materials: &'a [Material],
    /// Lights.
    pub lights: &'a [Light],
    /// Texture table.
    pub textures: &'a [TextureInfo],
    /// Texels.
    pub texels: &'a [u32],
    /// Poisson disk patterns.
    pub sample_table: &'a [[f32; 2]],
    /// The parts of the trace the scene uses (the twin of the shader's overrides).
    pub features: crate::frame::Features,
    /// The world mesh's packed BVH (and in a flat scene each instanced mesh's).
    pub packed_nodes: &'a [crate::types::PackedNode],
    /// The flat walks' object table (`SceneBuffers::flat_objects`).
    pub flat_objects: &'a [Object],
    /// The world box of each entry of `flat_objects`.
    pub flat_boxes: &'a [crate::types::FlatBox],
    /// The packed BVH widened to f32, made on first use ([`SceneView::decoded_nodes`]):
    /// only one-mesh scenes and the flat walk's tests walk it.
    decoded: std::sync::OnceLock<Vec<bvh::DecodedNode>>,
    /// How intersections are found.
    pub traversal: Traversal,
    /// Brute force: each object's triangle range.
    pub mesh_ranges: Vec<[u32; 2]>,
}

impl<'a> SceneView<'a> {
    /// Borrow a scene's buffers with the render's constants and tables.
    pub fn new(
        buffers: &'a SceneBuffers,
        frame: &'a crate::frame::Frame,
        traversal: Traversal,
    ) -> Self {
        let mesh_ranges = buffers
            .objects
            .iter()
            .map(|o| {
                if o.kind == OBJECT_MESH {
                    bvh::mesh_range(&buffers.nodes, o.root)
                } else {
                    [0, 0]
                }
            })
            .collect();
        Self {
            params: &frame.params,
            nodes: &buffers.nodes,
            triangles: &buffers.triangles,
            shading: &buffers.shading,
            vertices: &buffers.vertices,
            objects: &buffers.objects,
            materials: &buffers.materials,
            lights: &buffers.lights,
            textures: &buffers.textures,
            texels: &buffers.texels,
            sample_table: &frame.sample_table,
            features: frame.features,
            packed_nodes: &buffers.packed_nodes,
            flat_objects: &buffers.flat_objects,
            flat_boxes: &buffers.flat_boxes,
            decoded: std::sync::OnceLock::new(),
            traversal,
            mesh_ranges,
        }
    }

    /// The packed BVH widened to f32 (decoded on the first call).
    pub fn decoded_nodes(&self) -> &[bvh::DecodedNode] {
        self.decoded
            .get_or_init(|| bvh::decode_packed(self.packed_nodes))
    }

    /// Trace a ray with this view's traversal (see [`bvh::traverse`]).
    pub fn trace(&self, origin: Vec3, dir: Vec3, t_max: f32, shadow: bool) -> bvh::Trace {
        match self.traversal {
            Traversal::Bvh if !self.features.two_level && self.features.packed_nodes => {
                bvh::traverse_packed(self, origin, dir, t_max, shadow)
            }
            Traversal::Bvh => bvh::traverse(self, origin, dir, t_max, shadow),
            Traversal::BruteForce => bvh::traverse_brute_force(self, origin, dir, t_max, shadow),
        }
    }
}

/// The samples of one trace dispatch: radiance, and the first hits when AOVs are on.
#[derive(Clone, Debug, Default)]
pub struct TracedSamples {
    /// Every sample, laid out as the trace stage writes them.
    pub samples: Vec<Sample>,
    /// Their first hits (empty without AOVs).
    pub aovs: Vec<AovSample>,
}

/// Run the trace stage over a tile's trace window (rows in parallel).
pub fn trace_tile(scene: &SceneView, tile: &Tile) -> (TracedSamples, DispatchCounts) {
    let [w, h] = tile.trace_size;
    let spp = tile.sample_count as usize;
    let row_len = (w as usize * spp).max(1);
    let aovs = scene.params.flags & PARAMS_AOVS != 0;
    let mut samples = vec![Sample::default(); w as usize * h as usize * spp];
    let mut aov_samples = vec![AovSample::default(); if aovs { samples.len() } else { 0 }];
    let mut aov_rows: Vec<&mut [AovSample]> = if aovs {
        aov_samples.chunks_mut(row_len).collect()
    } else {
        (0..h).map(|_| &mut [][..]).collect()
    };
    let counts: Vec<RayCounts> = samples
        .par_chunks_mut(row_len)
        .zip(aov_rows.par_iter_mut())
        .enumerate()
        .map(|(y, (row, aov_row))| {
            let mut counts = RayCounts::default();
            if trace::quads(scene) {
                let [ox, oy] = tile.trace_origin;
                for x in (0..w as usize).step_by(4) {
                    let n = (w as usize - x).min(4);
                    let out = &mut row[x * spp..(x + n) * spp];
                    let aov_out = if aovs {
                        &mut aov_row[x * spp..(x + n) * spp]
                    } else {
                        &mut [][..]
                    };
                    let pixels = (ox + x as u32, oy + y as u32, ox + w);
                    trace::trace_pixels4(scene, tile, pixels, out, aov_out, &mut counts);
                }
                return counts;
            }
            for x in 0..w as usize {
                let out = &mut row[x * spp..(x + 1) * spp];
                let aov_out = if aovs {
                    &mut aov_row[x * spp..(x + 1) * spp]
                } else {
                    &mut [][..]
                };
                trace::trace_pixel(
                    scene,
                    tile,
                    tile.trace_origin[0] + x as u32,
                    tile.trace_origin[1] + y as u32,
                    out,
                    aov_out,
                    &mut counts,
                );
            }
            counts
        })
        .collect();
    drop(aov_rows);
    let total = DispatchCounts {
        primary: w as u64 * h as u64 * spp as u64,
        shadow: counts.iter().map(|c| c.shadow).sum(),
        secondary: counts.iter().map(|c| c.secondary).sum(),
    };
    (
        TracedSamples {
            samples,
            aovs: aov_samples,
        },
        total,
    )
}

/// Run the reconstruction stage over a tile's output window, adding to `film` (and to
/// `aov_film`, which is as long as `film` when AOVs are on and empty otherwise).
pub fn reconstruct_tile(
    params: &Params,
    tile: &Tile,
    traced: &TracedSamples,
    film: &mut [FilmPixel],
    aov_film: &mut [AovPixel],
) {
    let w = (tile.out_size[0] as usize).max(1);
    let mut aov_rows: Vec<&mut [AovPixel]> = if aov_film.is_empty() {
        (0..film.len().div_ceil(w)).map(|_| &mut [][..]).collect()
    } else {
        aov_film.chunks_mut(w).collect()
    };
    film.par_chunks_mut(w)
        .zip(aov_rows.par_iter_mut())
        .enumerate()
        .for_each(|(y, (row, aov_row))| {
            let mut unused = AovPixel::default();
            for (x, px) in row.iter_mut().enumerate() {
                let aov = if aov_row.is_empty() {
                    &mut unused
                } else {
                    &mut aov_row[x]
                };
                reconstruct::reconstruct_pixel_aov(
                    params,
                    tile,
                    &traced.samples,
                    &traced.aovs,
                    x as u32,
                    y as u32,
                    px,
                    aov,
                );
            }
        });
}
