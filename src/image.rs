//! Float RGB images and the metrics strahl measures them with: the sRGB transfer curve,
//! reading PNG, EXR and HDR files (through [`crate::decode`]), RMSE and PSNR.
//!
//! Renders, the study's images and the test suite's images are linear; `strahl diff`
//! reads its inputs as sRGB-encoded values ([`Encoding::Srgb`]), so that an 8-bit file
//! compares exactly as stored.

use crate::error::{Error, Location, Result};
use std::path::Path;

/// Encode a linear value as sRGB in [0, 1].
pub fn linear_to_srgb(x: f32) -> f32 {
    let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Decode an sRGB value in [0, 1] to linear.
pub fn srgb_to_linear(x: f32) -> f32 {
    if x <= 0.040_45 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// Decode an 8-bit sRGB value to linear: `srgb_to_linear(byte / 255)`, from a table of
/// the 256 values (the CPU twin decodes every texel it reads; `powf` was a fifth of
/// room.toml's frame).
pub fn srgb8_to_linear(byte: u8) -> f32 {
    static TABLE: std::sync::LazyLock<[f32; 256]> =
        std::sync::LazyLock::new(|| std::array::from_fn(|b| srgb_to_linear(b as f32 / 255.0)));
    TABLE[byte as usize]
}

/// Encode a linear value as an 8-bit sRGB value.
pub fn linear_to_srgb8(x: f32) -> u8 {
    (linear_to_srgb(x) * 255.0 + 0.5) as u8
}

/// What the values of an [`Image`] read from a file are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Linear RGB: 8- and 16-bit files are decoded from sRGB, float files kept as stored.
    Linear,
    /// sRGB-encoded values in [0, 1]: 8- and 16-bit files as stored, float files encoded.
    Srgb,
}

/// An RGB image of `f32` values: linear unless it was read as sRGB-encoded values
/// (`Encoding::Srgb`; what `strahl diff` compares).
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Row-major RGB.
    pub pixels: Vec<[f32; 3]>,
}

impl Image {
    /// Read a PNG (or other 8- or 16-bit image), EXR or HDR file as linear RGB.
    pub fn load(path: &Path) -> Result<Image> {
        Image::load_as(path, Encoding::Linear)
    }

    /// Read an image file, its values in `encoding`.
    pub fn load_as(path: &Path, encoding: Encoding) -> Result<Image> {
        let image = crate::decode::open(path).map_err(|e| match e {
            ::image::ImageError::IoError(io) => Error::read(path, io),
            other => Error::Parse {
                location: Location::file(path),
                message: format!("not a readable image: {other}"),
            },
        })?;
        let float = matches!(
            image,
            ::image::DynamicImage::ImageRgb32F(_) | ::image::DynamicImage::ImageRgba32F(_)
        );
        let (width, height) = (image.width(), image.height());
        // What an integer value in [0, 1] (sRGB-encoded) and a float one (linear) become.
        let from_srgb = |c: f32| match encoding {
            Encoding::Linear => srgb_to_linear(c),
            Encoding::Srgb => c,
        };
        let from_linear = |c: f32| match encoding {
            Encoding::Linear => c,
            Encoding::Srgb => linear_to_srgb(c),
        };
        // 8-bit images convert texel by texel (no float copy of the whole image beside it).
        let pixels = match image {
            ::image::DynamicImage::ImageRgb8(rgb) => rgb
                .pixels()
                .map(|p| p.0.map(|c| from_srgb(c as f32 / 255.0)))
                .collect(),
            ::image::DynamicImage::ImageRgba8(rgba) => rgba
                .pixels()
                .map(|p| [p.0[0], p.0[1], p.0[2]].map(|c| from_srgb(c as f32 / 255.0)))
                .collect(),
            image => image
                .to_rgb32f()
                .pixels()
                .map(|p| {
                    if float {
                        p.0.map(from_linear)
                    } else {
                        p.0.map(|c| from_srgb(c.clamp(0.0, 1.0)))
                    }
                })
                .collect(),
        };
        Ok(Image {
            width,
            height,
            pixels,
        })
    }

