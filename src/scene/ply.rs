//! PLY meshes (ASCII, binary little- and big-endian): vertex positions, optional normals
//! (`nx ny nz`) and texture coordinates (`u v`, `s t`, `texture_u texture_v`), and faces
//! (polygons, fan-triangulated). Other elements and properties are skipped. A small
//! reader that checks every count and index, so a malformed file is one clear error.

use super::Mesh;
use super::obj::{MAX_OBJ_ELEMENTS, ObjFile};
use crate::error::{Error, Location, Result};
use glam::{Vec2, Vec3};
use std::path::Path;

/// Load a PLY file as a mesh without materials.
pub fn load(path: &Path) -> Result<ObjFile> {
    let bytes = std::fs::read(path).map_err(|e| Error::read(path, e))?;
    parse(&bytes, path)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
}

#[derive(Clone, Debug)]
struct Property {
    name: String,
    /// `Some(count type)` for a list property.
    list: Option<Scalar>,
    value: Scalar,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

#[derive(Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

fn error(path: &Path, line: Option<usize>, message: impl Into<String>) -> Error {
    Error::Parse {
        location: Location {
            path: path.to_path_buf(),
            line,
            column: None,
        },
        message: message.into(),
    }
}

/// Read PLY bytes that came from `path`.
pub fn parse(bytes: &[u8], path: &Path) -> Result<ObjFile> {
    let (encoding, elements, body) = header(bytes, path)?;
    let mut reader = Body {
        bytes: &bytes[body..],
        at: 0,
        encoding,
        path,
    };
    let mut mesh = Mesh {
        source: path.to_path_buf(),
        ..Default::default()
    };
    let mut vertices_seen = false;
    for e in &elements {
        match e.name.as_str() {
            "vertex" if !vertices_seen => {
                vertices_seen = true;
                reader.vertices(e, &mut mesh)?;
            }
            "face" => reader.faces(e, &mut mesh)?,
            _ => reader.skip(e)?,
        }
    }
    if mesh.triangles.is_empty() {
        return Err(error(path, None, "the PLY file has no faces"));
    }
    let triangle_materials = vec![None; mesh.triangles.len()];
    Ok(ObjFile {
        mesh,
        triangle_materials,
        materials: Vec::new(),
    })
}

/// The encoding, the elements, and the byte offset where the data begins.
fn header(bytes: &[u8], path: &Path) -> Result<(Encoding, Vec<Element>, usize)> {
    if !bytes.starts_with(b"ply") {
        return Err(error(path, Some(1), "not a PLY file (no `ply` magic line)"));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut at = 0;
    let mut line_no = 0;
    loop {
        let rest = &bytes[at..];
        let Some(end) = rest.iter().position(|&b| b == b'\n') else {
            return Err(error(
                path,
                Some(line_no + 1),
                "the header has no `end_header`",
            ));
        };
        line_no += 1;
        let line = String::from_utf8_lossy(&rest[..end]);
        at += end + 1;
        let words: Vec<&str> = line.split_whitespace().collect();
        let bad = |m: &str| error(path, Some(line_no), m.to_string());
        match words.first().copied() {
            Some("ply") | Some("comment") | Some("obj_info") | None => {}
            Some("format") => {
                encoding = Some(match words.get(1).copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Little,
                    Some("binary_big_endian") => Encoding::Big,
                    _ => {
                        return Err(bad(
                            "unknown format (ascii, binary_little_endian, binary_big_endian)",
                        ));
                    }
                });
            }
            Some("element") => {
                let (Some(name), Some(count)) = (words.get(1), words.get(2)) else {
                    return Err(bad("`element` needs a name and a count"));
                };
                let count: usize = count
                    .parse()
                    .map_err(|_| bad("the element count is not a number"))?;
                if count > MAX_OBJ_ELEMENTS {
                    return Err(bad(&format!("more than {MAX_OBJ_ELEMENTS} elements")));
                }
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            Some("property") => {
                let Some(element) = elements.last_mut() else {
                    return Err(bad("`property` before any `element`"));
                };
                let property = if words.get(1) == Some(&"list") {
                    match (
                        words.get(2).and_then(|w| Scalar::from_name(w)),
                        words.get(3).and_then(|w| Scalar::from_name(w)),
                        words.get(4),
                    ) {
                        (Some(count), Some(value), Some(name)) => Property {
                            name: name.to_string(),
                            list: Some(count),
                            value,
                        },
                        _ => {
                            return Err(bad(
                                "`property list` needs a count type, a value type and a name",
                            ));
                        }
                    }
                } else {
                    match (
                        words.get(1).and_then(|w| Scalar::from_name(w)),
                        words.get(2),
                    ) {
                        (Some(value), Some(name)) => Property {
                            name: name.to_string(),
                            list: None,
                            value,
                        },
                        _ => return Err(bad("`property` needs a known type and a name")),
                    }
                };
                element.properties.push(property);
            }
            Some("end_header") => break,
            Some(other) => return Err(bad(&format!("unknown header line `{other}`"))),
        }
    }
    let encoding = encoding.ok_or_else(|| error(path, None, "the header has no `format` line"))?;
    Ok((encoding, elements, at))
}

struct Body<'a> {
    bytes: &'a [u8],
    at: usize,
    encoding: Encoding,
    path: &'a Path,
}

impl Body<'_> {
    fn fail(&self, message: String) -> Error {
        error(self.path, None, message)
    }

