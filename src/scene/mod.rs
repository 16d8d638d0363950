//! Scenes: the TOML scene file, its meshes and textures, checked and resolved into world
//! space. See `docs/scene-format.md` for every key.

mod chunks;
pub mod file;
pub mod frames;
pub mod gltf;
pub mod gltf_accessor;
pub mod gltf_material;
pub mod limits;
pub mod mip;
pub mod models;
pub mod obj;
mod obj_lines;
pub mod ply;
pub mod smooth;
pub mod spans;
pub mod texture;
pub mod transform;
pub mod warnings;

use crate::error::{Error, Location, Result};
use crate::film::{FilterKind, SamplerKind, SamplingSettings};
use chunks::Parsed;
use file::{ObjectSection, SceneFile};
use glam::{Mat4, Vec2, Vec3};
pub use mip::TextureFilter;
use spans::LineIndex;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
pub use texture::Texture;

/// Largest accepted image side in pixels.
pub const MAX_IMAGE_SIDE: u32 = 65_536;
/// Largest accepted number of pixels in an image.
pub const MAX_IMAGE_PIXELS: u64 = 1 << 31;
/// Largest accepted `max_depth`.
pub const MAX_DEPTH: u32 = 16;
/// Largest accepted samples per pixel.
pub const MAX_SPP: u32 = 65_536;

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
    /// Read and check a scene file.
    pub fn load(path: &Path) -> Result<Self> {
        let text =
            limits::read_text(path, limits::Input::Scene).map_err(|e| Error::read(path, e))?;
        Self::from_toml(&text, path)
    }

    /// Check and resolve a scene from TOML text; `path` names it in messages, and
    /// relative file paths resolve against its folder.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self> {
        let file = match chunks::parse(text) {
            Parsed::File(file) => *file,
            Parsed::ObjectError(base, e) => return Err(toml_error(text, path, base, &e)),
            Parsed::Whole => toml::from_str(text).map_err(|e| {
                // An error inside the n-th `[[objects]]` table carries the span of the
                // first: parsed alone, the failing table gives its own.
                match chunks::object_error(text) {
                    Some((base, e)) => toml_error(text, path, base, &e),
                    None => toml_error(text, path, 0, &e),
                }
            })?,
        };
        Resolver::new(text, path).resolve(file)
    }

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

/// A TOML error located in `text`, its spans counted from byte `base` (the start of the
/// part that was parsed).
fn toml_error(text: &str, path: &Path, base: usize, e: &toml::de::Error) -> Error {
    let lines = LineIndex::new(text);
    let span = e.span().map(|s| s.start + base..s.end + base);
    let (mut line, mut column) = span
        .clone()
        .map(|s| lines.line_column(s.start))
        .unwrap_or((0, 0));
    // Errors about a key inside a table carry the table's span: find the key.
    if let (Some(span), Some(key)) = (span, e.message().split('`').nth(1)) {
        if let Some(l) = key_line(text, &lines, span, key) {
            (line, column) = (l, 0);
        }
    }
    Error::Parse {
        location: Location {
            path: path.to_path_buf(),
            line: (line > 0).then_some(line),
            column: (column > 0).then_some(column),
        },
        message: e.message().trim().to_string(),
    }
}

/// The 1-based line of `key = ...` in the table whose header starts at byte `span.start`
/// (up to the next table header).
fn key_line(text: &str, lines: &LineIndex, span: Range<usize>, key: &str) -> Option<usize> {
    let start = span.start.min(text.len());
    let mut offset = start;
    for (k, line) in text[start..].split_inclusive('\n').enumerate() {
        let trimmed = line.trim_start();
        if k > 0 && trimmed.starts_with('[') && !is_continuation(trimmed) {
            // A new table begins: the key is not in this one.
            return None;
        }
        if let Some(rest) = trimmed.strip_prefix(key) {
            if rest.trim_start().starts_with('=') {
                return Some(lines.line(offset));
            }
        }
        offset += line.len();
    }
    None
}

/// Whether a line starting with `[` continues a value (an array) rather than opening a
/// table: table headers are `[name]` or `[[name]]` with a bare or quoted key.
fn is_continuation(line: &str) -> bool {
    let inner = line.trim_start_matches('[');
    !inner
        .starts_with(|c: char| c.is_alphanumeric() || c == '"' || c == '\'' || c == '_' || c == '-')
}

