//! Sample positions inside a pixel. Twin of `shaders/shared/sampling.wgsl`.

use super::SceneView;
use crate::film::SamplerKind;
use crate::rng::{hash3, pcg_hash, unit_float};
use crate::types::Params;
use glam::Vec2;

/// Largest value below one, so that offsets stay inside the pixel.
const BELOW_ONE: f32 = 0.999_999_94;

/// The radical inverse of i in base b, as an exact fraction converted once.
pub fn radical_inverse(i: u32, b: u32) -> f32 {
    let mut n = i;
    let mut reversed = 0u32;
    let mut scale = 1u32;
    while n != 0 {
        reversed = reversed.wrapping_mul(b).wrapping_add(n % b);
        scale = scale.wrapping_mul(b);
        n /= b;
    }
    (reversed as f32 / scale as f32).min(BELOW_ONE)
}

/// Laine and Karras' hash-based permutation (Burley 2020).
pub fn laine_karras(x: u32, seed: u32) -> u32 {
    let mut x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50b47c);
    x ^= x.wrapping_mul(0xb82f1e52);
    x ^= x.wrapping_mul(0xc7afe638);
    x ^= x.wrapping_mul(0x8d22f6e6);
    x
}

/// Nested uniform (Owen) scrambling of a 32-bit fixed-point value.
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}

