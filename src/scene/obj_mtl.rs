//! MTL material libraries as OBJ files use them: which keys strahl reads, how they map
//! to scene materials, and the checks and clean-up done before tobj reads a library.

use super::MaterialDesc;
use glam::Vec3;
use std::path::{Path, PathBuf};

/// The MTL keys that [`mtl_to_desc`] reads.
const MTL_KEYS_USED: [&str; 13] = [
    "newmtl", "Ka", "Kd", "Ks", "Ke", "Ns", "Ni", "d", "Tr", "map_Kd", "map_Bump", "map_bump",
    "bump",
];

/// Each key of an MTL file that strahl does not use, once, with the 1-based line where
/// it first appears (in order of appearance).
pub fn ignored_mtl_keys(text: &[u8]) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = Vec::new();
    for (k, raw) in text.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(raw);
        let Some(key) = line.split_whitespace().next() else {
            continue;
        };
        if key.starts_with('#') || MTL_KEYS_USED.contains(&key) {
            continue;
        }
        if !out.iter().any(|(seen, _)| seen == key) {
            out.push((key.to_string(), k + 1));
        }
    }
    out
}

/// Map an MTL material to scene material keys: Ka, Kd, Ks, Ke, Ns, map_Kd, bump/map_Bump,
/// d/Tr and Ni.
pub(super) fn mtl_to_desc(m: &tobj::Material, folder: &Path) -> MaterialDesc {
    let finite3 = |v: Option<[f32; 3]>| v.filter(|v| v.iter().all(|x| x.is_finite()));
    let finite = |v: Option<f32>| v.filter(|x| x.is_finite());
    let mut desc = MaterialDesc::default();
    if let Some(kd) = finite3(m.diffuse) {
        desc.diffuse = Vec3::from(kd);
        desc.ambient = desc.diffuse;
    }
    if let Some(ka) = finite3(m.ambient) {
        // Many exporters write Ka 1 1 1 or 0 0 0 meaning "unused"; take it as given.
        desc.ambient = Vec3::from(ka);
    }
    if let Some(ks) = finite3(m.specular) {
        desc.specular = Vec3::from(ks);
    }
    if let Some(ke) = finite3(m.emissive) {
        desc.emission = Vec3::from(ke).max(Vec3::ZERO);
    }
    if let Some(ns) = finite(m.shininess) {
        desc.shininess = ns.max(0.0);
    }
    let mut transparency = finite(m.dissolve).map(|d| 1.0 - d.clamp(0.0, 1.0));
    if transparency.is_none() {
        transparency = m
            .unknown_param
            .get("Tr")
            .and_then(|t| t.trim().parse::<f32>().ok())
            .filter(|t| t.is_finite())
            .map(|t| t.clamp(0.0, 1.0));
    }
    desc.transparency = transparency.unwrap_or(0.0);
    if let Some(ni) = finite(m.optical_density).filter(|&n| n > 0.0) {
        desc.ior = ni;
    }
    if let Some(tex) = &m.diffuse_texture {
        desc.texture = Some(folder.join(map_file_name(tex).0));
    }
    if let Some(bump) = &m.normal_texture {
        let (file, strength) = map_file_name(bump);
        desc.bump = Some(folder.join(file));
        if let Some(s) = strength {
            desc.bump_strength = s;
        }
    }
    desc
}

/// The file name of an MTL map statement (the last word, after options such as
/// `-bm 0.5`), and the `-bm` multiplier when given.
fn map_file_name(statement: &str) -> (PathBuf, Option<f32>) {
    let words: Vec<&str> = statement.split_whitespace().collect();
    let strength = words
        .iter()
        .position(|w| *w == "-bm")
        .and_then(|i| words.get(i + 1))
        .and_then(|s| s.parse::<f32>().ok())
        .filter(|s| s.is_finite());
    let file = words.last().copied().unwrap_or(statement);
    (PathBuf::from(file), strength)
}

/// The text with comments that follow a record on its line (`Kd 1 1 1  # white`)
/// removed, which tobj would read as part of names and file names. A `#` counts as a
/// comment where it starts a word; lines keep their numbers. Borrowed when there are none.
pub(super) fn strip_inline_comments(text: &[u8]) -> std::borrow::Cow<'_, [u8]> {
    let comment_at = |line: &[u8]| {
        (1..line.len()).find(|&i| line[i] == b'#' && line[i - 1].is_ascii_whitespace())
    };
    let has_comment = text.split(|&b| b == b'\n').any(|l| comment_at(l).is_some());
    if !has_comment {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = Vec::with_capacity(text.len());
    for (k, line) in text.split(|&b| b == b'\n').enumerate() {
        if k > 0 {
            out.push(b'\n');
        }
        out.extend_from_slice(&line[..comment_at(line).unwrap_or(line.len())]);
    }
    std::borrow::Cow::Owned(out)
}

/// Check the MTL records that tobj cannot read safely (a colour with fewer than three
/// numbers makes it panic): the 1-based line and what is wrong.
pub(super) fn check_mtl(text: &[u8]) -> Result<(), (usize, String)> {
    for (k, raw) in text.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(raw);
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        if matches!(key, "Ka" | "Kd" | "Ks" | "Ke") {
            let numbers = words.take(3).filter(|w| w.parse::<f32>().is_ok()).count();
            if numbers < 3 {
                return Err((k + 1, format!("`{key}` needs three numbers")));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_statements_take_the_last_word_and_bm() {
        let (f, s) = map_file_name("-bm 0.25 bricks_height.png");
        assert_eq!(f, PathBuf::from("bricks_height.png"));
        assert_eq!(s, Some(0.25));
        assert_eq!(map_file_name("wood.png"), (PathBuf::from("wood.png"), None));
    }

    #[test]
    fn ignored_mtl_keys_are_listed_once_each() {
        let text = b"# comment\nnewmtl a\nKd 1 1 1\nKe 1 0 0\nillum 2\nmap_Ks s.png\nnewmtl b\nillum 1\nPr 0.5\n";
        assert_eq!(
            ignored_mtl_keys(text),
            vec![
                ("illum".to_string(), 5),
                ("map_Ks".to_string(), 6),
                ("Pr".to_string(), 9)
            ]
        );
    }
}
