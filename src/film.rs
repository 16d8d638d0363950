//! The film: how pixels are sampled and how samples are reconstructed into pixels, and
//! the sRGB encoding of the result.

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

/// Encode a linear value as sRGB in [0, 1].
pub fn linear_to_srgb(x: f32) -> f32 {
    let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Decode an sRGB value in [0, 1] to linear.
pub fn srgb_to_linear(x: f32) -> f32 {
    if x <= 0.040_45 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// Encode a linear value as an 8-bit sRGB value.
pub fn linear_to_srgb8(x: f32) -> u8 {
    (linear_to_srgb(x) * 255.0 + 0.5) as u8
}
