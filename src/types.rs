//! The flat, GPU-shared data of a render: `#[repr(C)]` Pod twins of the structs in
//! `shaders/shared/types.wgsl`, with the same snake_case names. Both backends read these
//! buffers; `tests/it/layout.rs` checks every size and field offset against naga's layout.

use bytemuck::{Pod, Zeroable};

/// Marks a triangle without vertex attributes (flat shading, no UVs).
pub const NO_VERTEX: u32 = u32::MAX;
/// Marks a mesh instance that keeps its triangles' own materials.
pub const NO_MATERIAL: u32 = u32::MAX;
/// Marks a material without a texture or bump map.
pub const NO_TEXTURE: u32 = u32::MAX;
/// `Object::kind`: an instance of a mesh's bottom-level BVH.
pub const OBJECT_MESH: u32 = 0;
/// `Object::kind`: the unit sphere in object space.
pub const OBJECT_SPHERE: u32 = 1;
/// `Object::kind`: the cylinder of radius 1 along z from 0 to 1 in object space.
pub const OBJECT_CYLINDER: u32 = 2;
/// `Object::kind`: the unit square [0,1]² in the plane z = 0 in object space.
pub const OBJECT_QUAD: u32 = 3;
/// `Object::kind`: the infinite plane z = 0 in object space.
pub const OBJECT_PLANE: u32 = 4;
/// `Object::flags`: the cylinder has end caps.
pub const OBJECT_FLAG_CAPS: u32 = 1;
/// `Light::kind`: a point light.
pub const LIGHT_POINT: u32 = 0;
/// `Light::kind`: a directional light.
pub const LIGHT_DIRECTIONAL: u32 = 1;
/// `Light::kind`: a spot light (a point light limited to a cone).
pub const LIGHT_SPOT: u32 = 2;
/// `Light::falloff`: constant intensity with distance.
pub const FALLOFF_NONE: u32 = 0;
/// `Light::falloff`: intensity divided by the squared distance.
pub const FALLOFF_INVERSE_SQUARE: u32 = 1;
/// `TextureInfo::flags`: texels are sRGB-encoded colour (decoded to linear on lookup).
pub const TEXTURE_SRGB: u32 = 1;
/// `TextureInfo::flags`: a bump map's height gradient (`scene::texture::height_gradient`:
/// two `i16` per texel), not an image.
pub const TEXTURE_GRADIENT: u32 = 2;
/// `Material::flags`: textures are looked up bilinearly in the full-size image only
/// (otherwise trilinearly in the mip chain, at the ray cone's footprint).
pub const MATERIAL_BILINEAR: u32 = 1;

/// A node of a bounding volume hierarchy, 32 bytes.
///
/// Must be kept in sync with `BvhNode` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BvhNode {
    /// Lower corner of the node's box.
    pub aabb_min: [f32; 3],
    /// Leaf: first primitive. Interior: left child (the right child follows it).
    pub left_first: u32,
    /// Upper corner of the node's box.
    pub aabb_max: [f32; 3],
    /// Number of primitives in a leaf; zero for an interior node.
    pub prim_count: u32,
}

impl BvhNode {
    /// Whether the node is a leaf.
    pub fn is_leaf(&self) -> bool {
        self.prim_count > 0
    }
}

/// `PackedNode` child reference bit: the child is a leaf (first triangle in bits 0-26,
/// count in bits 27-30).
pub const PACKED_LEAF: u32 = 0x8000_0000;
/// `PackedNode` child reference: no child.
pub const PACKED_NONE: u32 = u32::MAX;
/// Most triangles a packed leaf reference can hold.
pub const PACKED_MAX_LEAF: u32 = 15;
/// Largest first-triangle index a packed leaf reference can hold.
pub const PACKED_MAX_TRIANGLE: u32 = (1 << 27) - 1;

/// An interior node of a bottom-level BVH with both children's boxes in half precision
/// (rounded outwards), 32 bytes.
///
/// Must be kept in sync with `PackedNode` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct PackedNode {
    /// (left, right) f16 pairs of min x, min y, min z and max x (left in the low half).
    pub bounds_a: [u32; 4],
    /// (left, right) f16 pairs of max y and max z, then the left and right child references.
    pub bounds_b_children: [u32; 4],
}

