//! Reassembling farm renders: film EXRs (tiles of an image, or sample shards of the same
//! pixels) added up into one film, exactly as one machine would have rendered it.

use crate::error::{Error, Result};
use crate::output::Aovs;
use crate::render::{Film, Window};
use crate::types::{AovPixel, FilmPixel};
use std::path::{Path, PathBuf};

/// A film EXR as read: the image size, the window it covers, and its sums.
#[derive(Clone, Debug, PartialEq)]
pub struct FilmFile {
    /// The file.
    pub path: PathBuf,
    /// The whole image's size (the display window).
    pub image: (u32, u32),
    /// Its sums.
    pub film: Film,
    /// Which AOVs it holds.
    pub aovs: Aovs,
}

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Parse {
        location: crate::error::Location::file(path),
        message: message.into(),
    }
}

/// Read a film EXR written by `strahl render --tile/--crop/--spp-offset ... -o X.exr`.
pub fn read_film(path: &Path) -> Result<FilmFile> {
    use exr::prelude::{AttributeValue, ReadChannels, ReadLayers, Text, read};
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .map_err(|e| match e {
            exr::error::Error::Io(io) => crate::Error::read(path, io),
            other => bad(path, format!("not a readable EXR file: {other}")),
        })?;
    let display = image.attributes.display_window;
    if display.position.x() != 0 || display.position.y() != 0 {
        return Err(bad(path, "the display window does not start at (0, 0)"));
    }
    let layer = match image.layer_data.as_slice() {
        [layer] => layer,
        _ => return Err(bad(path, "expected one layer")),
    };
    let is_film = layer
        .attributes
        .other
        .get(&Text::from("strahl"))
        .is_some_and(|v| matches!(v, AttributeValue::Text(t) if t == "film"));
    if !is_film {
        return Err(bad(
            path,
            "not a strahl film (render tiles with --tile, --crop or --spp-offset to an .exr file)",
        ));
    }
    let pos = layer.attributes.layer_position;
    let (w, h) = (layer.size.x() as u32, layer.size.y() as u32);
    if pos.x() < 0 || pos.y() < 0 {
        return Err(bad(
            path,
            "the data window starts left of or above the image",
        ));
    }
    let window = Window {
        x: pos.x() as u32,
        y: pos.y() as u32,
        width: w,
        height: h,
    };
    let (iw, ih) = (display.size.x() as u32, display.size.y() as u32);
    if window.x + w > iw || window.y + h > ih {
        return Err(bad(path, "the data window reaches outside the image"));
    }
    let channel = |name: &str| -> Option<Vec<f32>> {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .map(|c| c.sample_data.values_as_f32().collect())
    };
    let need = |name: &str| channel(name).ok_or_else(|| bad(path, format!("no `{name}` channel")));
    let (r, g, b, weight) = (need("R")?, need("G")?, need("B")?, need("W")?);
    let aovs = Aovs {
        depth: channel("depth.Z").is_some(),
        normal: channel("normal.X").is_some(),
        albedo: channel("albedo.R").is_some(),
    };
    let mut film = Film::new(window, aovs.any());
    for k in 0..film.pixels.len() {
        film.pixels[k] = FilmPixel {
            r: r[k],
            g: g[k],
            b: b[k],
            weight: weight[k],
        };
    }
    if aovs.any() {
        let get = |name: &str| channel(name).unwrap_or_else(|| vec![0.0; film.pixels.len()]);
        let (dz, dw) = (get("depth.Z"), get("depth.W"));
        let (nx, ny, nz) = (get("normal.X"), get("normal.Y"), get("normal.Z"));
        let (ar, ag, ab) = (get("albedo.R"), get("albedo.G"), get("albedo.B"));
        for (k, a) in film.aovs.iter_mut().enumerate() {
            *a = AovPixel {
                depth: dz[k],
                hit_weight: dw[k],
                normal_x: nx[k],
                normal_y: ny[k],
                normal_z: nz[k],
                albedo_r: ar[k],
                albedo_g: ag[k],
                albedo_b: ab[k],
            };
        }
    }
    Ok(FilmFile {
        path: path.to_path_buf(),
        image: (iw, ih),
        film,
        aovs,
    })
}

/// Add film files up into one film over the union of their windows. Files over the
/// same pixels (sample shards) add; every pixel of the union must be covered.
pub fn merge(files: &[FilmFile]) -> Result<(u32, u32, Film, Aovs)> {
    let first = files.first().ok_or_else(|| Error::Argument {
        flag: "TILES".into(),
        message: "give at least one film EXR".into(),
    })?;
    let image = first.image;
    let aovs = first.aovs;
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for f in files {
        if f.image != image {
            return Err(bad(
                &f.path,
                format!(
                    "is of a {}x{} image, {} of {}x{}",
                    f.image.0,
                    f.image.1,
                    first.path.display(),
                    image.0,
                    image.1
                ),
            ));
        }
        if f.aovs != aovs {
            return Err(bad(
                &f.path,
                format!("has other AOVs than {}", first.path.display()),
            ));
        }
        let w = f.film.window;
        x0 = x0.min(w.x);
        y0 = y0.min(w.y);
        x1 = x1.max(w.x + w.width);
        y1 = y1.max(w.y + w.height);
    }
    let window = Window {
        x: x0,
        y: y0,
        width: x1 - x0,
        height: y1 - y0,
    };
    let mut film = Film::new(window, aovs.any());
    let mut covered = vec![false; window.pixels() as usize];
    for f in files {
        let w = f.film.window;
        let tile = crate::render::TileFilm {
            pixels: f.film.pixels.clone(),
            aovs: f.film.aovs.clone(),
        };
        film.add(&w, &tile);
        for y in w.y..w.y + w.height {
            let row = ((y - window.y) * window.width + (w.x - window.x)) as usize;
            covered[row..row + w.width as usize]
                .iter_mut()
                .for_each(|c| *c = true);
        }
    }
    if let Some(k) = covered.iter().position(|c| !c) {
        let (x, y) = (
            window.x + k as u32 % window.width,
            window.y + k as u32 / window.width,
        );
        return Err(Error::Argument {
            flag: "TILES".into(),
            message: format!(
                "the tiles leave pixel ({x}, {y}) uncovered ({} of {} pixels covered)",
                covered.iter().filter(|c| **c).count(),
                covered.len()
            ),
        });
    }
    Ok((image.0, image.1, film, aovs))
}
