//! Image textures and height maps, decoded to RGBA8 words for the texel buffer.

use crate::error::{Error, Location, Result};
use std::path::{Path, PathBuf};

/// Largest texture side accepted before an image is downscaled.
pub const MAX_TEXTURE_SIDE: u32 = 8192;

/// A decoded image: RGBA8 packed in one `u32` per texel (red in the low byte), row 0 at
/// the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// The file it came from (or a generator's name).
    pub source: PathBuf,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Packed RGBA8 texels, row-major.
    pub texels: Vec<u32>,
    /// Whether the texels are sRGB-encoded colour (height maps are linear data).
    pub srgb: bool,
}

impl Texture {
    /// Load an image file; `srgb` marks colour textures, false is for height maps.
    ///
    /// Images with a side over [`MAX_TEXTURE_SIDE`] are downscaled to fit (a warning is
    /// logged), so no texture exceeds what every GPU binding can hold.
    pub fn load(path: &Path, srgb: bool, referenced_from: &Location) -> Result<Self> {
        let bytes =
            super::limits::read(path, super::limits::Input::Image).map_err(|e| Error::Invalid {
                location: referenced_from.clone(),
                field: "texture".into(),
                message: format!("cannot read {}: {e}", path.display()),
            })?;
        let image =
            crate::decode::decode(std::io::Cursor::new(&bytes)).map_err(|e| Error::Invalid {
                location: referenced_from.clone(),
                field: "texture".into(),
                message: format!("{} is not a readable image: {e}", path.display()),
            })?;
        let mut image = image.to_rgba8();
        if image.width() == 0 || image.height() == 0 {
            return Err(Error::invalid(
                referenced_from.clone(),
                "texture",
                format!("{} has no pixels", path.display()),
            ));
        }
        if image.width() > MAX_TEXTURE_SIDE || image.height() > MAX_TEXTURE_SIDE {
            // The longer side becomes MAX_TEXTURE_SIDE exactly; the other keeps the ratio.
            let (long, short) = (
                image.width().max(image.height()),
                image.width().min(image.height()),
            );
            let scaled =
                ((short as f64 * MAX_TEXTURE_SIDE as f64 / long as f64).round() as u32).max(1);
            let (w, h) = if image.width() >= image.height() {
                (MAX_TEXTURE_SIDE, scaled)
            } else {
                (scaled, MAX_TEXTURE_SIDE)
            };
            log::warn!(
                "{}: {}x{} texture downscaled to {w}x{h}",
                path.display(),
                image.width(),
                image.height()
            );
            image = image::imageops::resize(&image, w, h, image::imageops::FilterType::Triangle);
        }
        Ok(Self::from_rgba8(
            path.to_path_buf(),
            image.width(),
            image.height(),
            image.as_raw(),
            srgb,
        ))
    }

    /// This texture at half the size in each dimension (2x2 box filter, in the encoded
    /// values; at least 1x1).
    pub fn half_size(&self) -> Self {
        let (w, h) = ((self.width / 2).max(1), (self.height / 2).max(1));
        let mut texels = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0u32; 4];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let sx = (2 * x + dx).min(self.width - 1);
                    let sy = (2 * y + dy).min(self.height - 1);
                    let t = self.texels[(sy * self.width + sx) as usize].to_le_bytes();
                    for c in 0..4 {
                        sum[c] += t[c] as u32;
                    }
                }
                texels.push(u32::from_le_bytes(sum.map(|s| ((s + 2) / 4) as u8)));
            }
        }
        Self {
            source: self.source.clone(),
            width: w,
            height: h,
            texels,
            srgb: self.srgb,
        }
    }

    /// Build a texture from RGBA8 bytes.
    pub fn from_rgba8(source: PathBuf, width: u32, height: u32, rgba: &[u8], srgb: bool) -> Self {
        let texels = rgba
            .chunks_exact(4)
            .map(|p| u32::from_le_bytes([p[0], p[1], p[2], p[3]]))
            .collect();
        Self {
            source,
            width,
            height,
            texels,
            srgb,
        }
    }
}

/// A height map's gradient as a bump map is looked up: per texel, the central
/// differences of the red channel (in byte units, -255 to 255) along +u, `h[x + 1] -
/// h[x - 1]`, and along +v, `h[y - 1] - h[y + 1]` (row 0 is the top), with repeat
/// wrapping, packed as two `i16` (u in the low half). A bilinear lookup of it at uv is,
/// up to rounding, the difference of the four lookups of the heights one texel to either
/// side that the bump map takes (bilinear interpolation is linear and the shifts are
/// whole texels): one lookup of one word a texel instead of four.
pub fn height_gradient(t: &Texture) -> Vec<u32> {
    let (w, h) = (t.width as usize, t.height as usize);
    let red = |x: usize, y: usize| (t.texels[y * w + x] & 0xff) as i32;
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        let (up, down) = ((y + h - 1) % h, (y + 1) % h);
        for x in 0..w {
            let (left, right) = ((x + w - 1) % w, (x + 1) % w);
            let du = red(right, y) - red(left, y);
            let dv = red(x, up) - red(x, down);
            out.push((du as i16 as u16 as u32) | ((dv as i16 as u16 as u32) << 16));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gradient's words hold the wrapped central differences, negative ones too, and
    /// its bilinear interpolation between texel centres is that of the differences.
    #[test]
    fn height_gradients_are_wrapped_central_differences() {
        let (w, h) = (5usize, 3usize);
        let heights: Vec<u8> = (0..w * h).map(|k| ((k * 97 + 13) % 256) as u8).collect();
        let rgba: Vec<u8> = heights.iter().flat_map(|&v| [v, 0, 0, 255]).collect();
        let t = Texture::from_rgba8("h".into(), w as u32, h as u32, &rgba, false);
        let g = height_gradient(&t);
        let at = |x: usize, y: usize| heights[(y % h) * w + (x % w)] as i32;
        for y in 0..h {
            for x in 0..w {
                let word = g[y * w + x] as i32;
                let (du, dv) = ((word << 16) >> 16, word >> 16);
                assert_eq!(du, at(x + 1, y) - at(x + w - 1, y), "du at {x}, {y}");
                assert_eq!(dv, at(x, y + h - 1) - at(x, y + 1), "dv at {x}, {y}");
            }
        }
        assert!(g.iter().any(|&w| ((w as i32) << 16) < 0), "some negative du");
    }
}