/// A triangle for intersection: first vertex, two edges and material, in BVH leaf order.
///
/// Must be kept in sync with `Triangle` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Triangle {
    /// First vertex.
    pub v0: [f32; 3],
    /// Index into the material buffer (an instance's material overrides it).
    pub material: u32,
    /// Second vertex (stored, not as an edge, so that neighbours share it bit for bit).
    pub v1: [f32; 3],
    /// Padding.
    pub pad1: u32,
    /// Third vertex.
    pub v2: [f32; 3],
    /// Padding.
    pub pad2: u32,
}

/// What shading needs of a triangle (same index as its [`Triangle`]).
///
/// Must be kept in sync with `TriangleShading` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct TriangleShading {
    /// Index of the first vertex's attributes, or [`NO_VERTEX`].
    pub vertex0: u32,
    /// Index of the second vertex's attributes.
    pub vertex1: u32,
    /// Index of the third vertex's attributes.
    pub vertex2: u32,
    /// Padding.
    pub pad0: u32,
}

/// Per-vertex shading attributes.
///
/// Must be kept in sync with `Vertex` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Shading normal (zero when the mesh has none: the face normal is used).
    pub normal: [f32; 3],
    /// Texture coordinate u.
    pub u: f32,
    /// Texture coordinate v.
    pub v: f32,
    /// Padding.
    pub pad0: f32,
    /// Padding.
    pub pad1: f32,
    /// Padding.
    pub pad2: f32,
}

/// An entry of the top-level BVH: a mesh instance or an analytic primitive.
///
/// Must be kept in sync with `Object` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Object {
    /// Rows of the affine world-to-object matrix (the fourth row is 0, 0, 0, 1).
    pub world_to_object: [[f32; 4]; 3],
    /// One of the `OBJECT_*` kinds.
    pub kind: u32,
    /// Material index, or [`NO_MATERIAL`] for a mesh keeping its own.
    pub material: u32,
    /// Mesh instances: the root node of the mesh's BVH.
    pub root: u32,
    /// `OBJECT_FLAG_*` bits.
    pub flags: u32,
}

/// The world box of an entry of the flat walks' object table (`FlatBox` in
/// `shaders/shared/types.wgsl`): a ray that does not enter it misses the entry.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FlatBox {
    /// Lower corner; `lo[3]` is 1 for an unbounded entry (a plane), which every ray enters.
    pub lo: [f32; 4],
    /// Upper corner (`hi[3]` unused).
    pub hi: [f32; 4],
}

/// A Phong material with reflection, transparency and textures.
///
/// Must be kept in sync with `Material` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Material {
    /// Ambient colour, multiplied by the scene's ambient light.
    pub ambient: [f32; 3],
    /// Phong exponent of the specular highlight.
    pub shininess: f32,
    /// Diffuse colour.
    pub diffuse: [f32; 3],
    /// Weight of the reflected ray.
    pub reflectivity: f32,
    /// Specular colour.
    pub specular: [f32; 3],
    /// Weight of the refracted ray.
    pub transparency: f32,
    /// Scale applied to texture coordinates (tiling).
    pub uv_scale: [f32; 2],
    /// Index of refraction.
    pub ior: f32,
    /// Strength of the bump map's normal perturbation.
    pub bump_strength: f32,
    /// Colour texture, or [`NO_TEXTURE`].
    pub texture: u32,
    /// Height map, or [`NO_TEXTURE`].
    pub bump: u32,
    /// Tangent-space normal map, or [`NO_TEXTURE`].
    pub normal_map: u32,
    /// `MATERIAL_*` bits.
    pub flags: u32,
    /// Emitted radiance, added unlit.
    pub emission: [f32; 3],
    /// Scale of the normal map's x and y.
    pub normal_scale: f32,
    /// Offset added to texture coordinates after scale and rotation.
    pub uv_offset: [f32; 2],
    /// Cosine and sine of the texture coordinates' rotation.
    pub uv_rotation: [f32; 2],
}

