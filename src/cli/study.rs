//! `strahl study`: the report's sampling study (chapter 7).

use super::args::{BackendChoice, progress};
use crate::cpu::Traversal;
use crate::progress::ProgressMode;
use crate::render;
use crate::scene::Scene;
use clap::value_parser;
use std::path::PathBuf;

/// `strahl study`'s flags.
#[derive(clap::Args)]
pub(crate) struct StudyArgs {
    /// The scene (default: the built-in scene of fine lines and a textured sphere).
    scene: Option<PathBuf>,
    /// The folder for the results (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    /// Where to render.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    backend: BackendChoice,
    /// Number of seeds each error is averaged over, 1 to 64.
    #[arg(long, default_value_t = 4, value_parser = value_parser!(u32).range(1..=64))]
    seeds: u32,
    /// Progress display: auto (a bar on a terminal), bar, plain (`progress 37% eta 12s`), none.
    #[arg(long, default_value = "auto", value_parser = progress())]
    progress: ProgressMode,
}

/// Run `strahl study`.
pub(crate) fn run(args: StudyArgs) -> anyhow::Result<()> {
    let scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => crate::study::default_scene(),
    };
    let options = crate::study::StudyOptions {
        seeds: (1..=args.seeds).collect(),
        ..Default::default()
    };
    let gpu = crate::job::BackendChoice::from(args.backend).open_gpu()?;
    let backend = match &gpu {
        Some(ctx) => render::Backend::Gpu(ctx),
        None => render::Backend::Cpu(Traversal::Bvh),
    };
    let start = std::time::Instant::now();
    let report =
        crate::study::run_with_progress(&scene, backend, &args.output, &options, args.progress)?;
    print!("{}", crate::study::markdown(&report, &options));
    println!(
        "\nwrote {} ({:.1} s)",
        args.output.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
