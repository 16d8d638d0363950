//! The strahl command line.

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;
use strahl::buffers::AccelOptions;
use strahl::bvh::SplitMethod;
use strahl::cpu::Traversal;
use strahl::gpu::GpuContext;
use strahl::job::{self, RenderRequest};
use strahl::output::{Aovs, AtomicFile, Format, ImageWriter, OutputSpec};
use strahl::progress::ProgressMode;
use strahl::render::{self, RenderOptions, Window};
use strahl::scene::{self, Scene};

#[derive(Parser)]
#[command(
    name = "strahl",
    version,
    about = "A GPU compute raytracer (wgpu, WGSL) with a CPU twin"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file to an image (.png, .exr or .hdr).
    Render(Box<RenderArgs>),
    /// Reassemble farm tiles or sample shards (film EXRs) into one image.
    Merge(MergeArgs),
    /// Compare two images: RMSE, PSNR, share of pixels over a threshold; exit status 1
    /// when over --max-rmse (2 on errors).
    Diff(DiffArgs),
    /// Measure whole renders: parse, BVH build, pipelines, first and median frame, rays,
    /// Mrays/s, BVH statistics and peak host memory, per scene and backend.
    Bench(BenchArgs),
    /// List the GPU adapters wgpu finds (name, backend, type).
    Info,
    /// Reproduce the report's sampling study (chapter 7): images, contact sheets, sample
    /// positions, error tables (Markdown, JSON) and a convergence plot.
    Study(StudyArgs),
    /// Write the scene that `strahl render MODEL` renders (a camera framing the model,
    /// three lights, a ground plane) as a scene file to edit.
    Scene(SceneArgs),
    /// Render thumbnails of many models (files or folders of .obj/.ply/.gltf/.glb) in one
    /// process; failures are reported and skipped, the exit status is how many failed.
    Thumbnails(ThumbnailArgs),
    /// Open a window that refines the scene progressively; the mouse and keys move the
    /// camera (`C` prints it as a [camera] block), saves reload the scene.
    View(Box<strahl::view::ViewArgs>),
    /// Write the project's procedural assets (meshes, textures) into a folder.
    Assets {
        /// The folder (created if missing).
        dir: PathBuf,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum BackendChoice {
    /// The GPU, falling back to the CPU with a warning when no adapter exists or it fails.
    Auto,
    /// The GPU only.
    Gpu,
    /// The CPU reference path.
    Cpu,
}

impl From<BackendChoice> for job::BackendChoice {
    fn from(b: BackendChoice) -> Self {
        match b {
            BackendChoice::Auto => job::BackendChoice::Auto,
            BackendChoice::Gpu => job::BackendChoice::Gpu,
            BackendChoice::Cpu => job::BackendChoice::Cpu,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum BvhChoice {
    /// Binned surface area heuristic.
    Sah,
    /// The report's median split.
    Median,
    /// No BVH: every primitive for every ray (CPU only).
    None,
}

#[derive(clap::Args)]
struct StudyArgs {
    /// The scene (default: the built-in scene of fine lines and a textured sphere).
    scene: Option<PathBuf>,
    /// The folder for the results (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    /// Where to render.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    backend: BackendChoice,
    /// Number of seeds each error is averaged over.
    #[arg(long, default_value_t = 4)]
    seeds: u32,
    /// Progress display: auto (a bar on a terminal), bar, plain (`progress 37% eta 12s`), none.
    #[arg(long, default_value = "auto")]
    progress: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum BenchBackends {
    /// The GPU path.
    Gpu,
    /// The CPU twin.
    Cpu,
    /// Both, GPU first.
    Both,
}

#[derive(clap::Args)]
struct BenchArgs {
    /// Scene files.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    /// Which backends to measure.
    #[arg(long, value_enum, default_value_t = BenchBackends::Both)]
    backend: BenchBackends,
    /// Frames to time after the first (the median is reported).
    #[arg(long, default_value_t = 5)]
    frames: u32,
    /// Print one JSON object per scene and backend instead of text.
    #[arg(long)]
    json: bool,
    /// Side of the square tiles rendered per dispatch, in pixels (0: chosen by device).
    #[arg(long, default_value_t = 0)]
    tile_size: u32,
    /// How the BVH is built.
    #[arg(long, value_enum, default_value_t = BvhChoice::Sah)]
    bvh: BvhChoice,
    /// Most triangles per BVH leaf.
    #[arg(long, default_value_t = strahl::bvh::BuildOptions::default().max_leaf_size)]
    max_leaf: u32,
    /// SAH bins per axis.
    #[arg(long, default_value_t = strahl::bvh::BuildOptions::default().bins)]
    bins: usize,
    /// SAH cost of a node visit relative to a triangle test.
    #[arg(long, default_value_t = strahl::bvh::BuildOptions::default().traversal_cost)]
    traversal_cost: f32,
    /// Also bench the GPU path with the shaders in this directory (laid out like
    /// `shaders/`), frame by frame alternating with the built-in ones, and print the
    /// paired speedup.
    #[arg(long, value_name = "DIR")]
    against_shaders: Option<PathBuf>,
}

#[derive(clap::Args)]
struct MergeArgs {
    /// Film EXRs written with --tile, --crop or --spp-offset.
    #[arg(required = true)]
    tiles: Vec<PathBuf>,
    /// The merged image (.exr, .png or .hdr).
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(clap::Args)]
struct DiffArgs {
    /// The first image (.png, .exr, .hdr, ...).
    a: PathBuf,
    /// The second image.
    b: PathBuf,
    /// Exit with status 1 when the RMSE (of sRGB values in [0, 1]) is above this.
    #[arg(long)]
    max_rmse: Option<f64>,
    /// Count pixels whose largest channel difference is above this many 1/255 steps.
    #[arg(long, default_value_t = 2.0)]
    threshold: f64,
    /// Write an image of the differences (magnified 8x) here.
    #[arg(long)]
    diff_image: Option<PathBuf>,
}

/// How a bare model is set up (`render MODEL`, `scene`, `thumbnails`).
#[derive(clap::Args, Clone)]
struct BareArgs {
    /// For a bare model: front, side, top, iso or three-quarter (default: the model's own
    /// glTF camera, else three-quarter).
    #[arg(long)]
    view: Option<String>,
    /// For a bare model: no ground plane.
    #[arg(long)]
    no_ground: bool,
    /// For a bare model: smooth normals where the model has none.
    #[arg(long)]
    smooth: bool,
}

impl BareArgs {
    fn options(&self) -> Result<strahl::model::BareOptions, strahl::Error> {
        use strahl::model::View;
        let view = match &self.view {
            None => None,
            Some(name) => Some(View::from_name(name).ok_or_else(|| {
                arg_error(
                    "--view",
                    format!("unknown view `{name}` (one of {})", View::NAMES.join(", ")),
                )
            })?),
        };
        Ok(strahl::model::BareOptions {
            view,
            ground: !self.no_ground,
            smooth: self.smooth,
            width: None,
            height: None,
        })
    }
}

#[derive(clap::Args)]
struct SceneArgs {
    /// The model (.obj, .ply, .gltf, .glb).
    model: PathBuf,
    /// The scene file to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Image width.
    #[arg(long)]
    width: Option<u32>,
    /// Image height.
    #[arg(long)]
    height: Option<u32>,
    #[command(flatten)]
    bare: BareArgs,
}

#[derive(clap::Args)]
struct ThumbnailArgs {
    /// Model files, or folders of them.
    #[arg(required = true)]
    models: Vec<PathBuf>,
    /// The folder for the PNGs (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    /// Side of each square thumbnail in pixels.
    #[arg(long, default_value_t = 256)]
    size: u32,
    /// Where to render.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    backend: BackendChoice,
    #[command(flatten)]
    bare: BareArgs,
}

#[derive(clap::Args)]
struct RenderArgs {
    /// The scene file (TOML), or a model (.obj, .ply, .gltf, .glb) to render bare.
    scene: PathBuf,
    #[command(flatten)]
    bare: BareArgs,
    /// The output image; the format follows the extension (.png, .exr, .hdr).
    #[arg(short, long)]
    output: PathBuf,
    /// Where to render.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    backend: BackendChoice,
    /// Image width (overrides the scene file).
    #[arg(long)]
    width: Option<u32>,
    /// Image height (overrides the scene file).
    #[arg(long)]
    height: Option<u32>,
    /// Bound on the ray tree's depth (overrides the scene file).
    #[arg(long)]
    max_depth: Option<i64>,
    /// Sampler: center, random, stratified, poisson, halton or sobol (overrides the file).
    #[arg(long)]
    sampler: Option<String>,
    /// Samples per pixel (overrides the file).
    #[arg(long)]
    spp: Option<i64>,
    /// Reconstruction filter: box, triangle, gaussian, mitchell or lanczos (overrides the file).
    #[arg(long)]
    filter: Option<String>,
    /// Filter radius in pixels (overrides the file).
    #[arg(long)]
    radius: Option<f32>,
    /// Standard deviation of the Gaussian filter in pixels (overrides the file).
    #[arg(long)]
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
    #[arg(long, default_value = "auto")]
    progress: String,
    /// How the BVH is built.
    #[arg(long, value_enum, default_value_t = BvhChoice::Sah)]
    bvh: BvhChoice,
    /// Side of the square tiles rendered per dispatch, in pixels (0: 512 on GPUs and the
    /// CPU backend, 2048 on CPU adapters such as lavapipe).
    #[arg(long, default_value_t = 0)]
    tile_size: u32,
    /// Most samples per pixel in one dispatch.
    #[arg(long, default_value_t = RenderOptions::default().batch_spp)]
    batch_spp: u32,
    /// Print nothing but errors (no progress, no summary).
    #[arg(short, long)]
    quiet: bool,
}

fn main() -> ExitCode {
    quiet_headless_vulkan_layers();
    env_logger_init();
    if let Err(e) = strahl::interrupt::install() {
        eprintln!("warning: interruptions may leave temporary files: {e}");
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    let result = match cli.command {
        Command::Render(args) => render_command(*args),
        Command::Merge(args) => merge_command(args),
        Command::Diff(args) => return diff_command(args),
        Command::Bench(args) => bench_command(args),
        Command::Info => info_command(),
        Command::Study(args) => study_command(args),
        Command::Scene(args) => scene_command(args),
        Command::Thumbnails(args) => return thumbnails_command(args),
        Command::Assets { dir } => assets_command(&dir),
        Command::View(args) => strahl::view::run(*args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Print clap's message; help and version exit 0, bad usage 1 as for any bad input (2
/// for `strahl diff`, whose errors exit 2 so that 1 can mean "over --max-rmse").
fn usage_error(e: &clap::Error) -> ExitCode {
    let _ = e.print();
    if !e.use_stderr() {
        return ExitCode::SUCCESS;
    }
    let diff = std::env::args().nth(1).is_some_and(|a| a == "diff");
    ExitCode::from(if diff { 2 } else { 1 })
}

/// On a headless machine (no `XDG_RUNTIME_DIR`), Mesa's implicit device-select Vulkan
/// layer prints "error: XDG_RUNTIME_DIR is invalid" twice while probing for a Wayland
/// compositor; strahl chooses its adapter itself, so the layer is switched off there.
fn quiet_headless_vulkan_layers() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        // SAFETY: called first thing in `main`, before any other thread exists, so no
        // other code can be reading the environment concurrently.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

/// Print warnings (`log::warn!`) to stderr without a logging crate.
fn env_logger_init() {
    struct Stderr;
    impl log::Log for Stderr {
        fn enabled(&self, m: &log::Metadata) -> bool {
            m.level() <= log::Level::Warn && m.target().starts_with("strahl")
        }
        fn log(&self, r: &log::Record) {
            if self.enabled(r.metadata()) {
                eprintln!("warning: {}", r.args());
            }
        }
        fn flush(&self) {}
    }
    static LOGGER: Stderr = Stderr;
    let _ = log::set_logger(&LOGGER).map(|()| log::set_max_level(log::LevelFilter::Warn));
}

fn info_command() -> anyhow::Result<()> {
    let adapters = strahl::gpu::adapters();
    if adapters.is_empty() {
        println!("no GPU adapters found (`--backend cpu` renders on the CPU)");
    }
    for a in adapters {
        println!("{}", strahl::gpu::describe(&a));
    }
    Ok(())
}

fn bench_command(args: BenchArgs) -> anyhow::Result<()> {
    use strahl::bench::{BenchBackend, bench, bench_against};
    if args.frames == 0 || args.frames > 1000 {
        return Err(arg_error(
            "--frames",
            format!("must be from 1 to 1000 (got {})", args.frames),
        )
        .into());
    }
    if args.bvh == BvhChoice::None {
        return Err(arg_error("--bvh", "bench measures BVH traversal; use sah or median").into());
    }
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
            let shaders = strahl::gpu::shaders::ShaderDir::load(dir)?;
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
    let mut accel = AccelOptions::default();
    if args.bvh == BvhChoice::Median {
        accel.blas.method = SplitMethod::Median;
        accel.tlas.method = SplitMethod::Median;
    }
    if !(1..=strahl::types::PACKED_MAX_LEAF).contains(&args.max_leaf) {
        return Err(arg_error(
            "--max-leaf",
            format!("must be from 1 to {}", strahl::types::PACKED_MAX_LEAF),
        )
        .into());
    }
    if !(2..=64).contains(&args.bins) {
        return Err(arg_error("--bins", "must be from 2 to 64").into());
    }
    if !(args.traversal_cost.is_finite() && args.traversal_cost > 0.0) {
        return Err(arg_error("--traversal-cost", "must be positive").into());
    }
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

fn arg_error(flag: &str, message: impl Into<String>) -> strahl::Error {
    strahl::Error::Argument {
        flag: flag.into(),
        message: message.into(),
    }
}

fn merge_command(args: MergeArgs) -> anyhow::Result<()> {
    Format::from_path(&args.output)?;
    let files: Vec<_> = args
        .tiles
        .iter()
        .map(|p| strahl::merge::read_film(p))
        .collect::<Result<_, _>>()?;
    let (width, height, film, aovs) = strahl::merge::merge(&files)?;
    let mut writer = ImageWriter::create(&OutputSpec {
        path: args.output.clone(),
        image: (width, height),
        window: film.window,
        film: false,
        aovs,
        identity: None,
    })?;
    writer.push_film(&film)?;
    writer.finish()?;
    println!(
        "merged {} files into {}x{} -> {}",
        files.len(),
        film.window.width,
        film.window.height,
        args.output.display()
    );
    Ok(())
}

fn diff_command(args: DiffArgs) -> ExitCode {
    let run = || -> anyhow::Result<bool> {
        if !(args.threshold.is_finite() && args.threshold >= 0.0) {
            return Err(arg_error(
                "--threshold",
                format!(
                    "must be a number of 1/255 steps, at least 0 (got {})",
                    args.threshold
                ),
            )
            .into());
        }
        if let Some(m) = args.max_rmse {
            if !(m.is_finite() && m >= 0.0) {
                return Err(
                    arg_error("--max-rmse", format!("must be at least 0 (got {m})")).into(),
                );
            }
        }
        let a = strahl::diff::read_encoded(&args.a)?;
        let b = strahl::diff::read_encoded(&args.b)?;
        let d = strahl::diff::compare(&a, &b, args.threshold / 255.0)
            .map_err(|m| anyhow::anyhow!("{}: {m}", args.b.display()))?;
        println!(
            "rmse {:.6} psnr {:.2} dB max {:.4} over {}/255: {:.4}% ({} of {} pixels)",
            d.rmse,
            d.psnr,
            d.max,
            args.threshold,
            100.0 * d.over as f64 / d.pixels.max(1) as f64,
            d.over,
            d.pixels
        );
        if let Some(path) = &args.diff_image {
            let image = image::DynamicImage::ImageRgb8(strahl::diff::difference_image(&a, &b, 8.0));
            // By extension, as render writes: EXR and HDR hold the differences as floats.
            let (image, format) = match image::ImageFormat::from_path(path) {
                Ok(image::ImageFormat::Png) => (image, image::ImageFormat::Png),
                Ok(f @ (image::ImageFormat::OpenExr | image::ImageFormat::Hdr)) => {
                    (image::DynamicImage::ImageRgb32F(image.to_rgb32f()), f)
                }
                _ => {
                    return Err(arg_error(
                        "--diff-image",
                        format!("{}: use a .png, .exr or .hdr file", path.display()),
                    )
                    .into());
                }
            };
            let mut file = AtomicFile::create(path)?;
            image
                .write_to(file.writer(), format)
                .with_context(|| format!("writing {}", path.display()))?;
            file.commit()?;
        }
        Ok(args.max_rmse.is_some_and(|m| d.rmse > m))
    };
    match run() {
        Ok(false) => ExitCode::SUCCESS,
        Ok(true) => {
            eprintln!("rmse over --max-rmse {}", args.max_rmse.unwrap_or_default());
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn study_command(args: StudyArgs) -> anyhow::Result<()> {
    let scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => strahl::study::default_scene(),
    };
    if args.seeds == 0 || args.seeds > 64 {
        return Err(strahl::Error::Argument {
            flag: "--seeds".into(),
            message: format!("must be from 1 to 64 (got {})", args.seeds),
        }
        .into());
    }
    let progress = ProgressMode::from_name(&args.progress).ok_or_else(|| {
        arg_error(
            "--progress",
            format!(
                "unknown mode `{}` (one of {})",
                args.progress,
                ProgressMode::NAMES.join(", ")
            ),
        )
    })?;
    let options = strahl::study::StudyOptions {
        seeds: (1..=args.seeds).collect(),
        ..Default::default()
    };
    let gpu = job::BackendChoice::from(args.backend).open_gpu()?;
    let backend = match &gpu {
        Some(ctx) => render::Backend::Gpu(ctx),
        None => render::Backend::Cpu(Traversal::Bvh),
    };
    let start = std::time::Instant::now();
    let report =
        strahl::study::run_with_progress(&scene, backend, &args.output, &options, progress)?;
    print!("{}", strahl::study::markdown(&report, &options));
    println!(
        "\nwrote {} ({:.1} s)",
        args.output.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn assets_command(dir: &std::path::Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    for mesh in strahl::assets::meshes() {
        let path = dir.join(mesh.name);
        let mut file = AtomicFile::create(&path)?;
        std::io::Write::write_all(file.writer(), mesh.text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        file.commit()?;
        println!("{} ({} triangles)", path.display(), mesh.triangles);
    }
    for t in strahl::assets::textures() {
        let path = dir.join(t.name);
        let mut file = AtomicFile::create(&path)?;
        let encoder = image::codecs::png::PngEncoder::new(file.writer());
        image::ImageEncoder::write_image(
            encoder,
            &t.rgba,
            t.width,
            t.height,
            image::ExtendedColorType::Rgba8,
        )
        .with_context(|| format!("writing {}", path.display()))?;
        file.commit()?;
        println!("{} ({}x{})", path.display(), t.width, t.height);
    }
    Ok(())
}

/// Apply `--sampler`, `--spp`, `--filter`, `--radius`, `--sigma` and `--seed`.
fn apply_sampling_flags(
    args: &RenderArgs,
    s: &mut strahl::film::SamplingSettings,
) -> Result<(), strahl::Error> {
    use strahl::film::{FilterKind, SamplerKind};
    let arg = |flag: &str, message: String| strahl::Error::Argument {
        flag: flag.into(),
        message,
    };
    if let Some(name) = &args.sampler {
        s.sampler = SamplerKind::from_name(name).ok_or_else(|| {
            arg(
                "--sampler",
                format!(
                    "unknown sampler `{name}` (one of {})",
                    SamplerKind::NAMES.join(", ")
                ),
            )
        })?;
        if args.spp.is_none() && s.spp == 1 && s.sampler != SamplerKind::Center {
            s.spp = 16;
        }
    }
    if let Some(spp) = args.spp {
        s.spp = scene::check_spp(spp).map_err(|m| arg("--spp", m))?;
    }
    if let Some(name) = &args.filter {
        s.filter = FilterKind::from_name(name).ok_or_else(|| {
            arg(
                "--filter",
                format!(
                    "unknown filter `{name}` (one of {})",
                    FilterKind::NAMES.join(", ")
                ),
            )
        })?;
    }
    if let Some(r) = args.radius {
        s.radius = scene::check_radius(r).map_err(|m| arg("--radius", m))?;
    }
    if let Some(sigma) = args.sigma {
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(arg("--sigma", format!("must be positive (got {sigma})")));
        }
        s.sigma = sigma;
    }
    if let Some(seed) = args.seed {
        s.seed = seed;
    }
    Ok(())
}

fn render_command(args: RenderArgs) -> anyhow::Result<()> {
    let format = Format::from_path(&args.output)?;
    for (flag, value) in [("--width", args.width), ("--height", args.height)] {
        if let Some(v) = value {
            if v == 0 || v > scene::MAX_IMAGE_SIDE {
                return Err(arg_error(
                    flag,
                    format!("must be from 1 to {} (got {v})", scene::MAX_IMAGE_SIDE),
                )
                .into());
            }
        }
    }
    let progress = ProgressMode::from_name(&args.progress).ok_or_else(|| {
        arg_error(
            "--progress",
            format!(
                "unknown mode `{}` (one of {})",
                args.progress,
                ProgressMode::NAMES.join(", ")
            ),
        )
    })?;
    let aovs = match &args.aov {
        Some(list) => Aovs::parse(list).map_err(|m| arg_error("--aov", m))?,
        None => Aovs::default(),
    };
    let time_limit = match &args.time_limit {
        Some(t) => Some(job::parse_duration(t).map_err(|m| arg_error("--time-limit", m))?),
        None => None,
    };
    if args.tile_size > 4096 {
        return Err(arg_error(
            "--tile-size",
            format!(
                "must be from 1 to 4096, or 0 for the device's choice (got {})",
                args.tile_size
            ),
        )
        .into());
    }
    if args.batch_spp == 0 {
        return Err(arg_error("--batch-spp", "must be at least 1").into());
    }
    let load_start = std::time::Instant::now();
    let mut scene = if scene::models::is_model(&args.scene) {
        let options = strahl::model::BareOptions {
            width: args.width,
            height: args.height,
            ..args.bare.options()?
        };
        strahl::model::bare_scene(&args.scene, &options)?
    } else {
        Scene::load(&args.scene)?
    };
    let load_seconds = load_start.elapsed().as_secs_f64();
    let width = args.width.unwrap_or(scene.image.width);
    let height = args.height.unwrap_or(scene.image.height);
    scene::check_image_size(width, height).map_err(|m| arg_error("--width/--height", m))?;
    scene.image.width = width;
    scene.image.height = height;
    if let Some(depth) = args.max_depth {
        if !(0..=scene::MAX_DEPTH as i64).contains(&depth) {
            return Err(arg_error(
                "--max-depth",
                format!("must be from 0 to {} (got {depth})", scene::MAX_DEPTH),
            )
            .into());
        }
        scene.image.max_depth = depth as u32;
    }
    apply_sampling_flags(&args, &mut scene.sampling)?;
    if let Some(w) = strahl::film::sampling_warning(&scene.sampling) {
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
    let mut accel = AccelOptions::default();
    if args.bvh == BvhChoice::Median {
        accel.blas.method = SplitMethod::Median;
        accel.tlas.method = SplitMethod::Median;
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
        accel,
        traversal: if args.bvh == BvhChoice::None {
            Traversal::BruteForce
        } else {
            Traversal::Bvh
        },
        backend: args.backend.into(),
        progress: if args.quiet {
            ProgressMode::None
        } else {
            progress
        },
    };
    let mut summary = job::run(&request)?;
    summary.load_seconds = load_seconds;
    summary.wall_seconds += load_seconds;
    if !args.quiet {
        println!("{}", summary.line(&request));
    }
    Ok(())
}

fn scene_command(args: SceneArgs) -> anyhow::Result<()> {
    let options = strahl::model::BareOptions {
        width: args.width,
        height: args.height,
        ..args.bare.options()?
    };
    if !scene::models::is_model(&args.model) {
        return Err(strahl::Error::Argument {
            flag: "MODEL".into(),
            message: format!(
                "{} is not a model (.obj, .ply, .gltf or .glb)",
                args.model.display()
            ),
        }
        .into());
    }
    let text = strahl::model::scene_file_text(&args.model, &args.output, &options)?;
    let mut file = AtomicFile::create(&args.output)?;
    std::io::Write::write_all(file.writer(), text.as_bytes())
        .with_context(|| format!("writing {}", args.output.display()))?;
    file.commit()?;
    println!("wrote {}", args.output.display());
    Ok(())
}

fn thumbnails_command(args: ThumbnailArgs) -> ExitCode {
    let run = || -> anyhow::Result<strahl::thumbnails::Report> {
        if !(1..=4096).contains(&args.size) {
            return Err(arg_error(
                "--size",
                format!("must be from 1 to 4096 (got {})", args.size),
            )
            .into());
        }
        let options = args.bare.options()?;
        let models = strahl::thumbnails::expand(&args.models)?;
        let gpu = job::BackendChoice::from(args.backend).open_gpu()?;
        let backend = match &gpu {
            Some(ctx) => render::Backend::Gpu(ctx),
            None => render::Backend::Cpu(Traversal::Bvh),
        };
        let mut on_done = |model: &std::path::Path, r: Result<&std::path::Path, &str>| match r {
            Ok(out) => println!("{} -> {}", model.display(), out.display()),
            Err(e) => eprintln!("error: {e} (skipped)"),
        };
        Ok(strahl::thumbnails::render_all(
            &models,
            &args.output,
            args.size,
            &options,
            backend,
            &mut on_done,
        )?)
    };
    match run() {
        Ok(report) => {
            println!("{}", report.line(&args.output));
            // The exit status counts the failures (at most 100; 101 and up stay free).
            ExitCode::from(report.failed.len().min(100) as u8)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(101)
        }
    }
}
