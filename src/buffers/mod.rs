//! The scene as flat buffers: a two-level BVH (one bottom-level BVH per mesh, a
//! top-level BVH over mesh instances and analytic primitives) plus triangle, object,
//! material, light and texture buffers. Both backends trace these same buffers.

use crate::bvh::{self, Aabb, BuildOptions, Bvh};
use crate::error::Result;
use crate::scene::{self, Light as SceneLight, Mesh, Scene, Shape};
use crate::types::*;
use glam::{Mat4, Vec3};
use std::time::Instant;

pub mod flat;
pub use flat::{FLAT_GROUP, FLAT_GROUPED_MESHES, FLAT_GROUPS, FLAT_MAX_ANALYTIC, FLAT_MESH_GROUPS, FLAT_MAX_MESHES, FLAT_OBJECTS};

/// Build settings of the two levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelOptions {
    /// Bottom-level (triangle) BVHs.
    pub blas: BuildOptions,
    /// The top-level BVH over objects.
    pub tlas: BuildOptions,
    /// Mesh instances are baked into the world mesh when the scene has at most this many
    /// triangles (instances counted again; see `scene::flatten`), so that one packed BVH
    /// holds every triangle, and quads as two triangles each where the world mesh stays
    /// within it; zero keeps every instance in the two-level BVH and every quad analytic.
    pub flatten_triangles: u64,
}

/// Whether quads are baked into the world mesh as two triangles each (with
/// [`AccelOptions::flatten_triangles`] above zero): `STRAHL_QUAD_TRIANGLES=0` keeps them
/// analytic, for measuring the two against each other (docs/performance.md).
fn quad_triangles() -> bool {
    std::env::var("STRAHL_QUAD_TRIANGLES").map_or(true, |v| v.trim() != "0")
}

/// The default [`AccelOptions::flatten_triangles`]: about 250 MB of buffers at most.
pub const FLATTEN_TRIANGLES: u64 = 1 << 21;

impl Default for AccelOptions {
    fn default() -> Self {
        Self {
            blas: BuildOptions::default(),
            tlas: BuildOptions {
                max_leaf_size: 1,
                max_depth: 24,
                ..Default::default()
            },
            flatten_triangles: FLATTEN_TRIANGLES,
        }
    }
}

/// Numbers about a build, for `strahl bench` and the logs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuildStats {
    /// Wall time of all BVH builds, in seconds.
    pub build_seconds: f64,
    /// Triangles stored (instanced meshes once).
    pub triangles: usize,
    /// Nodes of all BVHs.
    pub nodes: usize,
    /// Nodes of the top-level BVH.
    pub tlas_nodes: usize,
    /// Number of bottom-level BVHs.
    pub blas_count: usize,
    /// SAH cost of the largest bottom-level BVH.
    pub sah_cost: f32,
    /// Leaf-size histogram of all bottom-level BVHs.
    pub leaf_histogram: Vec<usize>,
    /// Deepest bottom-level leaf.
    pub max_depth: u32,
}

/// Everything a trace reads, flat and GPU-ready.
#[derive(Clone, Debug, Default)]
pub struct SceneBuffers {
    /// Top-level nodes first (`tlas_size` of them), then each mesh's nodes.
    pub nodes: Vec<BvhNode>,
    /// Triangles in leaf order.
    pub triangles: Vec<Triangle>,
    /// Shading data per triangle.
    pub shading: Vec<TriangleShading>,
    /// Vertex attributes.
    pub vertices: Vec<Vertex>,
    /// Objects in top-level leaf order, then the unbounded ones.
    pub objects: Vec<Object>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Lights.
    pub lights: Vec<Light>,
    /// Texture table.
    pub textures: Vec<TextureInfo>,
    /// All texels.
    pub texels: Vec<u32>,
    /// The world mesh's BVH in the GPU's compact layout (see `bvh::packed`), empty
    /// when there is no world mesh or it does not fit the layout; in a flat scene with
    /// mesh instances, each instanced mesh's packed BVH after it.
    pub packed_nodes: Vec<PackedNode>,
    /// The packed root of the world mesh.
    pub packed_root: u32,
    /// The flat walks' object table (see [`flat::table`]), empty where the scene is not
    /// flat: at most [`FLAT_OBJECTS`] objects, every mesh's BVH packed.
    pub flat_objects: Vec<Object>,
    /// Analytic entries at the start of `flat_objects` (the meshes follow them).
    pub flat_analytic: u32,
    /// The world box of each entry of `flat_objects`.
    pub flat_boxes: Vec<FlatBox>,
    /// The boxes of groups of its meshes and analytic objects ([`flat::group_boxes`]; empty where the scene
    /// is not flat).
    pub flat_groups: Vec<FlatBox>,
    /// Nodes of the top-level BVH (zero when it is empty).
    pub tlas_size: u32,
    /// First unbounded object.
    pub unbounded_first: u32,
    /// Number of unbounded objects.
    pub unbounded_count: u32,
    /// Number of mesh instances left in the two-level BVH (not baked).
    pub instances: u32,
    /// Build numbers.
    pub stats: BuildStats,
}

