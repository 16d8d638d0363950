//! The report's sampling study (chapter 7), as a command: render a reference, then the
//! low-resolution renders of every sampler and filter, and measure how well each
//! reconstructs the reference.

pub mod plot;
pub mod progress;

use crate::buffers::AccelOptions;
use crate::error::{Error, Result};
use crate::film::{FilterKind, SamplerKind, SamplingSettings};
use crate::render::{Backend, RenderOptions, render_scene_with_progress};
use crate::scene::{
    Camera, ImageSettings, Light, Material, MaterialDesc, Mesh, Scene, SceneObject, Shape, Texture,
};
use glam::{Mat4, Vec2, Vec3};
use std::path::Path;

/// The samplers the study compares (the report's four, and Sobol).
pub const SAMPLERS: [SamplerKind; 5] = [
    SamplerKind::Random,
    SamplerKind::Stratified,
    SamplerKind::Poisson,
    SamplerKind::Halton,
    SamplerKind::Sobol,
];

/// Settings of a study run.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyOptions {
    /// Size of the low-resolution renders.
    pub width: u32,
    /// Height of the low-resolution renders.
    pub height: u32,
    /// The reference is rendered this many times larger in each direction, then
    /// box-filtered down.
    pub reference_scale: u32,
    /// Stratified samples per pixel of the large reference render.
    pub reference_spp: u32,
    /// Samples per pixel of the report's comparison renders.
    pub spp: Vec<u32>,
    /// Filter radii of the comparison renders.
    pub radii: Vec<f32>,
    /// Samples per pixel of the convergence measurement (box filter, radius 0.5).
    pub convergence_spp: Vec<u32>,
    /// Seeds every error is averaged over.
    pub seeds: Vec<u32>,
    /// Bases of the Halton sampler.
    pub halton_bases: [u32; 2],
}

impl Default for StudyOptions {
    fn default() -> Self {
        Self {
            width: 64,
            height: 48,
            reference_scale: 10,
            reference_spp: 16,
            spp: vec![1, 4],
            radii: vec![0.5, 1.5],
            convergence_spp: vec![1, 2, 4, 8, 16, 32, 64, 128, 256],
            seeds: vec![1, 2, 3, 4],
            halton_bases: [2, 3],
        }
    }
}

/// One measured configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// The sampler.
    pub sampler: SamplerKind,
    /// The filter.
    pub filter: FilterKind,
    /// The filter radius.
    pub radius: f32,
    /// Samples per pixel.
    pub spp: u32,
    /// Root mean square error against the reference (linear RGB in [0, 1]), averaged
    /// over the seeds.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB (peak 1) of the average RMSE.
    pub psnr: f64,
}

/// What a study found.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyReport {
    /// The report's comparisons: every sampler, filter, radius and spp of the options.
    pub comparisons: Vec<Measurement>,
    /// Error against spp per sampler (box filter, radius 0.5).
    pub convergence: Vec<Measurement>,
    /// Slope of log(RMSE) against log(spp) per sampler (least squares).
    pub slopes: Vec<(SamplerKind, f64)>,
}

impl StudyReport {
    /// The measurement of one configuration.
    pub fn find(
        &self,
        sampler: SamplerKind,
        filter: FilterKind,
        radius: f32,
        spp: u32,
    ) -> Option<&Measurement> {
        self.comparisons.iter().chain(&self.convergence).find(|m| {
            m.sampler == sampler && m.filter == filter && m.radius == radius && m.spp == spp
        })
    }

    /// The convergence slope of a sampler.
    pub fn slope(&self, sampler: SamplerKind) -> Option<f64> {
        self.slopes
            .iter()
            .find(|(s, _)| *s == sampler)
            .map(|(_, v)| *v)
    }
}

