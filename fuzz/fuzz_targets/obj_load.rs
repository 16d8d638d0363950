//! Fuzz OBJ loading (with the MTL files of tests/data that `mtllib` may name).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/fuzz.obj"));
    let _ = strahl::scene::obj::parse(data, path);
});
