//! Fuzz the scene parser and everything after it up to the flat buffers.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/fuzz.toml"));
    if let Ok(scene) = strahl::scene::Scene::from_toml(text, path) {
        let _ = strahl::buffers::SceneBuffers::build(&scene, &Default::default());
    }
});
