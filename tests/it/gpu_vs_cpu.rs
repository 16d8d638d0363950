//! Every example scene renders the same on the GPU (here lavapipe) as on the CPU twin:
//! mean |difference| at most 0.5/255 and 99.9% of pixels within 2/255 per channel.
//! Failures leave both images and a difference image in `target/test-output/`.

use crate::common;

use strahl::render::Backend;

fn example_scenes() -> Vec<String> {
    let mut scenes: Vec<String> = std::fs::read_dir(common::root().join("scenes"))
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            let name = p.file_name()?.to_string_lossy().into_owned();
            (p.extension()? == "toml").then(|| format!("scenes/{name}"))
        })
        .collect();
    scenes.sort();
    assert!(!scenes.is_empty());
    scenes
}

#[test]
fn example_scenes_match_on_gpu_and_cpu() {
    let Some(gpu) = common::gpu() else { return };
    for path in example_scenes() {
        let scene = common::scene(&path);
        let cpu = common::cpu(&scene);
        let gpu_image = common::render(&scene, Backend::Gpu(gpu));
        let name = path.trim_start_matches("scenes/").trim_end_matches(".toml");
        common::assert_images_close(name, &gpu_image, &cpu, 0.5, 2, 0.999);
    }
}

/// The GPU counts only shadow and secondary rays (camera rays are known on the host, and
/// a scene without a ray tree adds no secondary count): its totals must still be the
/// CPU twin's, over several tiles and sample batches.
#[test]
fn ray_counts_match_on_gpu_and_cpu() {
    use strahl::buffers::AccelOptions;
    use strahl::render::render_scene;
    use strahl::tile::RenderOptions;
    let Some(gpu) = common::gpu() else { return };
    let options = RenderOptions {
        tile_size: 48,
        batch_spp: 2,
    };
    for path in example_scenes() {
        let mut scene = common::scene(&path);
        scene.sampling.spp = 3;
        let accel = AccelOptions::default();
        let count = |backend| {
            render_scene(&scene, &accel, backend, &options)
                .unwrap_or_else(|e| panic!("{path}: {e}"))
                .1
                .rays
        };
        let cpu = count(Backend::Cpu(strahl::cpu::Traversal::Bvh));
        let gpu = count(Backend::Gpu(gpu));
        let pixels = u64::from(scene.image.width) * u64::from(scene.image.height);
        assert_eq!(cpu.primary, gpu.primary, "{path}: camera rays");
        assert!(
            gpu.primary >= 3 * pixels,
            "{path}: {} camera rays",
            gpu.primary
        );
        assert!(cpu.shadow > 0, "{path}: no shadow rays counted");
        // Float differences between the two paths may flip a ray near an edge.
        for (what, c, g) in [
            ("shadow", cpu.shadow, gpu.shadow),
            ("secondary", cpu.secondary, gpu.secondary),
        ] {
            let tolerance = c / 1000 + 2;
            assert!(
                c.abs_diff(g) <= tolerance,
                "{path}: {what} rays: CPU {c}, GPU {g}"
            );
        }
    }
}
