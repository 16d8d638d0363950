//! The reconstruction stage's pipeline. Twin of `src/cpu/reconstruct.rs`; shader
//! `shaders/reconstruct.wgsl`.

use super::pipeline::StagePipeline;
use super::shaders::{RECONSTRUCT_STAGE, ShaderDir};

/// The reconstruction stage's pipeline, from the shaders in `dir` when given; its
/// bindings come from `shaders/reconstruct.wgsl`.
pub fn pipeline(
    device: (&wgpu::Device, Option<&wgpu::PipelineCache>),
    constants: &[(&str, f64)],
    dir: Option<&ShaderDir>,
) -> Result<StagePipeline, String> {
    StagePipeline::new(
        device,
        RECONSTRUCT_STAGE,
        RECONSTRUCT_STAGE.source_from(&super::split::SplitLayout::unsplit(), false, dir),
        "main",
        constants,
    )
}