/// A bottom-level BVH before it is placed in the node buffer.
struct Blas {
    bvh: Bvh,
    tri_offset: u32,
}

impl SceneBuffers {
    /// Build the BVHs and pack the scene's buffers.
    pub fn build(scene: &Scene, options: &AccelOptions) -> Result<Self> {
        let start = Instant::now();
        let geometry = scene.geometry_flattened(options.flatten_triangles, quad_triangles());
        let mut out = SceneBuffers::default();

        // Bottom level: the world mesh and every instanced mesh, each a BVH in its space.
        let mut blases: Vec<Blas> = Vec::new();
        let mut blas_of_mesh: Vec<Option<usize>> = vec![None; geometry.meshes.len()];
        let world_blas = if geometry.world_mesh.triangles.is_empty() {
            None
        } else {
            blases.push(out.add_mesh(&geometry.world_mesh, &options.blas));
            Some(0)
        };
        for o in geometry.objects.iter() {
            if let Shape::Instance { mesh } = o.shape {
                if blas_of_mesh[mesh].is_none() {
                    blas_of_mesh[mesh] = Some(blases.len());
                    blases.push(out.add_mesh(&geometry.meshes[mesh], &options.blas));
                }
            }
        }

        // Objects and their world boxes.
        let mut objects: Vec<(Object, Option<Aabb>)> = Vec::new();
        let blas_box = |b: usize| bvh::node_box(&blases[b].bvh.nodes[0]);
        if let Some(b) = world_blas {
            objects.push((
                object(OBJECT_MESH, &Mat4::IDENTITY, NO_MATERIAL, 0, 0),
                Some(blas_box(b)),
            ));
        }
        let mut object_blas: Vec<Option<usize>> = Vec::new();
        if world_blas.is_some() {
            object_blas.push(world_blas);
        }
        for o in geometry.objects.iter() {
            let material = o.material.unwrap_or(NO_MATERIAL);
            let m = &o.object_to_world;
            let (kind, flags, bounds, blas) = match o.shape {
                Shape::Sphere => (OBJECT_SPHERE, 0, Some(ellipsoid_box(m)), None),
                Shape::Cylinder { caps } => {
                    let flags = if caps { OBJECT_FLAG_CAPS } else { 0 };
                    let canonical = Aabb {
                        min: Vec3::new(-1.0, -1.0, 0.0),
                        max: Vec3::ONE,
                    };
                    (
                        OBJECT_CYLINDER,
                        flags,
                        Some(transform_box(m, &canonical)),
                        None,
                    )
                }
                Shape::Quad => {
                    let canonical = Aabb {
                        min: Vec3::ZERO,
                        max: Vec3::new(1.0, 1.0, 0.0),
                    };
                    (OBJECT_QUAD, 0, Some(transform_box(m, &canonical)), None)
                }
                Shape::Plane => (OBJECT_PLANE, 0, None, None),
                Shape::Instance { mesh } => {
                    out.instances += 1;
                    let b = blas_of_mesh[mesh].expect("instanced meshes have a BLAS");
                    (
                        OBJECT_MESH,
                        0,
                        Some(transform_box(m, &blas_box(b))),
                        Some(b),
                    )
                }
            };
            let mut obj = object(kind, m, material, 0, flags);
            obj.flags = flags;
            objects.push((obj, bounds));
            object_blas.push(blas);
        }

        // Top level over the bounded objects; unbounded ones (planes) follow its leaves.
        let bounded: Vec<usize> = (0..objects.len())
            .filter(|&i| objects[i].1.is_some())
            .collect();
        let boxes: Vec<Aabb> = bounded.iter().map(|&i| objects[i].1.unwrap()).collect();
        if boxes.len() > 1 << (options.tlas.max_depth - 1) {
            return Err(crate::Error::invalid(
                crate::error::Location::file(&scene.path),
                "objects",
                format!(
                    "{} objects are more than the top-level BVH holds ({})",
                    boxes.len(),
                    1u64 << (options.tlas.max_depth - 1)
                ),
            ));
        }
        let tlas = bvh::build(&boxes, &options.tlas);
        assert!(
            tlas.nodes.iter().all(|n| n.prim_count <= 1),
            "top-level leaves hold one object"
        );
        let tlas_size = tlas.nodes.len() as u32;

        // Node buffer: top level, then every bottom level at its offset.
        out.nodes = tlas.nodes.clone();
        let mut blas_root = Vec::with_capacity(blases.len());
        for blas in &blases {
            let base = out.nodes.len() as u32;
            blas_root.push(base);
            // In parallel: most of the time is the first touch of the new pages.
            use rayon::prelude::*;
            out.nodes.par_extend(blas.bvh.nodes.par_iter().map(|n| {
                let mut n = *n;
                n.left_first += if n.is_leaf() { blas.tri_offset } else { base };
                n
            }));
        }
        let place = |i: usize| {
            let mut o = objects[i].0;
            if let Some(b) = object_blas[i] {
                o.root = blas_root[b];
            }
            o
        };
        out.objects = tlas
            .indices
            .iter()
            .map(|&k| place(bounded[k as usize]))
            .collect();
        out.tlas_size = tlas_size;
        out.unbounded_first = out.objects.len() as u32;
        let unbounded: Vec<usize> = (0..objects.len())
            .filter(|&i| objects[i].1.is_none())
            .collect();
        for &i in &unbounded {
            out.objects.push(place(i));
        }
        out.unbounded_count = out.objects.len() as u32 - out.unbounded_first;

        // The meshes' BVHs packed for the GPU, and the flat table.
        let ranges: Vec<std::ops::Range<usize>> = blases
            .iter()
            .zip(&blas_root)
            .map(|(b, &root)| root as usize..root as usize + b.bvh.nodes.len())
            .collect();
        let object_blas: Vec<Option<usize>> = tlas
            .indices
            .iter()
            .map(|&k| object_blas[bounded[k as usize]])
            .chain(unbounded.iter().map(|&i| object_blas[i]))
            .collect();
        let bounds: Vec<Option<Aabb>> = tlas
            .indices
            .iter()
            .map(|&k| objects[bounded[k as usize]].1)
            .chain(unbounded.iter().map(|_| None))
            .collect();
        let packed = flat::pack_meshes(&out, &ranges, world_blas, &object_blas, &bounds);
        (out.packed_nodes, out.packed_root) = (packed.nodes, packed.world_root);
        let table = packed.table;
        (out.flat_objects, out.flat_boxes) = (table.objects, table.boxes);
        out.flat_groups = table.groups;
        out.flat_analytic = table.analytic;

        out.pack_materials(scene);
        out.lights = scene.lights.iter().map(pack_light).collect();

        // Stats.
        out.stats.build_seconds = start.elapsed().as_secs_f64();
        out.stats.triangles = out.triangles.len();
        out.stats.nodes = out.nodes.len();
        out.stats.tlas_nodes = tlas_size as usize;
        out.stats.blas_count = blases.len();
        if let Some(largest) = blases.iter().max_by_key(|b| b.bvh.indices.len()) {
            out.stats.sah_cost = largest.bvh.sah_cost(options.blas.traversal_cost);
        }
        for b in &blases {
            let h = b.bvh.leaf_histogram();
            if out.stats.leaf_histogram.len() < h.len() {
                out.stats.leaf_histogram.resize(h.len(), 0);
            }
            for (k, c) in h.iter().enumerate() {
                out.stats.leaf_histogram[k] += c;
            }
            out.stats.max_depth = out.stats.max_depth.max(b.bvh.depth());
        }
        Ok(out)
    }