/// The study's default scene: fine horizontal lines, finer towards the bottom, on a dark
/// wall, and a checker-textured sphere, where aliasing shows.
pub fn default_scene() -> Scene {
    let checker = crate::assets::checker();
    let texture = Texture::from_rgba8(
        "checker (generated)".into(),
        checker.width,
        checker.height,
        &checker.rgba,
        true,
    );
    let material = |name: &str, desc: MaterialDesc, texture: Option<usize>| Material {
        name: name.into(),
        desc,
        texture,
        bump: None,
        normal_map: None,
    };
    let matte = |c: f32| MaterialDesc {
        ambient: Vec3::splat(c),
        diffuse: Vec3::splat(c),
        ..MaterialDesc::default()
    };
    let materials = vec![
        material("wall", matte(0.08), None),
        material("line", matte(0.9), None),
        material(
            "globe",
            MaterialDesc {
                ambient: Vec3::ONE,
                diffuse: Vec3::ONE,
                specular: Vec3::splat(0.2),
                shininess: 30.0,
                uv_scale: Vec2::new(3.0, 2.0),
                ..MaterialDesc::default()
            },
            Some(0),
        ),
    ];
    let quad = |corner: Vec3, u: Vec3, v: Vec3, material: u32| SceneObject {
        shape: Shape::Quad,
        object_to_world: Mat4::from_cols(
            u.extend(0.0),
            v.extend(0.0),
            u.cross(v).normalize().extend(0.0),
            corner.extend(1.0),
        ),
        material: Some(material),
        line: 0,
    };
    let mut objects = vec![quad(
        Vec3::new(-4.0, -3.0, -0.1),
        Vec3::new(8.0, 0.0, 0.0),
        Vec3::new(0.0, 6.0, 0.0),
        0,
    )];
    // 32 lines, each spacing 0.88 of the one above: from about 5 pixels to a fifth of one.
    let (mut y, mut spacing) = (2.4f32, 0.55f32);
    for _ in 0..32 {
        objects.push(quad(
            Vec3::new(-3.6, y - spacing * 0.5, 0.0),
            Vec3::new(3.4, 0.0, 0.0),
            Vec3::new(0.0, spacing * 0.5, 0.0),
            1,
        ));
        y -= spacing;
        spacing *= 0.88;
    }
    objects.push(SceneObject {
        shape: Shape::Sphere,
        object_to_world: Mat4::from_translation(Vec3::new(1.7, 0.0, 0.3))
            * Mat4::from_rotation_x(0.4)
            * Mat4::from_scale(Vec3::splat(1.35)),
        material: Some(2),
        line: 0,
    });
    Scene {
        path: "study (built in)".into(),
        image: ImageSettings {
            width: 64,
            height: 48,
            background: Vec3::ZERO,
            ambient: Vec3::splat(0.25),
            max_depth: 0,
            // The study compares samplers on the unfiltered texture (as it always has).
            texture_filter: crate::scene::TextureFilter::Bilinear,
        },
        camera: Camera {
            position: Vec3::new(0.0, 0.0, 10.0),
            forward: -Vec3::Z,
            up: Vec3::Y,
            fov: 30.0,
        },
        sampling: SamplingSettings::default(),
        materials,
        textures: vec![texture],
        lights: vec![Light::Directional {
            direction: Vec3::new(-0.3, -0.4, -1.0).normalize(),
            color: Vec3::splat(0.8),
        }],
        world_mesh: Mesh::default(),
        meshes: Vec::new(),
        objects,
    }
}

/// A linear RGB image.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Row-major linear RGB.
    pub pixels: Vec<[f32; 3]>,
}

impl LinearImage {
    /// The image as 8-bit sRGB.
    pub fn to_rgb8(&self) -> image::RgbImage {
        image::RgbImage::from_raw(
            self.width,
            self.height,
            crate::output::to_srgb8(&self.pixels),
        )
        .expect("sizes match")
    }

