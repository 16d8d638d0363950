//! The frame of a render: the scene constants ([`Params`]), the sample tables and the
//! parts of the trace the scene uses ([`Features`]), shared by both backends.

use crate::buffers::SceneBuffers;
use crate::film::SamplingSettings;
use crate::scene::Scene;
use crate::types::{
    OBJECT_CYLINDER, OBJECT_PLANE, OBJECT_QUAD, OBJECT_SPHERE, PARAMS_AOVS, PARAMS_TRANSPARENT_SHADOWS,
    Params,
};

pub use crate::buffers::{FLAT_GROUP, FLAT_GROUPED_MESHES, FLAT_GROUPS, FLAT_MAX_ANALYTIC, FLAT_MESH_GROUPS, FLAT_MAX_MESHES, FLAT_OBJECTS};

/// Lights a scene has at most for the trace stage to read them from a uniform buffer
/// (`LIGHT_TABLE_SIZE` in shaders/trace.wgsl: 16 KiB, the least uniform block size
/// that OpenGL ES 3 guarantees, so that the table binds on every backend).
pub const LIGHT_TABLE_SIZE: usize = 256;

/// The most rays a task stack holds: one more than the deepest ray tree
/// ([`MAX_DEPTH`](crate::scene::MAX_DEPTH)), and the size `tasks` is declared with in
/// shaders/trace.wgsl (`TASK_STACK_SIZE`, checked by tests/it/layout.rs).
pub const TASK_STACK_MAX: u32 = crate::scene::MAX_DEPTH + 2;

/// Every analytic kind ([`Features::analytic_kinds`] of the general shader).
pub const ALL_ANALYTIC_KINDS: u32 = u32::MAX;

/// The analytic kinds among a scene's objects, bit `1 << kind` for each.
fn analytic_kinds(buffers: &SceneBuffers) -> u32 {
    buffers
        .objects
        .iter()
        .filter(|o| o.kind != crate::types::OBJECT_MESH)
        .fold(0, |bits, o| bits | 1u32.checked_shl(o.kind).unwrap_or(0))
}

/// Whether flat scenes may be traced as such: `STRAHL_FLAT=0` keeps every scene on the
/// top-level walk (for measuring the two against each other).
fn flat_allowed() -> bool {
    std::env::var("STRAHL_FLAT").map_or(true, |v| v.trim() != "0")
}

/// Whether a scene without a ray tree takes the row packets' quads (see
/// [`Features::quads`]): one mesh in world space, or as `STRAHL_QUADS` says.
fn quads_for(one_world_mesh: bool, flat: bool) -> bool {
    match std::env::var("STRAHL_QUADS").as_deref().map(str::trim) {
        Ok("0") => false,
        Ok("1") => one_world_mesh || flat,
        _ => one_world_mesh,
    }
}

