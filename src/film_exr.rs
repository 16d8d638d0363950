//! The film EXR, what `strahl render` writes with `--tile`, `--crop`, `--spp-offset` or
//! `--film` and `strahl merge` reads: the filter's weighted sums (`R`, `G`, `B`), their
//! weights (`W`) and AOV sums over a data window of the image, and attributes that say
//! what the file is, so that a merge can refuse a set that does not make one image:
//!
//! * `strahl` = `film`;
//! * `strahl.scene`: a hash (64-bit FNV-1a, hex) of everything the render depends on
//!   besides the window and the sample range: the scene's buffers as rendered (geometry,
//!   materials, lights, textures) and its frame constants (camera, size, sampler, filter,
//!   spp, seed, depth, AOVs);
//! * `strahl.image` (`WxH`), `strahl.window` (`x,y,w,h`), `strahl.samples` (`first+count`),
//!   `strahl.sampler` and `strahl.seed`, in words, for the messages.
//!
//! [`channels`] is the one list of EXR channels, for films and for plain EXR images:
//! [`crate::output`]'s streaming writer writes them and [`read_film`] reads them back.

use crate::buffers::SceneBuffers;
use crate::error::{Error, Result};
use crate::film::Aovs;
use crate::frame::Frame;
use crate::tile::{Film, Window};
use crate::types::{AovPixel, FilmPixel};
use exr::meta::attribute::{AttributeValue, Text};
use std::path::{Path, PathBuf};

/// What an EXR channel holds of a pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Red, green or blue (0, 1, 2): sums in a film, normalised in an image.
    Color(usize),
    /// The filter weight sum (films only).
    Weight,
    /// Distance to the first hit.
    Depth,
    /// The weight of the samples that hit something (films only).
    HitWeight,
    /// The shading normal's x, y or z.
    Normal(usize),
    /// The albedo's red, green or blue.
    Albedo(usize),
}

impl Channel {
    /// The channel's value for a pixel: the sums as they are (`raw`, films) or normalised.
    pub fn get(self, p: &FilmPixel, a: &AovPixel, raw: bool) -> f32 {
        let color = [p.r, p.g, p.b];
        let normal = [a.normal_x, a.normal_y, a.normal_z];
        let albedo = [a.albedo_r, a.albedo_g, a.albedo_b];
        if raw {
            return match self {
                Self::Color(i) => color[i],
                Self::Weight => p.weight,
                Self::Depth => a.depth,
                Self::HitWeight => a.hit_weight,
                Self::Normal(i) => normal[i],
                Self::Albedo(i) => albedo[i],
            };
        }
        let (depth, normal, albedo) = a.resolve(p.weight);
        match self {
            Self::Color(i) if p.weight != 0.0 => color[i] / p.weight,
            Self::Color(_) => 0.0,
            Self::Weight => p.weight,
            Self::Depth => depth,
            Self::HitWeight => a.hit_weight,
            Self::Normal(i) => normal[i],
            Self::Albedo(i) => albedo[i],
        }
    }

    /// Store a film's raw value of this channel in a pixel (the inverse of `get(.., true)`).
    pub fn set(self, p: &mut FilmPixel, a: &mut AovPixel, v: f32) {
        match self {
            Self::Color(0) => p.r = v,
            Self::Color(1) => p.g = v,
            Self::Color(_) => p.b = v,
            Self::Weight => p.weight = v,
            Self::Depth => a.depth = v,
            Self::HitWeight => a.hit_weight = v,
            Self::Normal(0) => a.normal_x = v,
            Self::Normal(1) => a.normal_y = v,
            Self::Normal(_) => a.normal_z = v,
            Self::Albedo(0) => a.albedo_r = v,
            Self::Albedo(1) => a.albedo_g = v,
            Self::Albedo(_) => a.albedo_b = v,
        }
    }
}

