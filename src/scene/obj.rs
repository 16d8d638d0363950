//! OBJ meshes and their MTL materials (see `obj_mtl.rs`), read with tobj and checked
//! before use.

use super::limits::{self, Input};
use super::obj_lines::{self, ObjLines, Source};
pub use super::obj_mtl::ignored_mtl_keys;
use super::obj_mtl::{check_mtl, mtl_to_desc, strip_inline_comments};
use super::{MaterialDesc, Mesh};
use crate::error::{Error, Location, Result};
use glam::{Vec2, Vec3};
use std::io::BufReader;
use std::path::Path;

/// Most vertices or triangles one OBJ file may hold.
pub const MAX_OBJ_ELEMENTS: usize = 1 << 28;

/// A material read from an MTL file, with its texture paths resolved.
#[derive(Clone, Debug)]
pub struct MtlMaterial {
    /// `newmtl` name.
    pub name: String,
    /// The material, in scene terms.
    pub desc: MaterialDesc,
}

/// An OBJ file as loaded: one mesh (all groups merged, triangulated) in its own space,
/// with per-triangle indices into `materials` (or `None` for faces without `usemtl`).
#[derive(Clone, Debug)]
pub struct ObjFile {
    /// The triangles.
    pub mesh: Mesh,
    /// Per-triangle index into `materials`.
    pub triangle_materials: Vec<Option<usize>>,
    /// The MTL materials.
    pub materials: Vec<MtlMaterial>,
}

/// Load an OBJ file (and its MTL files, resolved against the OBJ's folder).
///
/// A missing or unreadable MTL file is repaired by using the scene's material (a warning
/// is logged); faces with out-of-range indices, non-finite coordinates and other
/// malformed records are refused with the file and line.
pub fn load(path: &Path) -> Result<ObjFile> {
    read(Source::File(path), path)
}

/// Read OBJ text that came from `path` (which names it in messages; MTL files resolve
/// against its folder).
pub fn parse(text: &[u8], path: &Path) -> Result<ObjFile> {
    read(Source::Bytes(text), path)
}

