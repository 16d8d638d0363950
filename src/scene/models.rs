//! Mesh files of every format (OBJ, PLY, glTF, GLB) as the scene file loads them:
//! `type = "mesh"`, `[meshes]`, and `type = "gltf"` with its cameras and lights.

use super::gltf::{self, GltfCamera};
use super::obj::{self, ObjFile};
use super::resolve::Resolver;
use super::{Camera, Light, Mesh, Texture, ply, smooth, transform};
use crate::error::{Error, Location, Result};
use glam::Mat4;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The file extensions of the mesh formats strahl reads.
pub const MODEL_EXTENSIONS: &[&str] = &["obj", "ply", "gltf", "glb"];

/// Whether a path names a mesh file (by its extension, any case).
pub fn is_model(path: &Path) -> bool {
    extension(path).is_some_and(|e| MODEL_EXTENSIONS.contains(&e.as_str()))
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}

/// A mesh file as loaded, whatever its format.
#[derive(Clone, Debug)]
pub struct ModelFile {
    /// Triangles and materials.
    pub model: ObjFile,
    /// Decoded embedded images (glTF), under the names materials use.
    pub textures: Vec<(PathBuf, Texture)>,
    /// Cameras (glTF).
    pub cameras: Vec<GltfCamera>,
    /// Lights (glTF).
    pub lights: Vec<Light>,
}

/// Load a mesh file by its extension: `.ply`, `.gltf`, `.glb`, else OBJ.
pub fn load_model_file(path: &Path) -> Result<ModelFile> {
    match extension(path).as_deref() {
        Some("ply") => Ok(ModelFile {
            model: ply::load(path)?,
            textures: Vec::new(),
            cameras: Vec::new(),
            lights: Vec::new(),
        }),
        Some("gltf" | "glb") => {
            let g = gltf::load(path)?;
            Ok(ModelFile {
                model: g.model,
                textures: g.textures,
                cameras: g.cameras,
                lights: g.lights,
            })
        }
        _ => Ok(ModelFile {
            model: obj::load(path)?,
            textures: Vec::new(),
            cameras: Vec::new(),
            lights: Vec::new(),
        }),
    }
}

/// A camera moved by an object's placement (`None` where it degenerates).
pub fn place_camera(c: &Camera, m: &Mat4) -> Option<Camera> {
    let position = transform::point(m, c.position);
    let forward = transform::vector(m, c.forward).normalize_or_zero();
    let up = transform::vector(m, c.up);
    let right = forward.cross(up);
    if forward == glam::Vec3::ZERO || right.length_squared() < 1e-12 {
        return None;
    }
    Some(Camera {
        position,
        forward,
        up: right.normalize().cross(forward),
        fov: c.fov,
    })
}

/// A light moved by an object's placement.
pub fn place_light(l: &Light, m: &Mat4) -> Light {
    match *l {
        Light::Point {
            position,
            color,
            inverse_square,
        } => Light::Point {
            position: transform::point(m, position),
            color,
            inverse_square,
        },
        Light::Spot {
            position,
            direction,
            color,
            inverse_square,
            inner_angle,
            outer_angle,
        } => Light::Spot {
            position: transform::point(m, position),
            direction: transform::vector(m, direction)
                .try_normalize()
                .unwrap_or(direction),
            color,
            inverse_square,
            inner_angle,
            outer_angle,
        },
        Light::Directional { direction, color } => Light::Directional {
            direction: transform::vector(m, direction)
                .try_normalize()
                .unwrap_or(direction),
            color,
        },
    }
}

impl Resolver<'_> {
    /// Load a mesh file once per path; its materials join the scene as `file:name` and its
    /// embedded images as textures. glTF cameras and lights are kept for `type = "gltf"`.
    pub(super) fn load_model(
        &mut self,
        path: &Path,
        span: Range<usize>,
        field: &str,
    ) -> Result<Mesh> {
        if let Some(cached) = self.obj_cache.get(path) {
            return Ok(cached.clone());
        }
        if !path.exists() {
            return Err(self.invalid(span, field, format!("{} does not exist", path.display())));
        }
        let file = load_model_file(path).map_err(|e| self.asked_for_by(e, span.clone(), field))?;
        for (name, texture) in file.textures {
            if !self
                .texture_index
                .contains_key(&(name.clone(), texture.srgb))
            {
                let srgb = texture.srgb;
                self.texture_index
                    .insert((name.clone(), srgb), self.textures.len());
                self.textures.push(texture);
            }
        }
        self.model_extras
            .insert(path.to_path_buf(), (file.cameras, file.lights));
        let obj = file.model;
        let file_name = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut mtl_index = Vec::with_capacity(obj.materials.len());
        for m in &obj.materials {
            let name = format!("{file_name}:{}", m.name);
            let index = match self.material_index.get(&name) {
                Some(&i) => i,
                None => self.add_material(name, m.desc.clone(), span.clone())?,
            };
            mtl_index.push(index);
        }
        let default = if obj
            .triangle_materials
            .iter()
            .any(|m| m.is_none_or(|i| i >= mtl_index.len()))
        {
            self.default_material()
        } else {
            0
        };
        let mut mesh = obj.mesh;
        mesh.materials = obj
            .triangle_materials
            .iter()
            .map(|m| m.and_then(|i| mtl_index.get(i).copied()).unwrap_or(default))
            .collect();
        self.obj_cache.insert(path.to_path_buf(), mesh.clone());
        Ok(mesh)
    }

    /// `smooth` and `smooth_angle` applied to a loaded mesh.
    pub(super) fn smoothed(
        &self,
        mut mesh: Mesh,
        smooth: bool,
        angle: Option<f32>,
        span: Range<usize>,
        field: &str,
    ) -> Result<Mesh> {
        if let Some(a) = angle {
            if !(a.is_finite() && (0.0..=180.0).contains(&a)) {
                return Err(self.invalid(
                    span,
                    format!("{field}.smooth_angle"),
                    format!("must be from 0 to 180 degrees (got {a})"),
                ));
            }
            if !smooth {
                return Err(self.invalid(
                    span,
                    format!("{field}.smooth_angle"),
                    "needs `smooth = true`",
                ));
            }
        }
        if smooth {
            smooth::smooth_normals(&mut mesh, angle);
        }
        Ok(mesh)
    }

    /// The cameras and lights of a glTF file loaded by [`Resolver::load_model`].
    pub(super) fn model_extras(&self, path: &Path) -> (Vec<GltfCamera>, Vec<Light>) {
        self.model_extras.get(path).cloned().unwrap_or_default()
    }
}

/// The camera of a `type = "gltf"` object: the one named `wanted`, else the first.
pub(super) fn pick_camera(
    cameras: &[GltfCamera],
    wanted: Option<&str>,
) -> std::result::Result<Option<Camera>, String> {
    match wanted {
        None => Ok(cameras.first().map(|c| c.camera.clone())),
        Some(name) => cameras
            .iter()
            .find(|c| c.name == name)
            .map(|c| Some(c.camera.clone()))
            .ok_or_else(|| {
                let names: Vec<&str> = cameras.iter().map(|c| c.name.as_str()).collect();
                format!(
                    "no perspective camera named `{name}` (the file has: {})",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                )
            }),
    }
}

/// The error for a scene without any camera.
pub(super) fn no_camera(path: &Path) -> Error {
    Error::invalid(
        Location::file(path),
        "camera",
        "the scene has no [camera] and no glTF object brings one",
    )
}
