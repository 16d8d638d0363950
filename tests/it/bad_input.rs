//! Bad input gives one clear error line naming the file (and line and field where
//! known), exit code 1, no panic, and leaves any existing output untouched.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

const GOOD: &str = r#"
[image]
width = 16
height = 12

[camera]
position = [0.0, 1.0, 5.0]
look_at = [0.0, 0.5, 0.0]

[materials.grey]
diffuse = [0.8, 0.8, 0.8]

[[lights]]
type = "point"
position = [2.0, 4.0, 3.0]

[[objects]]
type = "sphere"
center = [0.0, 1.0, 0.0]
radius = 1.0
material = "grey"
"#;

/// A fresh folder for one case.
fn case_dir(name: &str) -> PathBuf {
    let dir = common::output_dir().join("bad-input").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run `strahl render SCENE -o OUT.png ARGS` with an existing OUT.png, and check the
/// failure: exit code 1, one `error:` line containing every `expected` part, no panic,
/// the old output intact and no temporary file left.
fn fails(name: &str, scene_text: Option<&str>, extra: &[&str], expected: &[&str]) {
    let dir = case_dir(name);
    let scene = dir.join("scene.toml");
    if let Some(text) = scene_text {
        std::fs::write(&scene, text).unwrap();
    }
    let out = dir.join("out.png");
    std::fs::write(&out, b"previous render").unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_strahl"));
    command
        .arg("render")
        .arg(&scene)
        .args(["--backend", "cpu"])
        .args(extra);
    if !extra.contains(&"-o") {
        command.arg("-o").arg(&out);
    }
    let output = command.current_dir(&dir).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.code(),
        Some(1),
        "{name}: exit code; stderr:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{name}: panicked:\n{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(
        errors.len(),
        1,
        "{name}: want one error line, got:\n{stderr}"
    );
    for part in expected {
        assert!(
            errors[0].contains(part),
            "{name}: {:?} lacks {part:?}",
            errors[0]
        );
    }
    if !extra.iter().any(|a| a.contains("nonexistent")) {
        assert_eq!(
            std::fs::read(&out).unwrap(),
            b"previous render",
            "{name}: output clobbered"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{name}: left {leftovers:?}");
}

fn with(find: &str, replace: &str) -> String {
    assert!(GOOD.contains(find), "{find}");
    GOOD.replacen(find, replace, 1)
}

#[test]
fn the_good_scene_renders() {
    let dir = case_dir("good");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let out = dir.join("out.png");
    let status = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(["render", "--backend", "cpu", "-q", "-o"])
        .arg(&out)
        .arg(&scene)
        .status()
        .unwrap();
    assert!(status.success());
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (16, 12));
}

#[test]
fn missing_scene_file() {
    fails("missing", None, &[], &["scene.toml", "cannot read"]);
}

#[test]
fn unreadable_scene_file() {
    let dir = case_dir("unreadable");
    let as_dir = dir.join("scene.toml");
    std::fs::create_dir_all(&as_dir).unwrap();
    fails("unreadable", None, &[], &["scene.toml", "cannot read"]);
}

#[test]
fn toml_syntax_error_has_line_and_column() {
    fails(
        "syntax",
        Some(&with("height = 12", "height = ")),
        &[],
        &["scene.toml:4:10"],
    );
}

#[test]
fn unknown_key() {
    fails(
        "unknown-key",
        Some(&with("radius = 1.0", "radiu = 1.0")),
        &[],
        &["scene.toml:20", "unknown field `radiu`"],
    );
    fails(
        "unknown-section",
        Some(&format!("{GOOD}\n[imagee]\nwidth = 3\n")),
        &[],
        &["scene.toml:", "unknown field `imagee`"],
    );
}

#[test]
fn unknown_material() {
    fails(
        "unknown-material",
        Some(&with("material = \"grey\"", "material = \"gray\"")),
        &[],
        &[
            "scene.toml:21",
            "objects[0].material",
            "unknown material `gray`",
            "grey",
        ],
    );
}

#[test]
fn wrong_types() {
    fails(
        "type-radius",
        Some(&with("radius = 1.0", "radius = \"big\"")),
        &[],
        &["scene.toml:17", "invalid type"],
    );
    fails(
        "type-width",
        Some(&with("width = 16", "width = 16.5")),
        &[],
        &["scene.toml:3", "invalid type"],
    );
    fails(
        "type-vector",
        Some(&with("center = [0.0, 1.0, 0.0]", "center = [0.0, 1.0]")),
        &[],
        &["scene.toml:17", "length 2"],
    );
}

#[test]
fn negative_radius() {
    fails(
        "negative-radius",
        Some(&with("radius = 1.0", "radius = -1.0")),
        &[],
        &["scene.toml:20", "objects[0].radius", "positive"],
    );
}

#[test]
fn zero_sized_image() {
    fails(
        "zero-width",
        Some(&with("width = 16", "width = 0")),
        &[],
        &["scene.toml", "image.width"],
    );
    fails(
        "zero-width-flag",
        Some(GOOD),
        &["--width", "0"],
        &["--width"],
    );
}

#[test]
fn nan_and_infinite_numbers() {
    fails(
        "nan",
        Some(&with("radius = 1.0", "radius = nan")),
        &[],
        &["scene.toml:20", "objects[0].radius"],
    );
    fails(
        "inf",
        Some(&with(
            "center = [0.0, 1.0, 0.0]",
            "center = [inf, 1.0, 0.0]",
        )),
        &[],
        &["scene.toml:19", "objects[0].center", "finite"],
    );
    fails(
        "inf-light",
        Some(&with(
            "position = [2.0, 4.0, 3.0]",
            "position = [2.0, -inf, 3.0]",
        )),
        &[],
        &["scene.toml:15", "lights[0].position"],
    );
}

#[test]
fn unwritable_output_path() {
    fails(
        "unwritable",
        Some(GOOD),
        &["-o", "/nonexistent/dir/out.png"],
        &["/nonexistent/dir/out.png", "cannot write"],
    );
}

#[test]
fn unknown_output_format() {
    fails(
        "format",
        Some(GOOD),
        &["-o", "out.jpg"],
        &["out.jpg", "format"],
    );
}

#[test]
fn missing_and_malformed_obj_files() {
    let mesh = |file: &str| format!("{GOOD}\n[[objects]]\ntype = \"mesh\"\nfile = \"{file}\"\n");
    fails(
        "missing-obj",
        Some(&mesh("nothing.obj")),
        &[],
        &["scene.toml:25", "objects[1].file", "nothing.obj"],
    );
    let dir = case_dir("malformed-obj");
    std::fs::write(
        dir.join("bad.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n",
    )
    .unwrap();
    let text = mesh("bad.obj");
    // `fails` recreates the folder; write the OBJ after it does.
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, &text).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(["render", "--backend", "cpu", "-o"])
        .arg(dir.join("out.png"))
        .arg(&scene)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1));
    assert!(stderr.contains("bad.obj:5"), "{stderr}");
    assert!(!Path::new(&dir.join("out.png")).exists());
}

