//! The tables a sampler needs besides its formula: the strata of stratified sampling and
//! the Poisson disk patterns, built once per render and shared by both backends.

use super::{SamplerKind, SamplingSettings};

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

