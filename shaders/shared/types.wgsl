// GPU data shared by every stage. Each struct here has a Rust twin of the same name in
// `src/types.rs` (a `#[repr(C)]` Pod type); `tests/layout.rs` checks that both agree.

// Must be kept in sync with `BvhNode` in src/types.rs.
// 32 bytes. `prim_count == 0` marks an interior node whose left child is `left_first`
// and whose right child is `left_first + 1`; a leaf covers `prim_count` primitives from
// `left_first` on (triangles in a bottom-level BVH, objects in the top-level BVH).
struct BvhNode {
    aabb_min: vec3<f32>,
    left_first: u32,
    aabb_max: vec3<f32>,
    prim_count: u32,
}

// Must be kept in sync with `PackedNode` in src/types.rs.
// An interior node of a bottom-level BVH holding both children's boxes in half precision
// (rounded outwards), 32 bytes. `bounds_a` packs pack2x16float(left, right) of min x, y,
// z and max x; `bounds_b_children` of max y and z, then the left and right child
// references: an interior node's index, or with PACKED_LEAF set a leaf's first triangle
// (bits 0-26) and triangle count (bits 27-30); PACKED_NONE for no child.
struct PackedNode {
    bounds_a: vec4<u32>,
    bounds_b_children: vec4<u32>,
}

// Must be kept in sync with `Triangle` in src/types.rs.
// A triangle for intersection, in BVH leaf order: its three vertices (not edges, so that
// neighbouring triangles share an edge bit for bit and the test stays watertight).
struct Triangle {
    v0: vec3<f32>,
    // Index into `materials` (an instance's material overrides it).
    material: u32,
    v1: vec3<f32>,
    pad1: u32,
    v2: vec3<f32>,
    pad2: u32,
}

// Must be kept in sync with `TriangleShading` in src/types.rs.
// What shading needs of a triangle (same index as `Triangle`): its three entries in
// `vertices` (`NO_VERTEX` when it has no vertex attributes).
struct TriangleShading {
    vertex0: u32,
    vertex1: u32,
    vertex2: u32,
    pad0: u32,
}

// Must be kept in sync with `Vertex` in src/types.rs.
// Per-vertex shading attributes: the normal (zero when the mesh has none) and the UV.
struct Vertex {
    normal: vec3<f32>,
    u: f32,
    v: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
}

// Must be kept in sync with `Object` in src/types.rs.
// An entry of the top-level BVH: a mesh instance or an analytic primitive, with the
// rows of its affine world-to-object matrix. Analytic primitives are canonical in
// object space: the unit sphere, the cylinder of radius 1 along z from 0 to 1, the unit
// square [0,1]^2 in z = 0 (quads), and the plane z = 0 (infinite planes).
struct Object {
    world_to_object: array<vec4<f32>, 3>,
    kind: u32,
    // `NO_MATERIAL` for a mesh instance that keeps its triangles' materials.
    material: u32,
    // Mesh instances: the root node of the mesh's BVH.
    root: u32,
    flags: u32,
}

// The world box of an entry of the flat walks' object table (shared/flat.wgsl): `lo.w`
// is 1 for an unbounded entry (a plane), which every ray enters. Twin: `FlatBox` in
// src/types.rs.
struct FlatBox {
    lo: vec4<f32>,
    hi: vec4<f32>,
}

// Must be kept in sync with `Material` in src/types.rs.
struct Material {
    ambient: vec3<f32>,
    shininess: f32,
    diffuse: vec3<f32>,
    reflectivity: f32,
    specular: vec3<f32>,
    transparency: f32,
    uv_scale: vec2<f32>,
    ior: f32,
    bump_strength: f32,
    // Index into `textures`, or `NO_TEXTURE`.
    texture: u32,
    bump: u32,
    // Tangent-space normal map, or `NO_TEXTURE`.
    normal_map: u32,
    // `MATERIAL_*` bits.
    flags: u32,
    // Emitted radiance, added unlit.
    emission: vec3<f32>,
    normal_scale: f32,
    // Texture coordinates: uv' = uv_offset + R * (uv_scale * uv) with
    // R = [[cos, sin], [-sin, cos]] and uv_rotation = (cos, sin).
    uv_offset: vec2<f32>,
    uv_rotation: vec2<f32>,
}

