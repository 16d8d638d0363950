//! Sampling and reconstruction: the same seed gives the same sample positions on the GPU
//! and the CPU, every sampler/filter combination renders alike on both, and the filters
//! have the properties a reconstruction needs.

use crate::common;

use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::cpu::reconstruct::{filter_1d, reconstruct_pixel};
use strahl::film::{FilterKind, SamplerKind, SamplingSettings};
use strahl::render::Backend;
use strahl::tile::{RenderOptions, Window};
use strahl::types::{FilmPixel, Params, Sample};

#[test]
fn gpu_and_cpu_place_samples_identically() {
    let Some(gpu) = common::gpu() else { return };
    let mut scene = common::scene("scenes/example.toml");
    scene.image.width = 40;
    scene.image.height = 30;
    let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
    for sampler in SamplerKind::ALL {
        let sampling = SamplingSettings {
            sampler,
            spp: 16,
            seed: 7,
            ..Default::default()
        };
        let mut frame = strahl::frame::frame(&scene, &buffers, 40, 30, 1, &sampling);
        // Samples are kept only where the reconstruction stage runs.
        frame.features.film_in_trace = false;
        let (mut r, _) =
            strahl::gpu::GpuRenderer::new(gpu, &buffers, &frame, &RenderOptions::default())
                .unwrap();
        let window = Window::full(40, 30);
        // The second batch of 8, to check that sample indices carry across batches.
        let gpu_samples = r.trace_samples(&window, &window, 8, 8).unwrap();
        for py in 0..30 {
            for px in 0..40 {
                let want = strahl::cpu::sampling::pixel_samples(&sampling, px, py);
                for s in 0..8 {
                    let got = gpu_samples[((py * 40 + px) * 8 + s) as usize];
                    let (wx, wy) = (
                        px as f32 + want[8 + s as usize][0],
                        py as f32 + want[8 + s as usize][1],
                    );
                    assert!(
                        (got.x - wx).abs() < 1e-5 && (got.y - wy).abs() < 1e-5,
                        "{sampler:?} pixel ({px}, {py}) sample {}: GPU ({}, {}), CPU ({wx}, {wy})",
                        8 + s,
                        got.x,
                        got.y
                    );
                }
            }
        }
    }
}

#[test]
fn every_sampler_and_filter_matches_on_gpu_and_cpu() {
    let Some(gpu) = common::gpu() else { return };
    let mut scene = common::scene("scenes/example.toml");
    scene.image.width = 96;
    scene.image.height = 72;
    for sampler in SamplerKind::ALL {
        for (filter, radius) in [
            (FilterKind::Box, 0.5),
            (FilterKind::Gaussian, 1.5),
            (FilterKind::Mitchell, 1.5),
            (FilterKind::Lanczos, 2.0),
            (FilterKind::Triangle, 1.0),
        ] {
            scene.sampling = SamplingSettings {
                sampler,
                spp: 6,
                filter,
                radius,
                seed: 3,
                ..Default::default()
            };
            // Small tiles and batches: filters reach across tile borders and batches add up.
            let options = RenderOptions {
                tile_size: 32,
                batch_spp: 4,
            };
            let cpu =
                common::render_with(&scene, Backend::Cpu(strahl::cpu::Traversal::Bvh), &options);
            let gpu_image = common::render_with(&scene, Backend::Gpu(gpu), &options);
            common::assert_images_close(
                &format!("sampling-{}-{}", sampler.name(), filter.name()),
                &gpu_image,
                &cpu,
                0.5,
                2,
                0.999,
            );
        }
    }
}

#[test]
fn tiles_and_batches_do_not_change_the_image() {
    let mut scene = common::scene("scenes/example.toml");
    scene.image.width = 64;
    scene.image.height = 48;
    scene.sampling = SamplingSettings {
        sampler: SamplerKind::Halton,
        spp: 8,
        filter: FilterKind::Mitchell,
        radius: 1.5,
        ..Default::default()
    };
    let cpu = Backend::Cpu(strahl::cpu::Traversal::Bvh);
    let whole = common::render_with(
        &scene,
        cpu,
        &RenderOptions {
            tile_size: 512,
            batch_spp: 8,
        },
    );
    let pieces = common::render_with(
        &scene,
        cpu,
        &RenderOptions {
            tile_size: 16,
            batch_spp: 3,
        },
    );
    for (a, b) in whole.pixels.iter().zip(&pieces.pixels) {
        for c in 0..3 {
            assert!(
                (a[c] - b[c]).abs() <= 1e-5 * a[c].abs().max(1.0),
                "{a:?} vs {b:?}"
            );
        }
    }
}

fn params(filter: FilterKind, radius: f32) -> Params {
    Params {
        filter_kind: filter as u32,
        filter_radius: radius,
        filter_sigma: 0.5,
        ..Default::default()
    }
}