/// Which parts of the trace the scene uses: the twin of the pipeline-overridable
/// constants in `shaders/shared/features.wgsl`. Turning a part off only skips work whose
/// result would not change the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Features {
    /// Walk the top-level BVH (off: the scene is one mesh in world space).
    pub two_level: bool,
    /// Traverse the world mesh's packed BVH (without `two_level`, or with `flat`).
    pub packed_nodes: bool,
    /// With `two_level`: at most [`FLAT_MAX_ANALYTIC`] analytic objects and
    /// [`FLAT_MAX_MESHES`] meshes ([`FLAT_OBJECTS`] in all), every mesh (the world mesh
    /// and any instances left after baking) with a packed BVH, so that a ray tests the
    /// analytic objects whose boxes it enters and walks the packed BVH of each mesh it
    /// enters instead of the top-level BVH (`SceneBuffers::flat_objects`).
    pub flat: bool,
    /// With `flat`: some mesh is an instance (not baked), so that the flat walks move
    /// each mesh's rays into its space; without, the one mesh is the world mesh, walked
    /// in world space.
    pub flat_instances: bool,
    /// With `flat_instances`: more meshes than [`FLAT_GROUPED_MESHES`], so that the flat
    /// walks test the boxes of groups of [`FLAT_GROUP`] meshes first and a mesh's box
    /// only where some ray of the row enters its group's (`SceneBuffers::flat_groups`).
    pub flat_grouped: bool,
    /// With `flat`: more analytic objects than [`FLAT_GROUPED_MESHES`], so that the flat
    /// walks test the boxes of groups of [`FLAT_GROUP`] of them first (as `flat_grouped`
    /// does for meshes).
    pub flat_analytic_grouped: bool,
    /// With the row packets, each lane traces four pixels (the `main_quads` entry point
    /// of shaders/trace.wgsl; not a pipeline constant): one mesh in world space without
    /// a ray tree. Elsewhere each lane traces one pixel and its ray tree: on flat scenes
    /// the four inlined copies of the analytic tests took Mesa 25's lavapipe 8 to 34 s to
    /// compile (docs/performance.md). For measuring, `STRAHL_QUADS=1` gives flat scenes
    /// without a ray tree the quads too, `STRAHL_QUADS=0` gives them to no scene.
    pub quads: bool,
    /// The analytic kinds that occur, bit `1 << kind` for each (`OBJECT_SPHERE` ...),
    /// passed as one boolean constant per kind (`SPHERES` ...): the shader compiles out
    /// the intersection and surface code of the others, which lavapipe on Mesa 22.3
    /// would run for every analytic object and surface (docs/performance.md).
    /// [`ALL_ANALYTIC_KINDS`] in the general shader.
    pub analytic_kinds: u32,
    /// Some object is a mesh (the world mesh or an instance). Without, the shader holds
    /// no triangle surface code, which lavapipe on Mesa 22.3 would run on the stand-in
    /// surface of every row with a miss (docs/performance.md, twelfth stop).
    pub meshes: bool,
    /// Some triangle has vertex attributes.
    pub vertex_attributes: bool,
    /// Some material has a colour texture.
    pub textures: bool,
    /// Some material has a bump map or a normal map.
    pub bump: bool,
    /// Some material has a normal map (within `bump`): without, the shader holds no
    /// normal-map lookup, which lavapipe on Mesa 22 would run for every surface (it runs
    /// every branch; docs/performance.md).
    pub normal_maps: bool,
    /// Some material has a specular colour.
    pub specular: bool,
    /// Secondary rays are traced.
    pub ray_tree: bool,
    /// Shadow rays look at every crossing.
    pub transparent_shadows: bool,
    /// The lights are read from the uniform light table (at most [`LIGHT_TABLE_SIZE`]).
    pub light_table: bool,
    /// The filter reaches no neighbouring pixel (radius at most 0.5): the trace stage
    /// adds its samples to the film itself and the reconstruction stage does not run
    /// (the GPU path; the CPU twin reconstructs the same sums either way).
    pub film_in_trace: bool,
    /// AOVs are written.
    pub aovs: bool,
    /// Rays the trace stage's task stack holds (`tasks` in shaders/trace.wgsl): one more
    /// than `max_depth` with a ray tree (a binary tree walked depth first keeps at most
    /// that many), else one. The GPU sizes the array to it (`gpu::trace`): each access
    /// to a private array lavapipe lowers to a chain of branches over its length, and a
    /// stack of 18 took Mesa 22.3 2.6 s longer to compile than one of 7 on room.toml
    /// (docs/performance.md). Not a pipeline constant: WGSL sizes private arrays by
    /// constants only.
    pub task_stack: u32,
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
            flat: false,
            flat_instances: false,
            flat_grouped: false,
            flat_analytic_grouped: false,
            quads: false,
            analytic_kinds: ALL_ANALYTIC_KINDS,
            meshes: true,
            vertex_attributes: true,
            textures: true,
            bump: true,
            normal_maps: true,
            specular: true,
            ray_tree: true,
            transparent_shadows: true,
            light_table: false,
            film_in_trace: false,
            aovs: true,
            task_stack: TASK_STACK_MAX,
            sampler,
            filter,
        }
    }

    /// Whether the trace stage may take the row packets (shared/rows.wgsl): one mesh in
    /// world space over packed nodes, or a flat scene.
    pub fn allows_packets(&self) -> bool {
        (!self.two_level && self.packed_nodes) || self.flat
    }

    /// These features for a trace that walks a flat scene as such only with the row
    /// `packets`: a lane walking alone, and the CPU twin, walk the top level instead,
    /// which measured as fast or faster there (docs/performance.md).
    pub fn walked_flat(&self, packets: bool) -> Self {
        Self {
            flat: self.flat && packets,
            flat_instances: self.flat_instances && packets,
            flat_grouped: self.flat_grouped && packets,
            flat_analytic_grouped: self.flat_analytic_grouped && packets,
            ..*self
        }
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
        let flat = !one_world_mesh && flat_allowed() && !buffers.flat_objects.is_empty();
        let m = &buffers.materials;
        let textures = m.iter().any(|m| m.texture != NO_TEXTURE);
        let bump = m
            .iter()
            .any(|m| m.bump != NO_TEXTURE || m.normal_map != NO_TEXTURE);
        let ray_tree = params.max_depth > 0
            && m.iter()
                .any(|m| m.reflectivity > 0.0 || m.transparency > 0.0);
        Self {
            two_level: !one_world_mesh,
            quads: !ray_tree && quads_for(one_world_mesh, flat),
            packed_nodes: (one_world_mesh || flat) && !buffers.packed_nodes.is_empty(),
            flat,
            flat_instances: flat && buffers.instances > 0,
            flat_grouped: flat
                && buffers.instances > 0
                && buffers.flat_objects.len() - buffers.flat_analytic as usize > FLAT_GROUPED_MESHES,
            flat_analytic_grouped: flat && buffers.flat_analytic as usize > FLAT_GROUPED_MESHES,
            analytic_kinds: analytic_kinds(buffers),
            meshes: buffers.objects.iter().any(|o| o.kind == OBJECT_MESH),
            vertex_attributes: !buffers.vertices.is_empty(),
            textures,
            bump,
            normal_maps: m.iter().any(|m| m.normal_map != NO_TEXTURE),
            specular: m.iter().any(|m| m.specular.iter().any(|&c| c > 0.0)),
            ray_tree,
            transparent_shadows: params.flags & PARAMS_TRANSPARENT_SHADOWS != 0,
            light_table: buffers.lights.len() <= LIGHT_TABLE_SIZE,
            film_in_trace: crate::film::filter_reach(params.filter_radius) == 0,
            aovs: params.flags & PARAMS_AOVS != 0,
            task_stack: if ray_tree {
                (params.max_depth + 1).min(TASK_STACK_MAX)
            } else {
                1
            },
            sampler: params.sampler_kind,
            filter: params.filter_kind,
        }
    }

    /// Whether a flat scene may take the row packets' quads where a context is set to
    /// (`GpuContext::with_flat_quads`, for measuring): no instance, texture, bump map or
    /// ray tree (whose four copies a lane compile for long and gained little:
    /// planet.toml 1.04x to 1.08x for 0.6 s to 0.7 s more compile; docs/performance.md,
    /// twenty-first stop), at most one word of analytic objects, and `STRAHL_QUADS` not
    /// `0`.
    pub fn fits_flat_quads(&self) -> bool {
        self.flat
            && !self.flat_instances
            && !self.flat_analytic_grouped
            && !self.textures
            && !self.bump
            && !self.ray_tree
            && std::env::var("STRAHL_QUADS").map_or(true, |v| v.trim() != "0")
    }

    /// Whether analytic primitives exist.
    pub fn analytic(&self) -> bool {
        self.analytic_kinds != 0
    }

    /// Whether analytic `kind` (`OBJECT_SPHERE` ...) may occur.
    pub fn has_analytic(&self, kind: u32) -> bool {
        kind < u32::BITS && self.analytic_kinds & (1 << kind) != 0
    }

    /// The pipeline constants of `shaders/shared/features.wgsl`.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        vec![
            ("TWO_LEVEL", b(self.two_level)),
            ("PACKED_NODES", b(self.packed_nodes)),
            ("FLAT", b(self.flat)),
            ("FLAT_INSTANCES", b(self.flat_instances)),
            ("FLAT_GROUPED", b(self.flat_grouped)),
            ("FLAT_ANALYTIC_GROUPED", b(self.flat_analytic_grouped)),
            ("ANALYTIC", b(self.analytic())),
            ("SPHERES", b(self.has_analytic(OBJECT_SPHERE))),
            ("CYLINDERS", b(self.has_analytic(OBJECT_CYLINDER))),
            ("QUAD_SHAPES", b(self.has_analytic(OBJECT_QUAD))),
            ("PLANES", b(self.has_analytic(OBJECT_PLANE))),
            ("MESHES", b(self.meshes)),
            ("VERTEX_ATTRIBUTES", b(self.vertex_attributes)),
            ("TEXTURES", b(self.textures)),
            ("BUMP", b(self.bump)),
            ("NORMAL_MAPS", b(self.normal_maps)),
            ("SPECULAR", b(self.specular)),
            ("RAY_TREE", b(self.ray_tree)),
            ("TRANSPARENT_SHADOWS", b(self.transparent_shadows)),
            ("LIGHT_TABLE", b(self.light_table)),
            ("FILM_IN_TRACE", b(self.film_in_trace)),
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
        flat_analytic: buffers.flat_analytic,
        flat_meshes: buffers.flat_objects.len() as u32 - buffers.flat_analytic,
        pad0: 0,
        pad1: 0,
        pixel_spread: crate::scene::mip::pixel_spread(cam.fov, height),
    }
}
