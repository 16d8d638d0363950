//! The scene file as written (TOML, serde): every key of `docs/scene-format.md`.
//!
//! These types mirror the file one to one; [`Scene::load`](super::Scene::load) checks their values and turns
//! them into a [`Scene`](super::Scene).

use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

/// A whole scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[image]`.
    #[serde(default)]
    pub image: ImageSection,
    /// `[camera]` (optional when a `type = "gltf"` object brings a camera).
    pub camera: Option<Spanned<CameraSection>>,
    /// `[sampling]`.
    #[serde(default)]
    pub sampling: SamplingSection,
    /// `[materials.NAME]`.
    #[serde(default)]
    pub materials: BTreeMap<String, Spanned<MaterialSection>>,
    /// `[meshes.NAME]`: meshes for `type = "instance"` objects.
    #[serde(default)]
    pub meshes: BTreeMap<String, Spanned<MeshSection>>,
    /// `[[lights]]`.
    #[serde(default)]
    pub lights: Vec<Spanned<LightSection>>,
    /// `[[objects]]`.
    #[serde(default)]
    pub objects: Vec<Spanned<ObjectSection>>,
}

/// `[image]`: the film and global lighting.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSection {
    /// Width in pixels.
    #[serde(default = "default_width")]
    pub width: i64,
    /// Height in pixels.
    #[serde(default = "default_height")]
    pub height: i64,
    /// Linear RGB radiance of rays that hit nothing.
    #[serde(default)]
    pub background: [f32; 3],
    /// Ambient light colour.
    #[serde(default)]
    pub ambient: [f32; 3],
    /// Bound on the depth of the ray tree (reflection and refraction).
    #[serde(default = "default_max_depth")]
    pub max_depth: i64,
    /// `trilinear` (mip-mapped, the default) or `bilinear`: how textures are filtered.
    pub texture_filter: Option<String>,
}

impl Default for ImageSection {
    fn default() -> Self {
        Self {
            width: default_width(),
            height: default_height(),
            background: [0.0; 3],
            ambient: [0.0; 3],
            max_depth: default_max_depth(),
            texture_filter: None,
        }
    }
}

fn default_width() -> i64 {
    640
}
fn default_height() -> i64 {
    480
}
fn default_max_depth() -> i64 {
    5
}

/// `[camera]`: a pinhole camera.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Eye position.
    pub position: [f32; 3],
    /// Point the camera looks at.
    pub look_at: [f32; 3],
    /// Up direction.
    #[serde(default = "default_up")]
    pub up: [f32; 3],
    /// Vertical field of view in degrees.
    #[serde(default = "default_fov")]
    pub fov: f32,
    /// Transform applied to the camera after placing it.
    #[serde(default)]
    pub transform: Vec<TransformStep>,
}

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}
fn default_fov() -> f32 {
    40.0
}

/// `[sampling]`: samples per pixel and their reconstruction.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingSection {
    /// `center`, `random`, `stratified`, `poisson`, `halton` or `sobol`.
    pub sampler: Option<String>,
    /// Samples per pixel.
    pub spp: Option<i64>,
    /// `box`, `triangle`, `gaussian`, `mitchell` or `lanczos`.
    pub filter: Option<String>,
    /// Reach of the filter in pixels.
    pub radius: Option<f32>,
    /// Standard deviation of the Gaussian filter in pixels.
    pub sigma: Option<f32>,
    /// Seed of the sample pattern.
    pub seed: Option<i64>,
    /// Bases of the Halton sampler.
    pub halton_bases: Option<[i64; 2]>,
}

/// `[materials.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// Ambient colour (defaults to the diffuse colour).
    pub ambient: Option<[f32; 3]>,
    /// Diffuse colour.
    pub diffuse: Option<[f32; 3]>,
    /// Specular colour.
    pub specular: Option<[f32; 3]>,
    /// Phong exponent.
    pub shininess: Option<f32>,
    /// Weight of the reflected ray, in [0, 1].
    pub reflect: Option<f32>,
    /// Weight of the refracted ray, in [0, 1].
    pub transparency: Option<f32>,
    /// Index of refraction.
    pub ior: Option<f32>,
    /// Colour texture (image file).
    pub texture: Option<String>,
    /// Height map (grey image file).
    pub bump: Option<String>,
    /// Strength of the bump map.
    pub bump_strength: Option<f32>,
    /// Texture coordinate scale.
    pub uv_scale: Option<[f32; 2]>,
    /// Texture coordinate offset, added after scale and rotation.
    pub uv_offset: Option<[f32; 2]>,
    /// Texture coordinate rotation in degrees, between scale and offset.
    pub uv_rotation: Option<f32>,
    /// Emitted radiance, added unlit.
    pub emission: Option<[f32; 3]>,
    /// Tangent-space normal map (RGB image file).
    pub normal_map: Option<String>,
    /// Scale of the normal map's x and y.
    pub normal_scale: Option<f32>,
    /// `trilinear` or `bilinear`: overrides `[image] texture_filter`.
    pub texture_filter: Option<String>,
}

/// `[meshes.NAME]`: a mesh that instances refer to.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSection {
    /// The mesh file (OBJ, PLY, glTF, GLB).
    pub file: String,
    /// Compute smooth normals where the file has none.
    #[serde(default)]
    pub smooth: bool,
    /// With `smooth`: faces meeting at more than this angle (degrees) stay creased.
    pub smooth_angle: Option<f32>,
}

