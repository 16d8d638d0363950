//! Image decoding with explicit limits: the image library's default (512 MiB per
//! allocation) refuses a 16384 x 16384 RGB image, which `strahl diff` must read and which
//! a texture may be (it is then downscaled, see `scene::texture`).

use std::io::{BufRead, Seek};

/// Largest accepted image side in pixels, rendered or decoded (re-exported as
/// `scene::MAX_IMAGE_SIDE`).
pub const MAX_IMAGE_SIDE: u32 = 65_536;
/// Largest side of an image strahl decodes (the largest image side it renders).
pub const MAX_DECODE_SIDE: u32 = MAX_IMAGE_SIDE;
/// Most bytes the decoder may allocate for one image: 8 GiB, a 32768 x 32768 RGBA8
/// image or a 16384 x 16384 image of 32-bit float RGBA.
pub const MAX_DECODE_BYTES: u64 = 8 << 30;

/// The limits strahl decodes images with.
pub fn limits() -> image::Limits {
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_DECODE_SIDE);
    limits.max_image_height = Some(MAX_DECODE_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    limits
}

/// Decode an image from a reader, its format guessed from its first bytes.
pub fn decode(reader: impl BufRead + Seek) -> image::ImageResult<image::DynamicImage> {
    let mut reader = image::ImageReader::new(reader).with_guessed_format()?;
    reader.limits(limits());
    reader.decode()
}

/// Decode an image file, its format guessed from its contents.
pub fn open(path: &std::path::Path) -> image::ImageResult<image::DynamicImage> {
    let mut reader = image::ImageReader::open(path)?.with_guessed_format()?;
    reader.limits(limits());
    reader.decode()
}