#[test]
fn filters_are_zero_past_their_radius() {
    for filter in FilterKind::ALL {
        for radius in [0.5, 1.0, 1.5, 2.5] {
            let p = params(filter, radius);
            for k in 0..200 {
                let x = radius + k as f32 * 0.05;
                assert_eq!(filter_1d(&p, x), 0.0, "{filter:?} r={radius} x={x}");
                assert_eq!(
                    filter_1d(&p, -x - 0.001),
                    0.0,
                    "{filter:?} r={radius} x=-{x}"
                );
            }
            assert!(
                filter_1d(&p, 0.0) > 0.0,
                "{filter:?} is positive at the centre"
            );
        }
    }
}

/// A 3x3-pixel trace window of samples with the given radiance function.
fn samples(spp: u32, f: impl Fn(f32, f32) -> f32) -> (Vec<Sample>, strahl::types::Tile) {
    let sampling = SamplingSettings {
        sampler: SamplerKind::Random,
        spp,
        ..Default::default()
    };
    let mut out = Vec::new();
    for py in 0..3 {
        for px in 0..3 {
            for p in strahl::cpu::sampling::pixel_samples(&sampling, px, py) {
                let (x, y) = (px as f32 + p[0], py as f32 + p[1]);
                let v = f(x, y);
                out.push(Sample {
                    x,
                    y,
                    r: v,
                    g: v,
                    b: v,
                });
            }
        }
    }
    let centre = Window {
        x: 1,
        y: 1,
        width: 1,
        height: 1,
    };
    (
        out,
        strahl::tile::tile_batch(&centre, &Window::full(3, 3), 0, spp),
    )
}

#[test]
fn filter_weights_are_normalised() {
    let (samples, tile) = samples(16, |_, _| 0.37);
    for filter in FilterKind::ALL {
        for radius in [0.5, 1.0, 1.5] {
            let mut px = FilmPixel::default();
            reconstruct_pixel(&params(filter, radius), &tile, &samples, 0, 0, &mut px);
            assert!(px.weight != 0.0);
            assert!(
                (px.radiance()[0] - 0.37).abs() < 1e-5,
                "{filter:?} r={radius}: {:?}",
                px.radiance()
            );
        }
    }
}

#[test]
fn box_of_radius_half_is_the_mean_of_the_pixels_own_samples() {
    let (samples, tile) = samples(16, |x, y| x * 10.0 + y);
    let mut px = FilmPixel::default();
    reconstruct_pixel(
        &params(FilterKind::Box, 0.5),
        &tile,
        &samples,
        0,
        0,
        &mut px,
    );
    let own: Vec<f32> = samples
        .iter()
        .filter(|s| s.x >= 1.0 && s.x < 2.0 && s.y >= 1.0 && s.y < 2.0)
        .map(|s| s.r)
        .collect();
    assert_eq!(own.len(), 16);
    let mean = own.iter().sum::<f32>() / 16.0;
    assert!((px.radiance()[0] - mean).abs() < 1e-5);
    assert_eq!(px.weight, 16.0);
    // Radius 1.5 takes in the eight neighbours too.
    let mut px = FilmPixel::default();
    reconstruct_pixel(
        &params(FilterKind::Box, 1.5),
        &tile,
        &samples,
        0,
        0,
        &mut px,
    );
    assert_eq!(px.weight, 144.0);
}

#[test]
fn sampling_flags_override_the_scene_file() {
    let dir = common::output_dir();
    let run = |extra: &[&str], name: &str| {
        let out = dir.join(name);
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
            .args([
                "render",
                "scenes/example.toml",
                "--backend",
                "cpu",
                "--width",
                "32",
                "--height",
                "24",
                "-o",
            ])
            .arg(&out)
            .args(extra)
            .current_dir(common::root())
            .output()
            .unwrap();
        common::assert_success(&output);
        image::open(&out).unwrap().to_rgb8().into_raw()
    };
    let base = run(&[], "flags-base.png");
    let halton = |seed: &'static str| {
        [
            "--sampler",
            "halton",
            "--spp",
            "4",
            "--filter",
            "mitchell",
            "--radius",
            "1.5",
            "--seed",
            seed,
        ]
    };
    let flagged = run(&halton("9"), "flags-halton.png");
    assert_ne!(base, flagged);
    let reseeded = run(&halton("10"), "flags-seed.png");
    assert_ne!(flagged, reseeded, "--seed changes the image");
    let again = run(&halton("9"), "flags-again.png");
    assert_eq!(flagged, again, "same flags, same image");
    for (flag, value) in [
        ("--sampler", "jitter"),
        ("--spp", "0"),
        ("--filter", "sinc"),
        ("--radius", "-1"),
    ] {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
            .args([
                "render",
                "scenes/example.toml",
                "--backend",
                "cpu",
                "-o",
                "/tmp/never.png",
            ])
            .arg(format!("{flag}={value}"))
            .current_dir(common::root())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{flag} {value}: {stderr}");
        assert!(stderr.contains(flag), "{stderr}");
    }
}
