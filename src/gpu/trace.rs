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
/// row packets when `packets` (four pixels per lane when `quads`), its task stack sized
/// to `task_stack` rays ([`size_task_stack`]), from the shaders in `dir` when given. Its
/// bindings come from the source (`shaders/trace.wgsl` and the declarations `split`
/// generates).
pub fn pipeline(
    device: (&wgpu::Device, Option<&wgpu::PipelineCache>),
    constants: &[(&str, f64)],
    (split, task_stack): (&SplitLayout, u32),
    (packets, quads): (bool, bool),
    dir: Option<&ShaderDir>,
) -> Result<StagePipeline, String> {
    let mut module = TRACE_STAGE.parse(&TRACE_STAGE.source_from(split, packets, dir))?;
    size_task_stack(&mut module, task_stack)?;
    StagePipeline::from_module(device, TRACE_STAGE, module, entry_point(packets, quads), constants)
}

/// Declare the trace stage's task stack (the private array `tasks` of
/// shaders/trace.wgsl, `TASK_STACK_SIZE` long) `n` rays long instead
/// ([`Features::task_stack`](crate::frame::Features::task_stack)): WGSL sizes private
/// arrays by constants only, so the host sets this one in the module naga parsed.
pub fn size_task_stack(module: &mut naga::Module, n: u32) -> Result<(), String> {
    let size = std::num::NonZeroU32::new(n).ok_or("trace: a task stack of no rays")?;
    let tasks = module
        .global_variables
        .iter()
        .find(|(_, g)| g.name.as_deref() == Some("tasks"))
        .map(|(h, _)| h)
        .ok_or("trace: no private array `tasks` to size")?;
    let naga::TypeInner::Array { base, stride, .. } = module.types[module.global_variables[tasks].ty].inner else {
        return Err("trace: `tasks` is not an array".into());
    };
    let ty = module.types.insert(
        naga::Type {
            name: None,
            inner: naga::TypeInner::Array {
                base,
                size: naga::ArraySize::Constant(size),
                stride,
            },
        },
        naga::Span::UNDEFINED,
    );
    module.global_variables.get_mut(tasks).ty = ty;
    Ok(())
}