    /// Build a mesh's BVH and append its triangles in leaf order.
    fn add_mesh(&mut self, mesh: &Mesh, options: &BuildOptions) -> Blas {
        use rayon::prelude::*;
        let boxes: Vec<Aabb> = (0..mesh.triangles.len())
            .into_par_iter()
            .map(|t| Aabb::from_points(&mesh.corners(t)))
            .collect();
        let bvh = bvh::build(&boxes, options);
        let tri_offset = self.triangles.len() as u32;
        let with_vertices = mesh.has_normals || mesh.has_uvs;
        let vertex_base = self.vertices.len() as u32;
        if with_vertices {
            self.vertices
                .extend(mesh.normals.iter().zip(&mesh.uvs).map(|(n, uv)| Vertex {
                    normal: n.to_array(),
                    u: uv.x,
                    v: uv.y,
                    ..Default::default()
                }));
        }
        // The triangles in leaf order, with their shading data.
        self.triangles.par_extend(bvh.indices.par_iter().map(|&t| {
            let [a, b, c] = mesh.corners(t as usize);
            Triangle {
                v0: a.to_array(),
                v1: b.to_array(),
                v2: c.to_array(),
                material: mesh.materials[t as usize],
                ..Default::default()
            }
        }));
        self.shading.par_extend(bvh.indices.par_iter().map(|&t| {
            let [vertex0, vertex1, vertex2] = if with_vertices {
                mesh.triangles[t as usize].map(|i| vertex_base + i)
            } else {
                [NO_VERTEX; 3]
            };
            TriangleShading {
                vertex0,
                vertex1,
                vertex2,
                pad0: 0,
            }
        }));
        Blas { bvh, tri_offset }
    }

