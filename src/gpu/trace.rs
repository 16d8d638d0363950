//! The trace stage's pipeline. Twin of `src/cpu/trace.rs`; shader `shaders/trace.wgsl`.

use super::pipeline::StagePipeline;
use super::shaders::{ShaderDir, TRACE_STAGE};
use super::split::SplitLayout;

/// The trace stage's entry point in `shaders/trace.wgsl`: each lane alone (`main`), or
/// with the row packets one pixel per lane (`main_rows`) or four (`main_quads`).
pub fn entry_point(packets: bool, quads: bool) -> &'static str {
    match (packets, quads) {
        (false, _) => "main",
        (true, false) => "main_rows",
        (true, true) => "main_quads",
    }
}

/// The trace stage's pipeline, with its geometry arrays cut as `split` says, with the
/// row packets when `packets` (four pixels per lane when `quads`), from the shaders in
/// `dir` when given. Its bindings come from the source (`shaders/trace.wgsl` and the
/// declarations `split` generates).
pub fn pipeline(
    device: (&wgpu::Device, Option<&wgpu::PipelineCache>),
    constants: &[(&str, f64)],
    split: &SplitLayout,
    (packets, quads): (bool, bool),
    dir: Option<&ShaderDir>,
) -> Result<StagePipeline, String> {
    StagePipeline::new(
        device,
        TRACE_STAGE,
        TRACE_STAGE.source_from(split, packets, dir),
        entry_point(packets, quads),
        constants,
    )
}
