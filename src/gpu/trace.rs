//! The trace stage's pipeline. Twin of `src/cpu/trace.rs`; shader `shaders/trace.wgsl`.

use super::pipeline::{Kind, StagePipeline};
use super::shaders::{ShaderDir, TRACE_STAGE};
use super::split::SplitLayout;

/// The trace stage's bindings besides the split geometry arrays: (binding, kind).
const BINDINGS: [(u32, Kind); 11] = [
    (0, Kind::Uniform),
    (1, Kind::Uniform),
    (6, Kind::Read),
    (7, Kind::Read),
    (8, Kind::Read),
    (9, Kind::Read),
    (10, Kind::Read),
    (11, Kind::ReadWrite),
    (12, Kind::ReadWrite),
    (13, Kind::Read),
    (14, Kind::ReadWrite),
];

/// The trace stage's pipeline, with its geometry arrays cut as `split` says, with the
/// row packets when `packets`, from the shaders in `dir` when given.
pub fn pipeline(
    device: &wgpu::Device,
    constants: &[(&str, f64)],
    split: &SplitLayout,
    packets: bool,
    dir: Option<&ShaderDir>,
) -> StagePipeline {
    let mut bindings = BINDINGS.to_vec();
    bindings.extend(
        split
            .all_bindings(packets)
            .into_iter()
            .map(|b| (b, Kind::Read)),
    );
    bindings.sort_by_key(|b| b.0);
    StagePipeline::new(
        device,
        TRACE_STAGE,
        TRACE_STAGE.source_from(split, packets, dir),
        &bindings,
        constants,
    )
}