    /// Average `k` x `k` blocks (a box filter down to 1/k the size).
    pub fn downsample(&self, k: u32) -> LinearImage {
        let (w, h) = (self.width / k, self.height / k);
        let mut pixels = vec![[0.0f32; 3]; (w * h) as usize];
        for y in 0..h * k {
            for x in 0..w * k {
                let p = self.pixels[(y * self.width + x) as usize];
                let q = &mut pixels[((y / k) * w + x / k) as usize];
                for c in 0..3 {
                    q[c] += p[c];
                }
            }
        }
        let n = (k * k) as f32;
        for p in &mut pixels {
            for c in p.iter_mut() {
                *c /= n;
            }
        }
        LinearImage {
            width: w,
            height: h,
            pixels,
        }
    }
}

/// Root mean square error between two images, on linear values clamped to [0, 1].
pub fn rmse(a: &LinearImage, b: &LinearImage) -> f64 {
    let sum: f64 = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .flat_map(|(p, q)| {
            (0..3).map(move |c| (p[c].clamp(0.0, 1.0) as f64 - q[c].clamp(0.0, 1.0) as f64).powi(2))
        })
        .sum();
    (sum / (a.pixels.len() * 3) as f64).sqrt()
}

/// PSNR in dB of an RMSE with peak 1.
pub fn psnr(rmse: f64) -> f64 {
    if rmse == 0.0 {
        f64::INFINITY
    } else {
        -20.0 * rmse.log10()
    }
}

