//! Figures for the sampling study, drawn into RGB8 images with an 8x8 bitmap font:
//! log-log error plots, contact sheets of renders and sample-position panels.

use font8x8::{BASIC_FONTS, GREEK_FONTS, LATIN_FONTS, UnicodeFonts};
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

/// The 8x8 glyph of `c`: Basic Latin, Latin-1 and Greek are known, anything else is '?'.
fn glyph(c: char) -> [u8; 8] {
    BASIC_FONTS
        .get(c)
        .or_else(|| LATIN_FONTS.get(c))
        .or_else(|| GREEK_FONTS.get(c))
        .or_else(|| BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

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

    /// Text with the 8x8 font scaled by integer `scale` (1 = 8 px tall), top-left at (x, y).
    pub fn text(&mut self, x: i32, y: i32, s: &str, scale: u32, c: Rgb) {
        let scale = scale.clamp(1, 1 << 12);
        let si = i64::from(scale);
        let (w, h) = (
            i64::from(self.image.width()),
            i64::from(self.image.height()),
        );
        let (x, y) = (i64::from(x), i64::from(y));
        if y >= h || y + 8 * si <= 0 {
            return;
        }
        for (i, ch) in s.chars().enumerate() {
            let cx = x + i as i64 * 8 * si;
            if cx >= w {
                break;
            }
            if cx + 8 * si <= 0 {
                continue;
            }
            for (row, bits) in glyph(ch).iter().enumerate() {
                for col in 0..8 {
                    if (bits >> col) & 1 == 1 {
                        let px = (cx + col * si) as i32;
                        let py = (y + row as i64 * si) as i32;
                        self.rect(px, py, scale, scale, c);
                    }
                }
            }
        }
    }

    /// Width in pixels `text` would take.
    pub fn text_width(s: &str, scale: u32) -> u32 {
        (s.chars().count() as u32)
            .saturating_mul(8)
            .saturating_mul(scale.clamp(1, 1 << 12))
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

    /// Text reading bottom to top (rotated 90 degrees anticlockwise); its bounding box's top-left is (x, y).
    fn text_up(&mut self, x: i32, y: i32, s: &str, scale: u32, c: Rgb) {
        let scale = scale.clamp(1, 1 << 12);
        let si = scale as i32;
        let len = s.chars().count() as i32 * 8;
        for (i, ch) in s.chars().enumerate() {
            for (row, bits) in glyph(ch).iter().enumerate() {
                for col in 0..8 {
                    if (bits >> col) & 1 == 1 {
                        let along = i as i32 * 8 + col;
                        let px = x + row as i32 * si;
                        let py = y + (len - 1 - along) * si;
                        self.rect(px, py, scale, scale, c);
                    }
                }
            }
        }
    }

    /// Text horizontally centred on `cx`, top at `y`.
    fn text_centered(&mut self, cx: i32, y: i32, s: &str, scale: u32, c: Rgb) {
        let w = Canvas::text_width(s, scale) as i32;
        self.text(cx - w / 2, y, s, scale, c);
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

/// Break `s` into lines of at most `max_w` pixels at `scale` (words are split if they must be).
fn wrap(s: &str, max_w: u32, scale: u32) -> Vec<String> {
    let max_chars = (max_w / (8 * scale.max(1))).max(1) as usize;
    let mut lines = Vec::new();
    for paragraph in s.lines() {
        let mut cur: Vec<char> = Vec::new();
        for word in paragraph.split_whitespace() {
            let mut word: Vec<char> = word.chars().collect();
            while word.len() > max_chars {
                if !cur.is_empty() {
                    lines.push(cur.drain(..).collect());
                }
                lines.push(word.drain(..max_chars).collect());
            }
            if word.is_empty() {
                continue;
            }
            if cur.is_empty() {
                cur = word;
            } else if cur.len() + 1 + word.len() <= max_chars {
                cur.push(' ');
                cur.extend(word);
            } else {
                lines.push(cur.drain(..).collect());
                cur = word;
            }
        }
        if !cur.is_empty() {
            lines.push(cur.into_iter().collect());
        }
    }
    lines
}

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

/// One line of a log-log plot: a label, a colour and (x, y) points (both > 0).
pub struct Series {
    /// Name shown in the legend (empty: not listed).
    pub label: String,
    /// Colour of the line, markers and legend entry.
    pub color: Rgb,
    /// Data points; points with a non-positive or non-finite coordinate are skipped.
    pub points: Vec<(f64, f64)>,
}

/// The label of the tick at 10^e: "0.01", "0.1", "1", "10", "100", "1000", else "1e-3", "1e4".
fn decade_label(e: i32) -> String {
    match e {
        0..=3 => 10u32.pow(e as u32).to_string(),
        -2..=-1 => format!("0.{}1", "0".repeat((-e - 1) as usize)),
        _ => format!("1e{e}"),
    }
}

/// Whole-decade range (lo, hi) exponents covering the values; (0, 1) when there are none.
fn decade_range(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        min = min.min(v);
        max = max.max(v);
    }
    if !(min.is_finite() && max.is_finite()) {
        return (0, 1);
    }
    let lo = (min.log10() + 1e-9).floor() as i32;
    let hi = (max.log10() - 1e-9).ceil() as i32;
    if hi <= lo { (lo - 1, lo + 1) } else { (lo, hi) }
}

/// Maps log10 of data values onto a pixel interval.
struct LogAxis {
    lo: i32,
    hi: i32,
    start: f64,
    len: f64,
    flip: bool,
}

impl LogAxis {
    /// Pixel coordinate of the value with log10 `l`.
    fn map_log(&self, l: f64) -> f64 {
        let t = (l - f64::from(self.lo)) / f64::from(self.hi - self.lo);
        if self.flip {
            self.start + (1.0 - t) * self.len
        } else {
            self.start + t * self.len
        }
    }

    /// Pixel coordinate of the value `v` (> 0).
    fn map(&self, v: f64) -> f64 {
        self.map_log(v.log10())
    }

    /// Pixels per decade.
    fn decade_px(&self) -> f64 {
        self.len / f64::from(self.hi - self.lo)
    }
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

    fn count(img: &RgbImage, c: Rgb) -> usize {
        img.pixels().filter(|p| p.0 == c).count()
    }

    fn px(img: &RgbImage, x: u32, y: u32) -> Rgb {
        img.get_pixel(x, y).0
    }

    /// Bounding box (x0, y0, x1, y1) inclusive of pixels that are not `bg`.
    fn extent(img: &RgbImage, bg: Rgb) -> Option<(u32, u32, u32, u32)> {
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

    #[test]
    fn text_draws_within_its_width() {
        for scale in [1, 2, 3] {
            let mut cv = Canvas::new(200, 60, WHITE);
            cv.text(10, 5, "MW", scale, TEXT);
            let (x0, y0, x1, y1) = extent(&cv.image, WHITE).expect("text drew nothing");
            let w = Canvas::text_width("MW", scale);
            assert_eq!(w, 16 * scale);
            assert!(
                x0 >= 10 && x1 < 10 + w,
                "drawn x {x0}..{x1} outside width {w}"
            );
            // The second glyph really is drawn at the second advance.
            assert!(x1 >= 10 + 8 * scale + 5 * scale);
            assert!(x1 + 2 * scale >= 10 + w - 1);
            assert!(y0 >= 5 && y1 < 5 + 8 * scale);
        }
        let mut cv = Canvas::new(40, 20, WHITE);
        cv.text(0, 0, "   ", 1, TEXT);
        assert_eq!(count(&cv.image, TEXT), 0);
    }

    #[test]
    fn unknown_chars_render_as_question_mark() {
        let mut a = Canvas::new(20, 10, WHITE);
        let mut b = Canvas::new(20, 10, WHITE);
        a.text(0, 0, "\u{4e00}", 1, TEXT);
        b.text(0, 0, "?", 1, TEXT);
        assert!(count(&a.image, TEXT) > 0);
        assert_eq!(a.image, b.image);
        // Greek and Latin-1 are known and differ from '?'.
        let mut g = Canvas::new(20, 10, WHITE);
        g.text(0, 0, "σ", 1, TEXT);
        assert!(count(&g.image, TEXT) > 0);
        assert_ne!(g.image, b.image);
    }

    #[test]
    fn text_up_is_rotated() {
        let mut cv = Canvas::new(20, 40, WHITE);
        cv.text_up(2, 3, "ab", 1, TEXT);
        let (x0, y0, x1, y1) = extent(&cv.image, WHITE).unwrap();
        assert!(x0 >= 2 && x1 < 10 && y0 >= 3 && y1 < 19);
    }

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

    #[test]
    fn wrap_breaks_lines() {
        assert_eq!(wrap("ab cd ef", 40, 1), vec!["ab cd", "ef"]);
        assert_eq!(wrap("abcdefghij", 32, 1), vec!["abcd", "efgh", "ij"]);
        assert_eq!(wrap("a\nb", 100, 1), vec!["a", "b"]);
        assert!(wrap("", 100, 1).is_empty());
        for line in wrap("stratified sampling with sixteen samples", 64, 1) {
            assert!(Canvas::text_width(&line, 1) <= 64);
        }
    }

    #[test]
    fn decade_labels_and_ranges() {
        let labels: Vec<String> = (-5..=5).map(decade_label).collect();
        assert_eq!(
            labels,
            [
                "1e-5", "1e-4", "1e-3", "0.01", "0.1", "1", "10", "100", "1000", "1e4", "1e5"
            ]
        );
        assert_eq!(decade_range([1.0, 1024.0].into_iter()), (0, 4));
        assert_eq!(decade_range([0.0123, 0.5].into_iter()), (-2, 0));
        assert_eq!(decade_range([1000.0, 10.0].into_iter()), (1, 3));
        assert_eq!(decade_range([10.0].into_iter()), (0, 2));
        assert_eq!(decade_range(std::iter::empty()), (0, 1));
    }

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
