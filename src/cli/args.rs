//! What several subcommands share: the backend and BVH choices, a bare model's setup,
//! and the value parsers that check names and numbers while clap parses, so that
//! `--help` lists the names and a bad value is a usage error naming its flag.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::error::ErrorKind;
use std::ffi::OsStr;

/// Where to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum BackendChoice {
    /// The GPU, falling back to the CPU with a warning when no adapter exists or it fails.
    Auto,
    /// The GPU only.
    Gpu,
    /// The CPU reference path.
    Cpu,
}

impl From<BackendChoice> for crate::job::BackendChoice {
    fn from(b: BackendChoice) -> Self {
        match b {
            BackendChoice::Auto => Self::Auto,
            BackendChoice::Gpu => Self::Gpu,
            BackendChoice::Cpu => Self::Cpu,
        }
    }
}

/// How the BVH is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum BvhChoice {
    /// Binned surface area heuristic.
    Sah,
    /// The report's median split.
    Median,
    /// No BVH: every primitive for every ray (CPU only).
    None,
}

impl BvhChoice {
    /// The build options of this choice (`None` builds as `Sah`; it changes traversal).
    pub(crate) fn accel(self) -> crate::buffers::AccelOptions {
        let mut accel = crate::buffers::AccelOptions::default();
        if self == Self::Median {
            accel.blas.method = crate::bvh::SplitMethod::Median;
            accel.tlas.method = crate::bvh::SplitMethod::Median;
        }
        accel
    }
}

/// How a bare model is set up (`render MODEL`, `scene`, `thumbnails`).
#[derive(clap::Args, Clone)]
pub(crate) struct BareArgs {
    /// For a bare model: where the camera looks from (default: the model's own glTF
    /// camera, else three-quarter).
    #[arg(long, value_parser = named(crate::model::View::NAMES, crate::model::View::from_name))]
    view: Option<crate::model::View>,
    /// For a bare model: no ground plane.
    #[arg(long)]
    no_ground: bool,
    /// For a bare model: smooth normals where the model has none.
    #[arg(long)]
    smooth: bool,
}

impl BareArgs {
    /// The options of a bare scene, with the image size left to the model.
    pub(crate) fn options(&self) -> crate::model::BareOptions {
        crate::model::BareOptions {
            view: self.view,
            ground: !self.no_ground,
            smooth: self.smooth,
            width: None,
            height: None,
        }
    }
}

/// An error about one flag's value, found after parsing.
pub(crate) fn arg_error(flag: &str, message: impl Into<String>) -> crate::Error {
    crate::Error::Argument {
        flag: flag.into(),
        message: message.into(),
    }
}

/// A parser of one of `names`, looked up with `from_name` (which may also take aliases);
/// `--help` and the shell completions list `names`.
pub(crate) fn named<T: Clone + Send + Sync + 'static>(
    names: &'static [&'static str],
    from_name: fn(&str) -> Option<T>,
) -> Named<T> {
    Named { names, from_name }
}

/// See [`named`].
#[derive(Clone)]
pub(crate) struct Named<T> {
    names: &'static [&'static str],
    from_name: fn(&str) -> Option<T>,
}

impl<T: Clone + Send + Sync + 'static> TypedValueParser for Named<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<T, clap::Error> {
        if let Some(v) = value.to_str().and_then(self.from_name) {
            return Ok(v);
        }
        // Not a name: clap's own message, which names the flag and lists the names.
        PossibleValuesParser::new(self.names.iter().copied()).parse_ref(cmd, arg, value)?;
        Err(clap::Error::new(ErrorKind::InvalidValue).with_cmd(cmd))
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(self.names.iter().map(|n| PossibleValue::new(*n))))
    }
}

/// `--progress`: auto, bar, plain or none.
pub(crate) fn progress() -> Named<crate::progress::ProgressMode> {
    use crate::progress::ProgressMode;
    named(&ProgressMode::NAMES, ProgressMode::from_name)
}

/// A finite number above 0.
pub(crate) fn positive_f32(s: &str) -> Result<f32, String> {
    let x: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if !(x.is_finite() && x > 0.0) {
        return Err(format!("must be positive (got {x})"));
    }
    Ok(x)
}

/// A finite number, at least 0.
pub(crate) fn non_negative_f64(s: &str) -> Result<f64, String> {
    let x: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if !(x.is_finite() && x >= 0.0) {
        return Err(format!("must be at least 0 (got {x})"));
    }
    Ok(x)
}
