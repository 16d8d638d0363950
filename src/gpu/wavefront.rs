//! The trace stage's wavefront form (shaders/shared/wavefront.wgsl): the camera rays'
//! nearest hits in one kernel (`main_hits`), which queues the rows of 8 lanes where one
//! hit something, then those rows shaded and their ray trees walked in a second
//! (`main_shade`), dispatched indirectly over the queue. Twin: `src/cpu/trace.rs` (the
//! same rays, ray by ray).

use super::pipeline::{StagePipeline, WORKGROUP};

/// Which scenes take the wavefront form (where the row packets trace one pixel per lane).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaveUse {
    /// None: `main_rows` traces them in one kernel.
    None,
    /// Those with a heavy shading block: a bump or normal map, or a ray tree (reflection
    /// or refraction to `max_depth`) over colour textures.
    HeavyShading,
    /// All.
    All,
}

impl WaveUse {
    /// Whether a scene with `features` takes the wavefront form.
    pub fn takes(self, features: &crate::frame::Features) -> bool {
        match self {
            Self::None => false,
            Self::HeavyShading => features.bump || (features.ray_tree && features.textures),
            Self::All => true,
        }
    }
}

/// Bytes of one camera ray's hit in `wave_hits` (16) and `wave_prims` (4).
pub const HIT_BYTES: u64 = 20;

/// Rows of 8 lanes that each workgroup of `main_shade` takes from the queue (`WAVE_ROWS`
/// in the WGSL; checked in the tests).
pub const WAVE_ROWS: u32 = 8;

/// `wave_count` before `main_hits`: no workgroups of `main_shade` yet, one in y and z,
/// no rows queued.
const COUNT_START: [u32; 4] = [0, 1, 1, 0];

/// The widest square trace window whose rows fill at most `max_groups` workgroups of
/// `main_shade` (the device's `max_compute_workgroups_per_dimension`), a multiple of 8.
pub fn max_trace_side(max_groups: u32) -> u32 {
    // A window of (8k)^2 pixels has 8 k^2 rows, k^2 workgroups of WAVE_ROWS.
    (max_groups as f64).sqrt() as u32 * WORKGROUP
}

/// The widest tile the wavefront takes on a device with `limits`, where the filter
/// reaches `reach` pixels past a tile (both sides together), a multiple of 8: its second
/// kernel takes the queued rows of a trace window in one dimension of workgroups.
pub fn widest_tile(limits: &wgpu::Limits, reach: u32) -> u32 {
    let groups = max_trace_side(limits.max_compute_workgroups_per_dimension);
    (groups.saturating_sub(reach) / WORKGROUP * WORKGROUP).max(WORKGROUP)
}

/// The rows of 8 lanes that `main_hits` runs over a trace window of `side` x `side`.
fn rows_of(side: u64) -> u64 {
    side.div_ceil(WORKGROUP as u64).pow(2) * WAVE_ROWS as u64
}

/// The wavefront's working buffers: the hits, the queue of rows, its count and
/// `main_shade`'s indirect dispatch. One element each where the form is off (bindings
/// must not be empty).
pub struct WaveBuffers {
    hits: wgpu::Buffer,
    prims: wgpu::Buffer,
    rows: wgpu::Buffer,
    count: wgpu::Buffer,
    start: wgpu::Buffer,
    args: wgpu::Buffer,
}

impl WaveBuffers {
    /// Buffers for trace windows of up to `side` x `side` pixels and batches of `batch`
    /// samples, where `on`.
    pub fn new(device: &wgpu::Device, side: u64, batch: u32, on: bool) -> Self {
        use wgpu::BufferUsages as U;
        use wgpu::util::DeviceExt;
        let (samples, rows) = if on {
            (side * side * batch as u64, rows_of(side) * 4)
        } else {
            (1, 4)
        };
        let buffer = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        Self {
            hits: buffer("wave hits", samples * 16, U::STORAGE),
            prims: buffer("wave prims", samples * 4, U::STORAGE),
            rows: buffer("wave rows", rows, U::STORAGE),
            count: buffer("wave count", 16, U::STORAGE | U::COPY_SRC | U::COPY_DST),
            start: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("wave count start"),
                contents: bytemuck::cast_slice(&COUNT_START),
                usage: U::COPY_SRC,
            }),
            args: buffer("wave dispatch", 12, U::INDIRECT | U::COPY_DST),
        }
    }

    /// The buffers by the names the trace stage gives them.
    pub fn named(&self) -> [(&'static str, &wgpu::Buffer); 4] {
        [
            ("wave_hits", &self.hits),
            ("wave_prims", &self.prims),
            ("wave_rows", &self.rows),
            ("wave_count", &self.count),
        ]
    }

    /// Record both kernels over a trace window of `size` pixels: `main_hits` (`hits`,
    /// with `hits_group`), then `main_shade` (`shade`, with `shade_group`) over the rows
    /// it queued. The queue's count is copied to a buffer of its own for the indirect
    /// dispatch (a buffer may not be both in one dispatch).
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        (hits, hits_group): (&StagePipeline, &wgpu::BindGroup),
        (shade, shade_group): (&StagePipeline, &wgpu::BindGroup),
        size: [u32; 2],
    ) {
        encoder.copy_buffer_to_buffer(&self.start, 0, &self.count, 0, 16);
        hits.dispatch(encoder, hits_group, size);
        encoder.copy_buffer_to_buffer(&self.count, 0, &self.args, 0, 12);
        shade.dispatch_indirect(encoder, shade_group, &self.args);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hit_takes_hit_bytes_in_the_wgsl() {
        let source = crate::gpu::shaders::TRACE_STAGE.source_from(
            &crate::gpu::split::SplitLayout::unsplit(),
            true,
            None,
        );
        let module = naga::front::wgsl::parse_str(&source).unwrap();
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).unwrap();
        let element = |name: &str| {
            let (_, var) = module
                .global_variables
                .iter()
                .find(|(_, v)| v.name.as_deref() == Some(name))
                .unwrap_or_else(|| panic!("no {name}"));
            match module.types[var.ty].inner {
                naga::TypeInner::Array { base, .. } => layouter[base].size as u64,
                ref other => panic!("{name}: {other:?}"),
            }
        };
        assert_eq!(element("wave_hits") + element("wave_prims"), HIT_BYTES);
    }

    #[test]
    fn the_widest_window_fits_the_dispatch() {
        for groups in [65535, 4096, 100] {
            let side = max_trace_side(groups) as u64;
            assert_eq!(side % 8, 0);
            assert!(rows_of(side) / WAVE_ROWS as u64 <= groups as u64, "{groups}");
            assert!(rows_of(side + 8) / WAVE_ROWS as u64 > groups as u64, "{groups}");
        }
        assert_eq!(max_trace_side(65535), 2040);
    }

    #[test]
    fn tiles_fit_the_dispatch() {
        let limits = wgpu::Limits {
            max_compute_workgroups_per_dimension: 65535,
            ..Default::default()
        };
        assert_eq!(widest_tile(&limits, 0), 2040);
        assert_eq!(widest_tile(&limits, 6), 2032, "the reach, to a multiple of 8");
        let tiny = wgpu::Limits {
            max_compute_workgroups_per_dimension: 3,
            ..limits
        };
        assert_eq!(widest_tile(&tiny, 6), 8, "at least one workgroup");
    }
}