/// Render a one-mesh scene of OBJ text; returns (exit code, stderr).
fn render_obj(name: &str, obj: &str) -> (Option<i32>, String) {
    let dir = case_dir(&format!("obj-{name}"));
    std::fs::write(dir.join("mesh.obj"), obj).unwrap();
    let scene = dir.join("scene.toml");
    // Lit, so that a good OBJ renders without any warning (a scene without lights gets one).
    std::fs::write(&scene, "[camera]\nposition = [0.0, 0.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[[lights]]\ntype = \"point\"\nposition = [0.0, 2.0, 3.0]\n[[objects]]\ntype = \"mesh\"\nfile = \"mesh.obj\"\n").unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args([
            "render",
            "--backend",
            "cpu",
            "-q",
            "--width",
            "8",
            "--height",
            "8",
            "-o",
        ])
        .arg(dir.join("out.png"))
        .arg(&scene)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    (output.status.code(), stderr)
}

const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn malformed_obj_files_fail_with_file_and_line() {
    let cases = [
        ("zero-index", format!("{TRI}f 0 1 2\n"), "mesh.obj:4"),
        ("out-of-range", format!("{TRI}f 1 2 9\n"), "mesh.obj:4"),
        (
            "negative-out-of-range",
            format!("{TRI}f -1 -2 -9\n"),
            "mesh.obj:4",
        ),
        (
            "huge-index",
            format!("{TRI}f 1 2 99999999999999999999\n"),
            "mesh.obj:4",
        ),
        (
            "nan-vertex",
            "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n".to_string(),
            "mesh.obj:2",
        ),
        (
            "inf-vertex",
            "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n".to_string(),
            "mesh.obj:2",
        ),
        (
            "bad-number",
            "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n".to_string(),
            "mesh.obj:2",
        ),
        (
            "short-texcoord",
            format!("{TRI}vt 0.5\nf 1/1 2/1 3/1\n"),
            "mesh.obj:4",
        ),
        ("no-faces", TRI.to_string(), "no faces"),
        ("empty", String::new(), "no faces"),
        ("binary", "\u{0}\u{1}\u{2}\u{fffd}".to_string(), "mesh.obj"),
    ];
    for (name, text, expect) in cases {
        let (code, stderr) = render_obj(name, &text);
        assert_eq!(code, Some(1), "{name}: {stderr}");
        assert!(
            stderr.lines().count() == 1 && stderr.starts_with("error: ") && stderr.contains(expect),
            "{name}: {stderr}"
        );
    }
}

#[test]
fn repairable_obj_files_load_with_a_warning() {
    // Faces with fewer than three corners are skipped; the rest renders.
    let (code, stderr) = render_obj("short-face", &format!("{TRI}f 1 2\nf 1 2 3\n"));
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("warning:")
            && stderr.contains("mesh.obj:4")
            && stderr.contains("fewer than three"),
        "{stderr}"
    );
    // A missing material library: the scene's (default) material is used.
    let (code, stderr) = render_obj(
        "missing-mtl",
        &format!("mtllib gone.mtl\n{TRI}usemtl x\nf 1 2 3\n"),
    );
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("warning:") && stderr.contains("gone.mtl"),
        "{stderr}"
    );
    // Negative (relative) indices and polygons are fine.
    let (code, stderr) = render_obj("relative", &format!("{TRI}v 1 1 0\nf -4 -3 -2 -1\n"));
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}

#[test]
fn absurd_sizes_are_refused_before_any_allocation() {
    let cases = [
        (
            "huge-width",
            with("width = 16", "width = 1000000"),
            "image.width",
        ),
        (
            "huge-area",
            with("width = 16", "width = 65536").replacen("height = 12", "height = 65536", 1),
            "image",
        ),
        (
            "huge-spp",
            format!("{GOOD}\n[sampling]\nspp = 100000000\n"),
            "sampling.spp",
        ),
        (
            "huge-depth",
            with("height = 12", "height = 12\nmax_depth = 1000"),
            "image.max_depth",
        ),
        (
            "negative-depth",
            with("height = 12", "height = 12\nmax_depth = -1"),
            "image.max_depth",
        ),
    ];
    for (name, text, expect) in cases {
        let start = std::time::Instant::now();
        fails(name, Some(&text), &[], &[expect]);
        assert!(
            start.elapsed().as_secs_f64() < 5.0,
            "{name} took {:?}",
            start.elapsed()
        );
    }
}
