//! `strahl diff`: RMSE, PSNR and the share of pixels over a threshold between two
//! images; exit status 1 over `--max-rmse`, 2 on errors (usage errors too).

use super::args::{arg_error, non_negative_f64};
use crate::output::AtomicFile;
use anyhow::Context as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `strahl diff`'s flags.
#[derive(clap::Args)]
pub(crate) struct DiffArgs {
    /// The first image (.png, .exr, .hdr, ...).
    a: PathBuf,
    /// The second image.
    b: PathBuf,
    /// Exit with status 1 when the RMSE (of sRGB values in [0, 1]) is above this (at
    /// least 0).
    #[arg(long, value_parser = non_negative_f64)]
    max_rmse: Option<f64>,
    /// Count pixels whose largest channel difference is above this many 1/255 steps (at
    /// least 0).
    #[arg(long, default_value_t = 2.0, value_parser = non_negative_f64)]
    threshold: f64,
    /// Write an image of the differences (magnified 8x) here.
    #[arg(long)]
    diff_image: Option<PathBuf>,
}

/// Write the differences of `a` and `b`, magnified 8x, by the extension of `path`: EXR
/// and HDR hold them as floats, as render writes.
fn write_difference_image(
    path: &Path,
    a: &crate::diff::Encoded,
    b: &crate::diff::Encoded,
) -> anyhow::Result<()> {
    let image = image::DynamicImage::ImageRgb8(crate::diff::difference_image(a, b, 8.0));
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
    Ok(())
}

/// Compare and print; whether the RMSE is over `--max-rmse`.
fn compare(args: &DiffArgs) -> anyhow::Result<bool> {
    let a = crate::diff::read_encoded(&args.a)?;
    let b = crate::diff::read_encoded(&args.b)?;
    let d = crate::diff::compare(&a, &b, args.threshold / 255.0)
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
        write_difference_image(path, &a, &b)?;
    }
    Ok(args.max_rmse.is_some_and(|m| d.rmse > m))
}

/// Run `strahl diff`.
pub(crate) fn run(args: DiffArgs) -> ExitCode {
    match compare(&args) {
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
