//! Contact sheets: grids of captioned renders (the study's sampler and filter figures).

use super::text::wrap;
use super::{Canvas, IMAGE_FRAME, TEXT, WHITE, placeholder};
use image::RgbImage;

/// A contact sheet: a grid of captioned images with row and column labels and a title on top.
pub fn contact_sheet(
    title: &str,
    row_labels: &[String],
    col_labels: &[String],
    cells: &[Vec<(RgbImage, String)>],
    zoom: u32,
) -> RgbImage {
    let zoom = zoom.max(1);
    let nrows = cells.len().max(row_labels.len());
    let ncols = cells
        .iter()
        .map(Vec::len)
        .max()
        .unwrap_or(0)
        .max(col_labels.len());
    if nrows == 0 || ncols == 0 {
        return placeholder(title, "(no images)");
    }
    const MARGIN: i32 = 16;
    const GAP_X: i32 = 20;
    const GAP_Y: i32 = 18;
    const LINE_H: i32 = 11;

    let images = || cells.iter().flatten().map(|(img, _)| img);
    let cell_w = images()
        .map(|img| img.width().saturating_mul(zoom))
        .max()
        .unwrap_or(0)
        .max(64) as i32;
    let cell_h = images()
        .map(|img| img.height().saturating_mul(zoom))
        .max()
        .unwrap_or(0)
        .max(16) as i32;
    let captions: Vec<Vec<Vec<String>>> = cells
        .iter()
        .map(|row| row.iter().map(|(_, c)| wrap(c, cell_w as u32, 1)).collect())
        .collect();
    let caption_lines = captions.iter().flatten().map(Vec::len).max().unwrap_or(0) as i32;
    let col_wrapped: Vec<Vec<String>> = col_labels
        .iter()
        .map(|l| wrap(l, cell_w as u32, 1))
        .collect();
    let col_lines = col_wrapped.iter().map(Vec::len).max().unwrap_or(0) as i32;
    let row_label_max = row_labels
        .iter()
        .map(|l| Canvas::text_width(l, 1))
        .max()
        .unwrap_or(0)
        .min(176);
    let row_wrapped: Vec<Vec<String>> = row_labels
        .iter()
        .map(|l| wrap(l, row_label_max.max(8), 1))
        .collect();
    let row_label_w = row_wrapped
        .iter()
        .flatten()
        .map(|l| Canvas::text_width(l, 1) as i32)
        .max()
        .unwrap_or(0);

    let title_h = if title.is_empty() { 0 } else { 16 + 14 };
    let col_h = if col_lines > 0 {
        col_lines * LINE_H + 6
    } else {
        0
    };
    let label_band = if row_label_w > 0 { row_label_w + 14 } else { 0 };
    let caption_h = if caption_lines > 0 {
        6 + caption_lines * LINE_H
    } else {
        0
    };
    let pitch_x = cell_w + GAP_X;
    let pitch_y = cell_h + caption_h + GAP_Y;
    let grid_w = label_band + ncols as i32 * pitch_x - GAP_X;
    let grid_h = col_h + nrows as i32 * pitch_y - GAP_Y;
    let title_w = Canvas::text_width(title, 2) as i32;
    let width = grid_w.max(title_w) + 2 * MARGIN;
    let height = MARGIN + title_h + grid_h + MARGIN;
    let mut cv = Canvas::new(width as u32, height as u32, WHITE);

    if !title.is_empty() {
        cv.text_centered(width / 2, MARGIN, title, 2, TEXT);
    }
    let gx = (width - grid_w) / 2 + label_band;
    let gy = MARGIN + title_h + col_h;
    for (c, lines) in col_wrapped.iter().enumerate() {
        let cx = gx + c as i32 * pitch_x + cell_w / 2;
        let y0 = gy - 6 - lines.len() as i32 * LINE_H;
        for (k, line) in lines.iter().enumerate() {
            cv.text_centered(cx, y0 + k as i32 * LINE_H, line, 1, TEXT);
        }
    }
    for (r, lines) in row_wrapped.iter().enumerate() {
        let cy = gy + r as i32 * pitch_y + cell_h / 2;
        let y0 = cy - (lines.len() as i32 * LINE_H - 3) / 2;
        for (k, line) in lines.iter().enumerate() {
            cv.text(gx - label_band, y0 + k as i32 * LINE_H, line, 1, TEXT);
        }
    }
    for (r, row) in cells.iter().enumerate() {
        for (c, (img, _)) in row.iter().enumerate() {
            let (iw, ih) = (
                img.width().saturating_mul(zoom) as i32,
                img.height().saturating_mul(zoom) as i32,
            );
            let x = gx + c as i32 * pitch_x + (cell_w - iw) / 2;
            let y = gy + r as i32 * pitch_y + (cell_h - ih) / 2;
            if iw > 0 && ih > 0 {
                cv.frame(x - 1, y - 1, iw as u32 + 2, ih as u32 + 2, IMAGE_FRAME);
            }
            cv.blit(x, y, img, zoom);
            let cx = gx + c as i32 * pitch_x + cell_w / 2;
            let cy = gy + r as i32 * pitch_y + cell_h + 6;
            for (k, line) in captions[r][c].iter().enumerate() {
                cv.text_centered(cx, cy + k as i32 * LINE_H, line, 1, TEXT);
            }
        }
    }
    cv.image
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::plot::testing::count;
    use crate::study::plot::{PALETTE, Rgb};

    fn solid(c: Rgb) -> RgbImage {
        RgbImage::from_pixel(10, 10, image::Rgb(c))
    }

    #[test]
    fn contact_sheet_contains_every_image() {
        let labels = |n: usize, p: &str| (0..n).map(|i| format!("{p} {i}")).collect::<Vec<_>>();
        let cells: Vec<Vec<(RgbImage, String)>> = (0..2)
            .map(|r| {
                (0..3)
                    .map(|c| (solid(PALETTE[r * 3 + c]), format!("cell {r},{c}")))
                    .collect()
            })
            .collect();
        let img = contact_sheet("sheet", &labels(2, "row"), &labels(3, "col"), &cells, 4);
        for r in 0..2 {
            for c in 0..3 {
                // Each 10x10 image magnified 4x: 1600 pixels of its colour.
                assert_eq!(count(&img, PALETTE[r * 3 + c]), 1600, "cell {r},{c}");
            }
        }
        assert!(img.width() >= 3 * 40 && img.height() >= 2 * 40);
    }

    #[test]
    fn contact_sheet_ragged_and_empty() {
        let cells = vec![
            vec![(solid(PALETTE[0]), "a".to_string())],
            vec![],
            vec![
                (solid(PALETTE[1]), "b".to_string()),
                (RgbImage::new(0, 0), "empty image".to_string()),
                (solid(PALETTE[2]), String::new()),
            ],
        ];
        let img = contact_sheet("", &[], &["only one label".into()], &cells, 0);
        assert_eq!(count(&img, PALETTE[0]), 100);
        assert_eq!(count(&img, PALETTE[2]), 100);
        let img = contact_sheet("nothing", &[], &[], &[], 4);
        assert!(img.width() > 0 && img.height() > 0);
        let img = contact_sheet("", &[], &[], &[vec![], vec![]], 4);
        assert!(img.width() > 0 && img.height() > 0);
        let img = contact_sheet("", &["r".into()], &[], &[], 4);
        assert!(img.width() > 0 && img.height() > 0);
    }
}
