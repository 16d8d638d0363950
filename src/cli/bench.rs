//! `strahl bench`: whole renders timed stage by stage, per scene and backend.

use super::args::{BvhChoice, arg_error, positive_f32};
use crate::bench::{BenchBackend, bench, bench_against};
use crate::bvh::BuildOptions;
use crate::gpu::GpuContext;
use crate::tile::RenderOptions;
use clap::builder::RangedU64ValueParser;
use clap::value_parser;
use std::path::PathBuf;

/// Which backends `strahl bench` measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum BenchBackends {
    /// The GPU path.
    Gpu,
    /// The CPU twin.
    Cpu,
    /// Both, GPU first.
    Both,
}

/// How `strahl bench` builds the BVH (it measures BVH traversal, so not `none`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum BenchBvh {
    /// Binned surface area heuristic.
    Sah,
    /// The report's median split.
    Median,
}

/// `strahl bench`'s flags.
#[derive(clap::Args)]
pub(crate) struct BenchArgs {
    /// Scene files.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    /// Which backends to measure.
    #[arg(long, value_enum, default_value_t = BenchBackends::Both)]
    backend: BenchBackends,
    /// Frames to time after the first, 1 to 1000 (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = value_parser!(u32).range(1..=1000))]
    frames: u32,
    /// Print one JSON object per scene and backend instead of text.
    #[arg(long)]
    json: bool,
    /// Side of the square tiles rendered per dispatch, in pixels (0: chosen by device;
    /// others are clamped to 8 to 4096).
    #[arg(long, default_value_t = 0)]
    tile_size: u32,
    /// How the BVH is built.
    #[arg(long, value_enum, default_value_t = BenchBvh::Sah)]
    bvh: BenchBvh,
    /// Most triangles per BVH leaf, 1 to 15.
    #[arg(long, default_value_t = BuildOptions::default().max_leaf_size,
        value_parser = value_parser!(u32).range(1..=crate::types::PACKED_MAX_LEAF as i64))]
    max_leaf: u32,
    /// SAH bins per axis, 2 to 64.
    #[arg(long, default_value_t = BuildOptions::default().bins,
        value_parser = RangedU64ValueParser::<usize>::new().range(2..=64))]
    bins: usize,
    /// SAH cost of a node visit relative to a triangle test, above 0.
    #[arg(long, default_value_t = BuildOptions::default().traversal_cost, value_parser = positive_f32)]
    traversal_cost: f32,
    /// Also bench the GPU path with the shaders in this directory (laid out like
    /// `shaders/`), frame by frame alternating with the built-in ones, and print the
    /// paired speedup.
    #[arg(long, value_name = "DIR")]
    against_shaders: Option<PathBuf>,
}

/// Run `strahl bench`.
pub(crate) fn run(args: BenchArgs) -> anyhow::Result<()> {
    let backends: Vec<BenchBackend> = match args.backend {
        BenchBackends::Gpu => vec![BenchBackend::Gpu],
        BenchBackends::Cpu => vec![BenchBackend::Cpu],
        BenchBackends::Both => vec![BenchBackend::Gpu, BenchBackend::Cpu],
    };
    let gpu = if backends.contains(&BenchBackend::Gpu) {
        Some(GpuContext::new()?)
    } else {
        None
    };
    let other = match (&args.against_shaders, &gpu) {
        (None, _) => None,
        (Some(_), None) => {
            return Err(arg_error(
                "--against-shaders",
                "needs the GPU backend (--backend gpu or both)",
            )
            .into());
        }
        (Some(dir), Some(_)) => {
            let shaders = crate::gpu::shaders::ShaderDir::load(dir)?;
            Some(GpuContext::open(Some(shaders))?)
        }
    };
    let options = RenderOptions {
        tile_size: if args.tile_size == 0 {
            0
        } else {
            args.tile_size.clamp(8, 4096)
        },
        ..RenderOptions::default()
    };
    let mut accel = match args.bvh {
        BenchBvh::Sah => BvhChoice::Sah,
        BenchBvh::Median => BvhChoice::Median,
    }
    .accel();
    accel.blas.max_leaf_size = args.max_leaf;
    accel.blas.bins = args.bins;
    accel.blas.traversal_cost = args.traversal_cost;
    for scene in &args.scenes {
        for &backend in &backends {
            let rows = match (backend, &gpu, &other) {
                (BenchBackend::Gpu, Some(gpu), Some(other)) => {
                    bench_against(scene, gpu, other, args.frames, &options, &accel)?.to_vec()
                }
                _ => vec![bench(
                    scene,
                    backend,
                    gpu.as_ref(),
                    args.frames,
                    &options,
                    &accel,
                )?],
            };
            for result in rows {
                if args.json {
                    println!("{}", result.json());
                } else {
                    println!("{}", result.text());
                }
            }
        }
    }
    Ok(())
}