    fn pack_materials(&mut self, scene: &Scene) {
        let storage = scene::mip::texture_storage(scene);
        let textures = scene::mip::fit_textures(&scene.textures, &storage, TEXEL_BUDGET);
        // Per scene texture: its image's entry and its gradient's (bump maps).
        let mut image_index = vec![NO_TEXTURE; textures.len()];
        let mut gradient_index = vec![NO_TEXTURE; textures.len()];
        for (k, (t, s)) in textures.iter().zip(&storage).enumerate() {
            if s.image {
                let levels = if s.mipped {
                    scene::mip::level_count(t.width, t.height)
                } else {
                    1
                };
                let flags = if t.srgb { TEXTURE_SRGB } else { 0 };
                image_index[k] = self.push_texture(t, flags, levels, &t.texels);
                if s.mipped {
                    self.texels.extend(scene::mip::mip_levels(t));
                }
            }
            if s.gradient {
                let gradient = scene::texture::height_gradient(t);
                gradient_index[k] = self.push_texture(t, TEXTURE_GRADIENT, 1, &gradient);
            }
        }
        let tex = |i: Option<usize>| i.map_or(NO_TEXTURE, |i| image_index[i]);
        self.materials = scene
            .materials
            .iter()
            .map(|m| Material {
                ambient: m.desc.ambient.to_array(),
                shininess: m.desc.shininess,
                diffuse: m.desc.diffuse.to_array(),
                reflectivity: m.desc.reflect,
                specular: m.desc.specular.to_array(),
                transparency: m.desc.transparency,
                uv_scale: m.desc.uv_scale.to_array(),
                ior: m.desc.ior,
                bump_strength: m.desc.bump_strength,
                texture: tex(m.texture),
                bump: m.bump.map_or(NO_TEXTURE, |i| gradient_index[i]),
                normal_map: tex(m.normal_map),
                flags: if scene::mip::filter_of(scene, m) == scene::TextureFilter::Bilinear {
                    MATERIAL_BILINEAR
                } else {
                    0
                },
                emission: m.desc.emission.to_array(),
                normal_scale: m.desc.normal_scale,
                uv_offset: m.desc.uv_offset.to_array(),
                uv_rotation: [m.desc.uv_rotation.cos(), m.desc.uv_rotation.sin()],
            })
            .collect();
        if self.materials.is_empty() {
            // Keep every binding non-empty.
            self.materials.push(Material::default());
        }
    }

