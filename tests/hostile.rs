//! Hostile input at scale (issue 14): huge scene files, files that are not regular
//! files, reads past the documented limits, huge images, and the smaller cases.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use strahl::scene::Scene;

/// A fresh folder for one case.
fn case_dir(name: &str) -> PathBuf {
    let dir = common::output_dir().join("hostile").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The one `error:` line of a failed run with exit code 1, no panic.
fn one_error(name: &str, output: &Output) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{name}: stderr:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{name}: want one error line:\n{stderr}");
    errors[0].to_string()
}

/// A scene of `n` spheres, object `i` (0-based) starting on line `5 + 5 i`.
fn spheres(n: usize) -> String {
    let mut s = String::from("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n\n");
    for i in 0..n {
        s += &format!("[[objects]]\ntype = \"sphere\"\ncenter = [{i}, 0, 0]\nradius = 0.5\n\n");
    }
    s
}

#[test]
fn errors_in_huge_scenes_name_the_line_and_field() {
    let path = Path::new("big.toml");
    let n = 20_000;
    let good = spheres(n);
    let scene = Scene::from_toml(&good, path).unwrap();
    assert_eq!(scene.objects.len(), n);
    assert_eq!(scene.objects[12_345].line, 5 + 5 * 12_345);
    // A value error in object 15000: its radius line.
    let bad = good.replacen(
        "center = [15000, 0, 0]\nradius = 0.5",
        "center = [15000, 0, 0]\nradius = -1",
        1,
    );
    let e = Scene::from_toml(&bad, path).unwrap_err().to_string();
    let line = 5 + 5 * 15_000 + 3;
    assert!(
        e.contains(&format!("big.toml:{line}")) && e.contains("objects[15000].radius"),
        "{e}"
    );
    // A syntax error there: the same message as the whole file parsed as one.
    let bad = good.replacen(
        "radius = 0.5\n\n[[objects]]\ntype = \"sphere\"\ncenter = [15000",
        "radius = 0.5\n\n[[objects]]\ntype = \"sphere\"\ncenter = [15000,",
        1,
    );
    let e = Scene::from_toml(&bad, path).unwrap_err().to_string();
    assert!(
        e.contains(&format!("big.toml:{}", 5 + 5 * 15_000 + 2)),
        "{e}"
    );
    // An unknown key in object 19999.
    let bad = format!(
        "{good}[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\ncolour = 1\n"
    );
    let e = Scene::from_toml(&bad, path).unwrap_err().to_string();
    assert!(
        e.contains(&format!("big.toml:{}", 5 + 5 * n + 4)) && e.contains("colour"),
        "{e}"
    );
}

#[test]
fn errors_in_later_objects_name_their_own_line() {
    // Before, an error inside the n-th `[[objects]]` table was put at the first one's.
    let path = Path::new("few.toml");
    let last = 5 + 5 * 3;
    let cases = [
        (
            "radius = 0.5\ncolour = 1\n",
            "few.toml:24:",
            "unknown field `colour`",
        ),
        (
            "\n",
            &*format!("few.toml:{last}:1"),
            "missing field `radius`",
        ),
    ];
    for (tail, at, message) in cases {
        let text = format!(
            "{}[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\n{tail}",
            spheres(3)
        );
        let e = Scene::from_toml(&text, path).unwrap_err().to_string();
        assert!(e.contains(at) && e.contains(message), "{e}");
    }
}

const CAMERA: &str =
    "[image]\nwidth = 8\nheight = 6\n[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n";

