//! glTF 2.0 (`.gltf` with external or data-URI buffers, and `.glb`) through the `gltf`
//! crate: the default scene's node hierarchy flattened into one mesh in the file's space,
//! with its materials, cameras and `KHR_lights_punctual` lights. Buffer data is read and
//! bounds-checked here (not by the crate), so a malformed file is one clear error, never
//! a panic. Materials, textures and lights: [`gltf_material`](super::gltf_material).

use super::gltf_accessor::read_accessor;
use super::gltf_material::{self, Images};
use super::obj::{MtlMaterial, ObjFile};
use super::{Camera, Light, Mesh, Texture};
use crate::error::{Error, Location, Result};
use base64::Engine as _;
use glam::{Mat4, Vec2, Vec3};
use gltf::accessor::{DataType, Dimensions};
use std::path::{Path, PathBuf};

/// Extensions whose data strahl reads; a file may mark these required.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_texture_transform",
];

/// Deepest node hierarchy accepted (a deeper one is taken as a cycle).
const MAX_NODE_DEPTH: usize = 256;
/// Most node visits (nodes reached along several paths count each time).
const MAX_NODE_VISITS: usize = 1 << 20;

/// A camera of the glTF scene, placed in the file's space.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfCamera {
    /// Its name (`cameras[i]` when it has none).
    pub name: String,
    /// The pinhole camera.
    pub camera: Camera,
    /// Width over height, when the file gives it.
    pub aspect: Option<f32>,
}

/// A glTF file as loaded: one mesh in the file's space with per-triangle materials, the
/// images that its materials use, and its cameras and lights.
#[derive(Clone, Debug)]
pub struct GltfFile {
    /// The triangles (with `triangle_materials` indexing `materials`).
    pub model: ObjFile,
    /// Decoded images, under the paths that the materials' `texture`/`bump` name.
    pub textures: Vec<(PathBuf, Texture)>,
    /// Perspective cameras, in node order.
    pub cameras: Vec<GltfCamera>,
    /// Lights, in node order.
    pub lights: Vec<Light>,
}

/// An error about the glTF file at `path`.
pub(crate) fn error(path: &Path, message: impl Into<String>) -> Error {
    Error::Parse {
        location: Location::file(path),
        message: message.into(),
    }
}

/// Load a `.gltf` or `.glb` file (external buffers and images resolve against its folder).
pub fn load(path: &Path) -> Result<GltfFile> {
    let bytes = std::fs::read(path).map_err(|e| Error::read(path, e))?;
    parse(&bytes, path)
}

/// Read glTF or GLB bytes that came from `path`.
pub fn parse(bytes: &[u8], path: &Path) -> Result<GltfFile> {
    let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let (json, blob) = if bytes.starts_with(b"glTF") {
        let glb = gltf::binary::Glb::from_slice(bytes)
            .map_err(|e| error(path, format!("malformed GLB: {e}")))?;
        (glb.json.into_owned(), glb.bin.map(|b| b.into_owned()))
    } else {
        (bytes.to_vec(), None)
    };
    let root: gltf::json::Root = gltf::json::deserialize::from_slice(&json)
        .map_err(|e| error(path, format!("malformed glTF JSON: {e}")))?;
    let unsupported: Vec<&String> = root
        .extensions_required
        .iter()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(&e.as_str()))
        .collect();
    if !unsupported.is_empty() {
        let names: Vec<&str> = unsupported.iter().map(|s| s.as_str()).collect();
        return Err(error(
            path,
            format!(
                "requires the unsupported extension(s) {} (supported: {})",
                names.join(", "),
                SUPPORTED_EXTENSIONS.join(", ")
            ),
        ));
    }
    for e in &root.extensions_used {
        if !SUPPORTED_EXTENSIONS.contains(&e.as_str()) && !root.extensions_required.contains(e) {
            log::warn!(
                "{}: extension {e} is not supported and is ignored",
                path.display()
            );
        }
    }
    let doc = gltf::Document::from_json(root).map_err(|e| match e {
        gltf::Error::Validation(list) => {
            let shown: Vec<String> = list
                .iter()
                .take(3)
                .map(|(p, e)| format!("{}: {e}", p.as_str()))
                .collect();
            let more = if list.len() > 3 {
                format!(" (and {} more)", list.len() - 3)
            } else {
                String::new()
            };
            error(path, format!("invalid glTF: {}{more}", shown.join("; ")))
        }
        other => error(path, format!("invalid glTF: {other}")),
    })?;
    let buffers = load_buffers(&doc, blob, &folder, path)?;
    let mut loader = Loader {
        path,
        buffers: &buffers,
        mesh: Mesh {
            source: path.to_path_buf(),
            ..Default::default()
        },
        triangle_materials: Vec::new(),
        cameras: Vec::new(),
        lights: Vec::new(),
        warned_modes: false,
        visits: 0,
    };
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| error(path, "the file has no scene"))?;
    for node in scene.nodes() {
        loader.node(&node, Mat4::IDENTITY, 0)?;
    }
    let (mesh, triangle_materials) = (loader.mesh, loader.triangle_materials);
    let (cameras, lights) = (loader.cameras, loader.lights);
    if mesh.triangles.is_empty() {
        return Err(error(path, "the glTF scene has no triangles"));
    }
    let mut images = Images::new(path, &folder, &doc, &buffers);
    let mut materials: Vec<MtlMaterial> = Vec::new();
    for m in doc.materials() {
        materials.push(gltf_material::material(&m, &mut images)?);
    }
    Ok(GltfFile {
        model: ObjFile {
            mesh,
            triangle_materials,
            materials,
        },
        textures: images.into_textures(),
        cameras,
        lights,
    })
}

