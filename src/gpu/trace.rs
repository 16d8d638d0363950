//! The trace stage's pipeline. Twin of `src/cpu/trace.rs`; shader `shaders/trace.wgsl`.

use super::pipeline::StagePipeline;
use super::shaders::{ShaderDir, TRACE_STAGE};
use super::split::SplitLayout;

/// How the trace stage runs: which entry points of `shaders/trace.wgsl` (and
/// shared/wavefront.wgsl) it dispatches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// Each lane alone (`main`).
    Lanes,
    /// The row packets, one pixel per lane (`main_rows`).
    Rows,
    /// The row packets, four pixels per lane (`main_quads`).
    Quads,
    /// The row packets in two kernels: the camera rays' hits (`main_hits`), then the rows
    /// where one hit, shaded (`main_shade`, over a queue of them).
    Wavefront,
}

impl Form {
    /// The form for a scene and device: with the row packets or not, four pixels per
    /// lane or the wavefront where those are chosen (quads win).
    pub fn of(packets: bool, quads: bool, wavefront: bool) -> Self {
        match (packets, quads, wavefront) {
            (false, _, _) => Self::Lanes,
            (true, true, _) => Self::Quads,
            (true, false, false) => Self::Rows,
            (true, false, true) => Self::Wavefront,
        }
    }

    /// The entry point of the (first) kernel.
    pub fn entry_point(self) -> &'static str {
        match self {
            Self::Lanes => "main",
            Self::Rows => "main_rows",
            Self::Quads => "main_quads",
            Self::Wavefront => "main_hits",
        }
    }

    /// Whether the row packets' modules are in the source (shared/rows.wgsl).
    pub fn packets(self) -> bool {
        self != Self::Lanes
    }
}

/// The wavefront's second kernel (shared/wavefront.wgsl).
pub const SHADE_ENTRY_POINT: &str = "main_shade";

/// The trace stage's pipelines, with its geometry arrays cut as `split` says, in `form`
/// (the wavefront's second kernel too), its task stack sized to `task_stack` rays
/// ([`size_task_stack`]), from the shaders in `dir` when given. Their bindings come from
/// the source (`shaders/trace.wgsl` and the declarations `split` generates).
pub fn pipelines(
    device: (&wgpu::Device, Option<&wgpu::PipelineCache>),
    constants: &[(&str, f64)],
    (split, task_stack): (&SplitLayout, u32),
    form: Form,
    dir: Option<&ShaderDir>,
) -> Result<(StagePipeline, Option<StagePipeline>), String> {
    let mut module = TRACE_STAGE.parse(&TRACE_STAGE.source_from(split, form.packets(), dir))?;
    size_task_stack(&mut module, task_stack)?;
    let shade = if form == Form::Wavefront {
        Some(StagePipeline::from_module(device, TRACE_STAGE, module.clone(), SHADE_ENTRY_POINT, constants)?)
    } else {
        None
    };
    let first = StagePipeline::from_module(device, TRACE_STAGE, module, form.entry_point(), constants)?;
    Ok((first, shade))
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