/// The EXR channels of an image (`film`: a film, with its weights) with the given AOVs,
/// sorted by name as EXR requires.
pub fn channels(film: bool, aovs: Aovs) -> Vec<(&'static str, Channel)> {
    use Channel::*;
    let mut list = vec![("R", Color(0)), ("G", Color(1)), ("B", Color(2))];
    if film {
        list.push(("W", Weight));
    }
    if aovs.depth {
        list.push(("depth.Z", Depth));
        if film {
            list.push(("depth.W", HitWeight));
        }
    }
    if aovs.normal {
        list.extend([
            ("normal.X", Normal(0)),
            ("normal.Y", Normal(1)),
            ("normal.Z", Normal(2)),
        ]);
    }
    if aovs.albedo {
        list.extend([
            ("albedo.R", Albedo(0)),
            ("albedo.G", Albedo(1)),
            ("albedo.B", Albedo(2)),
        ]);
    }
    list.sort_by_key(|c| c.0);
    list
}

/// The attribute that marks a film EXR, and its value.
pub const FILM_MARK: (&str, &str) = ("strahl", "film");

/// What a film EXR holds: which render, and which part of it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FilmIdentity {
    /// Hash of the scene and the settings (everything but the window and sample range).
    pub scene_hash: u64,
    /// The whole image's size.
    pub image: (u32, u32),
    /// The pixels the file holds.
    pub window: Window,
    /// The first sample and the number of samples per pixel.
    pub samples: (u32, u32),
    /// The sampler's name.
    pub sampler: String,
    /// The sampler's seed.
    pub seed: u32,
}

/// 64-bit FNV-1a, stable across machines and builds.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(pub u64);

impl Fnv {
    /// The empty hash.
    pub fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    /// Hash in bytes.
    pub fn bytes(&mut self, data: &[u8]) -> &mut Self {
        for &b in data {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
        self
    }

    /// Hash in a slice of plain data, with its length.
    pub fn pod<T: bytemuck::NoUninit>(&mut self, data: &[T]) -> &mut Self {
        self.bytes(&(data.len() as u64).to_le_bytes());
        self.bytes(bytemuck::cast_slice(data))
    }
}

impl Default for Fnv {
    fn default() -> Self {
        Self::new()
    }
}

/// The hash of a render's scene and settings: its buffers and its frame.
pub fn scene_hash(buffers: &SceneBuffers, frame: &Frame) -> u64 {
    let mut h = Fnv::new();
    h.pod(&buffers.triangles)
        .pod(&buffers.shading)
        .pod(&buffers.vertices)
        .pod(&buffers.objects)
        .pod(&buffers.materials)
        .pod(&buffers.lights)
        .pod(&buffers.textures)
        .pod(&buffers.texels)
        .pod(std::slice::from_ref(&frame.params))
        .pod(&frame.sample_table);
    h.0
}

impl FilmIdentity {
    /// The attributes that record it (with the film mark).
    pub fn attributes(&self) -> Vec<(Text, AttributeValue)> {
        let w = self.window;
        let text =
            |k: &str, v: String| (Text::from(k), AttributeValue::Text(Text::from(v.as_str())));
        vec![
            text(FILM_MARK.0, FILM_MARK.1.into()),
            text("strahl.scene", format!("{:016x}", self.scene_hash)),
            text("strahl.image", format!("{}x{}", self.image.0, self.image.1)),
            text(
                "strahl.window",
                format!("{},{},{},{}", w.x, w.y, w.width, w.height),
            ),
            text(
                "strahl.samples",
                format!("{}+{}", self.samples.0, self.samples.1),
            ),
            text("strahl.sampler", self.sampler.clone()),
            text("strahl.seed", self.seed.to_string()),
        ]
    }

