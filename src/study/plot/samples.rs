//! The sample-positions figure: one pixel's samples per sampler, with projections.

use super::text::wrap;
use super::{AXIS, Canvas, GRID_MINOR, PALETTE, STRIP_BG, TEXT, WHITE, placeholder};
use image::RgbImage;

/// Side of the unit square of a sample-position panel, in pixels.
const SQUARE: i32 = 240;
/// Thickness of the projection strips.
const STRIP: i32 = 12;
/// Gap between the square and a strip.
const STRIP_GAP: i32 = 5;

/// Where the panels of `sample_positions` go.
struct SampleLayout {
    columns: usize,
    margin: i32,
    top: i32,
    pitch_x: i32,
    pitch_y: i32,
    panel_w: i32,
    caption_lines: Vec<Vec<String>>,
    width: i32,
    height: i32,
}

impl SampleLayout {
    /// Layout for the given title, panels and columns.
    fn new(title: &str, panels: &[(String, Vec<(f32, f32)>)], columns: usize) -> Self {
        let columns = columns.clamp(1, panels.len().max(1));
        let rows = panels.len().div_ceil(columns) as i32;
        let margin = 16;
        let panel_w = STRIP + STRIP_GAP + SQUARE + 1;
        let caption_lines: Vec<Vec<String>> = panels
            .iter()
            .map(|(name, _)| wrap(name, panel_w as u32, 1))
            .collect();
        let max_lines = caption_lines.iter().map(Vec::len).max().unwrap_or(0) as i32;
        let panel_h = SQUARE + 1 + STRIP_GAP + STRIP + 8 + max_lines * 11;
        let pitch_x = panel_w + 24;
        let pitch_y = panel_h + 20;
        let top = margin + if title.is_empty() { 0 } else { 16 + 16 };
        let grid_w = columns as i32 * pitch_x - 24;
        let width = grid_w.max(Canvas::text_width(title, 2) as i32) + 2 * margin;
        let height = top + rows * pitch_y - 20 + margin;
        SampleLayout {
            columns,
            margin: margin + (width - 2 * margin - grid_w) / 2,
            top,
            pitch_x,
            pitch_y,
            panel_w,
            caption_lines,
            width,
            height,
        }
    }

    /// Top-left pixel of panel `i`'s unit square.
    fn square_origin(&self, i: usize) -> (i32, i32) {
        let (r, c) = ((i / self.columns) as i32, (i % self.columns) as i32);
        (
            self.margin + c * self.pitch_x + STRIP + STRIP_GAP,
            self.top + r * self.pitch_y,
        )
    }
}

