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

/// The sRGB transfer curve (it lives with the images, in [`crate::image`]).
pub use crate::image::{linear_to_srgb, linear_to_srgb8, srgb_to_linear};

/// Most points of one Poisson disk pattern; samples beyond it reuse the patterns with a
/// new random toroidal shift.
pub const POISSON_POINTS: u32 = 256;
/// Number of distinct Poisson disk patterns (pixels pick one by hash).
pub const POISSON_PATTERNS: u32 = 32;

/// Strata across and down for `spp` stratified samples: an exact grid `a x b = spp`
/// when one exists with sides at most 2:1 (so every stratum gets a sample), otherwise the
/// smallest square grid that holds them with empty rows dropped.
pub fn strata(spp: u32) -> [u32; 2] {
    let spp = spp.max(1);
    let mut nx = 1;
    while nx * nx < spp {
        nx += 1;
    }
    let down = (1..=nx)
        .rev()
        .find(|d| spp % d == 0 && d * d <= spp)
        .unwrap_or(1);
    if spp / down <= 2 * down {
        return [spp / down, down];
    }
    [nx, spp.div_ceil(nx)]
}

/// The sample table of a render (Poisson patterns; a single point for other samplers)
/// with its points per pattern and pattern count.
pub fn sample_table(sampling: &SamplingSettings) -> (Vec<[f32; 2]>, u32, u32) {
    if sampling.sampler != SamplerKind::Poisson {
        return (vec![[0.5, 0.5]], 1, 1);
    }
    let points = sampling.spp.clamp(1, POISSON_POINTS);
    let mut table = Vec::with_capacity((points * POISSON_PATTERNS) as usize);
    for k in 0..POISSON_PATTERNS {
        table.extend(poisson_pattern(
            points,
            crate::rng::hash3(k, sampling.seed, 0x5bd1e995),
        ));
    }
    (table, points, POISSON_PATTERNS)
}

/// `n` points in the unit torus with a minimum distance between any two, by dart
/// throwing: the distance starts at 0.75 of the densest packing's and shrinks by 10%
/// whenever 1000 darts in a row miss.
pub fn poisson_pattern(n: u32, seed: u32) -> Vec<[f32; 2]> {
    use crate::rng::{pcg_hash, unit_float};
    let n = n.max(1) as usize;
    // Densest packing (hexagonal) of n discs in the unit square: r = sqrt(2 / (sqrt(3) n)).
    let mut radius = 0.75 * (2.0 / (3f32.sqrt() * n as f32)).sqrt();
    let mut points: Vec<[f32; 2]> = Vec::with_capacity(n);
    let mut state = seed;
    let mut misses = 0;
    while points.len() < n {
        state = pcg_hash(state);
        let x = unit_float(state);
        state = pcg_hash(state);
        let y = unit_float(state);
        let far = points.iter().all(|p| {
            let dx = (p[0] - x).abs().min(1.0 - (p[0] - x).abs());
            let dy = (p[1] - y).abs().min(1.0 - (p[1] - y).abs());
            dx * dx + dy * dy >= radius * radius
        });
        if far {
            points.push([x, y]);
            misses = 0;
        } else {
            misses += 1;
            if misses == 1000 {
                radius *= 0.9;
                misses = 0;
            }
        }
    }
    points
}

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
