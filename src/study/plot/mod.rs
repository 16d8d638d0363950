//! Figures for the sampling study, drawn into RGB8 images with an 8x8 bitmap font:
//! log-log error plots, contact sheets of renders and sample-position panels.
//!
//! [`Canvas`] draws lines, rectangles, dots, images and text; [`loglog_plot`],
//! [`contact_sheet`] and [`sample_positions`] lay out the figures on it.

mod axis;
mod canvas;
mod loglog;
mod samples;
mod sheet;
mod text;

pub use canvas::Canvas;
pub use loglog::{Series, loglog_plot};
pub use samples::sample_positions;
pub use sheet::contact_sheet;

use image::RgbImage;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Eight colours that are easy to tell apart on a white background (Tableau 10, no grey/olive).
pub const PALETTE: [Rgb; 8] = [
    [0x1f, 0x77, 0xb4], // blue
    [0xd6, 0x27, 0x28], // red
    [0x2c, 0xa0, 0x2c], // green
    [0xff, 0x7f, 0x0e], // orange
    [0x94, 0x67, 0xbd], // purple
    [0x8c, 0x56, 0x4b], // brown
    [0xe3, 0x77, 0xc2], // pink
    [0x17, 0xbe, 0xcf], // cyan
];

const WHITE: Rgb = [255, 255, 255];
const TEXT: Rgb = [25, 25, 25];
const AXIS: Rgb = [60, 60, 60];
const GRID_MAJOR: Rgb = [210, 210, 210];
const GRID_MINOR: Rgb = [236, 236, 236];
const IMAGE_FRAME: Rgb = [170, 170, 170];
const STRIP_BG: Rgb = [243, 243, 243];

/// A small image with the title and a note, returned for empty inputs.
fn placeholder(title: &str, note: &str) -> RgbImage {
    let w = Canvas::text_width(title, 2)
        .max(Canvas::text_width(note, 1))
        .max(160)
        + 24;
    let mut cv = Canvas::new(w, 72, WHITE);
    cv.text(12, 12, title, 2, TEXT);
    cv.text(12, 44, note, 1, AXIS);
    cv.image
}

/// Pixel helpers of the figures' tests.
#[cfg(test)]
mod testing {
    use super::*;

    pub fn count(img: &RgbImage, c: Rgb) -> usize {
        img.pixels().filter(|p| p.0 == c).count()
    }

    pub fn px(img: &RgbImage, x: u32, y: u32) -> Rgb {
        img.get_pixel(x, y).0
    }

    /// Bounding box (x0, y0, x1, y1) inclusive of pixels that are not `bg`.
    pub fn extent(img: &RgbImage, bg: Rgb) -> Option<(u32, u32, u32, u32)> {
        let mut b: Option<(u32, u32, u32, u32)> = None;
        for (x, y, p) in img.enumerate_pixels() {
            if p.0 != bg {
                b = Some(match b {
                    None => (x, y, x, y),
                    Some((a, c, d, e)) => (a.min(x), c.min(y), d.max(x), e.max(y)),
                });
            }
        }
        b
    }
}
