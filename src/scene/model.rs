//! The scene model: the checked, resolved types a renderer reads (all in world space).

use super::transform;
use super::{Texture, TextureFilter};
use crate::film::SamplingSettings;
use glam::{Mat4, Vec2, Vec3};
use std::path::PathBuf;

/// `[image]`, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Radiance of rays that hit nothing.
    pub background: Vec3,
    /// Ambient light colour.
    pub ambient: Vec3,
    /// Bound on the depth of the ray tree.
    pub max_depth: u32,
    /// How textures are filtered unless a material says otherwise.
    pub texture_filter: TextureFilter,
}

/// A pinhole camera in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub position: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    /// Unit up direction, orthogonal to `forward`.
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov: f32,
}

impl Camera {
    /// Unit right direction.
    pub fn right(&self) -> Vec3 {
        self.forward.cross(self.up).normalize()
    }
}

/// A material as the scene describes it, with texture files not yet loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDesc {
    /// Ambient colour.
    pub ambient: Vec3,
    /// Diffuse colour.
    pub diffuse: Vec3,
    /// Specular colour.
    pub specular: Vec3,
    /// Phong exponent.
    pub shininess: f32,
    /// Weight of the reflected ray.
    pub reflect: f32,
    /// Weight of the refracted ray.
    pub transparency: f32,
    /// Index of refraction.
    pub ior: f32,
    /// Colour texture file.
    pub texture: Option<PathBuf>,
    /// Height map file.
    pub bump: Option<PathBuf>,
    /// Strength of the bump map.
    pub bump_strength: f32,
    /// Texture coordinate scale.
    pub uv_scale: Vec2,
    /// Texture coordinate offset (the translation of KHR_texture_transform).
    pub uv_offset: Vec2,
    /// Texture coordinate rotation in radians, counter-clockwise in the (u right, v up)
    /// plane: uv' = offset + R(rotation) (scale ⊗ uv), R = [[cos, -sin], [sin, cos]]
    /// (KHR_texture_transform's order; glTF's v points down, so its rotation r is -r
    /// here once v is flipped).
    pub uv_rotation: f32,
    /// Emitted radiance, added unlit (never shadowed, not scaled by any light).
    pub emission: Vec3,
    /// Tangent-space normal map file (RGB, linear, +x along u, +y along v, +z out).
    pub normal_map: Option<PathBuf>,
    /// Scale of the normal map's x and y components (glTF's `normalTexture.scale`).
    pub normal_scale: f32,
    /// Texture filter (`None`: the scene's `[image] texture_filter`).
    pub texture_filter: Option<TextureFilter>,
}

impl Default for MaterialDesc {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.8),
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            shininess: 32.0,
            reflect: 0.0,
            transparency: 0.0,
            ior: 1.5,
            texture: None,
            bump: None,
            bump_strength: 1.0,
            uv_scale: Vec2::ONE,
            uv_offset: Vec2::ZERO,
            uv_rotation: 0.0,
            emission: Vec3::ZERO,
            normal_map: None,
            normal_scale: 1.0,
            texture_filter: None,
        }
    }
}

/// A resolved material: the description plus indices of its loaded textures.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Its name in the scene (`[materials.NAME]`, or `file.obj:name` for MTL materials).
    pub name: String,
    /// Its values.
    pub desc: MaterialDesc,
    /// Index into [`Scene::textures`] of the colour texture.
    pub texture: Option<usize>,
    /// Index into [`Scene::textures`] of the height map.
    pub bump: Option<usize>,
    /// Index into [`Scene::textures`] of the tangent-space normal map.
    pub normal_map: Option<usize>,
}

impl Material {
    /// Whether it reads a texture (colour, height or normal map), so that its surfaces
    /// need their uvs.
    pub fn textured(&self) -> bool {
        self.texture.is_some() || self.bump.is_some() || self.normal_map.is_some()
    }
}

