//! The pipeline cache kept on disk (`src/gpu/disk_cache.rs`): a context saves it after
//! compiling, the next context loads it and renders the same image, and a damaged file
//! is ignored and replaced.

use crate::common;

use strahl::buffers::AccelOptions;
use strahl::gpu::GpuContext;
use strahl::gpu::disk_cache::unframed;
use strahl::render::{Backend, render_scene};
use strahl::scene::Scene;
use strahl::tile::RenderOptions;

fn render(ctx: &GpuContext, scene: &Scene) -> Vec<[f32; 3]> {
    let options = RenderOptions {
        tile_size: 32,
        batch_spp: 1,
    };
    let (film, _, _) = render_scene(scene, &AccelOptions::default(), Backend::Gpu(ctx), &options)
        .unwrap_or_else(|e| panic!("{e}"));
    film.radiance()
}

#[test]
fn pipelines_are_cached_on_disk_and_a_damaged_file_is_replaced() {
    let Some(gpu) = common::gpu() else {
        return;
    };
    if !gpu
        .device
        .features()
        .contains(wgpu::Features::PIPELINE_CACHE)
    {
        common::skip(&format!(
            "the pipeline cache test: {} has no pipeline caches in wgpu",
            gpu.info.name
        ));
        return;
    }
    let dir = common::output_dir().join("pipeline-cache");
    let _ = std::fs::remove_dir_all(&dir);
    let scene = Scene::load(&common::root().join("scenes/lamp.toml")).unwrap();
    let mut scene = scene;
    scene.image.width = 48;
    scene.image.height = 32;
    let plain = render(
        &GpuContext::new().unwrap().with_pipeline_cache_in(None),
        &scene,
    );

    // A first context: nothing to load; its compile writes the file.
    let first = GpuContext::new()
        .unwrap()
        .with_pipeline_cache_in(Some(&dir));
    let cache = first
        .disk_cache()
        .expect("a cache where the device has them");
    assert_eq!(cache.loaded(), 0);
    assert!(!cache.path().exists());
    assert_eq!(render(&first, &scene), plain);
    let file = std::fs::read(cache.path()).expect("the cache was saved");
    assert!(
        unframed(&file).is_some_and(|d| !d.is_empty()),
        "a framed cache"
    );

    // A second context loads it and renders the same image.
    let second = GpuContext::new()
        .unwrap()
        .with_pipeline_cache_in(Some(&dir));
    let loaded = second.disk_cache().unwrap().loaded();
    assert_eq!(loaded, unframed(&file).unwrap().len());
    assert_eq!(render(&second, &scene), plain);

    // A damaged file is ignored, and the next compile writes a good one over it.
    let mut damaged = file.clone();
    let last = damaged.len() - 1;
    damaged[last] ^= 0x55;
    std::fs::write(cache.path(), &damaged).unwrap();
    let third = GpuContext::new()
        .unwrap()
        .with_pipeline_cache_in(Some(&dir));
    assert_eq!(
        third.disk_cache().unwrap().loaded(),
        0,
        "the damaged file is ignored"
    );
    assert_eq!(render(&third, &scene), plain);
    assert!(unframed(&std::fs::read(cache.path()).unwrap()).is_some());
}

/// `strahl bench` compiles the pipelines before it opens the renderer, to time them
/// apart: it must ask for the renderer's own layout (geometry in textures where the
/// device takes them), or the renderer compiles a second set and the first is wasted.
#[test]
fn bench_compiles_the_pipelines_it_renders_with_once() {
    if common::gpu().is_none() {
        return;
    }
    for textures in [false, true] {
        let ctx = GpuContext::new()
            .unwrap()
            .with_pipeline_cache_in(None)
            .with_geometry_textures(textures);
        let options = RenderOptions {
            tile_size: 32,
            batch_spp: 1,
        };
        let result = strahl::bench::bench(
            &common::root().join("scenes/lamp.toml"),
            strahl::bench::BenchBackend::Gpu,
            Some(&ctx),
            1,
            &options,
            &AccelOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(result.frame_s > 0.0);
        assert_eq!(
            ctx.compiled_pipelines(),
            1,
            "geometry textures {textures}: one set of pipelines"
        );
    }
}
