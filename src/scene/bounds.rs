//! Bounds on what a scene (or the command line) may ask for: image size, ray depth,
//! samples per pixel, filter radius.

pub use crate::decode::MAX_IMAGE_SIDE;

/// Largest accepted number of pixels in an image.
pub const MAX_IMAGE_PIXELS: u64 = 1 << 31;
/// Largest accepted `max_depth`.
pub const MAX_DEPTH: u32 = 16;
/// Largest accepted samples per pixel.
pub const MAX_SPP: u32 = 65_536;

/// Check an image size against the limits; the message says which.
pub fn check_image_size(width: u32, height: u32) -> Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!(
            "the image must have at least one pixel (got {width}x{height})"
        ));
    }
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(format!(
            "each side must be at most {MAX_IMAGE_SIDE} pixels (got {width}x{height})"
        ));
    }
    if width as u64 * height as u64 > MAX_IMAGE_PIXELS {
        return Err(format!(
            "at most {MAX_IMAGE_PIXELS} pixels (got {width}x{height})"
        ));
    }
    Ok(())
}

/// Check a samples-per-pixel count.
pub fn check_spp(spp: i64) -> Result<u32, String> {
    if !(1..=MAX_SPP as i64).contains(&spp) {
        return Err(format!("must be from 1 to {MAX_SPP} (got {spp})"));
    }
    Ok(spp as u32)
}

/// Check a filter radius.
pub fn check_radius(r: f32) -> Result<f32, String> {
    if !(r.is_finite() && r > 0.0 && r <= 8.0) {
        return Err(format!("must be above 0 and at most 8 pixels (got {r})"));
    }
    Ok(r)
}
