//! Parsing a scene file with many `[[objects]]` tables in pieces: the tables are cut
//! out at their headers and parsed in groups (in parallel), the rest of the file alone.
//! The TOML parser holds a token list and a document for all of its input, gigabytes
//! for a million objects; groups keep that small. Whenever the file does anything this
//! cut cannot be sure of, or any piece fails to parse, the caller parses the whole file
//! as one, so results and error messages are the same as a plain parse.

use super::file::{ObjectSection, SceneFile};
use rayon::prelude::*;
use serde::Deserialize;
use std::ops::Range;
use toml::Spanned;

/// Objects per separately parsed group.
const GROUP: usize = 2048;

/// Files with fewer objects than this are parsed whole (it costs nothing).
const MIN_OBJECTS: usize = 4 * GROUP;

/// A group of `[[objects]]` tables.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectGroup {
    objects: Vec<Spanned<ObjectSection>>,
}

/// What parsing in pieces gave.
pub enum Parsed {
    /// The scene file.
    File(Box<SceneFile>),
    /// The first failing `[[objects]]` table: its error, with spans counted from the
    /// table's byte offset.
    ObjectError(usize, toml::de::Error),
    /// Only a whole parse can tell: parse the whole file as one.
    Whole,
}

/// Parse `text` in pieces where that is sure to give what a whole parse gives.
pub fn parse(text: &str) -> Parsed {
    match pieces(text) {
        Some(Ok(file)) => Parsed::File(Box::new(file)),
        Some(Err((base, e))) => Parsed::ObjectError(base, e),
        None => Parsed::Whole,
    }
}

/// The first `[[objects]]` table that fails to parse alone, with its byte offset and
/// error; `None` when all parse (or the file cannot be cut into tables).
pub fn object_error(text: &str) -> Option<(usize, toml::de::Error)> {
    object_tables(text)?.into_iter().find_map(|t| {
        toml::from_str::<ObjectGroup>(&text[t.clone()])
            .err()
            .map(|e| (t.start, e))
    })
}

/// The file in pieces, the first failing object table, or `None` to parse it whole.
type Pieces = Option<Result<SceneFile, (usize, toml::de::Error)>>;

/// Parse `text` in pieces, or `None` where only a whole parse can tell.
fn pieces(text: &str) -> Pieces {
    let tables = object_tables(text)?;
    // Root keys such as `objects = []` or `objects.x = 1` clash with the tables: leave
    // any mention before the first table to the whole parse.
    let root = &text[..text.find("\n[").unwrap_or(text.len())];
    if root.contains("objects") {
        return None;
    }
    if tables.len() < MIN_OBJECTS {
        return None;
    }
    // The rest: the object tables blanked to spaces (newlines kept), so that every byte
    // offset, and so every span, stays that of the file.
    let mut rest = text.as_bytes().to_vec();
    for t in &tables {
        for b in &mut rest[t.clone()] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
    }
    let rest = String::from_utf8(rest).ok()?;
    let mut file: SceneFile = toml::from_str(&rest).ok()?;
    if !file.objects.is_empty() {
        return None;
    }
    // Groups of up to GROUP adjacent tables (another section ends a group).
    let mut groups: Vec<Range<usize>> = Vec::new();
    let mut count = 0;
    for t in &tables {
        match groups.last_mut() {
            Some(g) if g.end == t.start && count < GROUP => {
                g.end = t.end;
                count += 1;
            }
            _ => {
                groups.push(t.clone());
                count = 1;
            }
        }
    }
    let parsed: Option<Vec<Vec<Spanned<ObjectSection>>>> = groups
        .par_iter()
        .map(|g| {
            let group: ObjectGroup = toml::from_str(&text[g.clone()]).ok()?;
            Some(
                group
                    .objects
                    .into_iter()
                    .map(|o| {
                        let span = o.span();
                        Spanned::new(span.start + g.start..span.end + g.start, o.into_inner())
                    })
                    .collect(),
            )
        })
        .collect();
    let Some(parsed) = parsed else {
        // A group failed: the first table that fails alone is the error.
        return object_error(text).map(Err);
    };
    file.objects = parsed.into_iter().flatten().collect();
    (file.objects.len() == tables.len()).then_some(Ok(file))
}

/// The byte ranges of the `[[objects]]` tables (each from its header to the next header
/// of another top-level key), or `None` for a file the cut cannot be sure of.
fn object_tables(text: &str) -> Option<Vec<Range<usize>>> {
    let bytes = text.as_bytes();
    let mut tables: Vec<Range<usize>> = Vec::new();
    let mut open: Option<usize> = None;
    let mut depth = 0usize;
    let mut line_start = true;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        match b {
            b'\n' => {
                line_start = true;
                i += 1;
                continue;
            }
            b' ' | b'\t' | b'\r' => {
                i += 1;
                continue;
            }
            b'#' => {
                i = memchr_newline(bytes, i);
                continue;
            }
            b'[' if line_start && depth == 0 => {
                let (end, array, first_key, whole) = header(bytes, i)?;
                let is_objects = first_key == "objects";
                if array && whole == "objects" {
                    if let Some(s) = open.take() {
                        tables.push(s..i);
                    }
                    open = Some(i);
                } else if is_objects {
                    // `[objects.x]` or `[[objects.x]]`: part of the open table only.
                    open?;
                } else if let Some(s) = open.take() {
                    tables.push(s..i);
                }
                i = end;
                line_start = false;
                continue;
            }
            b'"' | b'\'' => i = string_end(bytes, i)?,
            b'[' | b'{' => {
                depth += 1;
                i += 1;
            }
            b']' | b'}' => {
                depth = depth.checked_sub(1)?;
                i += 1;
            }
            _ => i += 1,
        }
        line_start = false;
    }
    if let Some(s) = open {
        tables.push(s..bytes.len());
    }
    (depth == 0).then_some(tables)
}