/// A point, directional or spot light.
///
/// Must be kept in sync with `Light` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Light {
    /// Point and spot lights: the position. Directional lights: the unit direction of
    /// travel.
    pub position: [f32; 3],
    /// [`LIGHT_POINT`], [`LIGHT_DIRECTIONAL`] or [`LIGHT_SPOT`].
    pub kind: u32,
    /// Linear RGB colour (intensity).
    pub color: [f32; 3],
    /// [`FALLOFF_NONE`] or [`FALLOFF_INVERSE_SQUARE`].
    pub falloff: u32,
    /// Spot lights: the unit direction of the cone's axis.
    pub direction: [f32; 3],
    /// Spot lights: cosine of the inner cone's half-angle.
    pub cos_inner: f32,
    /// Spot lights: cosine of the outer cone's half-angle.
    pub cos_outer: f32,
    /// Padding.
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
    /// Padding.
    pub pad2: u32,
}

/// Where an image lies in the texel buffer.
///
/// Must be kept in sync with `TextureInfo` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct TextureInfo {
    /// First texel (one RGBA8 word each, row 0 at the top).
    pub offset: u32,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// [`TEXTURE_SRGB`] for colour textures.
    pub flags: u32,
    /// Mip levels (1: the full-size image only). Level k (max(1, width >> k) by
    /// max(1, height >> k) texels) follows level k - 1 in the texel buffer.
    pub levels: u32,
    /// Padding.
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
    /// Padding.
    pub pad2: u32,
}

/// The scene-wide constants of a render.
///
/// Must be kept in sync with `Params` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Params {
    /// Eye position.
    pub camera_origin: [f32; 3],
    /// Image width in pixels.
    pub width: u32,
    /// Unit view direction.
    pub camera_forward: [f32; 3],
    /// Image height in pixels.
    pub height: u32,
    /// Camera right, scaled by tan(fov / 2) * aspect.
    pub camera_right: [f32; 3],
    /// Bound on the depth of the ray tree.
    pub max_depth: u32,
    /// Camera up, scaled by tan(fov / 2).
    pub camera_up: [f32; 3],
    /// Number of lights.
    pub light_count: u32,
    /// Radiance of rays that hit nothing.
    pub background: [f32; 3],
    /// First object outside the top-level BVH (infinite planes).
    pub unbounded_first: u32,
    /// Ambient light colour.
    pub ambient: [f32; 3],
    /// Number of objects outside the top-level BVH.
    pub unbounded_count: u32,
    /// Number of nodes of the top-level BVH (zero when it is empty).
    pub tlas_size: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Sampler kind (see `film::SamplerKind`).
    pub sampler_kind: u32,
    /// Seed of the sample pattern.
    pub seed: u32,
    /// Bases of the Halton sampler.
    pub halton_bases: [u32; 2],
    /// Reconstruction filter kind (see `film::FilterKind`).
    pub filter_kind: u32,
    /// Render flags.
    pub flags: u32,
    /// Reach of the reconstruction filter in pixels.
    pub filter_radius: f32,
    /// Standard deviation of the Gaussian filter in pixels.
    pub filter_sigma: f32,
    /// Poisson disk sampler: points per pattern in the sample table.
    pub table_points: u32,
    /// Poisson disk sampler: patterns in the sample table.
    pub table_patterns: u32,
    /// Stratified sampler: strata across and down.
    pub strata: [u32; 2],
    /// With packed nodes: the root of the one mesh's packed BVH.
    pub packed_root: u32,
    /// Spread angle (radians) of a camera ray's cone: the angle one pixel subtends.
    pub pixel_spread: f32,
    /// Flat scenes: the analytic entries at the start of the flat object table.
    pub flat_analytic: u32,
    /// Flat scenes: the mesh entries after them.
    pub flat_meshes: u32,
    /// Padding.
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
}

/// One dispatch's window of the image.
///
/// Must be kept in sync with `Tile` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct Tile {
    /// First pixel traced (the output window grown by the filter's reach).
    pub trace_origin: [u32; 2],
    /// Size of the traced window.
    pub trace_size: [u32; 2],
    /// First pixel reconstructed.
    pub out_origin: [u32; 2],
    /// Size of the reconstructed window.
    pub out_size: [u32; 2],
    /// First sample index of this batch.
    pub sample_first: u32,
    /// Samples per pixel in this batch.
    pub sample_count: u32,
    /// Always 0: the index through which the stages read both uniform buffers
    /// (`load_uniforms` in `shaders/shared/uniforms.wgsl`).
    pub zero: u32,
    /// 1 in a tile's first batch: the stages write its film pixels without reading them
    /// (so the film needs no clearing); 0: they add to what the film holds.
    pub film_fresh: u32,
}