/// Every buffer's bytes: the GLB binary chunk, a base64 data URI or a file beside the glTF.
fn load_buffers(
    doc: &gltf::Document,
    blob: Option<Vec<u8>>,
    folder: &Path,
    path: &Path,
) -> Result<Vec<Vec<u8>>> {
    let mut blob = blob;
    let mut out = Vec::new();
    for b in doc.buffers() {
        let i = b.index();
        let data = match b.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                error(
                    path,
                    format!("buffers[{i}] refers to the GLB binary chunk, which the file lacks"),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => read_uri(uri, folder, path)
                .map_err(|m| error(path, format!("buffers[{i}]: {m}")))?,
        };
        if data.len() < b.length() {
            return Err(error(
                path,
                format!(
                    "buffers[{i}] declares {} bytes but its data has {}",
                    b.length(),
                    data.len()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// The bytes of a URI: a `data:` URI (base64) or a relative file path (percent-decoded).
pub(crate) fn read_uri(uri: &str, folder: &Path, path: &Path) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest
            .split_once(',')
            .ok_or_else(|| "the data URI has no `,`".to_string())?;
        if !header.ends_with(";base64") {
            return Err("the data URI is not base64 (`;base64,` missing)".into());
        }
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| format!("the data URI is not valid base64: {e}"));
    }
    if uri.contains("://") {
        return Err(format!("`{uri}` is not a relative file path"));
    }
    let file = folder.join(percent_decode(uri));
    let _ = path;
    std::fs::read(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))
}

/// `%20` and friends decoded (URIs in glTF are percent-encoded).
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        if bytes[i] == b'%' {
            if let Some(v) = hex {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

struct Loader<'a> {
    path: &'a Path,
    buffers: &'a [Vec<u8>],
    mesh: Mesh,
    triangle_materials: Vec<Option<usize>>,
    cameras: Vec<GltfCamera>,
    lights: Vec<Light>,
    warned_modes: bool,
    visits: usize,
}

impl Loader<'_> {
    fn node(&mut self, node: &gltf::Node, parent: Mat4, depth: usize) -> Result<()> {
        if depth > MAX_NODE_DEPTH {
            return Err(error(
                self.path,
                format!(
                    "nodes[{}]: the node hierarchy is deeper than {MAX_NODE_DEPTH} (a cycle?)",
                    node.index()
                ),
            ));
        }
        self.visits += 1;
        if self.visits > MAX_NODE_VISITS {
            return Err(error(
                self.path,
                format!("the node hierarchy reaches more than {MAX_NODE_VISITS} nodes"),
            ));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        if !local.is_finite() {
            return Err(error(
                self.path,
                format!("nodes[{}]: the transform is not finite", node.index()),
            ));
        }
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                self.primitive(&mesh, &prim, &world)?;
            }
        }
        if let Some(c) = node.camera() {
            if let Some(camera) = gltf_material::camera(&c, &world) {
                self.cameras.push(camera);
            }
        }
        if let Some(l) = node.light() {
            if let Some(light) = gltf_material::light(&l, &world, self.path) {
                self.lights.push(light);
            }
        }
        for child in node.children() {
            self.node(&child, world, depth + 1)?;
        }
        Ok(())
    }

    fn primitive(&mut self, mesh: &gltf::Mesh, prim: &gltf::Primitive, world: &Mat4) -> Result<()> {
        use gltf::mesh::Mode;
        let what = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
        if !matches!(
            prim.mode(),
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            if !self.warned_modes {
                log::warn!(
                    "{}: {what}: points and lines are not rendered",
                    self.path.display()
                );
                self.warned_modes = true;
            }
            return Ok(());
        }
        let positions_acc = prim
            .get(&gltf::Semantic::Positions)
            .ok_or_else(|| error(self.path, format!("{what} has no POSITION")))?;
        let positions = self.read(&positions_acc, &format!("{what}.POSITION"), 3, false)?;
        let count = positions.len();
        let mut local = Mesh {
            positions: positions
                .iter()
                .map(|p| Vec3::new(p[0], p[1], p[2]))
                .collect(),
            normals: vec![Vec3::ZERO; count],
            uvs: vec![Vec2::ZERO; count],
            ..Default::default()
        };
        if local.positions.iter().any(|p| !p.is_finite()) {
            return Err(error(
                self.path,
                format!("{what}.POSITION has a non-finite value"),
            ));
        }
        if let Some(acc) = prim.get(&gltf::Semantic::Normals) {
            let n = self.read(&acc, &format!("{what}.NORMAL"), 3, false)?;
            self.same_count(&what, "NORMAL", n.len(), count)?;
            for (dst, v) in local.normals.iter_mut().zip(&n) {
                let v = Vec3::new(v[0], v[1], v[2]);
                *dst = if v.is_finite() { v } else { Vec3::ZERO };
            }
            local.has_normals = true;
        }
        if let Some(acc) = prim.get(&gltf::Semantic::TexCoords(0)) {
            let t = self.read(&acc, &format!("{what}.TEXCOORD_0"), 2, true)?;
            self.same_count(&what, "TEXCOORD_0", t.len(), count)?;
            for (dst, v) in local.uvs.iter_mut().zip(&t) {
                // glTF's v runs down the image; strahl's texture lookups take v = 1 at the top.
                let uv = Vec2::new(v[0], 1.0 - v[1]);
                *dst = if uv.is_finite() { uv } else { Vec2::ZERO };
            }
            local.has_uvs = true;
        }
        let indices: Vec<u32> = match prim.indices() {
            Some(acc) => {
                let what = format!("{what}.indices");
                if acc.dimensions() != Dimensions::Scalar
                    || !matches!(
                        acc.data_type(),
                        DataType::U8 | DataType::U16 | DataType::U32
                    )
                {
                    return Err(error(
                        self.path,
                        format!("{what}: indices must be unsigned byte, short or int scalars"),
                    ));
                }
                let idx =
                    read_accessor(self.buffers, &acc, 1, false, 0u32, |v, _, x| *v = x as u32)
                        .map_err(|m| {
                            error(
                                self.path,
                                format!("accessors[{}] ({what}): {m}", acc.index()),
                            )
                        })?;
                let mut out = Vec::with_capacity(idx.len());
                for i in idx {
                    if i as usize >= count {
                        return Err(error(
                            self.path,
                            format!("{what}: index {i} is out of range ({count} vertices)"),
                        ));
                    }
                    out.push(i);
                }
                out
            }
            None => (0..count as u32).collect(),
        };
        local.triangles = match prim.mode() {
            Mode::TriangleStrip => (2..indices.len())
                .map(|k| {
                    let (a, b, c) = (indices[k - 2], indices[k - 1], indices[k]);
                    if k % 2 == 0 { [a, b, c] } else { [b, a, c] }
                })
                .collect(),
            Mode::TriangleFan => (2..indices.len())
                .map(|k| [indices[k - 1], indices[k], indices[0]])
                .collect(),
            _ => indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
        };
        let material = prim.material().index();
        let first = self.mesh.triangles.len();
        self.mesh.append_transformed(&local, world);
        if Mat4::determinant(world) < 0.0 {
            // A mirroring transform turns the winding around: restore it, so that the
            // geometric normal stays on the side of the (inverse-transposed) vertex normals.
            for t in &mut self.mesh.triangles[first..] {
                t.swap(1, 2);
            }
        }
        self.triangle_materials
            .extend(std::iter::repeat_n(material, local.triangles.len()));
        if self.mesh.triangles.len() > super::obj::MAX_OBJ_ELEMENTS {
            return Err(error(self.path, "more triangles than strahl accepts"));
        }
        Ok(())
    }

    fn same_count(&self, what: &str, name: &str, got: usize, want: usize) -> Result<()> {
        if got != want {
            return Err(error(
                self.path,
                format!("{what}.{name} has {got} elements, POSITION has {want}"),
            ));
        }
        Ok(())
    }

    /// An accessor's elements as `f32`s (`normalize`: normalized integers map to [0, 1] or
    /// [-1, 1]; other integers keep their value), each checked to lie inside its buffer view.
    fn read(
        &self,
        acc: &gltf::Accessor,
        what: &str,
        components: usize,
        normalize: bool,
    ) -> Result<Vec<[f32; 4]>> {
        read_accessor(
            self.buffers,
            acc,
            components,
            normalize,
            [0.0; 4],
            |v, c, x| v[c] = x as f32,
        )
        .map_err(|m| {
            error(
                self.path,
                format!("accessors[{}] ({what}): {m}", acc.index()),
            )
        })
    }
}
