//! The log-log line plot (the study's convergence figure).

use super::axis::{LogAxis, decade_label, decade_range};
use super::{AXIS, Canvas, GRID_MAJOR, GRID_MINOR, Rgb, TEXT, WHITE};
use image::RgbImage;

/// One line of a log-log plot: a label, a colour and (x, y) points (both > 0).
pub struct Series {
    /// Name shown in the legend (empty: not listed).
    pub label: String,
    /// Colour of the line, markers and legend entry.
    pub color: Rgb,
    /// Data points; points with a non-positive or non-finite coordinate are skipped.
    pub points: Vec<(f64, f64)>,
}

/// A log-log line plot with decade ticks and grid, axis labels, a title, a legend, markers and lines.
pub fn loglog_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    width: u32,
    height: u32,
) -> RgbImage {
    let mut cv = Canvas::new(width, height, WHITE);
    let (wi, hi) = (width as i32, height as i32);
    let s = (width / 700).min(height / 490).max(1);
    let ch = 8 * s as i32;

    let valid: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|se| {
            se.points
                .iter()
                .copied()
                .filter(|&(x, y)| x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite())
                .collect()
        })
        .collect();
    let (xlo, xhi) = decade_range(valid.iter().flatten().map(|p| p.0));
    let (ylo, yhi) = decade_range(valid.iter().flatten().map(|p| p.1));
    let has_data = valid.iter().any(|v| !v.is_empty());

    let ylab_w = (ylo..=yhi)
        .map(|e| Canvas::text_width(&decade_label(e), s) as i32)
        .max()
        .unwrap_or(0);
    let last_xlab_w = Canvas::text_width(&decade_label(xhi), s) as i32;

    let top = if title.is_empty() {
        14
    } else {
        12 + 16 * s as i32 + 12
    };
    let left = 12 + if y_label.is_empty() { 0 } else { ch + 12 } + ylab_w + 6 + 5;
    let bottom = 5 + 6 + ch + if x_label.is_empty() { 0 } else { 10 + ch } + 12;
    let mut right = (last_xlab_w / 2 + 12).max(20);

    // Legend geometry.
    let entries: Vec<&Series> = series.iter().filter(|se| !se.label.is_empty()).collect();
    let row_h = ch + 8;
    let swatch = 24 * s as i32;
    let label_w = entries
        .iter()
        .map(|se| Canvas::text_width(&se.label, s) as i32)
        .max()
        .unwrap_or(0);
    let leg_w = 8 + swatch + 8 + label_w + 8;
    let leg_h = 6 + entries.len() as i32 * row_h;
    let dot_r = 3.5 * s as f32;

    let axes = |right: i32| {
        let pw = (wi - left - right).max(1);
        let ph = (hi - top - bottom).max(1);
        let xa = LogAxis {
            lo: xlo,
            hi: xhi,
            start: f64::from(left),
            len: f64::from(pw),
            flip: false,
        };
        let ya = LogAxis {
            lo: ylo,
            hi: yhi,
            start: f64::from(top),
            len: f64::from(ph),
            flip: true,
        };
        (pw, ph, xa, ya)
    };

    let mut legend_at = None;
    if !entries.is_empty() {
        let (pw, ph, xa, ya) = axes(right);
        // Pixels covered by the data, sampled every 2 px along each polyline.
        let mut covered = Vec::new();
        for pts in &valid {
            let mapped: Vec<(f64, f64)> =
                pts.iter().map(|&(x, y)| (xa.map(x), ya.map(y))).collect();
            for (i, &(px, py)) in mapped.iter().enumerate() {
                covered.push((px, py));
                if let Some(&(qx, qy)) = mapped.get(i + 1) {
                    let n = ((qx - px).hypot(qy - py) / 2.0).ceil().clamp(1.0, 4096.0) as usize;
                    for k in 1..n {
                        let t = k as f64 / n as f64;
                        covered.push((px + t * (qx - px), py + t * (qy - py)));
                    }
                }
            }
        }
        let inset = 10;
        let (l, t) = (left + inset, top + inset);
        let (r, b) = (left + pw - inset - leg_w, top + ph - inset - leg_h);
        let margin = f64::from(dot_r) + 3.0;
        let free = |(lx, ly): (i32, i32)| {
            lx >= l
                && ly >= t
                && covered.iter().all(|&(px, py)| {
                    px < f64::from(lx) - margin
                        || px > f64::from(lx + leg_w) + margin
                        || py < f64::from(ly) - margin
                        || py > f64::from(ly + leg_h) + margin
                })
        };
        legend_at = [(r, t), (l, b), (l, t), (r, b)]
            .into_iter()
            .find(|&c| free(c));
        if legend_at.is_none() {
            if leg_w + 24 <= wi / 2 {
                right = leg_w + 24;
                legend_at = Some((wi - right + 14, top));
            } else {
                // Too wide to sit beside the plot: cover the data's top-right corner instead.
                legend_at = Some((r.max(left + 1), t));
            }
        }
    }
    let (pw, ph, xa, ya) = axes(right);

    // Grid: minor lines first, then major ones.
    let minor_x = xa.decade_px() >= 24.0;
    let minor_y = ya.decade_px() >= 24.0;
    let minor_logs = |lo: i32, hi: i32| {
        (lo..hi).flat_map(|e| (2..=9).map(move |k| f64::from(e) + f64::from(k).log10()))
    };
    if minor_x {
        for l in minor_logs(xlo, xhi) {
            let px = xa.map_log(l).round() as i32;
            cv.rect(px, top, 1, ph as u32, GRID_MINOR);
        }
    }
    if minor_y {
        for l in minor_logs(ylo, yhi) {
            let py = ya.map_log(l).round() as i32;
            cv.rect(left, py, pw as u32, 1, GRID_MINOR);
        }
    }
    for e in xlo..=xhi {
        let px = xa.map_log(f64::from(e)).round() as i32;
        cv.rect(px, top, 1, ph as u32, GRID_MAJOR);
    }
    for e in ylo..=yhi {
        let py = ya.map_log(f64::from(e)).round() as i32;
        cv.rect(left, py, pw as u32, 1, GRID_MAJOR);
    }
    cv.frame(left, top, pw as u32 + 1, ph as u32 + 1, AXIS);

    // Ticks and tick labels (thinned out when decades are too close for their labels).
    let xlab_w = (xlo..=xhi)
        .map(|e| Canvas::text_width(&decade_label(e), s) as i32)
        .max()
        .unwrap_or(0);
    let x_step = (1..)
        .find(|k| f64::from(*k) * xa.decade_px() >= f64::from(xlab_w + 8 * s as i32))
        .unwrap_or(1);
    let y_step = (1..)
        .find(|k| f64::from(*k) * ya.decade_px() >= f64::from(ch + 6))
        .unwrap_or(1);
    if minor_x {
        for l in minor_logs(xlo, xhi) {
            let px = xa.map_log(l).round() as i32;
            cv.rect(px, top + ph + 1, 1, 3, AXIS);
        }
    }
    if minor_y {
        for l in minor_logs(ylo, yhi) {
            let py = ya.map_log(l).round() as i32;
            cv.rect(left - 3, py, 3, 1, AXIS);
        }
    }
    for e in xlo..=xhi {
        let px = xa.map_log(f64::from(e)).round() as i32;
        cv.rect(px, top + ph + 1, 1, 5, AXIS);
        if (e - xlo) % x_step == 0 {
            cv.text_centered(px + 1, top + ph + 5 + 6, &decade_label(e), s, TEXT);
        }
    }
    for e in ylo..=yhi {
        let py = ya.map_log(f64::from(e)).round() as i32;
        cv.rect(left - 5, py, 5, 1, AXIS);
        if (e - ylo) % y_step == 0 {
            let label = decade_label(e);
            let w = Canvas::text_width(&label, s) as i32;
            cv.text(
                left - 5 - 6 - w,
                py - ch / 2 + s as i32 / 2,
                &label,
                s,
                TEXT,
            );
        }
    }

    // Axis labels and title.
    if !x_label.is_empty() {
        let y = top + ph + 5 + 6 + ch + 10;
        cv.text_centered(left + pw / 2, y, x_label, s, TEXT);
    }
    if !y_label.is_empty() {
        let len = Canvas::text_width(y_label, s) as i32;
        cv.text_up(12, top + ph / 2 - len / 2, y_label, s, TEXT);
    }
    if !title.is_empty() {
        cv.text_centered(left + pw / 2, 12, title, 2 * s, TEXT);
    }

    // Data: lines, then markers on top.
    for (se, pts) in series.iter().zip(&valid) {
        let mapped: Vec<(f32, f32)> = pts
            .iter()
            .map(|&(x, y)| (xa.map(x) as f32, ya.map(y) as f32))
            .collect();
        for w in mapped.windows(2) {
            cv.line(w[0].0, w[0].1, w[1].0, w[1].1, se.color, 2 * s);
        }
        for &(px, py) in &mapped {
            cv.dot(px, py, dot_r, se.color);
        }
    }
    if !has_data {
        cv.text_centered(left + pw / 2, top + ph / 2 - ch / 2, "(no data)", s, AXIS);
    }

    // Legend.
    if let Some((lx, ly)) = legend_at {
        cv.rect(lx, ly, leg_w as u32, leg_h as u32, WHITE);
        cv.frame(lx, ly, leg_w as u32, leg_h as u32, GRID_MAJOR);
        for (i, se) in entries.iter().enumerate() {
            let y = ly + 6 + i as i32 * row_h;
            let mid = (y + ch / 2) as f32;
            let x0 = (lx + 8) as f32;
            cv.line(x0, mid, x0 + swatch as f32, mid, se.color, 2 * s);
            cv.dot(x0 + swatch as f32 / 2.0, mid, dot_r, se.color);
            cv.text(lx + 8 + swatch + 8, y, &se.label, s, TEXT);
        }
    }
    cv.image
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::plot::PALETTE;
    use crate::study::plot::testing::count;

    fn demo_series() -> Vec<Series> {
        let spp = [1.0, 4.0, 16.0, 64.0, 256.0, 1024.0];
        let names = ["independent", "stratified", "halton", "sobol"];
        let slopes = [0.5, 0.75, 0.9, 1.0];
        names
            .iter()
            .zip(slopes)
            .enumerate()
            .map(|(i, (n, k))| Series {
                label: n.to_string(),
                color: PALETTE[i],
                points: spp.iter().map(|&s: &f64| (s, 0.3 / s.powf(k))).collect(),
            })
            .collect()
    }

    #[test]
    fn loglog_has_size_and_series_colours() {
        let series = demo_series();
        let img = loglog_plot("RMSE", "samples per pixel", "RMSE", &series, 800, 560);
        assert_eq!(img.dimensions(), (800, 560));
        for se in &series {
            assert!(count(&img, se.color) > 50, "colour of {} missing", se.label);
        }
        assert!(count(&img, TEXT) > 100);
    }

    #[test]
    fn loglog_point_positions_are_on_decades() {
        // A single series from (1, 1) to (100, 0.01): its ends sit at the plot's corners.
        let se = Series {
            label: String::new(),
            color: PALETTE[4],
            points: vec![(1.0, 1.0), (100.0, 0.01)],
        };
        let img = loglog_plot("", "", "", &[se], 400, 300);
        let (x0, y0, x1, y1) = {
            let mut b = (u32::MAX, u32::MAX, 0, 0);
            for (x, y, p) in img.enumerate_pixels() {
                if p.0 == PALETTE[4] {
                    b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
                }
            }
            b
        };
        // The frame's corners are dark; the dots are centred there.
        let (cx0, cy0) = ((x0 + 3) as i32, (y0 + 3) as i32);
        let (cx1, cy1) = ((x1 - 3) as i32, (y1 - 3) as i32);
        assert!(cx0 > 20 && cy0 > 5 && cx1 < 395 && cy1 < 295);
        // Along the diagonal the middle (10, 0.1) is half way.
        let mid = img
            .get_pixel(((cx0 + cx1) / 2) as u32, ((cy0 + cy1) / 2) as u32)
            .0;
        assert_eq!(mid, PALETTE[4]);
    }

    #[test]
    fn loglog_handles_empty_and_bad_inputs() {
        let img = loglog_plot("t", "x", "y", &[], 800, 560);
        assert_eq!(img.dimensions(), (800, 560));
        let bad = vec![
            Series {
                label: "empty".into(),
                color: PALETTE[0],
                points: vec![],
            },
            Series {
                label: "bad".into(),
                color: PALETTE[1],
                points: vec![
                    (0.0, 1.0),
                    (-1.0, 2.0),
                    (f64::NAN, 1.0),
                    (1.0, f64::INFINITY),
                ],
            },
            Series {
                label: "one".into(),
                color: PALETTE[2],
                points: vec![(10.0, 10.0)],
            },
        ];
        let img = loglog_plot("", "", "", &bad, 800, 560);
        assert_eq!(img.dimensions(), (800, 560));
        assert!(count(&img, PALETTE[2]) > 10);
        let img = loglog_plot("tiny", "x", "y", &demo_series(), 30, 20);
        assert_eq!(img.dimensions(), (30, 20));
        let img = loglog_plot("", "", "", &[], 0, 0);
        assert_eq!(img.dimensions(), (0, 0));
    }

    #[test]
    fn loglog_many_decades_and_long_legend() {
        let se: Vec<Series> = (0..8)
            .map(|i| Series {
                label: format!("a rather long series name number {i}"),
                color: PALETTE[i],
                points: (0..12)
                    .map(|k| (10f64.powi(k), 10f64.powi(-k - i as i32)))
                    .collect(),
            })
            .collect();
        let img = loglog_plot("many", "x", "y", &se, 800, 560);
        assert_eq!(img.dimensions(), (800, 560));
        for s in &se {
            assert!(count(&img, s.color) > 0);
        }
    }
}