/// Run strahl with `args` in `dir` and env `envs`, killing it after 120 s (a read that
/// blocks must fail the test, not hang it).
fn strahl_bounded(dir: &Path, args: &[&str], envs: &[(&str, &str)]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(args)
        .envs(envs.iter().copied())
        .current_dir(dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed().as_secs() > 120 {
            child.kill().unwrap();
            panic!("strahl {args:?} still running after 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(status.success());
}

fn mesh_scene(file: &str) -> String {
    format!("{CAMERA}[[objects]]\ntype = \"mesh\"\nfile = \"{file}\"\n")
}

fn texture_scene(file: &str) -> String {
    format!(
        "{CAMERA}[materials.t]\ntexture = \"{file}\"\n[[objects]]\ntype = \"sphere\"\n\
         center = [0, 0, 0]\nradius = 1\nmaterial = \"t\"\n"
    )
}

#[test]
fn fifos_devices_and_directories_are_refused() {
    let dir = case_dir("not-regular");
    mkfifo(&dir.join("pipe"));
    std::fs::create_dir_all(dir.join("folder")).unwrap();
    let cases: [(&str, String, &str); 7] = [
        (
            "scene fifo",
            String::new(),
            "FIFO (named pipe), not a regular file",
        ),
        (
            "mesh fifo",
            mesh_scene("pipe"),
            "FIFO (named pipe), not a regular file",
        ),
        (
            "mesh zero",
            mesh_scene("/dev/zero"),
            "a character device, not a regular file",
        ),
        (
            "mesh folder",
            mesh_scene("folder"),
            "a directory, not a regular file",
        ),
        (
            "texture fifo",
            texture_scene("pipe"),
            "FIFO (named pipe), not a regular file",
        ),
        (
            "texture zero",
            texture_scene("/dev/zero"),
            "a character device",
        ),
        (
            "texture folder",
            texture_scene("folder"),
            "a directory, not a regular file",
        ),
    ];
    for (name, scene, expected) in cases {
        let scene_path = if scene.is_empty() {
            "pipe".to_string()
        } else {
            std::fs::write(dir.join("scene.toml"), &scene).unwrap();
            "scene.toml".to_string()
        };
        let o = strahl_bounded(
            &dir,
            &["render", &scene_path, "--backend", "cpu", "-o", "o.png"],
            &[],
        );
        let e = one_error(name, &o);
        assert!(e.contains(expected), "{name}: {e}");
    }
    // A FIFO or /dev/zero as a material library: a warning, and the scene's material.
    for lib in ["pipe", "/dev/zero"] {
        std::fs::write(
            dir.join("m.obj"),
            format!("mtllib {lib}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        )
        .unwrap();
        std::fs::write(dir.join("scene.toml"), mesh_scene("m.obj")).unwrap();
        let o = strahl_bounded(
            &dir,
            &["render", "scene.toml", "--backend", "cpu", "-o", "o.png"],
            &[],
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{lib}: {stderr}");
        assert!(stderr.contains("not a regular file"), "{lib}: {stderr}");
    }
}

#[test]
fn inputs_over_their_limits_fail_with_one_error() {
    let dir = case_dir("limits");
    let limit = [("STRAHL_MAX_INPUT_MIB", "1")];
    let run = |scene: &str| {
        strahl_bounded(
            &dir,
            &["render", scene, "--backend", "cpu", "-o", "o.png"],
            &limit,
        )
    };
    // A 2 MiB scene (comments) over a 1 MiB limit.
    let mut big = mesh_scene("tri.obj");
    big += &"# padding\n".repeat(210_000);
    std::fs::write(dir.join("big.toml"), &big).unwrap();
    let e = one_error("scene", &run("big.toml"));
    assert!(
        e.contains("big.toml: cannot read:")
            && e.contains("over the 1.0 MiB limit for scene files"),
        "{e}"
    );
    // A 2 MiB OBJ.
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::fs::write(
        dir.join("tri.obj"),
        format!("{tri}{}", "# padding\n".repeat(210_000)),
    )
    .unwrap();
    std::fs::write(dir.join("scene.toml"), mesh_scene("tri.obj")).unwrap();
    let e = one_error("mesh", &run("scene.toml"));
    assert!(
        e.contains("over the 1.0 MiB limit for OBJ files")
            && e.contains("asked for by scene.toml:7, objects[0].file"),
        "{e}"
    );
    // A 2 MiB texture file.
    std::fs::write(dir.join("t.png"), vec![0u8; 2 << 20]).unwrap();
    std::fs::write(dir.join("scene.toml"), texture_scene("t.png")).unwrap();
    let e = one_error("texture", &run("scene.toml"));
    assert!(e.contains("over the 1.0 MiB limit for image files"), "{e}");
    // A bad value of the variable itself.
    let o = strahl_bounded(
        &dir,
        &["render", "scene.toml", "--backend", "cpu", "-o", "o.png"],
        &[("STRAHL_MAX_INPUT_MIB", "lots")],
    );
    assert!(
        one_error("variable", &o).contains("STRAHL_MAX_INPUT_MIB=\"lots\" is not a whole number")
    );
}

#[test]
fn a_sparse_2_gb_obj_fails_at_its_first_line() {
    let dir = case_dir("sparse");
    let file = std::fs::File::create(dir.join("sparse.obj")).unwrap();
    file.set_len(2 << 30).unwrap();
    std::fs::write(dir.join("scene.toml"), mesh_scene("sparse.obj")).unwrap();
    let start = std::time::Instant::now();
    let o = strahl_bounded(
        &dir,
        &["render", "scene.toml", "--backend", "cpu", "-o", "o.png"],
        &[],
    );
    let e = one_error("sparse", &o);
    assert!(
        e.contains("sparse.obj:1: the line is longer than 1.0 MiB"),
        "{e}"
    );
    // Streamed: it stops after one line's worth of bytes, not after reading 2 GB.
    assert!(start.elapsed().as_secs() < 60, "{:?}", start.elapsed());
    std::fs::remove_file(dir.join("sparse.obj")).unwrap();
}

#[test]
fn a_mesh_error_names_the_scene_line_that_asked_for_it() {
    let dir = case_dir("mesh-error");
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    std::fs::write(dir.join("scene.toml"), mesh_scene("bad.obj")).unwrap();
    let o = strahl_bounded(
        &dir,
        &["render", "scene.toml", "--backend", "cpu", "-o", "o.png"],
        &[],
    );
    let e = one_error("mesh", &o);
    assert!(
        e.contains("bad.obj:3") && e.contains("(asked for by scene.toml:7, objects[0].file)"),
        "{e}"
    );
}
