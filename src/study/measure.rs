//! Measuring the study: the reference render, the renders of every configuration, and
//! their errors against the reference.

use super::{Measurement, StudyOptions, StudyReport, progress};
use crate::buffers::AccelOptions;
use crate::error::{Error, Result};
use crate::film::{FilterKind, SamplerKind, SamplingSettings};
use crate::image::{Image, psnr, rmse};
use crate::render::{Backend, render_scene_with_progress};
use crate::tile::RenderOptions;
use crate::scene::Scene;

/// Render a scene at the given size with the given sampling.
fn render(
    scene: &Scene,
    backend: Backend,
    width: u32,
    height: u32,
    sampling: SamplingSettings,
) -> Result<Image> {
    let mut scene = scene.clone();
    scene.image.width = width;
    scene.image.height = height;
    scene.sampling = sampling;
    let options = RenderOptions {
        tile_size: crate::tile::AUTO_TILE,
        batch_spp: 64,
    };
    let (film, _, _) = progress::with(|report| {
        let options = match report {
            // Tiles do not change the image, only how often progress moves.
            Some(_) => RenderOptions {
                tile_size: crate::tile::progress_tile(options.batch_spp),
                ..options
            },
            None => options,
        };
        render_scene_with_progress(
            &scene,
            &AccelOptions::default(),
            backend,
            &options,
            &mut |n| {
                if let Some(r) = report.as_deref_mut() {
                    r.advance(n);
                }
            },
        )
    })?;
    Ok(Image {
        width,
        height,
        pixels: film.radiance(),
    })
}

/// The reference: a large stratified render, box-filtered down to the study's size.
pub fn reference(scene: &Scene, backend: Backend, options: &StudyOptions) -> Result<Image> {
    let k = options.reference_scale.max(1);
    let sampling = SamplingSettings {
        sampler: SamplerKind::Stratified,
        spp: options.reference_spp,
        seed: 0x5eed,
        ..SamplingSettings::default()
    };
    Ok(render(
        scene,
        backend,
        options.width * k,
        options.height * k,
        sampling,
    )?
    .downsample(k))
}

/// The sampling settings of one configuration and seed.
pub(super) fn sampling(
    options: &StudyOptions,
    sampler: SamplerKind,
    filter: FilterKind,
    radius: f32,
    spp: u32,
    seed: u32,
) -> SamplingSettings {
    SamplingSettings {
        sampler,
        spp,
        filter,
        radius,
        sigma: 0.5,
        seed,
        halton_bases: options.halton_bases,
    }
}

/// Measure one configuration: its RMSE averaged over the seeds, and the image of the
/// first seed.
fn measure(
    scene: &Scene,
    backend: Backend,
    options: &StudyOptions,
    reference: &Image,
    (sampler, filter, radius, spp): (SamplerKind, FilterKind, f32, u32),
) -> Result<(Measurement, Image)> {
    let mut first = None;
    let mut total = 0.0;
    for &seed in &options.seeds {
        let image = render(
            scene,
            backend,
            options.width,
            options.height,
            sampling(options, sampler, filter, radius, spp, seed),
        )?;
        total += rmse(&image, reference);
        first.get_or_insert(image);
    }
    let rmse = total / options.seeds.len().max(1) as f64;
    let image = first.ok_or_else(|| Error::Argument {
        flag: "seeds".into(),
        message: "the study needs at least one seed".into(),
    })?;
    Ok((
        Measurement {
            sampler,
            filter,
            radius,
            spp,
            rmse,
            psnr: psnr(rmse),
        },
        image,
    ))
}

/// Least-squares slope of log(y) against log(x).
pub fn loglog_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for &(x, y) in points {
        let (lx, ly) = (x.ln(), y.ln());
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
    }
    (n * sxy - sx * sy) / (n * sxx - sx * sx)
}

/// What [`measure_all`] returns: the report, the reference, and the first seed's image
/// of every comparison.
pub type Measured = (StudyReport, Image, Vec<(Measurement, Image)>);

/// Measure everything without writing files: the comparisons (if `comparisons`) and the
/// convergence of every sampler in `samplers`.
pub fn measure_all(
    scene: &Scene,
    backend: Backend,
    options: &StudyOptions,
    samplers: &[SamplerKind],
    comparisons: bool,
) -> Result<Measured> {
    let reference = reference(scene, backend, options)?;
    let mut images = Vec::new();
    let mut report = StudyReport {
        comparisons: Vec::new(),
        convergence: Vec::new(),
        slopes: Vec::new(),
    };
    if comparisons {
        for &spp in &options.spp {
            for &sampler in samplers {
                for filter in FilterKind::ALL {
                    for &radius in &options.radii {
                        let (m, image) = measure(
                            scene,
                            backend,
                            options,
                            &reference,
                            (sampler, filter, radius, spp),
                        )?;
                        report.comparisons.push(m.clone());
                        images.push((m, image));
                    }
                }
            }
        }
    }
    for &sampler in samplers {
        let mut points = Vec::new();
        for &spp in &options.convergence_spp {
            let (m, _) = measure(
                scene,
                backend,
                options,
                &reference,
                (sampler, FilterKind::Box, 0.5, spp),
            )?;
            points.push((spp as f64, m.rmse));
            report.convergence.push(m);
        }
        report.slopes.push((sampler, loglog_slope(&points)));
    }
    Ok((report, reference, images))
}