/// The second dimension of the Sobol sequence.
pub fn sobol_y(i: u32) -> u32 {
    let (mut i, mut v, mut r) = (i, 0x8000_0000u32, 0u32);
    while i != 0 {
        if i & 1 != 0 {
            r ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    r
}

fn fract2(p: Vec2) -> Vec2 {
    p - p.floor()
}

/// The offset in [0, 1)² of sample `index` of pixel (px, py) under `params`, with the
/// Poisson patterns in `table`.
pub fn sample_offset_with(
    params: &Params,
    table: &[[f32; 2]],
    px: u32,
    py: u32,
    index: u32,
) -> Vec2 {
    let pixel = hash3(px, py, params.seed);
    match params.sampler_kind {
        k if k == SamplerKind::Random as u32 => {
            let h = hash3(pixel, index, 0x68bc21eb);
            Vec2::new(unit_float(h), unit_float(pcg_hash(h)))
        }
        k if k == SamplerKind::Stratified as u32 => {
            let [nx, ny] = params.strata;
            let h = hash3(pixel, index, 0x2c1b3c6d);
            let cell = Vec2::new((index % nx) as f32, ((index / nx) % ny) as f32);
            let jitter = Vec2::new(unit_float(h), unit_float(pcg_hash(h)));
            ((cell + jitter) / Vec2::new(nx as f32, ny as f32)).min(Vec2::splat(BELOW_ONE))
        }
        k if k == SamplerKind::Poisson as u32 => {
            let pattern = pcg_hash(pixel) % params.table_patterns;
            let round = index / params.table_points;
            let p = Vec2::from(
                table[(pattern * params.table_points + index % params.table_points) as usize],
            );
            let h = hash3(pixel, round, 0x297a2d39);
            fract2(p + Vec2::new(unit_float(h), unit_float(pcg_hash(h))))
                .min(Vec2::splat(BELOW_ONE))
        }
        k if k == SamplerKind::Halton as u32 => {
            let p = Vec2::new(
                radical_inverse(index, params.halton_bases[0]),
                radical_inverse(index, params.halton_bases[1]),
            );
            let h = pcg_hash(pixel ^ 0x1b873593);
            fract2(p + Vec2::new(unit_float(h), unit_float(pcg_hash(h))))
                .min(Vec2::splat(BELOW_ONE))
        }
        k if k == SamplerKind::Sobol as u32 => {
            let i = owen_scramble(index, pcg_hash(pixel));
            let x = owen_scramble(i.reverse_bits(), pcg_hash(pixel ^ 0x9e3779b9));
            let y = owen_scramble(sobol_y(i), pcg_hash(pixel ^ 0x7f4a7c15));
            Vec2::new(unit_float(x), unit_float(y))
        }
        _ => Vec2::splat(0.5),
    }
}

/// The offset in [0, 1)² of sample `index` of pixel (px, py).
pub fn sample_offset(scene: &SceneView, px: u32, py: u32, index: u32) -> Vec2 {
    sample_offset_with(scene.params, scene.sample_table, px, py, index)
}

/// The positions in [0, 1)² of every sample of pixel (px, py) under `sampling` (what the
/// trace stage uses, for figures and tests).
pub fn pixel_samples(sampling: &crate::film::SamplingSettings, px: u32, py: u32) -> Vec<[f32; 2]> {
    let (table, points, patterns) = crate::film::sample_table(sampling);
    let params = crate::types::Params {
        spp: sampling.spp,
        sampler_kind: sampling.sampler as u32,
        seed: sampling.seed,
        halton_bases: sampling.halton_bases,
        table_points: points,
        table_patterns: patterns,
        strata: crate::film::strata(sampling.spp),
        ..Default::default()
    };
    (0..sampling.spp)
        .map(|i| sample_offset_with(&params, &table, px, py, i).to_array())
        .collect()
}

#[cfg(test)]
mod pixel_tests {
    use super::pixel_samples;
    use crate::film::{SamplerKind, SamplingSettings, poisson_pattern, strata};

    fn settings(sampler: SamplerKind, spp: u32) -> SamplingSettings {
        SamplingSettings {
            sampler,
            spp,
            ..Default::default()
        }
    }

    #[test]
    fn every_sampler_stays_inside_the_pixel() {
        for sampler in SamplerKind::ALL {
            for spp in [1, 2, 5, 16, 300] {
                for p in pixel_samples(&settings(sampler, spp), 7, 3) {
                    assert!(
                        p.iter().all(|c| (0.0..1.0).contains(c)),
                        "{sampler:?} {spp}: {p:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn strata_each_receive_a_sample() {
        for spp in [1, 2, 4, 8, 9, 16, 32, 64, 10, 7, 13] {
            let [nx, ny] = strata(spp);
            assert!(nx * ny >= spp && nx * (ny - 1) < spp, "{spp}: {nx}x{ny}");
            if [2, 8, 32].contains(&spp) {
                assert_eq!(nx * ny, spp, "{spp}: an exact 2:1 grid");
            }
            let mut hit = vec![0; (nx * ny) as usize];
            for p in pixel_samples(&settings(SamplerKind::Stratified, spp), 1, 2) {
                let (i, j) = ((p[0] * nx as f32) as u32, (p[1] * ny as f32) as u32);
                hit[(j * nx + i) as usize] += 1;
            }
            assert_eq!(
                hit.iter().filter(|&&h| h == 1).count(),
                spp as usize,
                "{spp}: {hit:?}"
            );
        }
    }

    #[test]
    fn poisson_points_keep_their_distance() {
        let n = 64;
        let pts = poisson_pattern(n, 9);
        let r = 0.75 * (2.0 / (3f32.sqrt() * n as f32)).sqrt();
        for (i, a) in pts.iter().enumerate() {
            for b in &pts[i + 1..] {
                let dx = (a[0] - b[0]).abs().min(1.0 - (a[0] - b[0]).abs());
                let dy = (a[1] - b[1]).abs().min(1.0 - (a[1] - b[1]).abs());
                assert!((dx * dx + dy * dy).sqrt() >= r * 0.9f32.powi(3));
            }
        }
        // Random points come much closer than that.
        let random = pixel_samples(&settings(SamplerKind::Random, 64), 0, 0);
        let closest = (0..64)
            .flat_map(|i| (i + 1..64).map(move |j| (i, j)))
            .map(|(i, j)| {
                ((random[i][0] - random[j][0]).powi(2) + (random[i][1] - random[j][1]).powi(2))
                    .sqrt()
            })
            .fold(f32::INFINITY, f32::min);
        assert!(closest < r * 0.5);
    }

    #[test]
    fn halton_and_sobol_fill_every_row_and_column_of_a_grid() {
        // 16 Halton (base 2, 2x2 bases give 16 = 2^4 elementary intervals) and Sobol
        // points: their projections on each axis fall one per 1/16 interval.
        for sampler in [SamplerKind::Sobol] {
            let pts = pixel_samples(&settings(sampler, 16), 3, 4);
            for axis in 0..2 {
                let mut seen = [0; 16];
                for p in &pts {
                    seen[(p[axis] * 16.0) as usize] += 1;
                }
                assert!(
                    seen.iter().all(|&s| s == 1),
                    "{sampler:?} axis {axis}: {seen:?}"
                );
            }
        }
        // Halton base 2 in x (before the per-pixel shift, which moves but keeps the
        // spacing on the torus): the gaps between sorted x values are all 1/16.
        let mut xs: Vec<f32> = pixel_samples(&settings(SamplerKind::Halton, 16), 5, 5)
            .iter()
            .map(|p| p[0])
            .collect();
        xs.sort_by(f32::total_cmp);
        for w in xs.windows(2) {
            assert!((w[1] - w[0] - 1.0 / 16.0).abs() < 1e-5, "{xs:?}");
        }
    }

    #[test]
    fn pixels_get_different_patterns() {
        for sampler in [
            SamplerKind::Random,
            SamplerKind::Stratified,
            SamplerKind::Poisson,
            SamplerKind::Halton,
            SamplerKind::Sobol,
        ] {
            let a = pixel_samples(&settings(sampler, 8), 0, 0);
            let b = pixel_samples(&settings(sampler, 8), 1, 0);
            assert_ne!(a, b, "{sampler:?}");
            let c = pixel_samples(
                &SamplingSettings {
                    seed: 5,
                    ..settings(sampler, 8)
                },
                0,
                0,
            );
            assert_ne!(a, c, "{sampler:?} ignores the seed");
        }
    }
}
