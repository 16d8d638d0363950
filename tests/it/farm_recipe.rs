//! The README's farm recipe with GNU parallel, run as written there (issue 14): the
//! commands of its first `sh` block under "Farming frames and tiles out", with `strahl`
//! on the PATH and a small `scene.toml`.

use crate::common;

use std::process::Command;

/// The README's GNU parallel block, verbatim.
fn recipe() -> String {
    let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
    let section = readme
        .split("### Farming frames and tiles out")
        .nth(1)
        .expect("the README's farm section");
    let block = section.split("```sh\n").nth(1).expect("its first sh block");
    block.split("```").next().unwrap().to_string()
}

#[test]
fn the_readme_parallel_recipe_runs_as_written() {
    let found = Command::new("parallel").arg("--version").output();
    if !found.is_ok_and(|o| o.status.success()) {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI installs GNU parallel (.ci/run)"
        );
        common::skip("GNU parallel is not installed");
        return;
    }
    let script = recipe();
    assert!(
        script.contains("parallel -j2 strahl render scene.toml --tile {}/8"),
        "{script}"
    );
    let dir = common::output_dir().join("farm-recipe");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = std::fs::read_to_string(common::root().join("scenes/example.toml")).unwrap();
    // Small, so that 8 tiles and 4 x 64 spp shards are quick; assets resolve from scenes/.
    let scene =
        scene
            .replacen("width = 640", "width = 48", 1)
            .replacen("height = 480", "height = 32", 1);
    let scene = scene.replace(
        "file = \"",
        &format!("file = \"{}/scenes/", common::root().display()),
    );
    let scene = scene.replace(
        "texture = \"",
        &format!("texture = \"{}/scenes/", common::root().display()),
    );
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_strahl"))
        .parent()
        .unwrap()
        .to_path_buf();
    let path = std::env::join_paths(
        std::iter::once(bin).chain(std::env::split_paths(&std::env::var_os("PATH").unwrap())),
    )
    .unwrap();
    let o = Command::new("bash")
        .args(["-euo", "pipefail", "-c", &script])
        .env("PATH", path)
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{script}\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let frame = image::open(dir.join("frame.png")).unwrap();
    assert_eq!((frame.width(), frame.height()), (48, 32));
    let shards = image::open(dir.join("frame.exr")).unwrap();
    assert_eq!((shards.width(), shards.height()), (48, 32));
}
