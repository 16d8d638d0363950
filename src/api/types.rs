//! The values a [`SceneBuilder`](super::SceneBuilder)(super::SceneBuilder) takes: camera, materials, lights
//! and meshes as plain arrays (`[f32; 3]`, so any vector type converts), and the ids it
//! hands back.

use crate::scene;

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub position: [f32; 3],
    /// The point it looks at.
    pub look_at: [f32; 3],
    /// Roughly up (made orthogonal to the view direction).
    pub up: [f32; 3],
    /// Vertical field of view in degrees.
    pub fov: f32,
}

impl Default for Camera {
    /// At (0, 0, 5) looking at the origin, y up, 40 degrees (a scene file's defaults
    /// for `up` and `fov`).
    fn default() -> Self {
        Self {
            position: [0.0, 0.0, 5.0],
            look_at: [0.0; 3],
            up: [0.0, 1.0, 0.0],
            fov: 40.0,
        }
    }
}

/// A Phong material with reflection and refraction (the keys of `[materials.NAME]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient colour (times the scene's ambient light).
    pub ambient: [f32; 3],
    /// Diffuse colour.
    pub diffuse: [f32; 3],
    /// Specular colour.
    pub specular: [f32; 3],
    /// Phong exponent.
    pub shininess: f32,
    /// Share of light reflected as by a mirror (0 to 1).
    pub reflect: f32,
    /// Share of light refracted through (0 to 1).
    pub transparency: f32,
    /// Index of refraction.
    pub ior: f32,
    /// Light the surface emits itself.
    pub emission: [f32; 3],
}

impl Default for Material {
    /// A scene file's default material: grey 0.8, no specular, exponent 32, IOR 1.5.
    fn default() -> Self {
        let d = scene::MaterialDesc::default();
        Self {
            ambient: d.ambient.to_array(),
            diffuse: d.diffuse.to_array(),
            specular: d.specular.to_array(),
            shininess: d.shininess,
            reflect: d.reflect,
            transparency: d.transparency,
            ior: d.ior,
            emission: d.emission.to_array(),
        }
    }
}

impl Material {
    /// A matte material of colour `rgb` (ambient and diffuse).
    pub fn matte(rgb: [f32; 3]) -> Self {
        Self {
            ambient: rgb,
            diffuse: rgb,
            ..Self::default()
        }
    }

    /// A mirror: black diffuse, everything reflected.
    pub fn mirror() -> Self {
        Self {
            ambient: [0.0; 3],
            diffuse: [0.0; 3],
            reflect: 1.0,
            ..Self::default()
        }
    }

    /// Clear glass of index of refraction `ior`.
    pub fn glass(ior: f32) -> Self {
        Self {
            ambient: [0.0; 3],
            diffuse: [0.0; 3],
            reflect: 0.1,
            transparency: 0.9,
            ior,
            ..Self::default()
        }
    }
}

/// A light (the kinds of `[[lights]]`); intensity does not fall off with distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Light from a point.
    Point {
        /// Position.
        position: [f32; 3],
        /// Colour.
        color: [f32; 3],
    },
    /// Parallel light travelling along `direction` (the sun).
    Directional {
        /// Direction of travel.
        direction: [f32; 3],
        /// Colour.
        color: [f32; 3],
    },
}

/// A triangle mesh from vertex arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Vertex indices of each triangle (counter-clockwise seen from the front).
    pub triangles: Vec<[u32; 3]>,
    /// One normal per position, or empty for flat shading.
    pub normals: Vec<[f32; 3]>,
    /// One texture coordinate per position, or empty.
    pub uvs: Vec<[f32; 2]>,
}

/// A material added to a [`SceneBuilder`](super::SceneBuilder).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaterialId(pub(super) u32);

/// A mesh added to a [`SceneBuilder`](super::SceneBuilder), to place with [`SceneBuilder::instance`](super::SceneBuilder::instance).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshId(pub(super) usize);
