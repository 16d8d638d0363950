//! Sample positions inside a pixel. Twin of `shaders/shared/sampling.wgsl`.

use super::SceneView;
use super::rng::{hash3, pcg_hash, unit_float};
use crate::film::SamplerKind;
use glam::Vec2;

/// The offset in [0, 1)² of sample `index` of pixel (px, py).
pub fn sample_offset(scene: &SceneView, px: u32, py: u32, index: u32) -> Vec2 {
    let p = scene.params;
    match p.sampler_kind {
        k if k == SamplerKind::Random as u32 => {
            let h = hash3(px, py, index ^ p.seed.wrapping_mul(0x9e3779b9));
            Vec2::new(unit_float(h), unit_float(pcg_hash(h)))
        }
        _ => Vec2::splat(0.5),
    }
}