/// `[[lights]]`.
#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum LightSection {
    /// A point light.
    Point {
        /// Position.
        position: [f32; 3],
        /// Colour (intensity).
        #[serde(default = "white")]
        color: [f32; 3],
        /// `none` (default) or `inverse_square`.
        #[serde(default)]
        falloff: Option<String>,
    },
    /// A spot light: a point light limited to a cone.
    Spot {
        /// Position.
        position: [f32; 3],
        /// Direction of the cone's axis (the way the light shines).
        direction: [f32; 3],
        /// Colour (intensity).
        #[serde(default = "white")]
        color: [f32; 3],
        /// `none` (default) or `inverse_square`.
        #[serde(default)]
        falloff: Option<String>,
        /// Half-angle in degrees of the fully lit inner cone.
        #[serde(default)]
        inner_angle: f32,
        /// Half-angle in degrees of the outer cone, beyond which nothing is lit.
        #[serde(default = "default_outer_angle")]
        outer_angle: f32,
    },
    /// A directional light.
    Directional {
        /// Direction the light travels.
        direction: [f32; 3],
        /// Colour (intensity).
        #[serde(default = "white")]
        color: [f32; 3],
    },
}

fn white() -> [f32; 3] {
    [1.0; 3]
}

fn default_outer_angle() -> f32 {
    45.0
}

/// `[[objects]]`.
#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectSection {
    /// A sphere.
    Sphere {
        /// Centre.
        center: [f32; 3],
        /// Radius.
        radius: f32,
        /// Material name.
        material: Option<String>,
        /// Placement.
        #[serde(default)]
        transform: Vec<TransformStep>,
    },
    /// A finite cylinder, optionally capped.
    Cylinder {
        /// Centre of the base.
        base: [f32; 3],
        /// Centre of the top.
        top: [f32; 3],
        /// Radius.
        radius: f32,
        /// Whether the ends are closed by discs.
        #[serde(default)]
        caps: bool,
        /// Material name.
        material: Option<String>,
        /// Placement.
        #[serde(default)]
        transform: Vec<TransformStep>,
    },
    /// A parallelogram.
    Quad {
        /// One corner.
        corner: [f32; 3],
        /// First edge from the corner.
        edge_u: [f32; 3],
        /// Second edge from the corner.
        edge_v: [f32; 3],
        /// Material name.
        material: Option<String>,
        /// Placement.
        #[serde(default)]
        transform: Vec<TransformStep>,
    },
    /// An infinite plane.
    Plane {
        /// A point on the plane.
        #[serde(default)]
        point: [f32; 3],
        /// The plane's normal.
        #[serde(default = "default_up")]
        normal: [f32; 3],
        /// Material name.
        material: Option<String>,
        /// Placement.
        #[serde(default)]
        transform: Vec<TransformStep>,
    },
    /// A single triangle.
    Triangle {
        /// The three corners.
        vertices: [[f32; 3]; 3],
        /// Material name.
        material: Option<String>,
        /// Placement.
        #[serde(default)]
        transform: Vec<TransformStep>,
    },
    /// A triangle mesh from an OBJ, PLY, glTF or GLB file.
    Mesh {
        /// The mesh file.
        file: String,
        /// Compute smooth normals where the file has none.
        #[serde(default)]
        smooth: bool,
        /// With `smooth`: faces meeting at more than this angle (degrees) stay creased.
        smooth_angle: Option<f32>,
        /// Material name (overrides the OBJ's own materials).
        material: Option<String>,
        /// Placement.
        #[serde(default)]
        transform: Vec<TransformStep>,
    },
    /// A whole glTF scene: its meshes, materials, cameras and lights.
    Gltf {
        /// The `.gltf` or `.glb` file.
        file: String,
        /// The glTF camera to use (by name) instead of the scene's `[camera]`.
        camera: Option<String>,
        /// Material name (overrides the file's materials).
        material: Option<String>,
        /// Compute smooth normals where the file has none.
        #[serde(default)]
        smooth: bool,
        /// With `smooth`: faces meeting at more than this angle (degrees) stay creased.
        smooth_angle: Option<f32>,
        /// Placement.
        #[serde(default)]
        transform: Vec<TransformStep>,
    },
    /// Another placement of a mesh of `[meshes]`, sharing its triangles.
    Instance {
        /// Name of the mesh in `[meshes]`.
        mesh: String,
        /// Material name (overrides the mesh's own materials).
        material: Option<String>,
        /// Placement.
        #[serde(default)]
        transform: Vec<TransformStep>,
    },
}

/// One step of a `transform` list; the steps apply in order.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TransformStep {
    /// Scale along x, y and z (or uniformly by one number).
    Scale(ScaleValue),
    /// Rotate about x, then y, then z, in degrees.
    Rotate([f32; 3]),
    /// Translate.
    Translate([f32; 3]),
    /// A raw 4x4 matrix, row-major.
    Matrix([f32; 16]),
}

/// The argument of a `scale` step.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ScaleValue {
    /// The same factor on every axis.
    Uniform(f32),
    /// One factor per axis.
    PerAxis([f32; 3]),
}
