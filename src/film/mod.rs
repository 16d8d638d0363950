//! The film: how pixels are sampled (the sampler and its tables, in [`tables`]), how
//! samples are reconstructed into pixels (the filter), and which AOVs it records. The
//! sRGB encoding is [`crate::image`]'s, re-exported here.

/// How sample positions are chosen inside a pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum SamplerKind {
    /// One sample at the pixel's centre (the default).
    Center = 0,
    /// Independent uniform positions.
    Random = 1,
    /// Jittered strata.
    Stratified = 2,
    /// Poisson disk: a minimum distance between the samples of a pixel.
    Poisson = 3,
    /// The Halton sequence (Hammersley-style per pixel) with two prime bases.
    Halton = 4,
    /// Owen-scrambled Sobol points.
    Sobol = 5,
}

impl SamplerKind {
    /// The names accepted in scene files and on the command line.
    pub const NAMES: [&'static str; 6] = [
        "center",
        "random",
        "stratified",
        "poisson",
        "halton",
        "sobol",
    ];
    /// Every sampler, in the order of [`Self::NAMES`].
    pub const ALL: [SamplerKind; 6] = [
        Self::Center,
        Self::Random,
        Self::Stratified,
        Self::Poisson,
        Self::Halton,
        Self::Sobol,
    ];

    /// Look a sampler up by name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| Self::ALL[i])
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// The reconstruction filter: the weight of a sample by its distance to the pixel centre.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum FilterKind {
    /// Every sample within the radius weighs the same.
    Box = 0,
    /// Weight falling linearly to zero at the radius.
    Triangle = 1,
    /// A normal distribution of the distance (what the report calls Mitchell).
    Gaussian = 2,
    /// The Mitchell–Netravali cubic with B = C = 1/3, scaled to the radius.
    Mitchell = 3,
    /// The Lanczos-windowed sinc (a = 2), scaled to the radius.
    Lanczos = 4,
}

impl FilterKind {
    /// The names accepted in scene files and on the command line.
    pub const NAMES: [&'static str; 5] = ["box", "triangle", "gaussian", "mitchell", "lanczos"];
    /// Every filter, in the order of [`Self::NAMES`].
    pub const ALL: [FilterKind; 5] = [
        Self::Box,
        Self::Triangle,
        Self::Gaussian,
        Self::Mitchell,
        Self::Lanczos,
    ];

    /// Look a filter up by name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| Self::ALL[i])
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// `[sampling]`: how many samples, where, and how they are reconstructed.
#[derive(Clone, Debug, PartialEq)]
pub struct SamplingSettings {
    /// Where samples go in a pixel.
    pub sampler: SamplerKind,
    /// Samples per pixel.
    pub spp: u32,
    /// The reconstruction filter.
    pub filter: FilterKind,
    /// Reach of the filter in pixels from the pixel centre.
    pub radius: f32,
    /// Standard deviation of the Gaussian filter in pixels.
    pub sigma: f32,
    /// Seed of the sample pattern.
    pub seed: u32,
    /// Bases of the Halton sampler.
    pub halton_bases: [u32; 2],
}

impl Default for SamplingSettings {
    fn default() -> Self {
        Self {
            sampler: SamplerKind::Center,
            spp: 1,
            filter: FilterKind::Box,
            radius: 0.5,
            sigma: 0.5,
            seed: 0,
            halton_bases: [2, 3],
        }
    }
}

/// The sRGB transfer curve (it lives with the images, in [`crate::image`]).
pub use crate::image::{linear_to_srgb, linear_to_srgb8, srgb_to_linear, srgb8_to_linear};
pub use tables::{POISSON_PATTERNS, POISSON_POINTS, poisson_pattern, sample_table, strata};

pub mod tables;

/// Smallest Gaussian `sigma` (in pixels) whose weights do not underflow for most
/// samples: at a quarter pixel from the centre, exp(-d^2 / 2 sigma^2) is 0 in f32 below it.
pub const MIN_USEFUL_SIGMA: f32 = 0.02;

/// A warning for settings that render black: a Gaussian filter with a `sigma` so small
/// that almost every sample weighs zero.
pub fn sampling_warning(s: &SamplingSettings) -> Option<String> {
    (s.filter == FilterKind::Gaussian && s.sigma < MIN_USEFUL_SIGMA).then(|| {
        format!(
            "sigma {:e} is below {MIN_USEFUL_SIGMA} pixels: the Gaussian weighs almost every sample zero, so the image comes out (nearly) black",
            s.sigma
        )
    })
}

/// Which AOVs to write.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Aovs {
    /// Distance along the camera ray to the first hit.
    pub depth: bool,
    /// Shading normal of the first hit.
    pub normal: bool,
    /// Diffuse colour (times texture) of the first hit.
    pub albedo: bool,
}

impl Aovs {
    /// Parse `depth,normal,albedo` (any subset, any order).
    pub fn parse(list: &str) -> std::result::Result<Self, String> {
        let mut a = Aovs::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "depth" => a.depth = true,
                "normal" => a.normal = true,
                "albedo" => a.albedo = true,
                other => return Err(format!("unknown AOV `{other}` (depth, normal, albedo)")),
            }
        }
        Ok(a)
    }

    /// Whether any is on.
    pub fn any(&self) -> bool {
        self.depth || self.normal || self.albedo
    }
}

/// How far (in pixels) the filter reaches beyond a pixel: the trace border of a tile.
pub fn filter_reach(radius: f32) -> u32 {
    (radius - 0.5).ceil().max(0.0) as u32
}