// Must be kept in sync with `Light` in src/types.rs.
struct Light {
    // Point and spot lights: the position. Directional lights: the direction the light
    // travels.
    position: vec3<f32>,
    kind: u32,
    color: vec3<f32>,
    // `FALLOFF_NONE` or `FALLOFF_INVERSE_SQUARE`.
    falloff: u32,
    // Spot lights: the unit direction of the cone's axis and the cosines of the inner
    // and outer cones' half-angles.
    direction: vec3<f32>,
    cos_inner: f32,
    cos_outer: f32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// Must be kept in sync with `TextureInfo` in src/types.rs.
// An image in `texels` (one RGBA8 word per texel, row 0 at the top).
struct TextureInfo {
    offset: u32,
    width: u32,
    height: u32,
    // `TEXTURE_SRGB` when the texels are sRGB-encoded colour, `TEXTURE_GRADIENT` for a
    // bump map's height gradient.
    flags: u32,
    // Mip levels; level k (max(1, width >> k) by max(1, height >> k) texels) follows
    // level k - 1 in `texels`.
    levels: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// Must be kept in sync with `Params` in src/types.rs.
// The scene-wide constants of a render.
struct Params {
    camera_origin: vec3<f32>,
    width: u32,
    // Unit view direction.
    camera_forward: vec3<f32>,
    height: u32,
    // Camera right, scaled by tan(fov / 2) * aspect.
    camera_right: vec3<f32>,
    max_depth: u32,
    // Camera up, scaled by tan(fov / 2).
    camera_up: vec3<f32>,
    light_count: u32,
    background: vec3<f32>,
    // First object outside the top-level BVH (infinite planes).
    unbounded_first: u32,
    ambient: vec3<f32>,
    unbounded_count: u32,
    // Zero when the scene has no bounded objects (the top-level BVH is empty).
    tlas_size: u32,
    spp: u32,
    sampler_kind: u32,
    seed: u32,
    halton_bases: vec2<u32>,
    filter_kind: u32,
    flags: u32,
    filter_radius: f32,
    filter_sigma: f32,
    // Poisson disk sampler: points per pattern and patterns in `sample_table`.
    table_points: u32,
    table_patterns: u32,
    // Stratified sampler: strata across and down (strata.x * strata.y >= spp).
    strata: vec2<u32>,
    // With PACKED_NODES: the root of the one mesh's packed BVH.
    packed_root: u32,
    // Spread angle (radians) of a camera ray's cone: the angle one pixel subtends.
    pixel_spread: f32,
    // FLAT scenes: the analytic entries at the start of `flat_objects` (shared/flat.wgsl)
    // and the mesh entries after them.
    flat_analytic: u32,
    flat_meshes: u32,
    pad0: u32,
    pad1: u32,
}

// Must be kept in sync with `Tile` in src/types.rs.
// One dispatch's window of the image: the pixels it traces (`trace_*`, the output window
// grown by the filter's reach) and the pixels it reconstructs (`out_*`).
struct Tile {
    trace_origin: vec2<u32>,
    trace_size: vec2<u32>,
    out_origin: vec2<u32>,
    out_size: vec2<u32>,
    // First sample index of this batch and the number of samples per pixel in it.
    sample_first: u32,
    sample_count: u32,
    // Always 0 (see shared/uniforms.wgsl).
    zero: u32,
    // 1 in a tile's first batch: the film's pixels are written without being read (the
    // host does not clear the film); 0: the batch adds to them.
    film_fresh: u32,
}

// Must be kept in sync with `Sample` in src/types.rs.
// A traced sample: its position in image coordinates (pixels, y down) and its radiance.
struct Sample {
    x: f32,
    y: f32,
    r: f32,
    g: f32,
    b: f32,
}

// Must be kept in sync with `AovSample` in src/types.rs.
// What a sample's camera ray hit first: distance along the ray (negative for a miss),
// shading normal and albedo (diffuse colour times texture). Written only with AOVs on.
struct AovSample {
    depth: f32,
    normal_x: f32,
    normal_y: f32,
    normal_z: f32,
    albedo_r: f32,
    albedo_g: f32,
    albedo_b: f32,
}

// The AOV sample of a camera ray that hit nothing.
fn miss_aov() -> AovSample {
    return AovSample(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
}

// Must be kept in sync with `AovPixel` in src/types.rs.
// A reconstructed pixel's AOV sums: depth weighted over the samples that hit something
// (`hit_weight`), normal and albedo weighted over all (the film's weight).
struct AovPixel {
    depth: f32,
    hit_weight: f32,
    normal_x: f32,
    normal_y: f32,
    normal_z: f32,
    albedo_r: f32,
    albedo_g: f32,
    albedo_b: f32,
}

// Must be kept in sync with `FilmPixel` in src/types.rs.
// A reconstructed pixel: the weighted sum of its samples' radiance and the sum of weights.
struct FilmPixel {
    r: f32,
    g: f32,
    b: f32,
    weight: f32,
}

// Must be kept in sync with the constants in src/types.rs.
const NO_VERTEX: u32 = 0xffffffffu;
const NO_MATERIAL: u32 = 0xffffffffu;
const NO_TEXTURE: u32 = 0xffffffffu;
const OBJECT_MESH: u32 = 0u;
const OBJECT_SPHERE: u32 = 1u;
const OBJECT_CYLINDER: u32 = 2u;
const OBJECT_QUAD: u32 = 3u;
const OBJECT_PLANE: u32 = 4u;
const OBJECT_FLAG_CAPS: u32 = 1u;
const LIGHT_POINT: u32 = 0u;
const LIGHT_DIRECTIONAL: u32 = 1u;
const LIGHT_SPOT: u32 = 2u;
const FALLOFF_NONE: u32 = 0u;
const FALLOFF_INVERSE_SQUARE: u32 = 1u;
const TEXTURE_SRGB: u32 = 1u;
// A bump map's height gradient (two i16 a texel), not an image.
const TEXTURE_GRADIENT: u32 = 2u;
const MATERIAL_BILINEAR: u32 = 1u;
const PACKED_LEAF: u32 = 0x80000000u;
const PACKED_NONE: u32 = 0xffffffffu;
// `Params::flags` bits. Must be kept in sync with the constants in src/types.rs.
const PARAMS_TRANSPARENT_SHADOWS: u32 = 1u;
const PARAMS_AOVS: u32 = 2u;