    /// The next value of type `t` (`what` names it in messages).
    fn value(&mut self, t: Scalar, what: &dyn Fn() -> String) -> Result<f64> {
        if self.encoding == Encoding::Ascii {
            while self.at < self.bytes.len() && self.bytes[self.at].is_ascii_whitespace() {
                self.at += 1;
            }
            let start = self.at;
            while self.at < self.bytes.len() && !self.bytes[self.at].is_ascii_whitespace() {
                self.at += 1;
            }
            if start == self.at {
                return Err(self.fail(format!("the file ends inside {}", what())));
            }
            let word = String::from_utf8_lossy(&self.bytes[start..self.at]);
            return word
                .parse::<f64>()
                .map_err(|_| self.fail(format!("{}: `{word}` is not a number", what())));
        }
        let n = t.size();
        let Some(b) = self.bytes.get(self.at..self.at + n) else {
            return Err(self.fail(format!("the file ends inside {}", what())));
        };
        self.at += n;
        let mut a = [0u8; 8];
        a[..n].copy_from_slice(b);
        if self.encoding == Encoding::Big {
            a[..n].reverse();
        }
        Ok(match t {
            Scalar::I8 => a[0] as i8 as f64,
            Scalar::U8 => a[0] as f64,
            Scalar::I16 => i16::from_le_bytes([a[0], a[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([a[0], a[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(a),
        })
    }

    /// The length of a list (a whole number, at most 1024).
    fn list_len(&mut self, t: Scalar, what: &dyn Fn() -> String) -> Result<usize> {
        let n = self.value(t, what)?;
        if !(n.fract() == 0.0 && (0.0..=1024.0).contains(&n)) {
            return Err(self.fail(format!("{}: list length {n} is not from 0 to 1024", what())));
        }
        Ok(n as usize)
    }

    /// Check that the rest holds at least `count` records of `min` bytes (binary only),
    /// before anything is allocated for them.
    fn room(&self, e: &Element, min: usize) -> Result<()> {
        // ASCII: each value takes a character and a separator at least.
        let (min, rest) = match self.encoding {
            Encoding::Ascii => (2 * e.properties.len(), self.bytes.len() - self.at + 1),
            _ => (min, self.bytes.len() - self.at),
        };
        if rest / min.max(1) < e.count {
            return Err(self.fail(format!(
                "the file ends before its {} {} elements",
                e.count, e.name
            )));
        }
        Ok(())
    }

    fn vertices(&mut self, e: &Element, mesh: &mut Mesh) -> Result<()> {
        let find = |names: &[&str]| {
            e.properties
                .iter()
                .position(|p| p.list.is_none() && names.contains(&p.name.as_str()))
        };
        let (Some(x), Some(y), Some(z)) = (find(&["x"]), find(&["y"]), find(&["z"])) else {
            return Err(self.fail("the vertex element lacks x, y or z".into()));
        };
        let normal = match (find(&["nx"]), find(&["ny"]), find(&["nz"])) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            _ => None,
        };
        let uv = match (
            find(&["u", "s", "texture_u", "texture_s"]),
            find(&["v", "t", "texture_v", "texture_t"]),
        ) {
            (Some(a), Some(b)) => Some([a, b]),
            _ => None,
        };
        let min: usize = e
            .properties
            .iter()
            .map(|p| p.list.unwrap_or(p.value).size())
            .sum();
        self.room(e, min)?;
        mesh.positions.reserve(e.count);
        let mut values = vec![0.0f64; e.properties.len()];
        for k in 0..e.count {
            for (j, p) in e.properties.iter().enumerate() {
                let what = || format!("vertex {k} property {}", p.name);
                values[j] = match p.list {
                    None => self.value(p.value, &what)?,
                    Some(t) => {
                        let n = self.list_len(t, &what)?;
                        for _ in 0..n {
                            self.value(p.value, &what)?;
                        }
                        0.0
                    }
                };
            }
            let pos = Vec3::new(values[x] as f32, values[y] as f32, values[z] as f32);
            if !pos.is_finite() {
                return Err(self.fail(format!("vertex {k} has a non-finite coordinate")));
            }
            mesh.positions.push(pos);
            let n = normal.map_or(Vec3::ZERO, |[a, b, c]| {
                Vec3::new(values[a] as f32, values[b] as f32, values[c] as f32)
            });
            mesh.normals
                .push(if n.is_finite() { n } else { Vec3::ZERO });
            let t = uv.map_or(Vec2::ZERO, |[a, b]| {
                Vec2::new(values[a] as f32, values[b] as f32)
            });
            mesh.uvs.push(if t.is_finite() { t } else { Vec2::ZERO });
        }
        mesh.has_normals = normal.is_some();
        mesh.has_uvs = uv.is_some();
        Ok(())
    }

    fn faces(&mut self, e: &Element, mesh: &mut Mesh) -> Result<()> {
        let index = e
            .properties
            .iter()
            .position(|p| {
                p.list.is_some() && (p.name == "vertex_indices" || p.name == "vertex_index")
            })
            .or_else(|| e.properties.iter().position(|p| p.list.is_some()))
            .ok_or_else(|| self.fail("the face element has no vertex_indices list".into()))?;
        let min: usize = e
            .properties
            .iter()
            .map(|p| p.list.unwrap_or(p.value).size())
            .sum();
        self.room(e, min)?;
        let count = mesh.positions.len();
        let mut corners = Vec::new();
        for k in 0..e.count {
            for (j, p) in e.properties.iter().enumerate() {
                let what = || format!("face {k}");
                match p.list {
                    None => {
                        self.value(p.value, &what)?;
                    }
                    Some(t) => {
                        let n = self.list_len(t, &what)?;
                        corners.clear();
                        for _ in 0..n {
                            let i = self.value(p.value, &what)?;
                            if j == index {
                                if !(i.fract() == 0.0 && i >= 0.0 && (i as usize) < count) {
                                    return Err(self.fail(format!(
                                        "face {k} refers to vertex {i}, but there are {count}"
                                    )));
                                }
                                corners.push(i as u32);
                            }
                        }
                        if j == index {
                            for c in 2..corners.len() {
                                mesh.triangles
                                    .push([corners[0], corners[c - 1], corners[c]]);
                            }
                        }
                    }
                }
            }
        }
        if mesh.triangles.len() > MAX_OBJ_ELEMENTS {
            return Err(self.fail(format!("more than {MAX_OBJ_ELEMENTS} triangles")));
        }
        Ok(())
    }

    fn skip(&mut self, e: &Element) -> Result<()> {
        let min: usize = e
            .properties
            .iter()
            .map(|p| p.list.unwrap_or(p.value).size())
            .sum();
        self.room(e, min)?;
        for k in 0..e.count {
            for p in &e.properties {
                let what = || format!("{} {k}", e.name);
                match p.list {
                    None => {
                        self.value(p.value, &what)?;
                    }
                    Some(t) => {
                        let n = self.list_len(t, &what)?;
                        for _ in 0..n {
                            self.value(p.value, &what)?;
                        }
                    }
                }
            }
        }
        Ok(())
    }
}
