//! Comparing two images, for pipelines that test their own renders: RMSE, PSNR and the
//! share of pixels that differ by more than a threshold, measured on sRGB-encoded values
//! in [0, 1] (linear EXR and HDR images are encoded first, so any two formats compare).

use crate::error::{Error, Result};
use crate::film::linear_to_srgb;
use std::path::Path;

/// An image as sRGB-encoded values in [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct Encoded {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Row-major RGB.
    pub pixels: Vec<[f32; 3]>,
}

/// Read a PNG (or other 8/16-bit image), EXR or HDR file.
pub fn read_encoded(path: &Path) -> Result<Encoded> {
    let is_exr = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if is_exr {
        if let Ok(film) = crate::merge::read_film(path) {
            let w = film.film.window;
            return Ok(Encoded {
                width: w.width,
                height: w.height,
                pixels: film
                    .film
                    .radiance()
                    .iter()
                    .map(|p| p.map(linear_to_srgb))
                    .collect(),
            });
        }
    }
    let image = crate::decode::open(path).map_err(|e| match e {
        image::ImageError::IoError(io) => Error::read(path, io),
        other => Error::Parse {
            location: crate::error::Location::file(path),
            message: format!("not a readable image: {other}"),
        },
    })?;
    let linear = matches!(
        image,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    // 8-bit images convert texel by texel (no float copy of the whole image beside it).
    let (width, height) = (image.width(), image.height());
    let pixels = match image {
        image::DynamicImage::ImageRgb8(rgb) => rgb
            .pixels()
            .map(|p| p.0.map(|c| c as f32 / 255.0))
            .collect(),
        image::DynamicImage::ImageRgba8(rgba) => rgba
            .pixels()
            .map(|p| [p.0[0], p.0[1], p.0[2]].map(|c| c as f32 / 255.0))
            .collect(),
        image => image
            .to_rgb32f()
            .pixels()
            .map(|p| {
                if linear {
                    p.0.map(linear_to_srgb)
                } else {
                    p.0.map(|c| c.clamp(0.0, 1.0))
                }
            })
            .collect(),
    };
    Ok(Encoded {
        width,
        height,
        pixels,
    })
}

/// How two images differ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Difference {
    /// Root mean square difference over all channels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB (peak 1; infinite for identical images).
    pub psnr: f64,
    /// Largest difference of any channel.
    pub max: f64,
    /// Pixels with some channel differing by more than the threshold.
    pub over: u64,
    /// Pixels compared.
    pub pixels: u64,
}

/// Compare two images of the same size; `threshold` is in [0, 1] units.
pub fn compare(
    a: &Encoded,
    b: &Encoded,
    threshold: f64,
) -> std::result::Result<Difference, String> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(format!(
            "the images differ in size: {}x{} and {}x{}",
            a.width, a.height, b.width, b.height
        ));
    }
    let (mut sum, mut max, mut over) = (0.0f64, 0.0f64, 0u64);
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        let mut pixel_max = 0.0f64;
        for c in 0..3 {
            let d = (p[c] as f64 - q[c] as f64).abs();
            sum += d * d;
            pixel_max = pixel_max.max(d);
        }
        max = max.max(pixel_max);
        over += (pixel_max > threshold) as u64;
    }
    let n = a.pixels.len().max(1) as f64;
    let rmse = (sum / (3.0 * n)).sqrt();
    Ok(Difference {
        rmse,
        psnr: crate::study::psnr(rmse),
        max,
        over,
        pixels: a.pixels.len() as u64,
    })
}

/// An image of the differences, magnified by `gain`, as 8-bit RGB.
pub fn difference_image(a: &Encoded, b: &Encoded, gain: f32) -> image::RgbImage {
    let bytes = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .flat_map(|(p, q)| {
            (0..3).map(move |c| (((p[c] - q[c]).abs() * gain).clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
        })
        .collect();
    image::RgbImage::from_raw(a.width, a.height, bytes).expect("sizes match")
}
