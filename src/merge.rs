//! Reassembling farm renders: film EXRs (tiles of an image, or sample shards of the same
//! pixels) added up into one film, exactly as one machine would have rendered it.

use crate::error::{Error, Result};
pub use crate::film_exr::{FilmFile, read_film};
use crate::film_exr::{FilmIdentity, bad};
use crate::output::Aovs;
use crate::tile::{Film, TileFilm, Window};
use std::path::Path;

/// The most distinct sample ranges a merge takes.
pub const MAX_SAMPLE_RANGES: usize = 64;

fn argument(message: String) -> Error {
    Error::Argument {
        flag: "TILES".into(),
        message,
    }
}

/// Check that the files are parts of one render: the same scene and settings (by their
/// recorded identity) and, together, every pixel of the image exactly once with the same
/// samples, each pixel's sample ranges joining without gap or overlap. Errors name the
/// offending file.
pub fn check_set(files: &[FilmFile]) -> Result<()> {
    let first = files
        .first()
        .ok_or_else(|| argument("give at least one film EXR".into()))?;
    let ids: Vec<&FilmIdentity> = files
        .iter()
        .map(|f| {
            f.identity.as_ref().ok_or_else(|| {
                bad(
                    &f.path,
                    "records no scene, window or samples (written by an older strahl: render it again)",
                )
            })
        })
        .collect::<Result<_>>()?;
    let id0 = ids[0];
    for (f, id) in files.iter().zip(&ids) {
        let other = |what: &str, a: String, b: String| {
            bad(
                &f.path,
                format!("has {what} {a}, {} has {b}", first.path.display()),
            )
        };
        if id.image != id0.image {
            let size = |s: (u32, u32)| format!("{}x{}", s.0, s.1);
            return Err(other("image size", size(id.image), size(id0.image)));
        }
        if id.sampler != id0.sampler {
            return Err(other("sampler", id.sampler.clone(), id0.sampler.clone()));
        }
        if id.seed != id0.seed {
            return Err(other("seed", id.seed.to_string(), id0.seed.to_string()));
        }
        if id.scene_hash != id0.scene_hash {
            return Err(bad(
                &f.path,
                format!(
                    "is of another scene or other settings (spp, filter, depth, AOVs, camera) than {}",
                    first.path.display()
                ),
            ));
        }
    }
    // The distinct sample ranges, and per pixel the set of them that covers it.
    let mut ranges: Vec<(u32, u32)> = ids.iter().map(|id| id.samples).collect();
    ranges.sort_unstable();
    ranges.dedup();
    if ranges.len() > MAX_SAMPLE_RANGES {
        return Err(argument(format!(
            "{} distinct sample ranges, at most {MAX_SAMPLE_RANGES} can be merged",
            ranges.len()
        )));
    }
    let (w, h) = id0.image;
    let mut masks = vec![0u64; w as usize * h as usize];
    for (k, (f, id)) in files.iter().zip(&ids).enumerate() {
        let bit = 1u64 << ranges.binary_search(&id.samples).expect("listed");
        let win = id.window;
        for y in win.y..win.y + win.height {
            for x in win.x..win.x + win.width {
                let m = &mut masks[(y * w + x) as usize];
                if *m & bit != 0 {
                    let twin = files[..k]
                        .iter()
                        .zip(&ids)
                        .find(|(_, o)| o.samples == id.samples && contains(&o.window, x, y))
                        .map_or_else(String::new, |(o, _)| format!(" as {}", o.path.display()));
                    let (a, n) = id.samples;
                    return Err(bad(
                        &f.path,
                        format!(
                            "covers pixel ({x}, {y}) with samples {a}..{} again{twin} (duplicate or overlapping tile)",
                            a + n
                        ),
                    ));
                }
                *m |= bit;
            }
        }
    }
    // Every pixel's ranges must chain from the first sample to the last.
    let start = ranges.iter().map(|r| r.0).min().unwrap_or(0);
    let end = ranges
        .iter()
        .map(|r| r.0 as u64 + r.1 as u64)
        .max()
        .unwrap_or(0);
    let mut checked: Vec<u64> = Vec::new();
    for (k, &m) in masks.iter().enumerate() {
        if checked.contains(&m) {
            continue;
        }
        let (x, y) = (k as u32 % w, k as u32 / w);
        if m == 0 {
            return Err(argument(format!(
                "pixel ({x}, {y}) of the {w}x{h} image is uncovered: no file holds it (a tile is missing)"
            )));
        }
        let mut at = start as u64;
        for (i, &(a, n)) in ranges.iter().enumerate() {
            if m & (1 << i) == 0 {
                continue;
            }
            let culprit = || {
                files
                    .iter()
                    .zip(&ids)
                    .find(|(_, id)| id.samples == (a, n) && contains(&id.window, x, y))
                    .map_or_else(String::new, |(f, _)| f.path.display().to_string())
            };
            if (a as u64) < at {
                return Err(bad(
                    Path::new(&culprit()),
                    format!(
                        "its samples {a}..{} at pixel ({x}, {y}) overlap another file's (shards must not share samples)",
                        a as u64 + n as u64
                    ),
                ));
            }
            if a as u64 > at {
                return Err(argument(format!(
                    "pixel ({x}, {y}) lacks samples {at}..{a} (a sample shard is missing before {})",
                    culprit()
                )));
            }
            at = a as u64 + n as u64;
        }
        if at != end {
            return Err(argument(format!(
                "pixel ({x}, {y}) has samples {start}..{at} but others reach {end} (a tile or shard is missing)"
            )));
        }
        checked.push(m);
    }
    Ok(())
}

fn contains(w: &Window, x: u32, y: u32) -> bool {
    x >= w.x && x < w.x + w.width && y >= w.y && y < w.y + w.height
}

/// Add film files up into one film of the whole image, after [`check_set`]: tiles join,
/// sample shards over the same pixels add.
pub fn merge(files: &[FilmFile]) -> Result<(u32, u32, Film, Aovs)> {
    check_set(files)?;
    let first = &files[0];
    let (width, height) = first.image;
    let aovs = first.aovs;
    for f in files {
        if f.aovs != aovs {
            return Err(bad(
                &f.path,
                format!("has other AOVs than {}", first.path.display()),
            ));
        }
    }
    let window = Window::full(width, height);
    let mut film = Film::new(window, aovs.any());
    for f in files {
        let tile = TileFilm {
            pixels: f.film.pixels.clone(),
            aovs: f.film.aovs.clone(),
        };
        film.add(&f.film.window, &tile);
    }
    Ok((width, height, film, aovs))
}
