//! `strahl render`: a scene file or a bare model to an image, whole or a farm's share.

use super::args::{BackendChoice, BareArgs, BvhChoice, arg_error, named, positive_f32, progress};
use crate::cpu::Traversal;
use crate::film::{FilterKind, SamplerKind, SamplingSettings};
use crate::job::{self, RenderRequest};
use crate::output::{Aovs, Format};
use crate::progress::ProgressMode;
use crate::scene::{self, MAX_DEPTH, MAX_IMAGE_SIDE, MAX_SPP, Scene};
use crate::tile::{RenderOptions, Window};
use clap::value_parser;

/// Largest `--tile-size`.
const MAX_TILE_SIZE: u32 = 4096;

/// `strahl render`'s flags.
#[derive(clap::Args)]
pub(crate) struct RenderArgs {
    /// The scene file (TOML), or a model (.obj, .ply, .gltf, .glb) to render bare.
    scene: std::path::PathBuf,
    #[command(flatten)]
    bare: BareArgs,
    /// The output image; the format follows the extension (.png, .exr, .hdr).
    #[arg(short, long)]
    output: std::path::PathBuf,
    /// Where to render.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    backend: BackendChoice,
    /// Image width, 1 to 65536 (overrides the scene file).
    #[arg(long, value_parser = value_parser!(u32).range(1..=MAX_IMAGE_SIDE as i64))]
    width: Option<u32>,
    /// Image height, 1 to 65536 (overrides the scene file).
    #[arg(long, value_parser = value_parser!(u32).range(1..=MAX_IMAGE_SIDE as i64))]
    height: Option<u32>,
    /// Bound on the ray tree's depth, 0 to 16 (overrides the scene file).
    #[arg(long, value_parser = value_parser!(u32).range(0..=MAX_DEPTH as i64))]
    max_depth: Option<u32>,
    /// Sampler (overrides the file).
    #[arg(long, value_parser = named(&SamplerKind::NAMES, SamplerKind::from_name))]
    sampler: Option<SamplerKind>,
    /// Samples per pixel, 1 to 65536 (overrides the file).
    #[arg(long, value_parser = value_parser!(u32).range(1..=MAX_SPP as i64))]
    spp: Option<u32>,
    /// Reconstruction filter (overrides the file).
    #[arg(long, value_parser = named(&FilterKind::NAMES, FilterKind::from_name))]
    filter: Option<FilterKind>,
    /// Filter radius in pixels, above 0 and at most 8 (overrides the file).
    #[arg(long, value_parser = radius)]
    radius: Option<f32>,
    /// Standard deviation of the Gaussian filter in pixels, above 0 (overrides the file).
    #[arg(long, value_parser = positive_f32)]
    sigma: Option<f32>,
    /// Seed of the sample pattern (overrides the file).
    #[arg(long)]
    seed: Option<u32>,
    /// Render only the pixels x0 <= x < x1, y0 <= y < y1.
    #[arg(long, value_name = "X0,Y0,X1,Y1")]
    crop: Option<String>,
    /// Render the i-th (from 0) of n horizontal bands, for farms; merge with `strahl merge`.
    #[arg(long, value_name = "I/N")]
    tile: Option<String>,
    /// Start at this sample index (sample shards of several machines use different
    /// offsets); like --tile and --crop, it makes an .exr output a film for `strahl merge`.
    #[arg(long)]
    spp_offset: Option<u32>,
    /// Write an .exr output as a film (weighted sums and weights) for `strahl merge`.
    #[arg(long)]
    film: bool,
    /// Extra outputs: any of depth, normal, albedo (EXR channels, or PNG files beside a PNG).
    #[arg(long, value_name = "LIST")]
    aov: Option<String>,
    /// Render sample passes until this much time is spent (e.g. 30s, 5m), then write.
    #[arg(long, value_name = "DURATION")]
    time_limit: Option<String>,
    /// Progress display: auto (a bar on a terminal), bar, plain (`progress 37% eta 12s`), none.
    #[arg(long, default_value = "auto", value_parser = progress())]
    progress: ProgressMode,
    /// How the BVH is built.
    #[arg(long, value_enum, default_value_t = BvhChoice::Sah)]
    bvh: BvhChoice,
    /// Side of the square tiles rendered per dispatch in pixels, 0 to 4096 (0: 512 on
    /// GPUs and the CPU backend, 2048 on CPU adapters such as lavapipe).
    #[arg(long, default_value_t = 0, value_parser = value_parser!(u32).range(0..=MAX_TILE_SIZE as i64))]
    tile_size: u32,
    /// Most samples per pixel in one dispatch, at least 1.
    #[arg(long, default_value_t = RenderOptions::default().batch_spp, value_parser = value_parser!(u32).range(1..))]
    batch_spp: u32,
    /// Print nothing but errors (no progress, no summary).
    #[arg(short, long)]
    quiet: bool,
}

/// `--radius`: above 0 and at most 8 pixels, as in scene files.
fn radius(s: &str) -> Result<f32, String> {
    scene::check_radius(s.parse().map_err(|e| format!("{e}"))?)
}