/// A light in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A point light.
    Point {
        /// Position.
        position: Vec3,
        /// Colour.
        color: Vec3,
        /// Whether intensity falls off with the squared distance.
        inverse_square: bool,
    },
    /// A spot light: a point light whose light leaves in a cone, fully inside the inner
    /// cone and falling off smoothly to nothing at the outer cone (KHR_lights_punctual's
    /// smooth falloff).
    Spot {
        /// Position.
        position: Vec3,
        /// Unit direction of the cone's axis (the way the light shines).
        direction: Vec3,
        /// Colour.
        color: Vec3,
        /// Whether intensity falls off with the squared distance.
        inverse_square: bool,
        /// Half-angle of the inner cone from the axis, in radians (0 <= inner <= outer).
        inner_angle: f32,
        /// Half-angle of the outer cone from the axis, in radians (0 < outer < pi).
        outer_angle: f32,
    },
    /// A directional light.
    Directional {
        /// Unit direction of travel.
        direction: Vec3,
        /// Colour.
        color: Vec3,
    },
}

/// A triangle mesh: positions, optional normals and UVs, triangles and their materials.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Where it came from.
    pub source: PathBuf,
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Vertex normals (zero where a vertex has none), one per position.
    pub normals: Vec<Vec3>,
    /// Vertex UVs, one per position.
    pub uvs: Vec<Vec2>,
    /// Whether any vertex has a normal.
    pub has_normals: bool,
    /// Whether any vertex has UVs.
    pub has_uvs: bool,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
    /// Material of each triangle (index into [`Scene::materials`]).
    pub materials: Vec<u32>,
}

impl Mesh {
    /// Append another mesh's triangles, mapped by `object_to_world`.
    pub fn append_transformed(&mut self, other: &Mesh, object_to_world: &Mat4) {
        let base = self.positions.len() as u32;
        self.positions.extend(
            other
                .positions
                .iter()
                .map(|&p| transform::point(object_to_world, p)),
        );
        self.normals.extend(other.normals.iter().map(|&n| {
            if n == Vec3::ZERO {
                n
            } else {
                transform::normal(object_to_world, n).normalize_or_zero()
            }
        }));
        self.uvs.extend_from_slice(&other.uvs);
        self.has_normals |= other.has_normals;
        self.has_uvs |= other.has_uvs;
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
        self.materials.extend_from_slice(&other.materials);
    }

    /// The corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|i| self.positions[i as usize])
    }
}

/// An analytic primitive's shape in world space (before its canonical frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// The unit sphere under `object_to_world`.
    Sphere,
    /// The cylinder of radius 1 along z from 0 to 1 under `object_to_world`.
    Cylinder {
        /// Whether the ends are closed.
        caps: bool,
    },
    /// The unit square in z = 0 under `object_to_world`.
    Quad,
    /// The plane z = 0 under `object_to_world`.
    Plane,
    /// An instance of [`Scene::meshes`]`[mesh]`.
    Instance {
        /// Index into [`Scene::meshes`].
        mesh: usize,
    },
}

/// An object that the top-level BVH places: an analytic primitive or a mesh instance.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneObject {
    /// What it is.
    pub shape: Shape,
    /// From its canonical object space to the world.
    pub object_to_world: Mat4,
    /// Its material (instances: `None` keeps the mesh's own materials).
    pub material: Option<u32>,
    /// The line of its `[[objects]]` entry.
    pub line: usize,
}

/// A scene, checked and resolved: everything a renderer needs, in world space.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The scene file.
    pub path: PathBuf,
    /// `[image]`.
    pub image: ImageSettings,
    /// `[camera]`.
    pub camera: Camera,
    /// `[sampling]`.
    pub sampling: SamplingSettings,
    /// Every material (scene materials, then MTL materials, then the default if used).
    pub materials: Vec<Material>,
    /// Every loaded texture and height map.
    pub textures: Vec<Texture>,
    /// The lights.
    pub lights: Vec<Light>,
    /// Triangles placed directly (`mesh` and `triangle` objects), baked into world space.
    pub world_mesh: Mesh,
    /// Meshes that instances refer to, in their own space.
    pub meshes: Vec<Mesh>,
    /// Analytic primitives and mesh instances.
    pub objects: Vec<SceneObject>,
}

impl Scene {
    /// Number of triangles, counting each instance's triangles again.
    pub fn triangle_count(&self) -> u64 {
        let instanced: u64 = self
            .objects
            .iter()
            .map(|o| match o.shape {
                Shape::Instance { mesh } => self.meshes[mesh].triangles.len() as u64,
                _ => 0,
            })
            .sum();
        self.world_mesh.triangles.len() as u64 + instanced
    }
}
