//! The reconstruction stage's pipeline. Twin of `src/cpu/reconstruct.rs`; shader
//! `shaders/reconstruct.wgsl`.

use super::pipeline::{Kind, StagePipeline};
use super::shaders::RECONSTRUCT_STAGE;

/// Bindings of the reconstruction stage: params, tile, samples, film.
const BINDINGS: [(u32, Kind); 4] = [
    (0, Kind::Uniform),
    (1, Kind::Uniform),
    (2, Kind::Read),
    (3, Kind::ReadWrite),
];

/// The reconstruction stage's pipeline.
pub fn pipeline(device: &wgpu::Device) -> StagePipeline {
    StagePipeline::new(device, RECONSTRUCT_STAGE, &BINDINGS)
}
