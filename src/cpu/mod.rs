//! The CPU twin of every GPU stage: the same algorithms over the same flat buffers,
//! written shader-style so that each module reads side by side with its WGSL file.

pub mod bvh;
pub mod camera;
pub mod intersect;
pub mod reconstruct;
pub mod rng;
pub mod sampling;
pub mod shade;
pub mod trace;

use crate::buffers::SceneBuffers;
use crate::types::*;
use glam::Vec3;
use rayon::prelude::*;
use shade::RayCounts;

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
    /// How intersections are found.
    pub traversal: Traversal,
    /// Brute force: each object's triangle range.
    pub mesh_ranges: Vec<[u32; 2]>,
}

impl<'a> SceneView<'a> {
    /// Borrow a scene's buffers with the render's constants and tables.
    pub fn new(
        buffers: &'a SceneBuffers,
        frame: &'a crate::render::Frame,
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
            traversal,
            mesh_ranges,
        }
    }

    /// Trace a ray with this view's traversal (see [`bvh::traverse`]).
    pub fn trace(&self, origin: Vec3, dir: Vec3, t_max: f32, shadow: bool) -> bvh::Trace {
        match self.traversal {
            Traversal::Bvh => bvh::traverse(self, origin, dir, t_max, shadow),
            Traversal::BruteForce => bvh::traverse_brute_force(self, origin, dir, t_max, shadow),
        }
    }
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

/// Run the trace stage over a tile's trace window (rows in parallel).
pub fn trace_tile(scene: &SceneView, tile: &Tile) -> (Vec<Sample>, DispatchCounts) {
    let [w, h] = tile.trace_size;
    let spp = tile.sample_count as usize;
    let mut samples = vec![Sample::default(); w as usize * h as usize * spp];
    let counts: Vec<RayCounts> = samples
        .par_chunks_mut((w as usize * spp).max(1))
        .enumerate()
        .map(|(y, row)| {
            let mut counts = RayCounts::default();
            for x in 0..w {
                let out = &mut row[x as usize * spp..(x as usize + 1) * spp];
                trace::trace_pixel(
                    scene,
                    tile,
                    tile.trace_origin[0] + x,
                    tile.trace_origin[1] + y as u32,
                    out,
                    &mut counts,
                );
            }
            counts
        })
        .collect();
    let total = DispatchCounts {
        primary: w as u64 * h as u64 * spp as u64,
        shadow: counts.iter().map(|c| c.shadow).sum(),
        secondary: counts.iter().map(|c| c.secondary).sum(),
    };
    (samples, total)
}

/// Run the reconstruction stage over a tile's output window, adding to `film`.
pub fn reconstruct_tile(params: &Params, tile: &Tile, samples: &[Sample], film: &mut [FilmPixel]) {
    let w = tile.out_size[0] as usize;
    film.par_chunks_mut(w.max(1))
        .enumerate()
        .for_each(|(y, row)| {
            for (x, px) in row.iter_mut().enumerate() {
                reconstruct::reconstruct_pixel(params, tile, samples, x as u32, y as u32, px);
            }
        });
}
