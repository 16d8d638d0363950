//! The trace stage's pipeline. Twin of `src/cpu/trace.rs`; shader `shaders/trace.wgsl`.

use super::pipeline::StagePipeline;
use super::shaders::{ShaderDir, TRACE_STAGE};
use super::split::SplitLayout;

/// The trace stage's pipeline, with its geometry arrays cut as `split` says, with the
/// row packets when `packets`, from the shaders in `dir` when given. Its bindings come
/// from the source (`shaders/trace.wgsl` and the declarations `split` generates).
pub fn pipeline(
    device: &wgpu::Device,
    constants: &[(&str, f64)],
    split: &SplitLayout,
    packets: bool,
    dir: Option<&ShaderDir>,
) -> Result<StagePipeline, String> {
    StagePipeline::new(
        device,
        TRACE_STAGE,
        TRACE_STAGE.source_from(split, packets, dir),
        constants,
    )
}
