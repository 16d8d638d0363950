//! Comparing two images, for pipelines that test their own renders: RMSE, PSNR and the
//! share of pixels that differ by more than a threshold, measured on sRGB-encoded values
//! in [0, 1] (linear EXR and HDR images are encoded first, so any two formats compare).

use crate::error::Result;
use crate::image::{Encoding, linear_to_srgb};
use std::path::Path;

/// An image as `strahl diff` compares it: sRGB-encoded RGB values in [0, 1], row-major
/// (`width`, `height`, `pixels`).
pub use crate::image::Image as Encoded;
use Encoded as Image;

/// A render as `strahl diff` sees it once written: its linear pixels sRGB-encoded.
pub fn encoded(image: &crate::Image) -> Encoded {
    Encoded {
        width: image.width(),
        height: image.height(),
        pixels: image
            .pixels()
            .iter()
            .map(|p| p.map(linear_to_srgb))
            .collect(),
    }
}

/// Compare a render with a reference image file (PNG, EXR, HDR or a strahl film), as
/// `strahl diff RENDER REFERENCE --threshold` does; `threshold` is in [0, 1] units. A
/// size mismatch is an error naming the file.
pub fn compare_with_file(
    image: &crate::Image,
    reference: &Path,
    threshold: f64,
) -> Result<Difference> {
    let golden = read_encoded(reference)?;
    compare(&encoded(image), &golden, threshold).map_err(|message| crate::Error::Invalid {
        location: crate::Location::file(reference),
        field: "size".into(),
        message,
    })
}

/// Read a PNG (or other 8/16-bit image), EXR or HDR file as sRGB-encoded values in
/// [0, 1]; a strahl film (EXR) is read as its normalised radiance.
pub fn read_encoded(path: &Path) -> Result<Image> {
    let is_exr = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if is_exr {
        if let Ok(film) = crate::merge::read_film(path) {
            let w = film.film.window;
            return Ok(Image {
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
    Image::load_as(path, Encoding::Srgb)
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

/// Compare two sRGB-encoded images of the same size; `threshold` is in [0, 1] units.
pub fn compare(a: &Image, b: &Image, threshold: f64) -> std::result::Result<Difference, String> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(format!(
            "the images differ in size: {}x{} and {}x{}",
            a.width, a.height, b.width, b.height
        ));
    }
    let (mut max, mut over) = (0.0f64, 0u64);
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        let pixel_max = (0..3)
            .map(|c| (p[c] as f64 - q[c] as f64).abs())
            .fold(0.0f64, f64::max);
        max = max.max(pixel_max);
        over += (pixel_max > threshold) as u64;
    }
    let rmse = crate::image::rmse(a, b);
    Ok(Difference {
        rmse,
        psnr: crate::image::psnr(rmse),
        max,
        over,
        pixels: a.pixels.len() as u64,
    })
}

/// An image of the differences of two sRGB-encoded images, magnified by `gain`, as
/// 8-bit RGB.
pub fn difference_image(a: &Image, b: &Image, gain: f32) -> image::RgbImage {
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
