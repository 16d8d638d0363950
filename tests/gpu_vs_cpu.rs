//! Every example scene renders the same on the GPU (here lavapipe) as on the CPU twin:
//! mean |difference| at most 0.5/255 and 99.9% of pixels within 2/255 per channel.
//! Failures leave both images and a difference image in `target/test-output/`.

mod common;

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