    /// Append a texture table entry for `t`'s size with its full-size `texels`; returns
    /// the entry's index (further mip levels follow the texels).
    fn push_texture(&mut self, t: &scene::Texture, flags: u32, levels: u32, texels: &[u32]) -> u32 {
        self.textures.push(TextureInfo {
            offset: self.texels.len() as u32,
            width: t.width,
            height: t.height,
            flags,
            levels,
            ..Default::default()
        });
        self.texels.extend_from_slice(texels);
        self.textures.len() as u32 - 1
    }

    /// Bytes of geometry per stored triangle (nodes, triangles, shading, vertices).
    pub fn bytes_per_triangle(&self) -> f64 {
        let bytes = self.nodes.len() * size_of::<BvhNode>()
            + self.triangles.len() * size_of::<Triangle>()
            + self.shading.len() * size_of::<TriangleShading>()
            + self.vertices.len() * size_of::<Vertex>();
        bytes as f64 / self.triangles.len().max(1) as f64
    }
}

/// Most texels of all textures together: what one 128 MiB binding holds (the binding
/// limit of WebGPU's defaults and of lavapipe).
pub const TEXEL_BUDGET: usize = (128 << 20) / 4;

fn object(kind: u32, object_to_world: &Mat4, material: u32, root: u32, flags: u32) -> Object {
    Object {
        world_to_object: scene::transform::affine_rows(&object_to_world.inverse()),
        kind,
        material,
        root,
        flags,
    }
}

fn pack_light(l: &SceneLight) -> Light {
    match *l {
        SceneLight::Point {
            position,
            color,
            inverse_square,
        } => Light {
            position: position.to_array(),
            kind: LIGHT_POINT,
            color: color.to_array(),
            falloff: if inverse_square {
                FALLOFF_INVERSE_SQUARE
            } else {
                FALLOFF_NONE
            },
            ..Default::default()
        },
        SceneLight::Spot {
            position,
            direction,
            color,
            inverse_square,
            inner_angle,
            outer_angle,
        } => Light {
            position: position.to_array(),
            kind: LIGHT_SPOT,
            color: color.to_array(),
            falloff: if inverse_square {
                FALLOFF_INVERSE_SQUARE
            } else {
                FALLOFF_NONE
            },
            direction: direction.to_array(),
            cos_inner: inner_angle.cos(),
            cos_outer: outer_angle.cos(),
            ..Default::default()
        },
        SceneLight::Directional { direction, color } => Light {
            position: direction.to_array(),
            kind: LIGHT_DIRECTIONAL,
            color: color.to_array(),
            falloff: FALLOFF_NONE,
            ..Default::default()
        },
    }
}

/// The world box of a box under an affine map (its eight corners).
fn transform_box(m: &Mat4, b: &Aabb) -> Aabb {
    let mut out = Aabb::EMPTY;
    for k in 0..8 {
        let corner = Vec3::new(
            if k & 1 == 0 { b.min.x } else { b.max.x },
            if k & 2 == 0 { b.min.y } else { b.max.y },
            if k & 4 == 0 { b.min.z } else { b.max.z },
        );
        out = out.grow(m.transform_point3(corner));
    }
    out
}

/// The exact world box of the unit sphere under an affine map.
fn ellipsoid_box(m: &Mat4) -> Aabb {
    let c = m.w_axis.truncate();
    let r = Vec3::new(
        m.row(0).truncate().length(),
        m.row(1).truncate().length(),
        m.row(2).truncate().length(),
    );
    Aabb {
        min: c - r,
        max: c + r,
    }
}