/// Sample positions inside one pixel: one panel per sampler with the points and their projections.
pub fn sample_positions(
    title: &str,
    panels: &[(String, Vec<(f32, f32)>)],
    columns: usize,
) -> RgbImage {
    if panels.is_empty() {
        return placeholder(title, "(no panels)");
    }
    let lay = SampleLayout::new(title, panels, columns);
    let mut cv = Canvas::new(lay.width as u32, lay.height as u32, WHITE);
    if !title.is_empty() {
        cv.text_centered(lay.width / 2, lay.margin.min(16), title, 2, TEXT);
    }
    let side = SQUARE as u32 + 1;
    for (i, (_, points)) in panels.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let (sx, sy) = lay.square_origin(i);
        let strip_x = sx - STRIP_GAP - STRIP;
        let strip_y = sy + SQUARE + 1 + STRIP_GAP;
        cv.rect(strip_x, sy, STRIP as u32, side, STRIP_BG);
        cv.rect(sx, strip_y, side, STRIP as u32, STRIP_BG);
        // Faint lines at the quarters of the pixel to help read positions.
        for q in 1..4 {
            let o = q * SQUARE / 4;
            cv.rect(sx + o, sy, 1, side, GRID_MINOR);
            cv.rect(sx, sy + o, side, 1, GRID_MINOR);
        }
        cv.frame(sx, sy, side, side, AXIS);
        let inside: Vec<(f32, f32)> = points
            .iter()
            .copied()
            .filter(|&(x, y)| (0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y))
            .collect();
        let r = (0.12 * SQUARE as f32 / (inside.len().max(1) as f32).sqrt()).clamp(1.0, 4.0);
        for &(x, y) in &inside {
            let px = sx as f32 + x * SQUARE as f32;
            let py = sy as f32 + y * SQUARE as f32;
            cv.rect(px.round() as i32, strip_y, 1, STRIP as u32, color);
            cv.rect(strip_x, py.round() as i32, STRIP as u32, 1, color);
        }
        for &(x, y) in &inside {
            let px = sx as f32 + x * SQUARE as f32;
            let py = sy as f32 + y * SQUARE as f32;
            cv.dot(px, py, r, color);
        }
        let cx = sx - STRIP_GAP - STRIP + lay.panel_w / 2;
        let cy = strip_y + STRIP + 8;
        for (k, line) in lay.caption_lines[i].iter().enumerate() {
            cv.text_centered(cx, cy + k as i32 * 11, line, 1, TEXT);
        }
    }
    cv.image
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::plot::testing::{count, px};

    #[test]
    fn sample_positions_places_dots() {
        let panels = vec![
            ("centre".to_string(), vec![(0.5, 0.5)]),
            ("corner".to_string(), vec![(0.25, 0.75)]),
            ("third".to_string(), vec![]),
        ];
        let img = sample_positions("samples", &panels, 2);
        let lay = SampleLayout::new("samples", &panels, 2);
        assert_eq!(img.dimensions(), (lay.width as u32, lay.height as u32));
        let (sx, sy) = lay.square_origin(0);
        let (cx, cy) = ((sx + SQUARE / 2) as u32, (sy + SQUARE / 2) as u32);
        assert_eq!(px(&img, cx, cy), PALETTE[0]);
        assert_eq!(px(&img, cx + 2, cy - 2), PALETTE[0]);
        assert_ne!(px(&img, cx + 20, cy), PALETTE[0]);
        // Projections: a tick below the square at x = 0.5 and left of it at y = 0.5.
        let strip_y = (sy + SQUARE + 1 + STRIP_GAP + STRIP / 2) as u32;
        let strip_x = (sx - STRIP_GAP - STRIP / 2) as u32;
        assert_eq!(px(&img, cx, strip_y), PALETTE[0]);
        assert_eq!(px(&img, strip_x, cy), PALETTE[0]);
        assert_ne!(px(&img, cx + 5, strip_y), PALETTE[0]);
        // Second panel (second column), its own colour, at (0.25, 0.75); y goes down.
        let (sx, sy) = lay.square_origin(1);
        assert!(sx > lay.square_origin(0).0 + SQUARE);
        let (x, y) = ((sx + SQUARE / 4) as u32, (sy + 3 * SQUARE / 4) as u32);
        assert_eq!(px(&img, x, y), PALETTE[1]);
        // Third panel goes to the second row.
        assert!(lay.square_origin(2).1 > sy + SQUARE);
        assert_eq!(lay.square_origin(2).0, lay.square_origin(0).0);
    }

    #[test]
    fn sample_positions_odd_inputs() {
        let panels = vec![(
            "outside".to_string(),
            vec![
                (-0.5, 0.5),
                (1.5, 2.0),
                (f32::NAN, 0.1),
                (0.5, f32::INFINITY),
                (1.0, 1.0),
            ],
        )];
        let img = sample_positions("", &panels, 0);
        assert!(img.width() > SQUARE as u32);
        let img = sample_positions("t", &[], 3);
        assert!(img.width() > 0 && img.height() > 0);
        let panels = vec![("none".to_string(), vec![])];
        let img = sample_positions("t", &panels, 5);
        assert!(img.width() > 0);
        assert_eq!(count(&img, PALETTE[0]), 0);
    }
}
