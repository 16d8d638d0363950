//! Text on the canvas: the 8x8 bitmap font, horizontal and rotated, and line wrapping.

use super::{Canvas, Rgb};
use font8x8::{BASIC_FONTS, GREEK_FONTS, LATIN_FONTS, UnicodeFonts};

/// The 8x8 glyph of `c`: Basic Latin, Latin-1 and Greek are known, anything else is '?'.
fn glyph(c: char) -> [u8; 8] {
    BASIC_FONTS
        .get(c)
        .or_else(|| LATIN_FONTS.get(c))
        .or_else(|| GREEK_FONTS.get(c))
        .or_else(|| BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

impl Canvas {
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

    /// Text reading bottom to top (rotated 90 degrees anticlockwise); its bounding box's top-left is (x, y).
    pub(super) fn text_up(&mut self, x: i32, y: i32, s: &str, scale: u32, c: Rgb) {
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
    pub(super) fn text_centered(&mut self, cx: i32, y: i32, s: &str, scale: u32, c: Rgb) {
        let w = Canvas::text_width(s, scale) as i32;
        self.text(cx - w / 2, y, s, scale, c);
    }
}

/// Break `s` into lines of at most `max_w` pixels at `scale` (words are split if they must be).
pub(super) fn wrap(s: &str, max_w: u32, scale: u32) -> Vec<String> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::plot::testing::{count, extent};
    use crate::study::plot::{TEXT, WHITE};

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
    fn wrap_breaks_lines() {
        assert_eq!(wrap("ab cd ef", 40, 1), vec!["ab cd", "ef"]);
        assert_eq!(wrap("abcdefghij", 32, 1), vec!["abcd", "efgh", "ij"]);
        assert_eq!(wrap("a\nb", 100, 1), vec!["a", "b"]);
        assert!(wrap("", 100, 1).is_empty());
        for line in wrap("stratified sampling with sixteen samples", 64, 1) {
            assert!(Canvas::text_width(&line, 1) <= 64);
        }
    }
}
