//! The resolver: turns a parsed [`SceneFile`] into a [`Scene`], section by section
//! (`sections.rs`: image, camera, sampling; `lights.rs`; `materials.rs`; `objects.rs`;
//! `models.rs`: mesh files), checking every value.

use super::file::SceneFile;
use super::gltf::GltfCamera;
use super::model::{Camera, Light, Material, Mesh, Scene, SceneObject};
use super::spans::LineIndex;
use super::{Texture, models, warnings};
use crate::error::Result;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Turns a parsed [`SceneFile`] into a [`Scene`], checking every value.
pub(super) struct Resolver<'a> {
    /// The scene file's text, for the lines of errors.
    pub(super) text: &'a str,
    /// Its line starts.
    pub(super) lines: LineIndex,
    /// The scene file.
    pub(super) path: &'a Path,
    /// Its folder, which relative file paths start from.
    pub(super) folder: PathBuf,
    /// The materials so far.
    pub(super) materials: Vec<Material>,
    /// Index into `materials` by name.
    pub(super) material_index: HashMap<String, u32>,
    /// The index of the default material, once an object needs it.
    pub(super) default_material: Option<u32>,
    /// The textures so far.
    pub(super) textures: Vec<Texture>,
    /// Index into `textures` by file and whether it is sRGB.
    pub(super) texture_index: HashMap<(PathBuf, bool), usize>,
    /// Each mesh file loaded, its materials resolved.
    pub(super) obj_cache: HashMap<PathBuf, Mesh>,
    /// The cameras and lights of each glTF file loaded.
    pub(super) model_extras: HashMap<PathBuf, (Vec<GltfCamera>, Vec<Light>)>,
}

/// What the `[[objects]]` add up to.
pub(super) struct Placed {
    /// Triangles baked into world space.
    pub(super) world_mesh: Mesh,
    /// Analytic primitives and instances.
    pub(super) objects: Vec<SceneObject>,
    /// The scene's lights, then those of glTF objects.
    pub(super) lights: Vec<Light>,
    /// The scene's `[camera]`, or one a glTF object brings.
    pub(super) camera: Option<Camera>,
    /// Whether the scene has a `[camera]`.
    pub(super) scene_camera: bool,
}

impl<'a> Resolver<'a> {
    /// A resolver for the scene file `path` whose text is `text`.
    pub(super) fn new(text: &'a str, path: &'a Path) -> Self {
        Self {
            text,
            lines: LineIndex::new(text),
            path,
            folder: path.parent().map(Path::to_path_buf).unwrap_or_default(),
            materials: Vec::new(),
            material_index: HashMap::new(),
            default_material: None,
            textures: Vec::new(),
            texture_index: HashMap::new(),
            obj_cache: HashMap::new(),
            model_extras: HashMap::new(),
        }
    }

    /// Check and resolve every section of `file`.
    pub(super) fn resolve(mut self, file: SceneFile) -> Result<Scene> {
        let image = self.image(&file.image)?;
        let camera = match &file.camera {
            Some(c) => Some(self.camera(c.span(), c.get_ref())?),
            None => None,
        };
        let sampling = self.sampling(&file.sampling)?;

        for (name, m) in &file.materials {
            let desc = self.material_desc(m.span(), &format!("materials.{name}"), m.get_ref())?;
            self.add_material(name.clone(), desc, m.span())?;
        }

        let mut lights = Vec::new();
        for (i, l) in file.lights.iter().enumerate() {
            lights.push(self.light(l.span(), i, l.get_ref())?);
        }

        let mut meshes = Vec::new();
        let mut mesh_index = HashMap::new();
        for (name, m) in &file.meshes {
            let section = m.get_ref();
            let obj_path = self.folder.join(&section.file);
            let mesh = self.load_model(&obj_path, m.span(), &format!("meshes.{name}.file"))?;
            let mesh = self.smoothed(
                mesh,
                section.smooth,
                section.smooth_angle,
                m.span(),
                &format!("meshes.{name}"),
            )?;
            mesh_index.insert(name.clone(), meshes.len());
            meshes.push(mesh);
        }

        let mut placed = Placed {
            world_mesh: Mesh {
                source: self.path.to_path_buf(),
                ..Default::default()
            },
            objects: Vec::new(),
            lights,
            camera,
            scene_camera: file.camera.is_some(),
        };
        for (i, o) in file.objects.iter().enumerate() {
            self.object(i, o, &mesh_index, &mut placed)?;
        }
        let Placed {
            mut world_mesh,
            objects,
            lights,
            camera,
            ..
        } = placed;
        let camera = camera.ok_or_else(|| models::no_camera(self.path))?;
        // Degenerate triangles can never be hit; drop them so they cost nothing.
        drop_degenerate(&mut world_mesh);
        for m in &mut meshes {
            drop_degenerate(m);
        }

        let scene = Scene {
            path: self.path.to_path_buf(),
            image,
            camera,
            sampling,
            materials: self.materials,
            textures: self.textures,
            lights,
            world_mesh,
            meshes,
            objects,
        };
        for w in warnings::lighting_warnings(&scene) {
            log::warn!("{w}");
        }
        Ok(scene)
    }
}

/// The names, comma-separated, or `none`.
pub(super) fn list_or_none(names: &[&str]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// Remove triangles of zero area (they can never be hit and only cost traversal time).
fn drop_degenerate(mesh: &mut Mesh) {
    let keep: Vec<bool> = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            (b - a).cross(c - a).length_squared() > 0.0
        })
        .collect();
    if keep.iter().all(|&k| k) {
        return;
    }
    let mut k = keep.iter();
    mesh.triangles.retain(|_| *k.next().unwrap_or(&true));
    let mut k = keep.iter();
    mesh.materials.retain(|_| *k.next().unwrap_or(&true));
}
