//! The trace stage's own film (`Features::film_in_trace`): where the filter reaches no
//! neighbouring pixel (a radius of at most 0.5) the trace stage adds each pixel's samples
//! to the film itself and the reconstruction stage does not run. Its film must be the
//! reconstruction stage's: on every entry point (a lane per pixel, the row packets with
//! and without a ray tree, four pixels per lane), with sample batches that add up, partial
//! tiles, samples the filter weighs zero, and AOVs.

use crate::{common, packets};

use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::film::{FilterKind, SamplerKind, SamplingSettings};
use strahl::gpu::{GpuContext, GpuRenderer};
use strahl::render::{Job, render};
use strahl::scene::Scene;
use strahl::tile::{Film, RenderOptions};

/// The GPU film of `scene` (tiles of 16 pixels, batches of 2 samples), the trace stage
/// adding its samples to the film itself or not (`in_trace`).
pub(crate) fn film(ctx: &GpuContext, scene: &Scene, aovs: bool, in_trace: bool) -> Film {
    let buffers = SceneBuffers::build(scene, &AccelOptions::default()).unwrap();
    let (w, h) = (scene.image.width, scene.image.height);
    let mut frame = strahl::frame::frame_with_aovs(
        scene,
        &buffers,
        w,
        h,
        scene.image.max_depth,
        &scene.sampling,
        aovs,
    );
    assert!(
        frame.features.film_in_trace,
        "a radius of {} reaches no neighbour",
        scene.sampling.radius
    );
    frame.features.film_in_trace = in_trace;
    let options = RenderOptions {
        tile_size: 16,
        batch_spp: 2,
    };
    let (mut renderer, options) = GpuRenderer::new(ctx, &buffers, &frame, &options).unwrap();
    // Every batch of a tile in one `render_tile`, so that the batches add up on the GPU.
    let job = Job::whole(w, h, &scene.sampling, &options);
    let mut film = Film::new(job.window, aovs);
    render(&mut renderer, &job, &mut |_| {}, &mut |window, tile| {
        film.put(window, tile);
        Ok(())
    })
    .unwrap();
    film
}

/// A film entry's words.
pub(crate) fn words<T: bytemuck::Pod>(x: &T) -> &[f32] {
    bytemuck::cast_slice(bytemuck::bytes_of(x))
}

/// Whether two film sums agree (to rounding: the two stages are compiled apart).
fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-5 * a.abs().max(1.0)
}

/// `scene`'s film from the trace stage against the reconstruction stage's, with AOVs.
fn assert_same_film(ctx: &GpuContext, name: &str, scene: &Scene) {
    let fused = film(ctx, scene, true, true);
    let reconstructed = film(ctx, scene, true, false);
    assert_eq!(fused.pixels.len(), reconstructed.pixels.len());
    let mut weighed = 0;
    for (i, (a, b)) in fused.pixels.iter().zip(&reconstructed.pixels).enumerate() {
        let (a, b) = (words(a), words(b));
        assert!(
            a.iter().zip(b).all(|(&x, &y)| close(x, y)),
            "{name}: pixel {i}: trace stage {a:?}, reconstruction stage {b:?}"
        );
        weighed += (a[3] > 0.0) as usize;
    }
    assert!(weighed > 0, "{name}: no sample weighed anything");
    for (i, (a, b)) in fused.aovs.iter().zip(&reconstructed.aovs).enumerate() {
        let (a, b) = (words(a), words(b));
        assert!(
            a.iter().zip(b).all(|(&x, &y)| close(x, y)),
            "{name}: AOVs of pixel {i}: trace stage {a:?}, reconstruction stage {b:?}"
        );
    }
    // And without AOVs, the colours alone.
    let plain = film(ctx, scene, false, true);
    for (i, (a, b)) in plain.pixels.iter().zip(&reconstructed.pixels).enumerate() {
        let (a, b) = (words(a), words(b));
        assert!(
            a.iter().zip(b).all(|(&x, &y)| close(x, y)),
            "{name}, no AOVs: pixel {i}: {a:?} against {b:?}"
        );
    }
}

/// Box-filtered sampling with `spp` samples (3 batches of 2 at most) over `radius`.
pub(crate) fn sampling(sampler: SamplerKind, spp: u32, radius: f32) -> SamplingSettings {
    SamplingSettings {
        sampler,
        spp,
        filter: FilterKind::Box,
        radius,
        seed: 5,
        ..Default::default()
    }
}

#[test]
fn the_trace_stage_film_is_the_reconstruction_stage_film() {
    let Some(gpu) = common::gpu() else { return };
    // Flat scene, no ray tree: a lane per pixel in row packets. 37x23: partial tiles.
    let mut example = common::scene("scenes/example.toml");
    example.image.width = 37;
    example.image.height = 23;
    example.sampling = sampling(SamplerKind::Stratified, 5, 0.5);
    assert_same_film(gpu, "example", &example);
    // A ray tree to depth 5, and a radius under half a pixel: some samples weigh zero.
    let mut reflection = common::scene("scenes/reflection.toml");
    reflection.image.width = 37;
    reflection.image.height = 23;
    reflection.sampling = sampling(SamplerKind::Random, 3, 0.35);
    assert_same_film(gpu, "reflection", &reflection);
    // One mesh in world space: four pixels per lane (`main_quads`).
    let mut quads = packets::scene("ambient = [0.2, 0.2, 0.2]\ndiffuse = [0.6, 0.6, 0.6]");
    quads.sampling = sampling(SamplerKind::Halton, 3, 0.5);
    assert_same_film(gpu, "one mesh", &quads);
    // Each lane walking alone (the `main` entry point).
    let lanes = GpuContext::new().unwrap().without_packets();
    assert_same_film(&lanes, "example, a lane alone", &example);
}
