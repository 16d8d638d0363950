//! The strahl command line: the clap definitions of every subcommand, and what each
//! runs. `src/main.rs` calls [`main`] with a [`SetEnv`]; nothing else here is public but
//! [`Cli`], whose `clap::CommandFactory` gives the definition to packagers' tools.
//!
//! Exit status: 0 on success (and for `--help`, `--version`), 1 for errors, usage errors
//! included, except where a subcommand gives 1 another meaning: `strahl diff` exits 1
//! over `--max-rmse` and 2 on errors, `strahl thumbnails` exits with the number of
//! models that failed and 101 on errors before any model.

mod args;
mod assets;
mod bench;
mod diff;
mod docs;
mod merge;
mod models;
mod render;
mod study;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// `strahl thumbnails`' exit status on errors before any model (1 to 100 count failures).
const THUMBNAILS_ERROR: u8 = 101;
/// `strahl diff`'s exit status on errors (1 means "over --max-rmse").
const DIFF_ERROR: u8 = 2;

/// The command line (`strahl --help`).
#[derive(Parser)]
#[command(
    name = "strahl",
    version,
    about = "A GPU compute raytracer (wgpu, WGSL) with a CPU twin"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands.
#[derive(Subcommand)]
enum Command {
    /// Render a scene file to an image (.png, .exr or .hdr).
    Render(Box<render::RenderArgs>),
    /// Reassemble farm tiles or sample shards (film EXRs) into one image.
    Merge(merge::MergeArgs),
    /// Compare two images: RMSE, PSNR, share of pixels over a threshold; exit status 1
    /// when over --max-rmse (2 on errors).
    Diff(diff::DiffArgs),
    /// Measure whole renders: parse, BVH build, pipelines, first and median frame, rays,
    /// Mrays/s, BVH statistics and peak host memory, per scene and backend.
    Bench(bench::BenchArgs),
    /// List the GPU adapters wgpu finds (name, backend, type).
    Info,
    /// Reproduce the report's sampling study (chapter 7): images, contact sheets, sample
    /// positions, error tables (Markdown, JSON) and a convergence plot.
    Study(study::StudyArgs),
    /// Write the scene that `strahl render MODEL` renders (a camera framing the model,
    /// three lights, a ground plane) as a scene file to edit.
    Scene(models::SceneArgs),
    /// Render thumbnails of many models (files or folders of .obj/.ply/.gltf/.glb) in one
    /// process; failures are reported and skipped, the exit status is how many failed.
    Thumbnails(models::ThumbnailArgs),
    /// Open a window that refines the scene progressively; the mouse and keys move the
    /// camera (`C` prints it as a [camera] block), saves reload the scene.
    View(Box<crate::view::ViewArgs>),
    /// Write the project's procedural assets (meshes, textures) into a folder.
    Assets {
        /// The folder (created if missing).
        dir: PathBuf,
    },
    /// Print a shell completion script (e.g. `strahl completions bash > strahl.bash`).
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff), or write one page per command with --dir.
    Man(docs::ManArgs),
}

/// Sets a variable in this process's environment, for a driver to read when the first
/// GPU instance lists its devices. The command line calls it only on its main thread and
/// before it creates any GPU instance (`strahl render`, for `gpu::quick_compile`);
/// the binary supplies it, as setting the environment needs `unsafe` (see `src/main.rs`).
pub type SetEnv = fn(&str, &str);

/// Run the command line of this process and say how it went.
pub fn main(set_env: SetEnv) -> ExitCode {
    env_logger_init();
    if let Err(e) = crate::interrupt::install() {
        eprintln!("warning: interruptions may leave temporary files: {e}");
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    let result = match cli.command {
        Command::Render(args) => render::run(*args, set_env),
        Command::Merge(args) => merge::run(args),
        Command::Diff(args) => return diff::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Info => assets::info(),
        Command::Study(args) => study::run(args),
        Command::Scene(args) => models::scene(args),
        Command::Thumbnails(args) => return models::thumbnails(args),
        Command::Assets { dir } => assets::assets(&dir),
        Command::View(args) => crate::view::run(*args),
        Command::Completions { shell } => docs::completions(shell),
        Command::Man(args) => docs::man(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Print clap's message; help and version exit 0, bad usage 1 as for any bad input
/// (`strahl diff` and `strahl thumbnails`: their error status, as 1 means something else
/// there).
fn usage_error(e: &clap::Error) -> ExitCode {
    let _ = e.print();
    if !e.use_stderr() {
        return ExitCode::SUCCESS;
    }
    let subcommand = std::env::args_os().nth(1);
    ExitCode::from(match subcommand.as_ref().and_then(|s| s.to_str()) {
        Some("diff") => DIFF_ERROR,
        Some("thumbnails") => THUMBNAILS_ERROR,
        _ => 1,
    })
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