/// Read an OBJ file from a source, as a stream of lines.
fn read(source: Source<'_>, path: &Path) -> Result<ObjFile> {
    let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = ObjLines::open(source).map_err(|e| Error::read(path, e))?;
    let loaded = tobj::load_obj_buf(&mut reader, &options, |mtl_path| {
        let full = folder.join(mtl_path);
        let text = match limits::read(&full, Input::Mtl) {
            Ok(t) => t,
            Err(e) => {
                log::warn!(
                    "{}: material library {} not loaded ({e}); using the scene's material",
                    path.display(),
                    full.display()
                );
                return Ok((Vec::new(), Default::default()));
            }
        };
        let text = strip_inline_comments(&text).into_owned();
        if let Err((line, message)) = check_mtl(&text) {
            log::warn!(
                "{}:{line}: {message}; material library not loaded, using the scene's material",
                full.display()
            );
            return Ok((Vec::new(), Default::default()));
        }
        for (key, line) in ignored_mtl_keys(&text) {
            log::warn!(
                "{}:{line}: MTL key `{key}` is not used by strahl (ignored)",
                full.display()
            );
        }
        tobj::load_mtl_buf(&mut BufReader::new(text.as_slice()))
    });
    if let Some((line, message)) = reader.error.take() {
        return Err(Error::Parse {
            location: Location {
                path: path.to_path_buf(),
                line,
                column: None,
            },
            message,
        });
    }
    let (models, materials) = loaded.map_err(|e| {
        let line = locate_error(source, &e);
        Error::Parse {
            location: Location {
                path: path.to_path_buf(),
                line,
                column: None,
            },
            message: format!("malformed OBJ: {e}"),
        }
    })?;
    let materials = match materials {
        Ok(m) => m,
        Err(e) => {
            log::warn!(
                "{}: material library not loaded ({e}); using the scene's material",
                path.display()
            );
            Vec::new()
        }
    };

    if let Some((count, line)) = reader.short_faces {
        log::warn!(
            "{}:{line}: {count} face(s) with fewer than three corners skipped",
            path.display()
        );
    }
    let mut mesh = Mesh {
        source: path.to_path_buf(),
        ..Default::default()
    };
    let mut triangle_materials = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let base = mesh.positions.len() as u64;
        let vertex_count = m.positions.len() / 3;
        if base as usize + vertex_count > MAX_OBJ_ELEMENTS
            || mesh.triangles.len() + m.indices.len() / 3 > MAX_OBJ_ELEMENTS
        {
            return Err(Error::invalid(
                Location::file(path),
                "mesh",
                format!("more than {MAX_OBJ_ELEMENTS} vertices or triangles"),
            ));
        }
        for (k, p) in m.positions.chunks_exact(3).enumerate() {
            let v = Vec3::new(p[0], p[1], p[2]);
            if !v.is_finite() {
                return Err(Error::Parse {
                    location: Location {
                        path: path.to_path_buf(),
                        line: nth_record_line(source, "v", base as usize + k),
                        column: None,
                    },
                    message: format!(
                        "vertex {} has a non-finite coordinate",
                        base as usize + k + 1
                    ),
                });
            }
            mesh.positions.push(v);
        }
        let has_normals = m.normals.len() == m.positions.len();
        let has_uvs = m.texcoords.len() / 2 == vertex_count;
        for k in 0..vertex_count {
            let n = if has_normals {
                Vec3::new(m.normals[3 * k], m.normals[3 * k + 1], m.normals[3 * k + 2])
            } else {
                Vec3::ZERO
            };
            // Non-finite or zero normals fall back to the face normal.
            mesh.normals
                .push(if n.is_finite() { n } else { Vec3::ZERO });
            let uv = if has_uvs {
                Vec2::new(m.texcoords[2 * k], m.texcoords[2 * k + 1])
            } else {
                Vec2::ZERO
            };
            mesh.uvs.push(if uv.is_finite() { uv } else { Vec2::ZERO });
        }
        mesh.has_normals |= has_normals;
        mesh.has_uvs |= has_uvs;
        for tri in m.indices.chunks_exact(3) {
            let idx = [tri[0], tri[1], tri[2]];
            if idx.iter().any(|&i| i as usize >= vertex_count) {
                return Err(Error::Parse {
                    location: Location::file(path),
                    message: "a face refers to a vertex that does not exist".into(),
                });
            }
            mesh.triangles.push(idx.map(|i| (base as u32) + i));
            triangle_materials.push(m.material_id.filter(|&id| id < materials.len()));
        }
    }
    if mesh.triangles.is_empty() {
        return Err(Error::Parse {
            location: Location::file(path),
            message: "the OBJ file has no faces".into(),
        });
    }
    let materials = materials
        .iter()
        .map(|m| MtlMaterial {
            name: m.name.clone(),
            desc: mtl_to_desc(m, path.parent().unwrap_or(Path::new(""))),
        })
        .collect();
    Ok(ObjFile {
        mesh,
        triangle_materials,
        materials,
    })
}

/// The 1-based line of the `n`-th (0-based) record starting with `keyword`.
fn nth_record_line(source: Source<'_>, keyword: &str, n: usize) -> Option<usize> {
    let mut seen = 0;
    let mut found = None;
    obj_lines::scan(source, |line_no, line| {
        let line = String::from_utf8_lossy(line);
        if line.split_whitespace().next() == Some(keyword) {
            if seen == n {
                found = Some(line_no);
                return true;
            }
            seen += 1;
        }
        false
    });
    found
}

