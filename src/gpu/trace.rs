//! The trace stage's pipeline. Twin of `src/cpu/trace.rs`; shader `shaders/trace.wgsl`.

use super::pipeline::{Kind, StagePipeline};
use super::shaders::TRACE_STAGE;

/// Bindings of the trace stage, in binding order: (binding, kind).
const BINDINGS: [(u32, Kind); 16] = [
    (0, Kind::Uniform),
    (1, Kind::Uniform),
    (2, Kind::Read),
    (3, Kind::Read),
    (4, Kind::Read),
    (5, Kind::Read),
    (6, Kind::Read),
    (7, Kind::Read),
    (8, Kind::Read),
    (9, Kind::Read),
    (10, Kind::Read),
    (11, Kind::ReadWrite),
    (12, Kind::ReadWrite),
    (13, Kind::Read),
    (14, Kind::ReadWrite),
    (15, Kind::Read),
];

/// The trace stage's pipeline.
pub fn pipeline(device: &wgpu::Device, constants: &[(&str, f64)]) -> StagePipeline {
    StagePipeline::new(device, TRACE_STAGE, &BINDINGS, constants)
}
