//! The wavefront form of the row packets (shared/wavefront.wgsl): the camera rays' hits
//! in one kernel, the rows where one hit shaded in a second, over a queue of them. Its
//! film must be the one-kernel form's (`main_rows`) word for word: with and without AOVs,
//! added up by the trace stage or through the samples and the reconstruction stage, in
//! partial rows and tiles, over sample batches, for ray trees to depth 8, kept mesh
//! instances, every shape, a filter reaching past the tile, and where no camera ray hits
//! anything (an empty queue); and its ray counts the same.

use crate::{common, film_in_trace, flat_packets};

use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::film::{FilterKind, SamplerKind};
use strahl::gpu::GpuContext;
use strahl::gpu::trace::Form;
use strahl::render::{Backend, render_scene};
use strahl::scene::Scene;
use strahl::tile::RenderOptions;

/// Contexts with the wavefront form on and off, or None (the reason printed) where there
/// are no 8-lane subgroups (no row packets, so neither form).
fn contexts() -> Option<(GpuContext, GpuContext)> {
    let gpu = common::gpu()?;
    if !gpu.packets() {
        common::skip(&format!(
            "the wavefront comparison: {} has no 8-lane subgroups",
            gpu.info.name
        ));
        return None;
    }
    let ctx = || GpuContext::new().unwrap();
    Some((ctx().with_wavefront(true), ctx().with_wavefront(false)))
}

/// How `ctx` traces `scene`.
fn form(ctx: &GpuContext, scene: &Scene) -> Form {
    let buffers = SceneBuffers::build(scene, &AccelOptions::default()).unwrap();
    let frame = strahl::frame::frame(
        scene,
        &buffers,
        scene.image.width,
        scene.image.height,
        scene.image.max_depth,
        &scene.sampling,
    );
    ctx.form_for(&frame.features)
}

/// The ray counts of `scene` on `ctx` (tiles of 16, batches of 2).
fn rays(ctx: &GpuContext, scene: &Scene) -> strahl::tile::DispatchCounts {
    let options = RenderOptions {
        tile_size: 16,
        batch_spp: 2,
    };
    render_scene(scene, &AccelOptions::default(), Backend::Gpu(ctx), &options)
        .unwrap_or_else(|e| panic!("{e}"))
        .1
        .rays
}

/// `scene`'s films from both forms, equal word for word, and its ray counts.
fn assert_same(name: &str, scene: &Scene, (wave, one): &(GpuContext, GpuContext)) {
    assert_eq!(form(wave, scene), Form::Wavefront, "{name}");
    assert_eq!(form(one, scene), Form::Rows, "{name}");
    use film_in_trace::words;
    for aovs in [true, false] {
        for in_trace in [true, false] {
            let a = film_in_trace::film(wave, scene, aovs, in_trace);
            let b = film_in_trace::film(one, scene, aovs, in_trace);
            let what = format!("{name} (AOVs {aovs}, film in the trace stage {in_trace})");
            assert_eq!(a.pixels.len(), b.pixels.len(), "{what}");
            for (i, (p, q)) in a.pixels.iter().zip(&b.pixels).enumerate() {
                assert_eq!(words(p), words(q), "{what}: pixel {i}");
            }
            assert_eq!(a.aovs.len(), b.aovs.len(), "{what}");
            for (i, (p, q)) in a.aovs.iter().zip(&b.aovs).enumerate() {
                assert_eq!(words(p), words(q), "{what}: AOVs of pixel {i}");
            }
        }
    }
    let (a, b) = (rays(wave, scene), rays(one, scene));
    assert_eq!(
        (a.primary, a.shadow, a.secondary),
        (b.primary, b.shadow, b.secondary),
        "{name}: ray counts"
    );
}

/// `scene` at 37x23 (partial tiles of 16 and partial rows) with `spp` samples of `sampler`
/// over a box of radius 0.5 (the trace stage's own film).
fn small(path: &str, sampler: SamplerKind, spp: u32) -> Scene {
    let mut scene = common::scene(path);
    scene.image.width = 37;
    scene.image.height = 23;
    scene.sampling = film_in_trace::sampling(sampler, spp, 0.5);
    scene
}

#[test]
fn the_wavefront_film_is_the_one_kernel_film() {
    let Some(contexts) = contexts() else { return };
    // No ray tree; 5 samples in batches of 2, 2 and 1.
    let example = small("scenes/example.toml", SamplerKind::Stratified, 5);
    assert_same("example", &example, &contexts);
    // A ray tree to depth 5, textures.
    let reflection = small("scenes/reflection.toml", SamplerKind::Random, 3);
    assert_same("reflection", &reflection, &contexts);
    // Every shape, mirrors and glass to depth 8; and at depth 0.
    for depth in [0, 8] {
        let mut scene = flat_packets::scene(depth, "");
        scene.sampling.spp = 2;
        assert_same(&format!("every shape, depth {depth}"), &scene, &contexts);
    }
    // Kept mesh instances walked as lists, with a ray tree.
    let instances = flat_packets::scene(3, &flat_packets::torus_instances(10));
    if contexts.0.instance_lists() {
        assert_same("instances", &instances, &contexts);
    }
}

/// A Mitchell filter of radius 1.5: each tile's trace window reaches past it, and the
/// reconstruction stage runs. Images equal, by the whole render path.
#[test]
fn the_wavefront_matches_with_a_wide_filter() {
    let Some((wave, one)) = contexts() else {
        return;
    };
    let mut scene = small("scenes/example.toml", SamplerKind::Halton, 3);
    scene.sampling.filter = FilterKind::Mitchell;
    scene.sampling.radius = 1.5;
    assert_eq!(form(&wave, &scene), Form::Wavefront);
    let options = RenderOptions {
        tile_size: 16,
        batch_spp: 2,
    };
    let a = common::render_with(&scene, Backend::Gpu(&wave), &options);
    let b = common::render_with(&scene, Backend::Gpu(&one), &options);
    common::assert_images_close("wavefront-mitchell", &a, &b, 0.0, 0, 1.0);
}

/// Every camera ray misses (the one sphere is behind the camera): no row is queued, the
/// second kernel runs no workgroup, and the image is the background.
#[test]
fn the_wavefront_with_nothing_in_view_is_the_background() {
    let Some(contexts) = contexts() else { return };
    let text = r#"
[image]
width = 29
height = 19
background = [0.2, 0.3, 0.4]
max_depth = 2

[camera]
position = [0.0, 0.0, 0.0]
look_at = [0.0, 0.0, -1.0]
fov = 40.0

[materials.mirror]
reflect = 0.5

[[lights]]
type = "point"
position = [0.0, 5.0, 0.0]
color = [1.0, 1.0, 1.0]

[[objects]]
type = "sphere"
center = [0.0, 0.0, 5.0]
radius = 1.0
material = "mirror"
"#;
    let scene = Scene::from_toml(text, &common::root().join("empty.toml")).unwrap();
    assert_same("nothing in view", &scene, &contexts);
    let image = common::render(&scene, Backend::Gpu(&contexts.0));
    assert_eq!(common::lit_pixels(&image), 29 * 19, "background everywhere");
    let background = [0.2f32, 0.3, 0.4];
    for (i, p) in image.pixels.iter().enumerate() {
        assert!(
            p.iter().zip(background).all(|(a, b)| (a - b).abs() < 1e-6),
            "pixel {i} is not the background: {p:?}"
        );
    }
}
