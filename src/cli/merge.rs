//! `strahl merge`: farm tiles or sample shards (film EXRs) into one image.

use crate::output::{Format, ImageWriter, OutputSpec};
use std::path::PathBuf;

/// `strahl merge`'s flags.
#[derive(clap::Args)]
pub(crate) struct MergeArgs {
    /// Film EXRs written with --tile, --crop or --spp-offset.
    #[arg(required = true)]
    tiles: Vec<PathBuf>,
    /// The merged image (.exr, .png or .hdr).
    #[arg(short, long)]
    output: PathBuf,
}

/// Run `strahl merge`.
pub(crate) fn run(args: MergeArgs) -> anyhow::Result<()> {
    Format::from_path(&args.output)?;
    let files: Vec<_> = args
        .tiles
        .iter()
        .map(|p| crate::merge::read_film(p))
        .collect::<Result<_, _>>()?;
    let (width, height, film, aovs) = crate::merge::merge(&files)?;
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
