//! The canvas figures are drawn on: pixels, lines, rectangles, dots and images.

use super::Rgb;
use image::RgbImage;

/// A canvas to draw on: wraps an image::RgbImage (white background by default).
pub struct Canvas {
    /// The image drawn into.
    pub image: RgbImage,
}

impl Canvas {
    /// A canvas of `width` x `height` pixels filled with `background`.
    pub fn new(width: u32, height: u32, background: Rgb) -> Self {
        Canvas {
            image: RgbImage::from_pixel(width, height, image::Rgb(background)),
        }
    }

    /// Set one pixel (silently ignore out-of-bounds coordinates, i32 coords).
    pub fn pixel(&mut self, x: i32, y: i32, c: Rgb) {
        if x < 0 || y < 0 {
            return;
        }
        let (x, y) = (x as u32, y as u32);
        if x < self.image.width() && y < self.image.height() {
            self.image.put_pixel(x, y, image::Rgb(c));
        }
    }

    /// A Bresenham line from (x0,y0) to (x1,y1), `width` px thick (width x width squares along it).
    pub fn line(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, c: Rgb, width: u32) {
        let w = width.clamp(1, 1 << 16);
        let pad = w as f32 + 1.0;
        let bounds = (
            -pad,
            -pad,
            self.image.width() as f32 + pad,
            self.image.height() as f32 + pad,
        );
        let Some((x0, y0, x1, y1)) = clip_segment(x0, y0, x1, y1, bounds) else {
            return;
        };
        let off = (w as i32 - 1) / 2;
        let (mut x, mut y) = (x0.round() as i32, y0.round() as i32);
        let (xe, ye) = (x1.round() as i32, y1.round() as i32);
        let dx = (xe - x).abs();
        let dy = -(ye - y).abs();
        let sx = if x < xe { 1 } else { -1 };
        let sy = if y < ye { 1 } else { -1 };
        let mut err = dx + dy;
        loop {
            if w == 1 {
                self.pixel(x, y, c);
            } else {
                self.rect(x - off, y - off, w, w, c);
            }
            if x == xe && y == ye {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// Filled axis-aligned rectangle.
    pub fn rect(&mut self, x: i32, y: i32, w: u32, h: u32, c: Rgb) {
        let x0 = i64::from(x).max(0);
        let y0 = i64::from(y).max(0);
        let x1 = (i64::from(x) + i64::from(w)).min(i64::from(self.image.width()));
        let y1 = (i64::from(y) + i64::from(h)).min(i64::from(self.image.height()));
        for py in y0..y1 {
            for px in x0..x1 {
                self.image.put_pixel(px as u32, py as u32, image::Rgb(c));
            }
        }
    }

    /// Rectangle outline, 1 px.
    pub fn frame(&mut self, x: i32, y: i32, w: u32, h: u32, c: Rgb) {
        if w == 0 || h == 0 {
            return;
        }
        let right =
            (i64::from(x) + i64::from(w) - 1).clamp(i32::MIN.into(), i32::MAX.into()) as i32;
        let bottom =
            (i64::from(y) + i64::from(h) - 1).clamp(i32::MIN.into(), i32::MAX.into()) as i32;
        self.rect(x, y, w, 1, c);
        self.rect(x, bottom, w, 1, c);
        self.rect(x, y, 1, h, c);
        self.rect(right, y, 1, h, c);
    }

    /// Filled disc (dot) of radius r px.
    pub fn dot(&mut self, x: f32, y: f32, r: f32, c: Rgb) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        // The centre snaps to the nearest pixel so that small dots stay symmetric.
        let snap = |v: f32| v.round().clamp(-1e12, 1e12) as i64;
        let (x, y) = (snap(x), snap(y));
        let r = if r.is_finite() {
            r.clamp(0.0, 1e6)
        } else {
            0.0
        };
        let ri = r.floor() as i64;
        let (w, h) = (
            i64::from(self.image.width()),
            i64::from(self.image.height()),
        );
        let r2 = r * r + 1e-3;
        for py in (y - ri).max(0)..=(y + ri).min(h - 1) {
            for px in (x - ri).max(0)..=(x + ri).min(w - 1) {
                let (dx, dy) = ((px - x) as f32, (py - y) as f32);
                if dx * dx + dy * dy <= r2 {
                    self.image.put_pixel(px as u32, py as u32, image::Rgb(c));
                }
            }
        }
    }

    /// Copy an RGB8 image in with its top-left at (x, y), magnified by integer `zoom` with nearest-neighbour.
    pub fn blit(&mut self, x: i32, y: i32, src: &RgbImage, zoom: u32) {
        let zoom = zoom.max(1);
        let zi = i64::from(zoom);
        for (sx, sy, p) in src.enumerate_pixels() {
            let px = i64::from(x) + i64::from(sx) * zi;
            let py = i64::from(y) + i64::from(sy) * zi;
            if px >= i64::from(self.image.width()) || py >= i64::from(self.image.height()) {
                continue;
            }
            if px + zi <= 0 || py + zi <= 0 {
                continue;
            }
            self.rect(px as i32, py as i32, zoom, zoom, p.0);
        }
    }
}

/// Clip a segment to the box (xmin, ymin, xmax, ymax) (Liang-Barsky); None when outside or not finite.
fn clip_segment(
    x0: f32,
    y0: f32,
    x1: f32,
    y1: f32,
    (xmin, ymin, xmax, ymax): (f32, f32, f32, f32),
) -> Option<(f32, f32, f32, f32)> {
    if !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite()) {
        return None;
    }
    let (dx, dy) = (x1 - x0, y1 - y0);
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [
        (-dx, x0 - xmin),
        (dx, xmax - x0),
        (-dy, y0 - ymin),
        (dy, ymax - y0),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    Some((x0 + t0 * dx, y0 + t0 * dy, x0 + t1 * dx, y0 + t1 * dy))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::plot::testing::{count, px};
    use crate::study::plot::{PALETTE, WHITE};

    #[test]
    fn line_sets_endpoints() {
        let red = PALETTE[1];
        let mut cv = Canvas::new(50, 50, WHITE);
        cv.line(3.0, 4.0, 40.0, 17.0, red, 1);
        assert_eq!(px(&cv.image, 3, 4), red);
        assert_eq!(px(&cv.image, 40, 17), red);
        // A 1-px line has exactly one pixel per step along its major axis.
        assert_eq!(count(&cv.image, red), 38);

        let mut cv = Canvas::new(50, 50, WHITE);
        cv.line(10.0, 40.0, 10.0, 5.0, red, 3);
        for (x, y) in [(9, 40), (11, 40), (10, 5), (9, 4), (11, 6), (10, 22)] {
            assert_eq!(px(&cv.image, x, y), red, "({x},{y})");
        }
        assert_eq!(px(&cv.image, 12, 22), WHITE);
        assert_eq!(count(&cv.image, red), 3 * 38);
    }

    #[test]
    fn drawing_outside_does_not_panic() {
        let c = PALETTE[0];
        let mut cv = Canvas::new(20, 20, WHITE);
        cv.pixel(-1, 5, c);
        cv.pixel(20, 5, c);
        cv.line(-1e30, -5.0, 1e30, 30.0, c, 2);
        cv.line(f32::NAN, 0.0, 5.0, 5.0, c, 1);
        cv.line(5.0, 5.0, 5.0, 5.0, c, 0);
        cv.rect(-10, -10, 15, 15, c);
        cv.rect(i32::MAX, i32::MAX, u32::MAX, u32::MAX, c);
        cv.frame(i32::MAX - 2, 0, u32::MAX, 3, c);
        cv.dot(1e20, -1e20, 5.0, c);
        cv.dot(f32::INFINITY, 0.0, 5.0, c);
        cv.text(-30, -3, "hello", 2, c);
        cv.text(i32::MAX - 10, 0, "hello", 2, c);
        cv.blit(-15, -15, &RgbImage::new(8, 8), 3);
        assert_eq!(px(&cv.image, 0, 0), [0, 0, 0]);
        // The huge horizontal-ish line crossed the canvas.
        let mut cv = Canvas::new(20, 20, WHITE);
        cv.line(-1e6, 10.0, 1e6, 10.0, c, 1);
        assert_eq!(count(&cv.image, c), 20);
    }

    #[test]
    fn rect_frame_dot() {
        let c = PALETTE[2];
        let mut cv = Canvas::new(30, 30, WHITE);
        cv.rect(2, 3, 4, 5, c);
        assert_eq!(count(&cv.image, c), 20);
        let mut cv = Canvas::new(30, 30, WHITE);
        cv.frame(2, 3, 4, 5, c);
        assert_eq!(count(&cv.image, c), 2 * 4 + 2 * 3);
        assert_eq!(px(&cv.image, 5, 7), c);
        assert_eq!(px(&cv.image, 3, 4), WHITE);
        let mut cv = Canvas::new(30, 30, WHITE);
        cv.dot(15.0, 15.0, 3.0, c);
        assert_eq!(px(&cv.image, 15, 15), c);
        assert_eq!(px(&cv.image, 18, 15), c);
        assert_eq!(px(&cv.image, 15, 12), c);
        assert_eq!(px(&cv.image, 18, 18), WHITE);
        let n = count(&cv.image, c) as f32;
        assert!((n - std::f32::consts::PI * 9.0).abs() < 8.0, "{n}");
        let mut cv = Canvas::new(30, 30, WHITE);
        cv.dot(7.2, 8.7, 0.0, c);
        assert_eq!(count(&cv.image, c), 1);
        assert_eq!(px(&cv.image, 7, 9), c);
    }

    #[test]
    fn blit_magnifies() {
        let mut src = RgbImage::new(2, 2);
        src.put_pixel(1, 0, image::Rgb(PALETTE[3]));
        let mut cv = Canvas::new(20, 20, WHITE);
        cv.blit(4, 5, &src, 3);
        assert_eq!(count(&cv.image, PALETTE[3]), 9);
        assert_eq!(count(&cv.image, [0, 0, 0]), 27);
        assert_eq!(px(&cv.image, 7, 5), PALETTE[3]);
        assert_eq!(px(&cv.image, 9, 7), PALETTE[3]);
        assert_eq!(px(&cv.image, 6, 7), [0, 0, 0]);
        assert_eq!(px(&cv.image, 10, 5), WHITE);
    }
}
