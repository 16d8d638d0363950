//! AOV images beside a PNG or HDR output (`out.png` -> `out.depth.png`, ...).

use super::{AtomicFile, OutputSpec, write_err};
use crate::error::Result;
use crate::film::linear_to_srgb8;
use crate::types::{AovPixel, FilmPixel};
use std::path::{Path, PathBuf};

/// The sibling file of `path` for an AOV: `out.png` -> `out.depth.png`.
pub fn sibling_path(path: &Path, aov: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!("{stem}.{aov}.png"))
}

/// Write the AOV images beside a PNG or HDR image, as 8-bit PNGs: depth as inverse
/// depth (the nearest point white, twice as far half as bright, no hit black), normals as
/// 0.5 + n / 2, albedo in sRGB.
pub(super) fn write_aov_siblings(
    spec: &OutputSpec,
    pixels: &[FilmPixel],
    aovs: &[AovPixel],
    files: Vec<AtomicFile>,
) -> Result<()> {
    let resolved: Vec<(f32, [f32; 3], [f32; 3])> = pixels
        .iter()
        .zip(aovs)
        .map(|(p, a)| a.resolve(p.weight))
        .collect();
    let near = resolved
        .iter()
        .map(|r| r.0)
        .filter(|d| d.is_finite() && *d > 0.0)
        .fold(f32::INFINITY, f32::min);
    let mut files = files.into_iter();
    let w = spec.window;
    let mut write = |bytes: Vec<u8>| -> Result<()> {
        let mut file = files.next().expect("one file per AOV");
        let path = file.path().to_path_buf();
        let encoder = image::codecs::png::PngEncoder::new(file.writer());
        image::ImageEncoder::write_image(
            encoder,
            &bytes,
            w.width,
            w.height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| write_err(&path, e))?;
        file.commit()
    };
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    if spec.aovs.depth {
        write(
            resolved
                .iter()
                .flat_map(|r| {
                    let g = if r.0.is_finite() && r.0 > 0.0 {
                        byte(near / r.0)
                    } else {
                        0
                    };
                    [g; 3]
                })
                .collect(),
        )?;
    }
    if spec.aovs.normal {
        write(
            resolved
                .iter()
                .flat_map(|r| r.1.map(|n| byte(0.5 + 0.5 * n)))
                .collect(),
        )?;
    }
    if spec.aovs.albedo {
        write(
            resolved
                .iter()
                .flat_map(|r| r.2.map(linear_to_srgb8))
                .collect(),
        )?;
    }
    Ok(())
}
