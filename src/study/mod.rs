//! The report's sampling study (chapter 7), as a command: render a reference, then the
//! low-resolution renders of every sampler and filter, and measure how well each
//! reconstructs the reference.
//!
//! `scene` builds the default scene, `measure` renders and measures, `report` writes the
//! tables, [`plot`] draws the figures, [`progress`] reports on all of the renders and
//! `run` puts it all together.

mod measure;
pub mod plot;
pub mod progress;
mod report;
mod run;
mod scene;

pub use measure::{Measured, loglog_slope, measure_all, reference};
pub use report::{json, markdown};
pub use run::{run, run_with_progress};
pub use scene::default_scene;

use crate::film::{FilterKind, SamplerKind};

/// The samplers the study compares (the report's four, and Sobol).
pub const SAMPLERS: [SamplerKind; 5] = [
    SamplerKind::Random,
    SamplerKind::Stratified,
    SamplerKind::Poisson,
    SamplerKind::Halton,
    SamplerKind::Sobol,
];

/// Settings of a study run.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyOptions {
    /// Size of the low-resolution renders.
    pub width: u32,
    /// Height of the low-resolution renders.
    pub height: u32,
    /// The reference is rendered this many times larger in each direction, then
    /// box-filtered down.
    pub reference_scale: u32,
    /// Stratified samples per pixel of the large reference render.
    pub reference_spp: u32,
    /// Samples per pixel of the report's comparison renders.
    pub spp: Vec<u32>,
    /// Filter radii of the comparison renders.
    pub radii: Vec<f32>,
    /// Samples per pixel of the convergence measurement (box filter, radius 0.5).
    pub convergence_spp: Vec<u32>,
    /// Seeds every error is averaged over.
    pub seeds: Vec<u32>,
    /// Bases of the Halton sampler.
    pub halton_bases: [u32; 2],
}

impl Default for StudyOptions {
    fn default() -> Self {
        Self {
            width: 64,
            height: 48,
            reference_scale: 10,
            reference_spp: 16,
            spp: vec![1, 4],
            radii: vec![0.5, 1.5],
            convergence_spp: vec![1, 2, 4, 8, 16, 32, 64, 128, 256],
            seeds: vec![1, 2, 3, 4],
            halton_bases: [2, 3],
        }
    }
}

/// One measured configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// The sampler.
    pub sampler: SamplerKind,
    /// The filter.
    pub filter: FilterKind,
    /// The filter radius.
    pub radius: f32,
    /// Samples per pixel.
    pub spp: u32,
    /// Root mean square error against the reference (linear RGB in [0, 1]), averaged
    /// over the seeds.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB (peak 1) of the average RMSE.
    pub psnr: f64,
}

/// What a study found.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyReport {
    /// The report's comparisons: every sampler, filter, radius and spp of the options.
    pub comparisons: Vec<Measurement>,
    /// Error against spp per sampler (box filter, radius 0.5).
    pub convergence: Vec<Measurement>,
    /// Slope of log(RMSE) against log(spp) per sampler (least squares).
    pub slopes: Vec<(SamplerKind, f64)>,
}

impl StudyReport {
    /// The measurement of one configuration.
    pub fn find(
        &self,
        sampler: SamplerKind,
        filter: FilterKind,
        radius: f32,
        spp: u32,
    ) -> Option<&Measurement> {
        self.comparisons.iter().chain(&self.convergence).find(|m| {
            m.sampler == sampler && m.filter == filter && m.radius == radius && m.spp == spp
        })
    }

    /// The convergence slope of a sampler.
    pub fn slope(&self, sampler: SamplerKind) -> Option<f64> {
        self.slopes
            .iter()
            .find(|(s, _)| *s == sampler)
            .map(|(_, v)| *v)
    }
}