/// Render a scene at its size with the given sampling.
fn render(
    scene: &Scene,
    backend: Backend,
    width: u32,
    height: u32,
    sampling: SamplingSettings,
) -> Result<LinearImage> {
    let mut scene = scene.clone();
    scene.image.width = width;
    scene.image.height = height;
    scene.sampling = sampling;
    let options = RenderOptions {
        tile_size: crate::render::AUTO_TILE,
        batch_spp: 64,
    };
    let (film, _, _) = progress::with(|report| {
        let options = match report {
            // Tiles do not change the image, only how often progress moves.
            Some(_) => RenderOptions {
                tile_size: crate::render::progress_tile(options.batch_spp),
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
    Ok(LinearImage {
        width,
        height,
        pixels: film.radiance(),
    })
}

/// The reference: a large stratified render, box-filtered down to the study's size.
pub fn reference(scene: &Scene, backend: Backend, options: &StudyOptions) -> Result<LinearImage> {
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

fn sampling(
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
    reference: &LinearImage,
    (sampler, filter, radius, spp): (SamplerKind, FilterKind, f32, u32),
) -> Result<(Measurement, LinearImage)> {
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
pub type Measured = (StudyReport, LinearImage, Vec<(Measurement, LinearImage)>);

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

fn write_png(path: &Path, image: &image::RgbImage) -> Result<()> {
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

fn write_text(path: &Path, text: &str) -> Result<()> {
    let mut file = crate::output::AtomicFile::create(path)?;
    std::io::Write::write_all(file.writer(), text.as_bytes()).map_err(|e| Error::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    file.commit()
}

fn image_name(m: &Measurement) -> String {
    format!(
        "{}spp_{}_{}_r{}.png",
        m.spp,
        m.sampler.name(),
        m.filter.name(),
        m.radius
    )
}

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

/// The measurements as JSON (one object with `comparisons`, `convergence`, `slopes`).
pub fn json(report: &StudyReport) -> String {
    let item = |m: &Measurement| {
        format!(
            "{{\"sampler\":\"{}\",\"filter\":\"{}\",\"radius\":{},\"spp\":{},\"rmse\":{:.6},\"psnr\":{:.3}}}",
            m.sampler.name(),
            m.filter.name(),
            m.radius,
            m.spp,
            m.rmse,
            m.psnr
        )
    };
    let list = |ms: &[Measurement]| ms.iter().map(item).collect::<Vec<_>>().join(",\n    ");
    let slopes = report
        .slopes
        .iter()
        .map(|(s, v)| format!("\"{}\":{v:.4}", s.name()))
        .collect::<Vec<_>>()
        .join(",");
    format!(
        "{{\n  \"comparisons\": [\n    {}\n  ],\n  \"convergence\": [\n    {}\n  ],\n  \"slopes\": {{{slopes}}}\n}}\n",
        list(&report.comparisons),
        list(&report.convergence)
    )
}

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
    let get = |sampler, filter, radius, spp| {
        images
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
    };
    // The report's figures 7.2/7.3: samplers across, 1 and 4 spp down, the Gaussian
    // ("Mitchell" in the report) over the pixel's own region.
    let zoom = (256 / options.width).max(1);
    let mut rows = vec![vec![(reference.to_rgb8(), "reference".to_string())]];
    let mut row_labels = vec!["reference".to_string()];
    for &spp in &options.spp {
        rows.push(
            SAMPLERS
                .iter()
                .filter_map(|&s| get(s, FilterKind::Gaussian, 0.5, spp))
                .collect(),
        );
        row_labels.push(format!("{spp} spp"));
    }
    let col_labels: Vec<String> = SAMPLERS.iter().map(|s| s.name().to_string()).collect();
    write_png(
        &dir.join("sheet_samplers.png"),
        &plot::contact_sheet(
            "Samplers, Gaussian reconstruction over the pixel (radius 0.5)",
            &row_labels,
            &col_labels,
            &rows,
            zoom,
        ),
    )?;
    // The report's figure 7.4: 4 spp random, box and Gaussian over one pixel and over its
    // neighbours too; and the same for every filter.
    let spp = options.spp.iter().copied().max().unwrap_or(4);
    let mut rows = Vec::new();
    let mut row_labels = Vec::new();
    for &radius in &options.radii {
        rows.push(
            FilterKind::ALL
                .iter()
                .filter_map(|&f| {
                    get(SamplerKind::Random, f, radius, spp).map(|(i, _)| (i, f.name().to_string()))
                })
                .collect(),
        );
        row_labels.push(format!("radius {radius}"));
    }
    let col_labels: Vec<String> = FilterKind::ALL
        .iter()
        .map(|f| f.name().to_string())
        .collect();
    write_png(
        &dir.join("sheet_filters.png"),
        &plot::contact_sheet(
            &format!("Filters, random sampling, {spp} spp"),
            &row_labels,
            &col_labels,
            &rows,
            zoom,
        ),
    )?;
    // Figure 5.5: the positions of one pixel's samples, with projections on both axes.
    let mut panels = Vec::new();
    for sampler in SAMPLERS {
        let s = sampling(options, sampler, FilterKind::Box, 0.5, 16, 1);
        let pts = crate::cpu::sampling::pixel_samples(&s, 0, 0)
            .iter()
            .map(|p| (p[0], p[1]))
            .collect();
        panels.push((sampler.name().to_string(), pts));
    }
    let report_halton = SamplingSettings {
        halton_bases: [2, 7],
        ..sampling(options, SamplerKind::Halton, FilterKind::Box, 0.5, 16, 1)
    };
    panels.push((
        "halton (2, 7)".to_string(),
        crate::cpu::sampling::pixel_samples(&report_halton, 0, 0)
            .iter()
            .map(|p| (p[0], p[1]))
            .collect(),
    ));
    write_png(
        &dir.join("samples.png"),
        &plot::sample_positions("Sample positions in one pixel (16 spp)", &panels, 3),
    )?;
    // Convergence.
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
    write_png(
        &dir.join("convergence.png"),
        &plot::loglog_plot(
            "RMSE against samples per pixel (box, radius 0.5)",
            "samples per pixel",
            "RMSE",
            &series,
            800,
            560,
        ),
    )?;
    write_text(&dir.join("errors.md"), &markdown(&report, options))?;
    write_text(&dir.join("errors.json"), &json(&report))?;
    Ok(report)
}