/// The offset of the next newline at or after `i` (or the end).
fn memchr_newline(bytes: &[u8], i: usize) -> usize {
    bytes[i..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |k| i + k)
}

/// Parse a table header at `i`: (offset after it, whether `[[...]]`, its first key, its
/// whole key with spaces removed). Quoted keys come back quoted, so `"objects"` is not
/// taken for `objects` (the whole parse then decides).
fn header(bytes: &[u8], i: usize) -> Option<(usize, bool, String, String)> {
    let array = bytes.get(i + 1) == Some(&b'[');
    let mut k = i + if array { 2 } else { 1 };
    let mut key = Vec::new();
    loop {
        match *bytes.get(k)? {
            b'"' | b'\'' => {
                let e = string_end(bytes, k)?;
                key.extend_from_slice(&bytes[k..e]);
                k = e;
            }
            b']' => break,
            b'\n' => return None,
            b' ' | b'\t' => k += 1,
            c => {
                key.push(c);
                k += 1;
            }
        }
    }
    if array {
        (bytes.get(k + 1) == Some(&b']')).then_some(())?;
        k += 2;
    } else {
        k += 1;
    }
    let whole = String::from_utf8(key).ok()?;
    let first = whole.split('.').next().unwrap_or_default().to_string();
    Some((k, array, first, whole))
}

/// The offset after the string starting at `i` (basic or literal, one-line or
/// multi-line).
fn string_end(bytes: &[u8], i: usize) -> Option<usize> {
    let q = bytes[i];
    let triple = bytes.get(i..i + 3) == Some(&[q, q, q][..]);
    let mut k = i + if triple { 3 } else { 1 };
    while k < bytes.len() {
        let c = bytes[k];
        if c == b'\\' && q == b'"' {
            k += 2;
            continue;
        }
        if c == b'\n' && !triple {
            return None;
        }
        if c == q {
            if !triple {
                return Some(k + 1);
            }
            if bytes.get(k..k + 3) == Some(&[q, q, q][..]) {
                // Up to two more quotes may close a multi-line string (`""""`).
                let mut e = k + 3;
                while e < bytes.len() && e < k + 5 && bytes[e] == q {
                    e += 1;
                }
                return Some(e);
            }
        }
        k += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(n: usize, between: &str) -> String {
        let mut s = String::from("# many\n[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n");
        for i in 0..n {
            s += &format!(
                "[[objects]] # {i}\ntype = \"sphere\"\ncenter = [{i}, 0, 0]\nradius = 0.5\n\
                 [[objects.transform]]\ntranslate = [0, 1, 0]\n\n[[objects]]\n\
                 type = 'triangle'\nvertices = [\n  [0, 0, 0],\n  [1, 0, 0], # ]\n  [0, 1, {i}],\n]\n"
            );
            if i == n / 2 {
                s += between;
            }
        }
        s
    }

    #[test]
    fn pieces_give_the_whole_parse() {
        // A quoted key with brackets, a multi-line string holding a header, a table between.
        let between = "[materials.\"a ]] b\"]\ndiffuse = [1, 0, 0]\ntexture = \"\"\"x\n[[objects]]\"\"\"\n\
                       [[lights]]\ntype = \"point\"\nposition = [0, 1, 0]\n";
        let text = scene(MIN_OBJECTS, between);
        let whole: SceneFile = toml::from_str(&text).unwrap();
        let pieces = pieces(&text).expect("cut into pieces").unwrap();
        assert_eq!(format!("{whole:?}"), format!("{pieces:?}"));
        assert_eq!(pieces.objects.len(), 2 * MIN_OBJECTS);
    }

    #[test]
    fn unsure_files_are_left_to_the_whole_parse() {
        let many = scene(MIN_OBJECTS, "");
        assert!(matches!(pieces(&many), Some(Ok(_))));
        for tail in [
            "[objects.x]\n",
            "objects = []\n",
            "[camera.x]\n[[objects.transform]]\n",
            "[[\"objects\"]]\ntype = \"sphere\"\n",
            "[[objects]]\ntype = \"sphere\"\ncenter = [0, 0]\nradius = 1\n",
            "[[objects]]\nname = \"open\n",
        ] {
            let text = format!("{tail}{many}");
            assert!(!matches!(pieces(&text), Some(Ok(_))), "{tail}");
        }
        assert!(
            pieces(&scene(10, "")).is_none(),
            "small files are parsed whole"
        );
    }
}
