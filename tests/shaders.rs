//! Every WGSL stage parses and validates with naga, and every module is used by a stage.

use strahl::gpu::shaders::STAGES;

#[test]
fn every_stage_validates() {
    for stage in STAGES {
        if let Err(e) = stage.validate() {
            panic!("{e}");
        }
    }
}

#[test]
fn every_stage_has_a_main_entry_point() {
    for stage in STAGES {
        let module = stage.validate().unwrap();
        assert!(
            module.entry_points.iter().any(|e| e.name == "main"),
            "{} has no `main`",
            stage.name
        );
    }
}

#[test]
fn every_shader_file_is_part_of_a_stage() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut files = Vec::new();
    for dir in [root.clone(), root.join("shared")] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "wgsl") {
                files.push(std::fs::read_to_string(&path).unwrap());
            }
        }
    }
    let sources: Vec<String> = STAGES.iter().map(|s| s.source()).collect();
    for text in files {
        assert!(
            sources.iter().any(|s| s.contains(&text)),
            "a shader file is in no stage:\n{}",
            &text[..text.len().min(200)]
        );
    }
}
