//! Running the whole study: measure, then write every image, the figures laid out like
//! the report's, and the error tables.

use super::measure::{measure_all, sampling};
use super::report::{image_name, json, markdown, write_png, write_text};
use super::{Measurement, SAMPLERS, StudyOptions, StudyReport, plot, progress};
use crate::error::{Error, Result};
use crate::film::{FilterKind, SamplerKind, SamplingSettings};
use crate::image::Image;
use crate::render::Backend;
use crate::scene::Scene;
use image::RgbImage;
use std::path::Path;

/// [`run`], showing progress in `mode` over all of the study's renders.
pub fn run_with_progress(
    scene: &Scene,
    backend: Backend,
    dir: &Path,
    options: &StudyOptions,
    mode: crate::progress::ProgressMode,
) -> Result<StudyReport> {
    let total = progress::study_samples(options);
    progress::reporting(mode, total, || run(scene, backend, dir, options))
}

/// Run the whole study and write its files into `dir`: every image, contact sheets laid
/// out like the report's figures, the sample positions figure, the error tables
/// (`errors.md`, `errors.json`) and the convergence plot.
pub fn run(
    scene: &Scene,
    backend: Backend,
    dir: &Path,
    options: &StudyOptions,
) -> Result<StudyReport> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Write {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let (report, reference, images) = measure_all(scene, backend, options, &SAMPLERS, true)?;
    write_png(&dir.join("reference.png"), &reference.to_rgb8())?;
    for (m, image) in &images {
        write_png(&dir.join(image_name(m)), &image.to_rgb8())?;
    }
    let sheets = Sheets {
        options,
        reference: &reference,
        images: &images,
        zoom: (256 / options.width).max(1),
    };
    write_png(&dir.join("sheet_samplers.png"), &sheets.samplers())?;
    write_png(&dir.join("sheet_filters.png"), &sheets.filters())?;
    write_png(&dir.join("samples.png"), &sample_positions(options))?;
    write_png(&dir.join("convergence.png"), &convergence_plot(&report))?;
    write_text(&dir.join("errors.md"), &markdown(&report, options))?;
    write_text(&dir.join("errors.json"), &json(&report))?;
    Ok(report)
}

/// The contact sheets of the comparison renders.
struct Sheets<'a> {
    options: &'a StudyOptions,
    reference: &'a Image,
    images: &'a [(Measurement, Image)],
    /// Magnification of every image on the sheets.
    zoom: u32,
}

impl Sheets<'_> {
    /// The first seed's image of one configuration, captioned with its sampler and PSNR.
    fn get(
        &self,
        sampler: SamplerKind,
        filter: FilterKind,
        radius: f32,
        spp: u32,
    ) -> Option<(RgbImage, String)> {
        self.images
            .iter()
            .find(|(m, _)| {
                m.sampler == sampler && m.filter == filter && m.radius == radius && m.spp == spp
            })
            .map(|(m, i)| {
                (
                    i.to_rgb8(),
                    format!("{} ({:.1} dB)", sampler.name(), m.psnr),
                )
            })
    }

    /// The report's figures 7.2/7.3: samplers across, 1 and 4 spp down, the Gaussian
    /// ("Mitchell" in the report) over the pixel's own region.
    fn samplers(&self) -> RgbImage {
        let mut rows = vec![vec![(self.reference.to_rgb8(), "reference".to_string())]];
        let mut row_labels = vec!["reference".to_string()];
        for &spp in &self.options.spp {
            rows.push(
                SAMPLERS
                    .iter()
                    .filter_map(|&s| self.get(s, FilterKind::Gaussian, 0.5, spp))
                    .collect(),
            );
            row_labels.push(format!("{spp} spp"));
        }
        let col_labels: Vec<String> = SAMPLERS.iter().map(|s| s.name().to_string()).collect();
        plot::contact_sheet(
            "Samplers, Gaussian reconstruction over the pixel (radius 0.5)",
            &row_labels,
            &col_labels,
            &rows,
            self.zoom,
        )
    }

    /// The report's figure 7.4: random sampling at the largest spp, box and Gaussian over
    /// one pixel and over its neighbours too; and the same for every filter.
    fn filters(&self) -> RgbImage {
        let spp = self.options.spp.iter().copied().max().unwrap_or(4);
        let mut rows = Vec::new();
        let mut row_labels = Vec::new();
        for &radius in &self.options.radii {
            rows.push(
                FilterKind::ALL
                    .iter()
                    .filter_map(|&f| {
                        self.get(SamplerKind::Random, f, radius, spp)
                            .map(|(i, _)| (i, f.name().to_string()))
                    })
                    .collect(),
            );
            row_labels.push(format!("radius {radius}"));
        }
        let col_labels: Vec<String> = FilterKind::ALL
            .iter()
            .map(|f| f.name().to_string())
            .collect();
        plot::contact_sheet(
            &format!("Filters, random sampling, {spp} spp"),
            &row_labels,
            &col_labels,
            &rows,
            self.zoom,
        )
    }
}

/// The report's figure 5.5: the positions of one pixel's 16 samples for every sampler
/// (and Halton with the report's bases 2 and 7), with projections on both axes.
fn sample_positions(options: &StudyOptions) -> RgbImage {
    let points = |s: &SamplingSettings| {
        crate::cpu::sampling::pixel_samples(s, 0, 0)
            .iter()
            .map(|p| (p[0], p[1]))
            .collect()
    };
    let mut panels: Vec<(String, Vec<(f32, f32)>)> = SAMPLERS
        .iter()
        .map(|&sampler| {
            let s = sampling(options, sampler, FilterKind::Box, 0.5, 16, 1);
            (sampler.name().to_string(), points(&s))
        })
        .collect();
    let report_halton = SamplingSettings {
        halton_bases: [2, 7],
        ..sampling(options, SamplerKind::Halton, FilterKind::Box, 0.5, 16, 1)
    };
    panels.push(("halton (2, 7)".to_string(), points(&report_halton)));
    plot::sample_positions("Sample positions in one pixel (16 spp)", &panels, 3)
}

/// RMSE against spp for every sampler, on log-log axes, with the fitted slopes.
fn convergence_plot(report: &StudyReport) -> RgbImage {
    let series: Vec<plot::Series> = report
        .slopes
        .iter()
        .enumerate()
        .map(|(k, (sampler, slope))| plot::Series {
            label: format!("{} (slope {slope:.2})", sampler.name()),
            color: plot::PALETTE[k % plot::PALETTE.len()],
            points: report
                .convergence
                .iter()
                .filter(|m| m.sampler == *sampler)
                .map(|m| (m.spp as f64, m.rmse))
                .collect(),
        })
        .collect();
    plot::loglog_plot(
        "RMSE against samples per pixel (box, radius 0.5)",
        "samples per pixel",
        "RMSE",
        &series,
        800,
        560,
    )
}
