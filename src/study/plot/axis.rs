//! Logarithmic axes: decade ranges, tick labels and the mapping to pixels.

/// The label of the tick at 10^e: "0.01", "0.1", "1", "10", "100", "1000", else "1e-3", "1e4".
pub(super) fn decade_label(e: i32) -> String {
    match e {
        0..=3 => 10u32.pow(e as u32).to_string(),
        -2..=-1 => format!("0.{}1", "0".repeat((-e - 1) as usize)),
        _ => format!("1e{e}"),
    }
}

/// Whole-decade range (lo, hi) exponents covering the values; (0, 1) when there are none.
pub(super) fn decade_range(values: impl Iterator<Item = f64>) -> (i32, i32) {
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
pub(super) struct LogAxis {
    /// Exponent of the lowest decade.
    pub(super) lo: i32,
    /// Exponent of the highest decade.
    pub(super) hi: i32,
    /// Pixel coordinate of the lowest decade (of the highest when `flip`).
    pub(super) start: f64,
    /// Pixels from the lowest decade to the highest.
    pub(super) len: f64,
    /// Whether values grow towards smaller pixel coordinates (a y axis).
    pub(super) flip: bool,
}

impl LogAxis {
    /// Pixel coordinate of the value with log10 `l`.
    pub(super) fn map_log(&self, l: f64) -> f64 {
        let t = (l - f64::from(self.lo)) / f64::from(self.hi - self.lo);
        if self.flip {
            self.start + (1.0 - t) * self.len
        } else {
            self.start + t * self.len
        }
    }

    /// Pixel coordinate of the value `v` (> 0).
    pub(super) fn map(&self, v: f64) -> f64 {
        self.map_log(v.log10())
    }

    /// Pixels per decade.
    pub(super) fn decade_px(&self) -> f64 {
        self.len / f64::from(self.hi - self.lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
