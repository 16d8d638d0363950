//! `strahl scene` and `strahl thumbnails`: bare models framed by a camera, three lights
//! and a ground plane, written as a scene file or rendered many at a time.

use super::args::{BackendChoice, BareArgs};
use crate::cpu::Traversal;
use crate::output::AtomicFile;
use crate::render;
use anyhow::Context as _;
use clap::value_parser;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `strahl scene`'s flags.
#[derive(clap::Args)]
pub(crate) struct SceneArgs {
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

/// `strahl thumbnails`' flags.
#[derive(clap::Args)]
pub(crate) struct ThumbnailArgs {
    /// Model files, or folders of them.
    #[arg(required = true)]
    models: Vec<PathBuf>,
    /// The folder for the PNGs (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    /// Side of each square thumbnail in pixels, 1 to 4096.
    #[arg(long, default_value_t = 256, value_parser = value_parser!(u32).range(1..=4096))]
    size: u32,
    /// Where to render.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    backend: BackendChoice,
    #[command(flatten)]
    bare: BareArgs,
}

/// Run `strahl scene`.
pub(crate) fn scene(args: SceneArgs) -> anyhow::Result<()> {
    let options = crate::model::BareOptions {
        width: args.width,
        height: args.height,
        ..args.bare.options()
    };
    if !crate::scene::models::is_model(&args.model) {
        return Err(crate::Error::Argument {
            flag: "MODEL".into(),
            message: format!(
                "{} is not a model (.obj, .ply, .gltf or .glb)",
                args.model.display()
            ),
        }
        .into());
    }
    let text = crate::model::scene_file_text(&args.model, &args.output, &options)?;
    let mut file = AtomicFile::create(&args.output)?;
    std::io::Write::write_all(file.writer(), text.as_bytes())
        .with_context(|| format!("writing {}", args.output.display()))?;
    file.commit()?;
    println!("wrote {}", args.output.display());
    Ok(())
}

/// Render every model; the report of what failed.
fn render_all(args: &ThumbnailArgs) -> anyhow::Result<crate::thumbnails::Report> {
    let options = args.bare.options();
    let models = crate::thumbnails::expand(&args.models)?;
    let gpu = crate::job::BackendChoice::from(args.backend).open_gpu()?;
    let backend = match &gpu {
        Some(ctx) => render::Backend::Gpu(ctx),
        None => render::Backend::Cpu(Traversal::Bvh),
    };
    let mut on_done = |model: &Path, r: Result<&Path, &str>| match r {
        Ok(out) => println!("{} -> {}", model.display(), out.display()),
        Err(e) => eprintln!("error: {e} (skipped)"),
    };
    Ok(crate::thumbnails::render_all(
        &models,
        &args.output,
        args.size,
        &options,
        backend,
        &mut on_done,
    )?)
}

/// Run `strahl thumbnails`: the exit status counts the failures (at most 100), 101 for
/// errors before any model.
pub(crate) fn thumbnails(args: ThumbnailArgs) -> ExitCode {
    match render_all(&args) {
        Ok(report) => {
            println!("{}", report.line(&args.output));
            ExitCode::from(report.failed.len().min(100) as u8)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(super::THUMBNAILS_ERROR)
        }
    }
}
