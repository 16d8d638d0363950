//! Progress reports: a bar on a terminal (indicatif), parseable lines for logs and farm
//! managers (`progress 37% eta 12s`), or nothing.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressMode {
    /// A bar when standard error is a terminal, otherwise nothing.
    Auto,
    /// A progress bar with samples done, elapsed time and ETA.
    Bar,
    /// One line per step on standard error: `progress 37% eta 12s`.
    Plain,
    /// Nothing.
    None,
}

impl ProgressMode {
    /// The names accepted by `--progress`.
    pub const NAMES: [&'static str; 4] = ["auto", "bar", "plain", "none"];

    /// Look a mode up by name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "auto" => Some(Self::Auto),
            "bar" => Some(Self::Bar),
            "plain" => Some(Self::Plain),
            "none" => Some(Self::None),
            _ => None,
        }
    }
}

/// Tracks samples done against a total (and optionally a time budget) and reports.
pub struct Progress {
    mode: ProgressMode,
    bar: Option<indicatif::ProgressBar>,
    total: u64,
    done: u64,
    start: Instant,
    budget: Option<Duration>,
    last_percent: Option<u32>,
}

impl ProgressMode {
    /// Whether progress will be shown (`auto` shows a bar on a terminal).
    pub fn shown(self) -> bool {
        match self {
            ProgressMode::Auto => std::io::stderr().is_terminal(),
            ProgressMode::Bar | ProgressMode::Plain => true,
            ProgressMode::None => false,
        }
    }
}

impl Progress {
    /// Start reporting on `total` samples (and a time budget, if the render has one).
    pub fn new(mode: ProgressMode, total: u64, budget: Option<Duration>) -> Self {
        let mode = match mode {
            ProgressMode::Auto if std::io::stderr().is_terminal() => ProgressMode::Bar,
            ProgressMode::Auto => ProgressMode::None,
            m => m,
        };
        let bar = (mode == ProgressMode::Bar).then(|| {
            let bar = indicatif::ProgressBar::new(total.max(1));
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40.cyan/blue} {percent:>3}% {human_pos}/{human_len} samples, {elapsed} elapsed, eta {eta}",
                )
                .expect("a valid template"),
            );
            bar
        });
        Self {
            mode,
            bar,
            total: total.max(1),
            done: 0,
            start: Instant::now(),
            budget,
            last_percent: None,
        }
    }

    /// The fraction done: of the samples, or of the time budget if that is further.
    pub fn fraction(&self) -> f64 {
        let by_samples = self.done as f64 / self.total as f64;
        let by_time = self.budget.map_or(0.0, |b| {
            self.start.elapsed().as_secs_f64() / b.as_secs_f64().max(1e-9)
        });
        by_samples.max(by_time).min(1.0)
    }

    /// The estimated time left.
    pub fn eta(&self) -> Duration {
        let f = self.fraction();
        if f <= 0.0 {
            return Duration::ZERO;
        }
        self.start.elapsed().mul_f64((1.0 - f) / f)
    }

    /// One line of plain progress, e.g. `progress 37% eta 12s`.
    pub fn line(&self) -> String {
        format!(
            "progress {}% eta {}s",
            (self.fraction() * 100.0).floor() as u32,
            self.eta().as_secs_f64().round() as u64
        )
    }

    /// Count `samples` more as done.
    pub fn advance(&mut self, samples: u64) {
        self.done += samples;
        match self.mode {
            ProgressMode::Bar => {
                if let Some(bar) = &self.bar {
                    bar.set_position(self.done.min(self.total));
                }
            }
            ProgressMode::Plain => {
                let percent = (self.fraction() * 100.0).floor() as u32;
                if self.last_percent != Some(percent) {
                    self.last_percent = Some(percent);
                    eprintln!("{}", self.line());
                }
            }
            _ => {}
        }
    }

    /// Stop reporting (clears the bar).
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_lines_are_parseable() {
        let mut p = Progress::new(ProgressMode::None, 200, None);
        p.advance(74);
        let line = p.line();
        let parts: Vec<&str> = line.split(' ').collect();
        assert_eq!(parts[0], "progress");
        assert_eq!(parts[1], "37%");
        assert_eq!(parts[2], "eta");
        assert!(parts[3].ends_with('s') && parts[3].trim_end_matches('s').parse::<u64>().is_ok());
    }

    #[test]
    fn a_time_budget_counts_as_progress() {
        let p = Progress::new(ProgressMode::None, 1000, Some(Duration::from_millis(1)));
        std::thread::sleep(Duration::from_millis(5));
        assert_eq!(p.fraction(), 1.0);
    }
}