/// Turns a parsed [`SceneFile`] into a [`Scene`], checking every value.
struct Resolver<'a> {
    text: &'a str,
    lines: LineIndex,
    path: &'a Path,
    folder: PathBuf,
    materials: Vec<Material>,
    material_index: HashMap<String, u32>,
    default_material: Option<u32>,
    textures: Vec<Texture>,
    texture_index: HashMap<(PathBuf, bool), usize>,
    obj_cache: HashMap<PathBuf, (Mesh, Vec<u32>)>,
    model_extras: HashMap<PathBuf, (Vec<gltf::GltfCamera>, Vec<Light>)>,
}

impl<'a> Resolver<'a> {
    fn new(text: &'a str, path: &'a Path) -> Self {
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

    fn at(&self, span: Range<usize>) -> Location {
        Location::line(self.path, self.lines.line(span.start))
    }

    /// An error about `field` (a key path such as `objects[2].radius`), located at the
    /// line of its key inside the table at `span` (or the table's first line).
    fn invalid(
        &self,
        span: Range<usize>,
        field: impl Into<String>,
        msg: impl Into<String>,
    ) -> Error {
        let field = field.into();
        let key = field.rsplit('.').next().unwrap_or(&field);
        let key = key.split('[').next().unwrap_or(key);
        let line = key_line(self.text, &self.lines, span.clone(), key)
            .unwrap_or_else(|| self.lines.line(span.start));
        Error::invalid(Location::line(self.path, line), field, msg)
    }

    fn resolve(mut self, file: SceneFile) -> Result<Scene> {
        let whole = 0..0;
        let image = self.image(&file.image)?;
        let mut camera = match &file.camera {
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
            let (mesh, _) = self.load_model(&obj_path, m.span(), &format!("meshes.{name}.file"))?;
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

        let mut world_mesh = Mesh {
            source: self.path.to_path_buf(),
            ..Default::default()
        };
        let mut objects = Vec::new();
        for (i, o) in file.objects.iter().enumerate() {
            let span = o.span();
            let line = self.lines.line(span.start);
            let field = |k: &str| format!("objects[{i}].{k}");
            let (material, steps) = object_common(o.get_ref());
            let object_to_world = self.transform(span.clone(), &field("transform"), steps)?;
            let material = match material {
                Some(name) => Some(self.material_named(name, span.clone(), &field("material"))?),
                None => None,
            };
            let mut place = |shape: Shape, frame: Mat4, default_ok: bool, this: &mut Self| {
                let material = match material {
                    Some(m) => Some(m),
                    None if default_ok => None,
                    None => Some(this.default_material()),
                };
                objects.push(SceneObject {
                    shape,
                    object_to_world: object_to_world * frame,
                    material,
                    line,
                });
            };
            match o.get_ref() {
                ObjectSection::Sphere { center, radius, .. } => {
                    let c = self.vec3(span.clone(), &field("center"), *center)?;
                    let r = self.positive(span.clone(), &field("radius"), *radius)?;
                    let frame = Mat4::from_translation(c) * Mat4::from_scale(Vec3::splat(r));
                    place(Shape::Sphere, frame, false, &mut self);
                }
                ObjectSection::Cylinder {
                    base,
                    top,
                    radius,
                    caps,
                    ..
                } => {
                    let b = self.vec3(span.clone(), &field("base"), *base)?;
                    let t = self.vec3(span.clone(), &field("top"), *top)?;
                    let r = self.positive(span.clone(), &field("radius"), *radius)?;
                    let axis = t - b;
                    if axis.length_squared() == 0.0 {
                        return Err(self.invalid(
                            span,
                            field("top"),
                            "equals `base`: the cylinder has no height",
                        ));
                    }
                    let (u, w) = axis.normalize().any_orthonormal_pair();
                    let frame = Mat4::from_cols(
                        (u * r).extend(0.0),
                        (w * r).extend(0.0),
                        axis.extend(0.0),
                        b.extend(1.0),
                    );
                    place(Shape::Cylinder { caps: *caps }, frame, false, &mut self);
                }
                ObjectSection::Quad {
                    corner,
                    edge_u,
                    edge_v,
                    ..
                } => {
                    let c = self.vec3(span.clone(), &field("corner"), *corner)?;
                    let u = self.vec3(span.clone(), &field("edge_u"), *edge_u)?;
                    let v = self.vec3(span.clone(), &field("edge_v"), *edge_v)?;
                    let n = u.cross(v);
                    if n.length_squared() <= f32::MIN_POSITIVE {
                        return Err(self.invalid(
                            span,
                            field("edge_v"),
                            "is parallel to `edge_u` (or one is zero): the quad has no area",
                        ));
                    }
                    let frame = Mat4::from_cols(
                        u.extend(0.0),
                        v.extend(0.0),
                        n.normalize().extend(0.0),
                        c.extend(1.0),
                    );
                    place(Shape::Quad, frame, false, &mut self);
                }
                ObjectSection::Plane { point, normal, .. } => {
                    let p = self.vec3(span.clone(), &field("point"), *point)?;
                    let n = self.vec3(span.clone(), &field("normal"), *normal)?;
                    if n.length_squared() == 0.0 {
                        return Err(self.invalid(span, field("normal"), "must not be zero"));
                    }
                    let n = n.normalize();
                    // u along the world axis least aligned with n (x for a floor), v = u x n.
                    let reference = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Z };
                    let u = (reference - n * n.dot(reference)).normalize();
                    let v = u.cross(n);
                    let frame =
                        Mat4::from_cols(u.extend(0.0), v.extend(0.0), n.extend(0.0), p.extend(1.0));
                    place(Shape::Plane, frame, false, &mut self);
                }
                ObjectSection::Triangle { vertices, .. } => {
                    let mut corners = [Vec3::ZERO; 3];
                    for (k, v) in vertices.iter().enumerate() {
                        corners[k] =
                            self.vec3(span.clone(), &field(&format!("vertices[{k}]")), *v)?;
                    }
                    let material = material.unwrap_or_else(|| self.default_material());
                    let tri = Mesh {
                        positions: corners.to_vec(),
                        normals: vec![Vec3::ZERO; 3],
                        uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
                        triangles: vec![[0, 1, 2]],
                        materials: vec![material],
                        ..Default::default()
                    };
                    world_mesh.append_transformed(&tri, &object_to_world);
                }
                ObjectSection::Mesh {
                    file: obj,
                    smooth,
                    smooth_angle,
                    ..
                }
                | ObjectSection::Gltf {
                    file: obj,
                    smooth,
                    smooth_angle,
                    ..
                } => {
                    let obj_path = self.folder.join(obj);
                    let (mesh, _) = self.load_model(&obj_path, span.clone(), &field("file"))?;
                    let mut mesh = self.smoothed(
                        mesh,
                        *smooth,
                        *smooth_angle,
                        span.clone(),
                        &format!("objects[{i}]"),
                    )?;
                    if let ObjectSection::Gltf { camera: wanted, .. } = o.get_ref() {
                        let (cameras, glights) = self.model_extras(&obj_path);
                        lights.extend(
                            glights
                                .iter()
                                .map(|l| models::place_light(l, &object_to_world)),
                        );
                        let picked = models::pick_camera(&cameras, wanted.as_deref())
                            .map_err(|m| self.invalid(span.clone(), field("camera"), m))?
                            .and_then(|c| models::place_camera(&c, &object_to_world));
                        match (&camera, wanted, picked) {
                            (Some(_), Some(_), Some(_)) if file.camera.is_some() => {
                                return Err(self.invalid(
                                    span,
                                    field("camera"),
                                    "names a glTF camera, but the scene has a [camera] too",
                                ));
                            }
                            (None, _, Some(c)) | (Some(_), Some(_), Some(c)) => camera = Some(c),
                            _ => {}
                        }
                    }
                    if let Some(m) = material {
                        mesh.materials.iter_mut().for_each(|x| *x = m);
                    }
                    world_mesh.append_transformed(&mesh, &object_to_world);
                }
                ObjectSection::Instance { mesh, .. } => {
                    let Some(&index) = mesh_index.get(mesh) else {
                        let known: Vec<&str> = mesh_index.keys().map(String::as_str).collect();
                        return Err(self.invalid(
                            span,
                            field("mesh"),
                            format!(
                                "unknown mesh `{mesh}` (defined in [meshes]: {})",
                                list_or_none(&known)
                            ),
                        ));
                    };
                    place(
                        Shape::Instance { mesh: index },
                        Mat4::IDENTITY,
                        true,
                        &mut self,
                    );
                }
            }
        }
        let _ = whole;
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

    fn image(&self, s: &file::ImageSection) -> Result<ImageSettings> {
        let loc = Location::file(self.path);
        let side = |v: i64, key: &str| -> Result<u32> {
            if v <= 0 {
                return Err(Error::invalid(
                    loc.clone(),
                    format!("image.{key}"),
                    format!("must be at least 1 (got {v})"),
                ));
            }
            if v > MAX_IMAGE_SIDE as i64 {
                return Err(Error::invalid(
                    loc.clone(),
                    format!("image.{key}"),
                    format!("must be at most {MAX_IMAGE_SIDE} (got {v})"),
                ));
            }
            Ok(v as u32)
        };
        let width = side(s.width, "width")?;
        let height = side(s.height, "height")?;
        check_image_size(width, height).map_err(|m| Error::invalid(loc.clone(), "image", m))?;
        let color = |v: [f32; 3], key: &str| -> Result<Vec3> {
            let v = Vec3::from(v);
            if !v.is_finite() || v.min_element() < 0.0 {
                return Err(Error::invalid(
                    loc.clone(),
                    format!("image.{key}"),
                    format!("must be finite and not negative (got {:?})", v.to_array()),
                ));
            }
            Ok(v)
        };
        if !(0..=MAX_DEPTH as i64).contains(&s.max_depth) {
            return Err(Error::invalid(
                loc.clone(),
                "image.max_depth",
                format!("must be from 0 to {MAX_DEPTH} (got {})", s.max_depth),
            ));
        }
        let texture_filter = match &s.texture_filter {
            None => TextureFilter::default(),
            Some(name) => texture_filter(name)
                .map_err(|m| Error::invalid(loc.clone(), "image.texture_filter", m))?,
        };
        Ok(ImageSettings {
            width,
            height,
            background: color(s.background, "background")?,
            ambient: color(s.ambient, "ambient")?,
            max_depth: s.max_depth as u32,
            texture_filter,
        })
    }

    fn camera(&self, span: Range<usize>, c: &file::CameraSection) -> Result<Camera> {
        let position = self.vec3(span.clone(), "camera.position", c.position)?;
        let look_at = self.vec3(span.clone(), "camera.look_at", c.look_at)?;
        let up = self.vec3(span.clone(), "camera.up", c.up)?;
        if !(c.fov.is_finite() && c.fov > 0.0 && c.fov < 180.0) {
            return Err(self.invalid(
                span,
                "camera.fov",
                format!("must be between 0 and 180 degrees (got {})", c.fov),
            ));
        }
        let m = self.transform(span.clone(), "camera.transform", &c.transform)?;
        let position_w = transform::point(&m, position);
        let forward = transform::vector(&m, look_at - position);
        let up = transform::vector(&m, up);
        if forward.length_squared() == 0.0 {
            return Err(self.invalid(
                span,
                "camera.look_at",
                "equals `position`: the camera has no view direction",
            ));
        }
        let forward = forward.normalize();
        let right = forward.cross(up);
        if right.length_squared() < 1e-12 * up.length_squared().max(1e-30)
            || up.length_squared() == 0.0
        {
            return Err(self.invalid(
                span,
                "camera.up",
                "is parallel to the view direction (or zero)",
            ));
        }
        let up = right.normalize().cross(forward);
        Ok(Camera {
            position: position_w,
            forward,
            up,
            fov: c.fov,
        })
    }

    fn sampling(&self, s: &file::SamplingSection) -> Result<SamplingSettings> {
        let loc = Location::file(self.path);
        let mut out = SamplingSettings::default();
        if let Some(name) = &s.sampler {
            out.sampler = SamplerKind::from_name(name).ok_or_else(|| {
                Error::invalid(
                    loc.clone(),
                    "sampling.sampler",
                    format!(
                        "unknown sampler `{name}` (one of {})",
                        SamplerKind::NAMES.join(", ")
                    ),
                )
            })?;
        }
        if let Some(name) = &s.filter {
            out.filter = FilterKind::from_name(name).ok_or_else(|| {
                Error::invalid(
                    loc.clone(),
                    "sampling.filter",
                    format!(
                        "unknown filter `{name}` (one of {})",
                        FilterKind::NAMES.join(", ")
                    ),
                )
            })?;
        }
        if let Some(spp) = s.spp {
            out.spp = check_spp(spp).map_err(|m| Error::invalid(loc.clone(), "sampling.spp", m))?;
        }
        if let Some(r) = s.radius {
            out.radius =
                check_radius(r).map_err(|m| Error::invalid(loc.clone(), "sampling.radius", m))?;
        }
        if let Some(sigma) = s.sigma {
            if !(sigma.is_finite() && sigma > 0.0) {
                return Err(Error::invalid(
                    loc,
                    "sampling.sigma",
                    format!("must be positive (got {sigma})"),
                ));
            }
            out.sigma = sigma;
        }
        if let Some(seed) = s.seed {
            out.seed = u32::try_from(seed).map_err(|_| {
                Error::invalid(
                    loc.clone(),
                    "sampling.seed",
                    format!("must be from 0 to {} (got {seed})", u32::MAX),
                )
            })?;
        }
        if let Some([a, b]) = s.halton_bases {
            for (k, base) in [a, b].into_iter().enumerate() {
                if !is_small_prime(base) {
                    return Err(Error::invalid(
                        loc.clone(),
                        format!("sampling.halton_bases[{k}]"),
                        format!("must be a prime below 100 (got {base})"),
                    ));
                }
            }
            if a == b {
                return Err(Error::invalid(
                    loc,
                    "sampling.halton_bases",
                    "the two bases must differ",
                ));
            }
            out.halton_bases = [a as u32, b as u32];
        }
        // A scene that names a sampler but no spp gets a useful number of samples.
        if s.spp.is_none() && s.sampler.is_some() && out.sampler != SamplerKind::Center {
            out.spp = 16;
        }
        Ok(out)
    }

    fn material_desc(
        &mut self,
        span: Range<usize>,
        field: &str,
        m: &file::MaterialSection,
    ) -> Result<MaterialDesc> {
        let mut d = MaterialDesc::default();
        let color = |this: &Self, v: Option<[f32; 3]>, key: &str| -> Result<Option<Vec3>> {
            match v {
                None => Ok(None),
                Some(v) => {
                    let v = this.vec3(span.clone(), &format!("{field}.{key}"), v)?;
                    if v.min_element() < 0.0 {
                        return Err(this.invalid(
                            span.clone(),
                            format!("{field}.{key}"),
                            format!("must not be negative (got {:?})", v.to_array()),
                        ));
                    }
                    Ok(Some(v))
                }
            }
        };
        if let Some(emission) = color(self, m.emission, "emission")? {
            d.emission = emission;
        }
        if let Some(diffuse) = color(self, m.diffuse, "diffuse")? {
            d.diffuse = diffuse;
            d.ambient = diffuse;
        }
        if let Some(ambient) = color(self, m.ambient, "ambient")? {
            d.ambient = ambient;
        }
        if let Some(specular) = color(self, m.specular, "specular")? {
            d.specular = specular;
        }
        let scalar = |this: &Self,
                      v: Option<f32>,
                      key: &str,
                      range: Range<f32>,
                      closed: bool|
         -> Result<Option<f32>> {
            match v {
                None => Ok(None),
                Some(x) => {
                    let ok = x.is_finite()
                        && x >= range.start
                        && (if closed {
                            x <= range.end
                        } else {
                            x < range.end
                        });
                    if !ok {
                        let upper = if range.end.is_infinite() {
                            String::new()
                        } else {
                            format!(" and at most {}", range.end)
                        };
                        return Err(this.invalid(
                            span.clone(),
                            format!("{field}.{key}"),
                            format!("must be at least {}{upper} (got {x})", range.start),
                        ));
                    }
                    Ok(Some(x))
                }
            }
        };
        if let Some(s) = scalar(self, m.shininess, "shininess", 0.0..f32::INFINITY, false)? {
            d.shininess = s;
        }
        if let Some(r) = scalar(self, m.reflect, "reflect", 0.0..1.0, true)? {
            d.reflect = r;
        }
        if let Some(t) = scalar(self, m.transparency, "transparency", 0.0..1.0, true)? {
            d.transparency = t;
        }
        if d.reflect + d.transparency > 1.0 + 1e-6 {
            return Err(self.invalid(
                span,
                format!("{field}.reflect"),
                format!(
                    "reflect + transparency must be at most 1 (got {} + {})",
                    d.reflect, d.transparency
                ),
            ));
        }
        if let Some(ior) = m.ior {
            if !(ior.is_finite() && ior > 0.0) {
                return Err(self.invalid(
                    span,
                    format!("{field}.ior"),
                    format!("must be positive (got {ior})"),
                ));
            }
            d.ior = ior;
        }
        if let Some(s) = m.bump_strength {
            if !s.is_finite() {
                return Err(self.invalid(
                    span,
                    format!("{field}.bump_strength"),
                    format!("must be finite (got {s})"),
                ));
            }
            d.bump_strength = s;
        }
        if let Some([su, sv]) = m.uv_scale {
            if !(su.is_finite() && sv.is_finite()) || su == 0.0 || sv == 0.0 {
                return Err(self.invalid(
                    span,
                    format!("{field}.uv_scale"),
                    format!("must be finite and not zero (got [{su}, {sv}])"),
                ));
            }
            d.uv_scale = Vec2::new(su, sv);
        }
        if let Some([ou, ov]) = m.uv_offset {
            if !(ou.is_finite() && ov.is_finite()) {
                return Err(self.invalid(
                    span,
                    format!("{field}.uv_offset"),
                    format!("must be finite (got [{ou}, {ov}])"),
                ));
            }
            d.uv_offset = Vec2::new(ou, ov);
        }
        if let Some(r) = m.uv_rotation {
            if !r.is_finite() {
                return Err(self.invalid(
                    span,
                    format!("{field}.uv_rotation"),
                    format!("must be finite (got {r})"),
                ));
            }
            d.uv_rotation = r.to_radians();
        }
        if let Some(s) = m.normal_scale {
            if !s.is_finite() {
                return Err(self.invalid(
                    span,
                    format!("{field}.normal_scale"),
                    format!("must be finite (got {s})"),
                ));
            }
            d.normal_scale = s;
        }
        if let Some(name) = &m.texture_filter {
            d.texture_filter = Some(texture_filter(name).map_err(|msg| {
                self.invalid(span.clone(), format!("{field}.texture_filter"), msg)
            })?);
        }
        d.texture = m.texture.as_ref().map(|t| self.folder.join(t));
        d.bump = m.bump.as_ref().map(|t| self.folder.join(t));
        d.normal_map = m.normal_map.as_ref().map(|t| self.folder.join(t));
        Ok(d)
    }

    fn add_material(
        &mut self,
        name: String,
        desc: MaterialDesc,
        span: Range<usize>,
    ) -> Result<u32> {
        let field = |k: &str| format!("materials.{name}.{k}");
        let location = self.at(span);
        let texture = match &desc.texture {
            Some(p) => Some(self.texture(p, true, &location, &field("texture"))?),
            None => None,
        };
        let bump = match &desc.bump {
            Some(p) => Some(self.texture(p, false, &location, &field("bump"))?),
            None => None,
        };
        let normal_map = match &desc.normal_map {
            Some(p) => Some(self.texture(p, false, &location, &field("normal_map"))?),
            None => None,
        };
        let index = self.materials.len() as u32;
        self.material_index.insert(name.clone(), index);
        self.materials.push(Material {
            name,
            desc,
            texture,
            bump,
            normal_map,
        });
        Ok(index)
    }

    fn texture(
        &mut self,
        path: &Path,
        srgb: bool,
        location: &Location,
        field: &str,
    ) -> Result<usize> {
        if let Some(&i) = self.texture_index.get(&(path.to_path_buf(), srgb)) {
            return Ok(i);
        }
        let texture = Texture::load(path, srgb, location).map_err(|e| match e {
            Error::Invalid {
                location, message, ..
            } => Error::Invalid {
                location,
                field: field.to_string(),
                message,
            },
            other => other,
        })?;
        let index = self.textures.len();
        self.textures.push(texture);
        self.texture_index.insert((path.to_path_buf(), srgb), index);
        Ok(index)
    }

    fn material_named(&self, name: &str, span: Range<usize>, field: &str) -> Result<u32> {
        self.material_index.get(name).copied().ok_or_else(|| {
            let mut known: Vec<&str> = self
                .material_index
                .keys()
                .map(String::as_str)
                .filter(|k| !k.contains(':'))
                .collect();
            known.sort_unstable();
            self.invalid(
                span,
                field,
                format!(
                    "unknown material `{name}` (defined: {})",
                    list_or_none(&known)
                ),
            )
        })
    }

    fn default_material(&mut self) -> u32 {
        if let Some(m) = self.default_material {
            return m;
        }
        let index = self.materials.len() as u32;
        self.materials.push(Material {
            name: "<default>".into(),
            desc: MaterialDesc::default(),
            texture: None,
            bump: None,
            normal_map: None,
        });
        self.default_material = Some(index);
        index
    }

    fn light(&self, span: Range<usize>, i: usize, l: &file::LightSection) -> Result<Light> {
        let field = |k: &str| format!("lights[{i}].{k}");
        let color = |this: &Self, c: [f32; 3]| -> Result<Vec3> {
            let c = this.vec3(span.clone(), &field("color"), c)?;
            if c.min_element() < 0.0 {
                return Err(this.invalid(
                    span.clone(),
                    field("color"),
                    format!("must not be negative (got {:?})", c.to_array()),
                ));
            }
            Ok(c)
        };
        let falloff = |this: &Self, f: &Option<String>| -> Result<bool> {
            match f.as_deref() {
                None | Some("none") => Ok(false),
                Some("inverse_square") => Ok(true),
                Some(other) => Err(this.invalid(
                    span.clone(),
                    field("falloff"),
                    format!("unknown falloff `{other}` (one of none, inverse_square)"),
                )),
            }
        };
        match l {
            file::LightSection::Point {
                position,
                color: c,
                falloff: f,
            } => {
                let inverse_square = falloff(self, f)?;
                Ok(Light::Point {
                    position: self.vec3(span.clone(), &field("position"), *position)?,
                    color: color(self, *c)?,
                    inverse_square,
                })
            }
            file::LightSection::Spot {
                position,
                direction,
                color: c,
                falloff: f,
                inner_angle,
                outer_angle,
            } => {
                let inverse_square = falloff(self, f)?;
                let d = self.vec3(span.clone(), &field("direction"), *direction)?;
                if d.length_squared() == 0.0 {
                    return Err(self.invalid(span, field("direction"), "must not be zero"));
                }
                let (inner, outer) = (*inner_angle, *outer_angle);
                if !(outer.is_finite() && outer > 0.0 && outer < 180.0) {
                    return Err(self.invalid(
                        span,
                        field("outer_angle"),
                        format!("must be above 0 and below 180 degrees (got {outer})"),
                    ));
                }
                if !(inner.is_finite() && inner >= 0.0 && inner <= outer) {
                    return Err(self.invalid(
                        span,
                        field("inner_angle"),
                        format!("must be from 0 to outer_angle ({outer}) degrees (got {inner})"),
                    ));
                }
                Ok(Light::Spot {
                    position: self.vec3(span.clone(), &field("position"), *position)?,
                    direction: d.normalize(),
                    color: color(self, *c)?,
                    inverse_square,
                    inner_angle: inner.to_radians(),
                    outer_angle: outer.to_radians(),
                })
            }
            file::LightSection::Directional {
                direction,
                color: c,
            } => {
                let d = self.vec3(span.clone(), &field("direction"), *direction)?;
                if d.length_squared() == 0.0 {
                    return Err(self.invalid(span, field("direction"), "must not be zero"));
                }
                Ok(Light::Directional {
                    direction: d.normalize(),
                    color: color(self, *c)?,
                })
            }
        }
    }

    fn transform(
        &self,
        span: Range<usize>,
        field: &str,
        steps: &[file::TransformStep],
    ) -> Result<Mat4> {
        for (k, step) in steps.iter().enumerate() {
            let values: &[f32] = match step {
                file::TransformStep::Scale(file::ScaleValue::Uniform(s)) => std::slice::from_ref(s),
                file::TransformStep::Scale(file::ScaleValue::PerAxis(s)) => s,
                file::TransformStep::Rotate(r) => r,
                file::TransformStep::Translate(t) => t,
                file::TransformStep::Matrix(m) => m,
            };
            if values.iter().any(|x| !x.is_finite()) {
                return Err(self.invalid(
                    span,
                    format!("{field}[{k}]"),
                    format!("must be finite (got {values:?})"),
                ));
            }
        }
        let m = transform::compose(steps);
        if !transform::is_affine(&m) {
            return Err(self.invalid(
                span,
                field,
                "the matrix's last row must be 0, 0, 0, 1 (projective placement is not supported)",
            ));
        }
        if !transform::is_invertible(&m) {
            return Err(self.invalid(span, field, "the transform is singular (a scale of zero?)"));
        }
        Ok(m)
    }

    fn vec3(&self, span: Range<usize>, field: &str, v: [f32; 3]) -> Result<Vec3> {
        let v = Vec3::from(v);
        if !v.is_finite() {
            return Err(self.invalid(
                span,
                field,
                format!("must be finite (got {:?})", v.to_array()),
            ));
        }
        Ok(v)
    }

    fn positive(&self, span: Range<usize>, field: &str, x: f32) -> Result<f32> {
        if !(x.is_finite() && x > 0.0) {
            return Err(self.invalid(span, field, format!("must be positive (got {x})")));
        }
        Ok(x)
    }

    /// An error in a file the scene refers to, naming the scene line and field that
    /// asked for the file.
    fn asked_for_by(&self, e: Error, span: Range<usize>, field: &str) -> Error {
        let by = format!("(asked for by {}, {field})", self.at(span));
        match e {
            Error::Read { path, error } => Error::Parse {
                location: Location::file(path),
                message: format!("cannot read: {error} {by}"),
            },
            Error::Parse { location, message } => Error::Parse {
                location,
                message: format!("{message} {by}"),
            },
            Error::Invalid {
                location,
                field: f,
                message,
            } => Error::Invalid {
                location,
                field: f,
                message: format!("{message} {by}"),
            },
            e => e,
        }
    }
}

fn object_common(o: &ObjectSection) -> (Option<&str>, &[file::TransformStep]) {
    match o {
        ObjectSection::Sphere {
            material,
            transform,
            ..
        }
        | ObjectSection::Cylinder {
            material,
            transform,
            ..
        }
        | ObjectSection::Quad {
            material,
            transform,
            ..
        }
        | ObjectSection::Plane {
            material,
            transform,
            ..
        }
        | ObjectSection::Triangle {
            material,
            transform,
            ..
        }
        | ObjectSection::Mesh {
            material,
            transform,
            ..
        }
        | ObjectSection::Instance {
            material,
            transform,
            ..
        }
        | ObjectSection::Gltf {
            material,
            transform,
            ..
        } => (material.as_deref(), transform),
    }
}

/// The texture filter of a scene-file name, or the message for an unknown one.
fn texture_filter(name: &str) -> Result<TextureFilter, String> {
    TextureFilter::from_name(name).ok_or_else(|| {
        format!(
            "unknown texture filter `{name}` (one of {})",
            TextureFilter::NAMES.join(", ")
        )
    })
}

fn list_or_none(names: &[&str]) -> String {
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

fn is_small_prime(n: i64) -> bool {
    (2..100).contains(&n) && (2..n).take_while(|d| d * d <= n).all(|d| n % d != 0)
}

/// Check an image size against the limits; the message says which.
pub fn check_image_size(width: u32, height: u32) -> Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!(
            "the image must have at least one pixel (got {width}x{height})"
        ));
    }
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(format!(
            "each side must be at most {MAX_IMAGE_SIDE} pixels (got {width}x{height})"
        ));
    }
    if width as u64 * height as u64 > MAX_IMAGE_PIXELS {
        return Err(format!(
            "at most {MAX_IMAGE_PIXELS} pixels (got {width}x{height})"
        ));
    }
    Ok(())
}

/// Check a samples-per-pixel count.
pub fn check_spp(spp: i64) -> Result<u32, String> {
    if !(1..=MAX_SPP as i64).contains(&spp) {
        return Err(format!("must be from 1 to {MAX_SPP} (got {spp})"));
    }
    Ok(spp as u32)
}

/// Check a filter radius.
pub fn check_radius(r: f32) -> Result<f32, String> {
    if !(r.is_finite() && r > 0.0 && r <= 8.0) {
        return Err(format!("must be above 0 and at most 8 pixels (got {r})"));
    }
    Ok(r)
}