    /// The linear image's pixels as 8-bit sRGB bytes, row-major RGB.
    pub fn srgb8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| p.map(linear_to_srgb8))
            .collect()
    }

    /// The linear image as an 8-bit sRGB image.
    pub fn to_rgb8(&self) -> ::image::RgbImage {
        ::image::RgbImage::from_raw(self.width, self.height, self.srgb8()).expect("sizes match")
    }

    /// Average `k` x `k` blocks (a box filter down to 1/k the size).
    pub fn downsample(&self, k: u32) -> Image {
        let (w, h) = (self.width / k, self.height / k);
        let mut pixels = vec![[0.0f32; 3]; (w * h) as usize];
        for y in 0..h * k {
            for x in 0..w * k {
                let p = self.pixels[(y * self.width + x) as usize];
                let q = &mut pixels[((y / k) * w + x / k) as usize];
                for c in 0..3 {
                    q[c] += p[c];
                }
            }
        }
        let n = (k * k) as f32;
        for p in &mut pixels {
            for c in p.iter_mut() {
                *c /= n;
            }
        }
        Image {
            width: w,
            height: h,
            pixels,
        }
    }
}

/// Root mean square difference of two images of the same size over all channels, on
/// values clamped to [0, 1] (0 for empty images).
pub fn rmse(a: &Image, b: &Image) -> f64 {
    let mut sum = 0.0f64;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        for c in 0..3 {
            let d = p[c].clamp(0.0, 1.0) as f64 - q[c].clamp(0.0, 1.0) as f64;
            sum += d * d;
        }
    }
    (sum / (3 * a.pixels.len().max(1)) as f64).sqrt()
}

/// Peak signal-to-noise ratio in dB of an RMSE, with peak 1 (infinite for 0).
pub fn psnr(rmse: f64) -> f64 {
    if rmse == 0.0 {
        f64::INFINITY
    } else {
        -20.0 * rmse.log10()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(pixels: Vec<[f32; 3]>) -> Image {
        Image {
            width: pixels.len() as u32,
            height: 1,
            pixels,
        }
    }

    #[test]
    fn rmse_and_psnr() {
        let a = image(vec![[0.0; 3], [1.0; 3]]);
        let b = image(vec![[0.5, 0.0, 0.0], [1.0; 3]]);
        // One channel of six differs by 0.5.
        let expected = (0.25f64 / 6.0).sqrt();
        assert!((rmse(&a, &b) - expected).abs() < 1e-12);
        assert_eq!(rmse(&a, &a), 0.0);
        assert_eq!(psnr(0.0), f64::INFINITY);
        assert!((psnr(0.1) - 20.0).abs() < 1e-12);
        // Values are clamped to [0, 1] first.
        let bright = image(vec![[4.0; 3], [1.0; 3]]);
        let white = image(vec![[1.0; 3], [1.0; 3]]);
        assert_eq!(rmse(&bright, &white), 0.0);
        assert_eq!(rmse(&image(vec![]), &image(vec![])), 0.0);
    }

    #[test]
    fn downsample_averages_blocks() {
        let img = Image {
            width: 4,
            height: 2,
            pixels: (0..8).map(|i| [i as f32; 3]).collect(),
        };
        let small = img.downsample(2);
        assert_eq!((small.width, small.height), (2, 1));
        assert_eq!(small.pixels, vec![[2.5; 3], [4.5; 3]]);
    }

    #[test]
    fn srgb_curve_round_trips_and_reads_both_encodings() {
        for b in [0u8, 1, 10, 128, 254, 255] {
            assert_eq!(linear_to_srgb8(srgb_to_linear(b as f32 / 255.0)), b);
            assert_eq!(srgb8_to_linear(b).to_bits(), srgb_to_linear(b as f32 / 255.0).to_bits());
        }
        let dir = std::env::temp_dir().join(format!("strahl-image-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("two.png");
        ::image::RgbImage::from_raw(2, 1, vec![0, 128, 255, 10, 20, 30])
            .unwrap()
            .save(&path)
            .unwrap();
        let srgb = Image::load_as(&path, Encoding::Srgb).unwrap();
        assert_eq!(srgb.pixels[0], [0.0, 128.0 / 255.0, 1.0]);
        let linear = Image::load(&path).unwrap();
        assert_eq!((linear.width, linear.height), (2, 1));
        assert_eq!(linear.srgb8(), vec![0, 128, 255, 10, 20, 30]);
        assert_eq!(linear.pixels[0][1], srgb_to_linear(128.0 / 255.0));
        let missing = Image::load(&dir.join("missing.png")).unwrap_err();
        assert!(missing.to_string().contains("missing.png"), "{missing}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