/// A traced sample: position in image coordinates (pixels, y down) and radiance.
///
/// Must be kept in sync with `Sample` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Sample {
    /// Horizontal position in pixels from the image's left edge.
    pub x: f32,
    /// Vertical position in pixels from the image's top edge.
    pub y: f32,
    /// Red radiance.
    pub r: f32,
    /// Green radiance.
    pub g: f32,
    /// Blue radiance.
    pub b: f32,
}

/// What a sample's camera ray hit first (written only with AOVs on).
///
/// Must be kept in sync with `AovSample` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct AovSample {
    /// Distance along the camera ray to the first hit; negative for a miss.
    pub depth: f32,
    /// Shading normal x.
    pub normal_x: f32,
    /// Shading normal y.
    pub normal_y: f32,
    /// Shading normal z.
    pub normal_z: f32,
    /// Albedo (diffuse colour times texture) red.
    pub albedo_r: f32,
    /// Albedo green.
    pub albedo_g: f32,
    /// Albedo blue.
    pub albedo_b: f32,
}

/// A reconstructed pixel's AOV sums.
///
/// Must be kept in sync with `AovPixel` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct AovPixel {
    /// Weighted depth sum over samples that hit something.
    pub depth: f32,
    /// Weight sum of the samples that hit something.
    pub hit_weight: f32,
    /// Weighted normal x sum.
    pub normal_x: f32,
    /// Weighted normal y sum.
    pub normal_y: f32,
    /// Weighted normal z sum.
    pub normal_z: f32,
    /// Weighted albedo red sum.
    pub albedo_r: f32,
    /// Weighted albedo green sum.
    pub albedo_g: f32,
    /// Weighted albedo blue sum.
    pub albedo_b: f32,
}

impl AovPixel {
    /// Add another pixel's sums.
    pub fn add(&mut self, o: &AovPixel) {
        self.depth += o.depth;
        self.hit_weight += o.hit_weight;
        self.normal_x += o.normal_x;
        self.normal_y += o.normal_y;
        self.normal_z += o.normal_z;
        self.albedo_r += o.albedo_r;
        self.albedo_g += o.albedo_g;
        self.albedo_b += o.albedo_b;
    }

    /// Normalised values given the film weight: (depth, normal, albedo); depth is
    /// infinite where no sample hit anything.
    pub fn resolve(&self, weight: f32) -> (f32, [f32; 3], [f32; 3]) {
        let depth = if self.hit_weight != 0.0 {
            self.depth / self.hit_weight
        } else {
            f32::INFINITY
        };
        let k = if weight != 0.0 { 1.0 / weight } else { 0.0 };
        (
            depth,
            [self.normal_x * k, self.normal_y * k, self.normal_z * k],
            [self.albedo_r * k, self.albedo_g * k, self.albedo_b * k],
        )
    }
}

/// A reconstructed pixel: the weighted radiance sum and the weight sum.
///
/// Must be kept in sync with `FilmPixel` in `shaders/shared/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FilmPixel {
    /// Weighted red sum.
    pub r: f32,
    /// Weighted green sum.
    pub g: f32,
    /// Weighted blue sum.
    pub b: f32,
    /// Sum of the filter weights.
    pub weight: f32,
}

impl FilmPixel {
    /// Add another pixel's sums.
    pub fn add(&mut self, o: &FilmPixel) {
        self.r += o.r;
        self.g += o.g;
        self.b += o.b;
        self.weight += o.weight;
    }

    /// The normalised radiance (zero where no sample contributed). Filters with negative
    /// lobes can make the weight sum negative; the ratio is still the normalised value.
    pub fn radiance(&self) -> [f32; 3] {
        if self.weight != 0.0 {
            [
                self.r / self.weight,
                self.g / self.weight,
                self.b / self.weight,
            ]
        } else {
            [0.0; 3]
        }
    }
}

/// `Params::flags`: some material is transparent, so shadow rays look at every crossing.
pub const PARAMS_TRANSPARENT_SHADOWS: u32 = 1;
/// `Params::flags`: write AOV samples (depth, normal, albedo) and reconstruct them.
pub const PARAMS_AOVS: u32 = 2;
