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
    /// Also bench the GPU path with one of its device-chosen forms set as given
    /// (`wavefront=0|1`, `instance-lists=0|1`, `geometry-textures=0|1`,
    /// `flat-quads=0|1`), frame by frame alternating with the default, and print the
    /// paired speedup; with `--against-shaders`, applied to that context.
    #[arg(long, value_name = "NAME=0|1", value_parser = parse_switch)]
    against_switch: Option<(Switch, bool)>,
}

/// A form of the GPU path that `--against-switch` sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Switch {
    Wavefront,
    InstanceLists,
    GeometryTextures,
    FlatQuads,
}

/// Parse `--against-switch NAME=0|1`.
fn parse_switch(s: &str) -> std::result::Result<(Switch, bool), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}` is not NAME=0|1"))?;
    let switch = match name.trim() {
        "wavefront" => Switch::Wavefront,
        "instance-lists" => Switch::InstanceLists,
        "geometry-textures" => Switch::GeometryTextures,
        "flat-quads" => Switch::FlatQuads,
        other => {
            return Err(format!(
                "unknown switch `{other}` (use wavefront, instance-lists, geometry-textures or flat-quads)"
            ));
        }
    };
    match value.trim() {
        "0" => Ok((switch, false)),
        "1" => Ok((switch, true)),
        v => Err(format!("`{v}` is not 0 or 1")),
    }
}

/// `ctx` with `switch` set to `on`.
fn switched(ctx: GpuContext, (switch, on): (Switch, bool)) -> GpuContext {
    match switch {
        Switch::Wavefront => ctx.with_wavefront(on),
        Switch::InstanceLists => ctx.with_instance_lists(on),
        Switch::GeometryTextures => ctx.with_geometry_textures(on),
        Switch::FlatQuads => ctx.with_flat_quads(on),
    }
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
    let paired = args.against_shaders.is_some() || args.against_switch.is_some();
    let other = match (paired, &gpu) {
        (false, _) => None,
        (true, None) => {
            let flag = if args.against_shaders.is_some() {
                "--against-shaders"
            } else {
                "--against-switch"
            };
            return Err(arg_error(flag, "needs the GPU backend (--backend gpu or both)").into());
        }
        (true, Some(_)) => {
            let shaders = match &args.against_shaders {
                Some(dir) => Some(crate::gpu::shaders::ShaderDir::load(dir)?),
                None => crate::gpu::shaders::ShaderDir::from_env()?,
            };
            let ctx = GpuContext::open(shaders)?;
            Some(match args.against_switch {
                Some(s) => switched(ctx, s),
                None => ctx,
            })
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
