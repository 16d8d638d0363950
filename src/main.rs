//! The strahl command line.

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::bvh::SplitMethod;
use strahl::cpu::Traversal;
use strahl::gpu::{GpuContext, GpuRenderer};
use strahl::output::{self, AtomicFile, Format};
use strahl::render::{self, CpuRenderer, Film, RenderOptions, TileRenderer, Window};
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
    Render(RenderArgs),
    /// List the GPU adapters wgpu finds (name, backend, type).
    Info,
    /// Reproduce the report's sampling study (chapter 7): images, contact sheets, sample
    /// positions, error tables (Markdown, JSON) and a convergence plot.
    Study(StudyArgs),
    /// Write the project's procedural assets (meshes, textures) into a folder.
    Assets {
        /// The folder (created if missing).
        dir: PathBuf,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum BackendChoice {
    /// The GPU, falling back to the CPU with a warning when no adapter exists.
    Auto,
    /// The GPU only.
    Gpu,
    /// The CPU reference path.
    Cpu,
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
}

#[derive(clap::Args)]
struct RenderArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// The output image; the format follows the extension.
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
    /// How the BVH is built.
    #[arg(long, value_enum, default_value_t = BvhChoice::Sah)]
    bvh: BvhChoice,
    /// Side of the square tiles rendered per dispatch, in pixels.
    #[arg(long, default_value_t = RenderOptions::default().tile_size)]
    tile_size: u32,
    /// Most samples per pixel in one dispatch.
    #[arg(long, default_value_t = RenderOptions::default().batch_spp)]
    batch_spp: u32,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

fn main() -> ExitCode {
    quiet_headless_vulkan_layers();
    env_logger_init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render_command(args),
        Command::Info => info_command(),
        Command::Study(args) => study_command(args),
        Command::Assets { dir } => assets_command(&dir),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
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
    let options = strahl::study::StudyOptions {
        seeds: (1..=args.seeds).collect(),
        ..Default::default()
    };
    let gpu = open_gpu(args.backend)?;
    let backend = match &gpu {
        Some(ctx) => render::Backend::Gpu(ctx),
        None => render::Backend::Cpu(Traversal::Bvh),
    };
    let start = std::time::Instant::now();
    let report = strahl::study::run(&scene, backend, &args.output, &options)?;
    print!("{}", strahl::study::markdown(&report, &options));
    println!(
        "\nwrote {} ({:.1} s)",
        args.output.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The GPU for a backend choice: `None` for the CPU (or `auto` without an adapter).
fn open_gpu(choice: BackendChoice) -> anyhow::Result<Option<GpuContext>> {
    Ok(match choice {
        BackendChoice::Cpu => None,
        BackendChoice::Gpu => Some(GpuContext::new()?),
        BackendChoice::Auto => match GpuContext::new() {
            Ok(ctx) => Some(ctx),
            Err(e) => {
                eprintln!("warning: {e}; rendering on the CPU");
                None
            }
        },
    })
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
    let mut scene = Scene::load(&args.scene)?;
    for (flag, value) in [("--width", args.width), ("--height", args.height)] {
        if let Some(v) = value {
            if v == 0 || v > scene::MAX_IMAGE_SIDE {
                return Err(strahl::Error::Argument {
                    flag: flag.into(),
                    message: format!("must be from 1 to {} (got {v})", scene::MAX_IMAGE_SIDE),
                }
                .into());
            }
        }
    }
    let width = args.width.unwrap_or(scene.image.width);
    let height = args.height.unwrap_or(scene.image.height);
    scene::check_image_size(width, height).map_err(|m| strahl::Error::Argument {
        flag: "--width/--height".into(),
        message: m,
    })?;
    scene.image.width = width;
    scene.image.height = height;
    apply_sampling_flags(&args, &mut scene.sampling)?;
    if args.bvh == BvhChoice::None && args.backend != BackendChoice::Cpu {
        anyhow::bail!("--bvh none needs --backend cpu");
    }
    // Fail on an unwritable output before any work.
    let file = AtomicFile::create(&args.output)?;

    let mut accel = AccelOptions::default();
    if args.bvh == BvhChoice::Median {
        accel.blas.method = SplitMethod::Median;
        accel.tlas.method = SplitMethod::Median;
    }
    let buffers = SceneBuffers::build(&scene, &accel)?;
    let frame = render::frame(
        &scene,
        &buffers,
        width,
        height,
        scene.image.max_depth,
        &scene.sampling,
    );
    let options = RenderOptions {
        tile_size: args.tile_size,
        batch_spp: args.batch_spp,
    };
    let traversal = if args.bvh == BvhChoice::None {
        Traversal::BruteForce
    } else {
        Traversal::Bvh
    };

    let gpu = open_gpu(args.backend)?;
    let (mut renderer, options): (Box<dyn TileRenderer + '_>, RenderOptions) = match &gpu {
        Some(ctx) => {
            let (r, o) = GpuRenderer::new(ctx, &buffers, &frame, &options)?;
            (Box::new(r), o)
        }
        None => (
            Box::new(CpuRenderer::new(&buffers, &frame, traversal)),
            options,
        ),
    };
    let image = Window::full(width, height);
    let mut film = Film::new(image);
    let stats = render::render(
        renderer.as_mut(),
        width,
        height,
        &image,
        &scene.sampling,
        0,
        &options,
        &mut |_| {},
        &mut |tile, pixels| {
            film.put(tile, pixels);
            Ok(())
        },
    )?;
    output::write_rgb(file, format, width, height, &film.radiance())
        .with_context(|| format!("writing {}", args.output.display()))?;
    if !args.quiet {
        println!(
            "{}x{}, {} spp, {}: {:.3} s, {:.1} Mrays/s -> {}",
            width,
            height,
            scene.sampling.spp,
            renderer.device_name(),
            stats.seconds,
            stats.mrays_per_second(),
            args.output.display()
        );
    }
    Ok(())
}
