//! The reconstruction stage's pipeline. Twin of `src/cpu/reconstruct.rs`; shader
//! `shaders/reconstruct.wgsl`.

use super::pipeline::{Kind, StagePipeline};
use super::shaders::{RECONSTRUCT_STAGE, ShaderDir};

/// Bindings of the reconstruction stage: params, tile, samples, film, AOV samples, AOV film.
const BINDINGS: [(u32, Kind); 6] = [
    (0, Kind::Uniform),
    (1, Kind::Uniform),
    (2, Kind::Read),
    (3, Kind::ReadWrite),
    (4, Kind::Read),
    (5, Kind::ReadWrite),
];

/// The reconstruction stage's pipeline, from the shaders in `dir` when given.
pub fn pipeline(
    device: &wgpu::Device,
    constants: &[(&str, f64)],
    dir: Option<&ShaderDir>,
) -> StagePipeline {
    StagePipeline::new(
        device,
        RECONSTRUCT_STAGE,
        RECONSTRUCT_STAGE.source_from(&super::split::SplitLayout::unsplit(), false, dir),
        &BINDINGS,
        constants,
    )
}