/// Apply `--sampler`, `--spp`, `--filter`, `--radius`, `--sigma` and `--seed`.
fn apply_sampling_flags(args: &RenderArgs, s: &mut SamplingSettings) {
    if let Some(sampler) = args.sampler {
        s.sampler = sampler;
        if args.spp.is_none() && s.spp == 1 && s.sampler != SamplerKind::Center {
            s.spp = 16;
        }
    }
    if let Some(spp) = args.spp {
        s.spp = spp;
    }
    if let Some(filter) = args.filter {
        s.filter = filter;
    }
    if let Some(r) = args.radius {
        s.radius = r;
    }
    if let Some(sigma) = args.sigma {
        s.sigma = sigma;
    }
    if let Some(seed) = args.seed {
        s.seed = seed;
    }
}

/// Load the scene file, or set up the bare model.
fn load(args: &RenderArgs) -> anyhow::Result<Scene> {
    Ok(if scene::models::is_model(&args.scene) {
        let options = crate::model::BareOptions {
            width: args.width,
            height: args.height,
            ..args.bare.options()
        };
        crate::model::bare_scene(&args.scene, &options)?
    } else {
        Scene::load(&args.scene)?
    })
}

/// Ask llvmpipe for quick compiles ([`crate::gpu::quick_compile`]) where the job may
/// render on a GPU adapter, is small, has no time limit (which wants the fastest frames)
/// and the user has not set the variable.
fn choose_quick_compile(request: &RenderRequest, set_env: super::SetEnv) {
    use crate::gpu::quick_compile;
    let w = request.window;
    let samples = u64::from(w.width) * u64::from(w.height) * u64::from(request.scene.sampling.spp);
    if request.backend != job::BackendChoice::Cpu
        && request.time_limit.is_none()
        && quick_compile::unset()
        && quick_compile::suits(samples, request.scene.lights.len())
    {
        set_env(quick_compile::VARIABLE, quick_compile::NO_OPT);
    }
}

/// Run `strahl render`.
pub(crate) fn run(args: RenderArgs, set_env: super::SetEnv) -> anyhow::Result<()> {
    let format = Format::from_path(&args.output)?;
    let aovs = match &args.aov {
        Some(list) => Aovs::parse(list).map_err(|m| arg_error("--aov", m))?,
        None => Aovs::default(),
    };
    let time_limit = match &args.time_limit {
        Some(t) => Some(job::parse_duration(t).map_err(|m| arg_error("--time-limit", m))?),
        None => None,
    };
    let load_start = std::time::Instant::now();
    let mut scene = load(&args)?;
    let load_seconds = load_start.elapsed().as_secs_f64();
    let width = args.width.unwrap_or(scene.image.width);
    let height = args.height.unwrap_or(scene.image.height);
    scene::check_image_size(width, height).map_err(|m| arg_error("--width/--height", m))?;
    scene.image.width = width;
    scene.image.height = height;
    if let Some(depth) = args.max_depth {
        scene.image.max_depth = depth;
    }
    apply_sampling_flags(&args, &mut scene.sampling);
    if let Some(w) = crate::film::sampling_warning(&scene.sampling) {
        eprintln!("warning: {w}");
    }
    let window = match (&args.crop, &args.tile) {
        (Some(_), Some(_)) => {
            return Err(arg_error("--crop", "give --crop or --tile, not both").into());
        }
        (Some(c), None) => job::parse_crop(c, width, height).map_err(|m| arg_error("--crop", m))?,
        (None, Some(t)) => job::parse_tile(t, width, height).map_err(|m| arg_error("--tile", m))?,
        (None, None) => Window::full(width, height),
    };
    let spp_offset = args.spp_offset.unwrap_or(0);
    if spp_offset.checked_add(scene.sampling.spp).is_none() {
        return Err(arg_error(
            "--spp-offset",
            "--spp-offset plus --spp must fit in 32 bits",
        )
        .into());
    }
    if args.bvh == BvhChoice::None && args.backend != BackendChoice::Cpu {
        return Err(arg_error("--bvh", "--bvh none needs --backend cpu").into());
    }
    let farm = args.film || args.crop.is_some() || args.tile.is_some() || args.spp_offset.is_some();
    if args.film && format != Format::Exr {
        return Err(arg_error("--film", "film output needs an .exr file").into());
    }
    let request = RenderRequest {
        scene,
        output: args.output.clone(),
        window,
        sample_first: spp_offset,
        aovs,
        film: farm && format == Format::Exr,
        time_limit,
        options: RenderOptions {
            tile_size: args.tile_size,
            batch_spp: args.batch_spp,
        },
        accel: args.bvh.accel(),
        traversal: if args.bvh == BvhChoice::None {
            Traversal::BruteForce
        } else {
            Traversal::Bvh
        },
        backend: args.backend.into(),
        progress: if args.quiet {
            ProgressMode::None
        } else {
            args.progress
        },
    };
    choose_quick_compile(&request, set_env);
    let mut summary = job::run(&request)?;
    summary.load_seconds = load_seconds;
    summary.wall_seconds += load_seconds;
    if !args.quiet {
        println!("{}", summary.line(&request));
    }
    Ok(())
}