/// Find the line that tobj's error is about, by re-reading the records of that kind.
fn locate_error(source: Source<'_>, error: &tobj::LoadError) -> Option<usize> {
    use tobj::LoadError as E;
    let keywords: &[&str] = match error {
        E::PositionParseError | E::ScalingByZeroError | E::ColorParseError => &["v"],
        E::NormalParseError => &["vn"],
        E::TexcoordParseError => &["vt"],
        E::FaceParseError
        | E::InvalidPolygon
        | E::FaceVertexOutOfBounds
        | E::FaceTexCoordOutOfBounds
        | E::FaceNormalOutOfBounds
        | E::FaceColorOutOfBounds => &["f"],
        E::InvalidObjectName => &["o", "g"],
        E::MaterialParseError => &["usemtl", "mtllib"],
        _ => return None,
    };
    let (mut v, mut vt, mut vn) = (0i64, 0i64, 0i64);
    let mut found = None;
    obj_lines::scan(source, |line_no, raw| {
        let line = String::from_utf8_lossy(raw);
        let mut words = line.split_whitespace();
        let Some(first) = words.next() else {
            return false;
        };
        let rest: Vec<&str> = words.collect();
        let bad = match first {
            "v" => {
                v += 1;
                keywords.contains(&"v") && !parses_floats(&rest, 3, 7)
            }
            "vt" => {
                vt += 1;
                keywords.contains(&"vt") && !parses_floats(&rest, 2, 3)
            }
            "vn" => {
                vn += 1;
                keywords.contains(&"vn") && !parses_floats(&rest, 3, 3)
            }
            "f" if keywords.contains(&"f") => !face_ok(&rest, v, vt, vn),
            k if keywords.contains(&k) => rest.is_empty(),
            _ => false,
        };
        if bad {
            found = Some(line_no);
        }
        bad
    });
    found
}

fn parses_floats(words: &[&str], min: usize, max: usize) -> bool {
    (min..=max).contains(&words.len()) && words.iter().all(|w| w.parse::<f32>().is_ok())
}

/// Whether an `f` record's corners all refer to existing elements (1-based, or negative
/// relative to the end so far).
fn face_ok(corners: &[&str], v: i64, vt: i64, vn: i64) -> bool {
    if corners.len() < 3 {
        return false;
    }
    corners.iter().all(|corner| {
        let parts: Vec<&str> = corner.split('/').collect();
        if parts.is_empty() || parts.len() > 3 {
            return false;
        }
        let counts = [v, vt, vn];
        parts.iter().enumerate().all(|(k, p)| {
            if p.is_empty() {
                return k > 0;
            }
            match p.parse::<i64>() {
                Ok(i) if i > 0 => i <= counts[k],
                Ok(i) if i < 0 => -i <= counts[k],
                _ => false,
            }
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_after_records_are_not_part_of_names() {
        let dir = std::env::temp_dir().join(format!("strahl-obj-comments-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("c.mtl"),
            "newmtl red  # the red one\nKd 0.8 0.1 0.1 # diffuse\nNs 12 # shininess\n",
        )
        .unwrap();
        let obj = b"mtllib c.mtl # library\nv 0 0 0\nv 1 0 0 # x\nv 0 1 0\nusemtl red # use it\nf 1 2 3 # one face\n";
        let file = parse(obj, &dir.join("c.obj")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(file.materials.len(), 1);
        assert_eq!(file.materials[0].name, "red");
        assert_eq!(file.triangle_materials, vec![Some(0)]);
        assert_eq!(file.mesh.triangles.len(), 1);
        assert_eq!(
            strip_inline_comments(b"v 1 2 3\n# whole line\n").as_ref(),
            b"v 1 2 3\n# whole line\n"
        );
        assert_eq!(
            strip_inline_comments(b"map_Kd a#b.png\n").as_ref(),
            b"map_Kd a#b.png\n"
        );
    }

    #[test]
    fn faces_are_located() {
        let text = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n";
        assert_eq!(
            locate_error(Source::Bytes(text), &tobj::LoadError::FaceVertexOutOfBounds),
            Some(5)
        );
        let text = b"v 0 0 0\nv 1 x 0\n";
        assert_eq!(
            locate_error(Source::Bytes(text), &tobj::LoadError::PositionParseError),
            Some(2)
        );
    }
}
