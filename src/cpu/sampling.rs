//! Sample positions inside a pixel. Twin of `shaders/shared/sampling.wgsl`.

use super::SceneView;
use super::rng::{hash3, pcg_hash, unit_float};
use crate::film::SamplerKind;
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