    /// Read it back from a layer's attributes; `None` when the file has none (a film EXR
    /// from before they were written, or not a strahl film).
    pub fn from_attributes(
        path: &Path,
        attributes: &std::collections::HashMap<Text, AttributeValue>,
    ) -> Result<Option<Self>> {
        let get = |k: &str| match attributes.get(&Text::from(k)) {
            Some(AttributeValue::Text(t)) => Some(t.to_string()),
            _ => None,
        };
        let Some(scene) = get("strahl.scene") else {
            return Ok(None);
        };
        let field = |k: &str| {
            get(k).ok_or_else(|| bad(path, format!("the film has `strahl.scene` but no `{k}`")))
        };
        let malformed = |k: &str, v: &str| bad(path, format!("malformed `{k}` attribute `{v}`"));
        let numbers = |k: &str, sep: &[char], n: usize| -> Result<Vec<u32>> {
            let v = field(k)?;
            let parts: Option<Vec<u32>> = v.split(sep).map(|p| p.trim().parse().ok()).collect();
            parts
                .filter(|p| p.len() == n)
                .ok_or_else(|| malformed(k, &v))
        };
        let scene_hash =
            u64::from_str_radix(&scene, 16).map_err(|_| malformed("strahl.scene", &scene))?;
        let image = numbers("strahl.image", &['x'], 2)?;
        let window = numbers("strahl.window", &[','], 4)?;
        let samples = numbers("strahl.samples", &['+'], 2)?;
        let seed = numbers("strahl.seed", &[','], 1)?;
        Ok(Some(Self {
            scene_hash,
            image: (image[0], image[1]),
            window: Window {
                x: window[0],
                y: window[1],
                width: window[2],
                height: window[3],
            },
            samples: (samples[0], samples[1]),
            sampler: field("strahl.sampler")?,
            seed: seed[0],
        }))
    }
}

/// A film EXR as read: the image size, the window it covers, its sums and identity.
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
    /// What it is (`None` for a film written before identities were recorded).
    pub identity: Option<FilmIdentity>,
}

/// An error about a film file.
pub fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Parse {
        location: crate::error::Location::file(path),
        message: message.into(),
    }
}

/// Read a film EXR written by `strahl render --tile/--crop/--spp-offset ... -o X.exr`.
pub fn read_film(path: &Path) -> Result<FilmFile> {
    use exr::prelude::{ReadChannels, ReadLayers, read};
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
        .get(&Text::from(FILM_MARK.0))
        .is_some_and(|v| matches!(v, AttributeValue::Text(t) if t == FILM_MARK.1));
    if !is_film {
        return Err(bad(
            path,
            "not a strahl film (render tiles with --tile, --crop or --spp-offset to an .exr file)",
        ));
    }
    let identity = FilmIdentity::from_attributes(path, &layer.attributes.other)?;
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
    if let Some(id) = &identity {
        if id.window != window || id.image != (iw, ih) {
            return Err(bad(
                path,
                "its `strahl.window` or `strahl.image` disagrees with the EXR's windows",
            ));
        }
    }
    let channel = |name: &str| -> Option<Vec<f32>> {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .map(|c| c.sample_data.values_as_f32().collect())
    };
    for name in ["R", "G", "B", "W"] {
        if channel(name).is_none() {
            return Err(bad(path, format!("no `{name}` channel")));
        }
    }
    let aovs = Aovs {
        depth: channel("depth.Z").is_some(),
        normal: channel("normal.X").is_some(),
        albedo: channel("albedo.R").is_some(),
    };
    let mut film = Film::new(window, aovs.any());
    let mut scratch = AovPixel::default();
    for (name, kind) in channels(true, aovs) {
        // AOV channels a film lacks (an older writer's) read as zero.
        let Some(values) = channel(name) else {
            continue;
        };
        for (k, v) in values.into_iter().enumerate().take(film.pixels.len()) {
            let aov = film.aovs.get_mut(k).unwrap_or(&mut scratch);
            kind.set(&mut film.pixels[k], aov, v);
        }
    }
    Ok(FilmFile {
        path: path.to_path_buf(),
        image: (iw, ih),
        film,
        aovs,
        identity,
    })
}
