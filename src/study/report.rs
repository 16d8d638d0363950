//! The study's tables and files: the error tables as Markdown and JSON, and writing
//! images and text atomically.

use super::{Measurement, SAMPLERS, StudyOptions, StudyReport};
use crate::error::{Error, Result};
use crate::film::{FilterKind, SamplerKind};
use serde::Serialize;
use std::path::Path;

/// The error tables as Markdown.
pub fn markdown(report: &StudyReport, options: &StudyOptions) -> String {
    let mut s = String::new();
    s += &format!(
        "RMSE (linear RGB in [0, 1]) and PSNR against the reference, averaged over {} seeds; {}x{} pixels.\n\n",
        options.seeds.len(),
        options.width,
        options.height
    );
    for &spp in &options.spp {
        for &radius in &options.radii {
            s += &format!("**{spp} spp, radius {radius}** (RMSE / PSNR dB)\n\n| sampler |");
            for f in FilterKind::ALL {
                s += &format!(" {} |", f.name());
            }
            s += "\n|---|";
            s += &"---:|".repeat(FilterKind::ALL.len());
            s += "\n";
            for sampler in SAMPLERS {
                let row: Vec<String> = FilterKind::ALL
                    .iter()
                    .filter_map(|&f| report.find(sampler, f, radius, spp))
                    .map(|m| format!(" {:.4} / {:.1} |", m.rmse, m.psnr))
                    .collect();
                if !row.is_empty() {
                    s += &format!("| {} |{}\n", sampler.name(), row.concat());
                }
            }
            s += "\n";
        }
    }
    s += "**Convergence** (box filter, radius 0.5): RMSE by samples per pixel\n\n| sampler |";
    for spp in &options.convergence_spp {
        s += &format!(" {spp} |");
    }
    s += " slope |\n|---|";
    s += &"---:|".repeat(options.convergence_spp.len() + 1);
    s += "\n";
    for (sampler, slope) in &report.slopes {
        s += &format!("| {} |", sampler.name());
        for &spp in &options.convergence_spp {
            if let Some(m) = report.find(*sampler, FilterKind::Box, 0.5, spp) {
                s += &format!(" {:.4} |", m.rmse);
            }
        }
        s += &format!(" {slope:.2} |\n");
    }
    s
}

/// `x` rounded to `decimals` decimal places (the precision the tables give).
fn rounded(x: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    (x * scale).round() / scale
}

/// One measurement in `errors.json`.
#[derive(Serialize)]
struct JsonMeasurement {
    sampler: &'static str,
    filter: &'static str,
    radius: f32,
    spp: u32,
    /// To 6 decimals.
    rmse: f64,
    /// To 3 decimals; `null` for identical images (infinite PSNR).
    psnr: f64,
}

impl From<&Measurement> for JsonMeasurement {
    fn from(m: &Measurement) -> Self {
        JsonMeasurement {
            sampler: m.sampler.name(),
            filter: m.filter.name(),
            radius: m.radius,
            spp: m.spp,
            rmse: rounded(m.rmse, 6),
            psnr: rounded(m.psnr, 3),
        }
    }
}

/// The slopes as one object, sampler name to slope (to 4 decimals), in the report's order.
struct JsonSlopes<'a>(&'a [(SamplerKind, f64)]);

impl Serialize for JsonSlopes<'_> {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        serializer.collect_map(self.0.iter().map(|(s, v)| (s.name(), rounded(*v, 4))))
    }
}

/// `errors.json`.
#[derive(Serialize)]
struct JsonReport<'a> {
    comparisons: Vec<JsonMeasurement>,
    convergence: Vec<JsonMeasurement>,
    slopes: JsonSlopes<'a>,
}

/// The measurements as JSON (one object with `comparisons`, `convergence`, `slopes`).
pub fn json(report: &StudyReport) -> String {
    let json = JsonReport {
        comparisons: report.comparisons.iter().map(Into::into).collect(),
        convergence: report.convergence.iter().map(Into::into).collect(),
        slopes: JsonSlopes(&report.slopes),
    };
    serde_json::to_string_pretty(&json).expect("the report serializes") + "\n"
}

/// The file name of a comparison's image, e.g. `4spp_halton_gaussian_r0.5.png`.
pub(super) fn image_name(m: &Measurement) -> String {
    format!(
        "{}spp_{}_{}_r{}.png",
        m.spp,
        m.sampler.name(),
        m.filter.name(),
        m.radius
    )
}

/// Write an 8-bit RGB image as a PNG file (through a temporary file).
pub(super) fn write_png(path: &Path, image: &image::RgbImage) -> Result<()> {
    let mut file = crate::output::AtomicFile::create(path)?;
    let encoder = image::codecs::png::PngEncoder::new(file.writer());
    image::ImageEncoder::write_image(
        encoder,
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| Error::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    file.commit()
}

/// Write a text file (through a temporary file).
pub(super) fn write_text(path: &Path, text: &str) -> Result<()> {
    let mut file = crate::output::AtomicFile::create(path)?;
    std::io::Write::write_all(file.writer(), text.as_bytes()).map_err(|e| Error::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    file.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measurement(sampler: SamplerKind, spp: u32, rmse: f64) -> Measurement {
        Measurement {
            sampler,
            filter: FilterKind::Box,
            radius: 0.5,
            spp,
            rmse,
            psnr: crate::image::psnr(rmse),
        }
    }

    #[test]
    fn json_keeps_the_keys_and_is_valid() {
        let report = StudyReport {
            comparisons: vec![measurement(SamplerKind::Sobol, 4, 0.0)],
            convergence: vec![
                measurement(SamplerKind::Random, 1, 0.123_456_78),
                measurement(SamplerKind::Random, 4, 0.061_728_39),
            ],
            slopes: vec![
                (SamplerKind::Random, -0.5),
                (SamplerKind::Halton, -0.912_345),
            ],
        };
        let text = json(&report);
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        let first = &value["convergence"][0];
        assert_eq!(first["sampler"], "random");
        assert_eq!(first["filter"], "box");
        assert_eq!(first["radius"], 0.5);
        assert_eq!(first["spp"], 1);
        assert_eq!(first["rmse"], 0.123457);
        assert_eq!(first["psnr"], 18.17);
        // Identical images: an infinite PSNR is written as null (JSON has no infinity).
        assert!(value["comparisons"][0]["psnr"].is_null());
        assert_eq!(value["slopes"]["halton"], -0.9123);
        // The slopes keep the report's order.
        assert!(text.find("\"random\": -0.5").unwrap() < text.find("\"halton\"").unwrap());
    }

    #[test]
    fn image_names() {
        let m = measurement(SamplerKind::Halton, 4, 0.1);
        assert_eq!(image_name(&m), "4spp_halton_box_r0.5.png");
    }
}
