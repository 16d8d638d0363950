//! Models from the command line and malformed model files: `strahl render MODEL`,
//! `strahl scene MODEL`, `strahl thumbnails`, bare-model framing, and malformed
//! glTF/GLB/PLY files failing with one clear line (never a panic). Optional checks over
//! `../shared/models` skip when it is absent.

use crate::common;
use crate::model_data;

use model_data::{Gltf, Storage, glb, pyramid, scene_around, temp_dir};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;
use strahl::model::{BareOptions, View, bare_scene};
use strahl::scene::Scene;

fn strahl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_strahl"))
}

/// Loading `file` (through a scene) fails with one line naming the file and `what`.
fn fails_clearly(dir: &Path, file: &str, what: &str) {
    let scene = scene_around(
        dir,
        "bad",
        &format!("type = \"mesh\"\nfile = \"{file}\""),
        "",
    );
    let result = std::panic::catch_unwind(|| Scene::load(&scene).map(|_| ()));
    let e = result
        .unwrap_or_else(|_| panic!("{file}: loading panicked"))
        .expect_err(file)
        .to_string();
    assert!(
        e.contains(file),
        "{file}: the message does not name the file: {e}"
    );
    assert!(e.contains(what), "{file}: expected `{what}` in: {e}");
    assert!(!e.contains('\n'), "{file}: more than one line: {e}");
}

#[test]
fn malformed_gltf_glb_and_ply_fail_with_one_clear_line() {
    let dir = temp_dir("malformed");
    let mesh = pyramid();
    let good = mesh.gltf(Some(5123), false);
    std::fs::write(
        dir.join("json.gltf"),
        b"{\"asset\": {\"version\": \"2.0\"}, ",
    )
    .unwrap();
    fails_clearly(&dir, "json.gltf", "malformed glTF JSON");

    // Every truncation of a GLB fails cleanly.
    let path = good.write(&dir, "whole", Storage::Glb);
    let bytes = std::fs::read(&path).unwrap();
    for cut in (0..bytes.len())
        .step_by(7)
        .chain([12, 19, 20, bytes.len() - 1])
    {
        std::fs::write(dir.join("cut.glb"), &bytes[..cut]).unwrap();
        let scene = scene_around(&dir, "cut", "type = \"mesh\"\nfile = \"cut.glb\"", "");
        let r = std::panic::catch_unwind(|| Scene::load(&scene).map(|_| ()));
        let e = r
            .unwrap_or_else(|_| panic!("cut at {cut}: panicked"))
            .expect_err("truncated");
        assert!(e.to_string().contains("cut.glb"), "{e}");
    }
    std::fs::write(dir.join("chunk.glb"), &bytes[..bytes.len() - 8]).unwrap();
    fails_clearly(&dir, "chunk.glb", "GLB");

    // An accessor reading past its view.
    let mut g = mesh.gltf(Some(5123), false);
    g.root["accessors"][0]["count"] = json!(500);
    g.write(&dir, "range", Storage::DataUri);
    fails_clearly(&dir, "range.gltf", "run past the end of bufferViews[0]");
    // An accessor index that does not exist.
    let mut g = mesh.gltf(Some(5123), false);
    g.root["meshes"][0]["primitives"][0]["indices"] = json!(42);
    g.write(&dir, "index", Storage::DataUri);
    fails_clearly(&dir, "index.gltf", "invalid glTF");
    // A buffer file that is missing.
    let mut g = mesh.gltf(Some(5123), false);
    g.write(&dir, "missing", Storage::External);
    std::fs::remove_file(dir.join("missing.bin")).unwrap();
    fails_clearly(&dir, "missing.gltf", "missing.bin");
    // A GLB whose buffer refers to a binary chunk it lacks.
    let text = serde_json::to_vec(&{
        let mut r = mesh.gltf(Some(5123), false).root;
        r["buffers"] = json!([{"byteLength": 100}]);
        r
    })
    .unwrap();
    let mut no_bin = glb(&text, &[]);
    no_bin.truncate(12 + 8 + text.len().div_ceil(4) * 4);
    let total = no_bin.len() as u32;
    no_bin[8..12].copy_from_slice(&total.to_le_bytes());
    std::fs::write(dir.join("nobin.glb"), no_bin).unwrap();
    fails_clearly(&dir, "nobin.glb", "binary chunk");
    // A data URI that is not base64.
    g = mesh.gltf(Some(5123), false);
    let mut root = g.root.clone();
    root["buffers"] = json!([{"byteLength": g.bin.len(), "uri": "data:application/octet-stream;base64,@@not*base64@@"}]);
    std::fs::write(dir.join("b64.gltf"), serde_json::to_vec(&root).unwrap()).unwrap();
    fails_clearly(&dir, "b64.gltf", "base64");
    // A required extension strahl lacks is an error; an optional one only a warning.
    let mut g = mesh.gltf(Some(5123), false);
    g.root["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    g.use_extension("KHR_draco_mesh_compression");
    g.write(&dir, "draco", Storage::DataUri);
    fails_clearly(&dir, "draco.gltf", "KHR_draco_mesh_compression");
    let mut g = mesh.gltf(Some(5123), false);
    g.use_extension("EXT_unknown_thing");
    g.write(&dir, "optional", Storage::DataUri);
    Scene::load(&scene_around(
        &dir,
        "opt",
        "type = \"mesh\"\nfile = \"optional.gltf\"",
        "",
    ))
    .unwrap();

    // A node that is its own child, and an accessor of a billion zeros.
    let mut g = mesh.gltf(Some(5123), false);
    g.root["nodes"][0]["children"] = json!([0]);
    g.write(&dir, "cycle", Storage::DataUri);
    fails_clearly(&dir, "cycle.gltf", "node");
    let mut g = mesh.gltf(Some(5123), false);
    let huge =
        g.push_accessor(json!({"componentType": 5126, "count": 1_000_000_000u64, "type": "VEC3"}));
    g.root["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(huge);
    g.write(&dir, "zeros", Storage::DataUri);
    fails_clearly(&dir, "zeros.gltf", "accessors[4]");
    std::fs::write(dir.join("huge.ply"), "ply\nformat ascii 1.0\nelement vertex 200000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n").unwrap();
    fails_clearly(&dir, "huge.ply", "ends before");

    // PLY: truncated binary, an index out of range, a word that is no number, no header end.
    let ply = mesh.ply("binary_little_endian");
    std::fs::write(dir.join("short.ply"), &ply[..ply.len() - 5]).unwrap();
    fails_clearly(&dir, "short.ply", "ends");
    let text = String::from_utf8(mesh.ply("ascii")).unwrap();
    std::fs::write(dir.join("index.ply"), text.replace("3 0 1 2", "3 0 1 9")).unwrap();
    fails_clearly(&dir, "index.ply", "refers to vertex 9");
    std::fs::write(
        dir.join("word.ply"),
        text.replacen("-1 0 -1", "-1 zero -1", 1),
    )
    .unwrap();
    fails_clearly(&dir, "word.ply", "not a number");
    std::fs::write(
        dir.join("header.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\n",
    )
    .unwrap();
    fails_clearly(&dir, "header.ply", "end_header");
    for cut in 0..ply.len() {
        let r =
            std::panic::catch_unwind(|| strahl::scene::ply::parse(&ply[..cut], Path::new("c.ply")));
        assert!(r.expect("no panic").is_err(), "cut at {cut}");
    }

    // The command line: exit status 1, one `error:` line, no panic.
    let out = strahl()
        .args(["render", "--backend", "cpu", "-o"])
        .arg(dir.join("x.png"))
        .arg(dir.join("b64.gltf"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: ") && stderr.contains("b64.gltf"),
        "{stderr}"
    );
}

/// A mesh of scattered points (as thin triangles) of the given size around `offset`.
fn scattered(dir: &Path, name: &str, size: f32, offset: [f32; 3]) -> PathBuf {
    let mut s = String::new();
    let mut x = 12345u32;
    let mut rnd = || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x as f32 / u32::MAX as f32 - 0.5
    };
    for _ in 0..60 {
        let p = [rnd() * size, rnd() * size * 0.5, rnd() * size * 2.0];
        s += &format!(
            "v {} {} {}\n",
            p[0] + offset[0],
            p[1] + offset[1],
            p[2] + offset[2]
        );
    }
    for k in 0..20 {
        s += &format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3);
    }
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, s).unwrap();
    path
}

#[test]
fn bare_model_framing_keeps_every_vertex_inside_the_image() {
    let dir = temp_dir("framing");
    let cases = [
        (0.002, [0.0, 0.0, 0.0]),
        (1.0, [5.0, -3.0, 2.0]),
        (5000.0, [1e4, 2e4, -3e4]),
        (0.5, [300.0, 0.0, 0.0]),
    ];
    for (k, (size, offset)) in cases.into_iter().enumerate() {
        let path = scattered(&dir, &format!("m{k}"), size, offset);
        for view in [
            None,
            Some(View::Front),
            Some(View::Side),
            Some(View::Top),
            Some(View::Iso),
        ] {
            for (w, h) in [(640, 480), (100, 300)] {
                let options = BareOptions {
                    view,
                    width: Some(w),
                    height: Some(h),
                    ..Default::default()
                };
                let scene = bare_scene(&path, &options).unwrap();
                let c = &scene.camera;
                let tan = (c.fov.to_radians() * 0.5).tan() as f64;
                let (f, u) = (c.forward.as_dvec3(), c.up.as_dvec3());
                let r = f.cross(u).normalize();
                let aspect = w as f64 / h as f64;
                let text = std::fs::read_to_string(&path).unwrap();
                for line in text.lines().filter(|l| l.starts_with("v ")) {
                    let p: Vec<f64> = line[2..]
                        .split_whitespace()
                        .map(|x| x.parse().unwrap())
                        .collect();
                    let d = glam::DVec3::new(p[0], p[1], p[2]) - c.position.as_dvec3();
                    let z = d.dot(f);
                    assert!(z > 0.0, "vertex behind the camera");
                    let sx = d.dot(r) / (z * tan * aspect);
                    let sy = d.dot(u) / (z * tan);
                    assert!(
                        sx.abs() < 1.0 && sy.abs() < 1.0,
                        "case {k} {view:?} {w}x{h}: ({sx}, {sy}) outside"
                    );
                }
            }
        }
    }
}

#[test]
fn bare_models_render_and_write_the_same_scene_file() {
    let dir = temp_dir("bare");
    std::fs::write(dir.join("p.ply"), pyramid().ply("ascii")).unwrap();
    let bare = dir.join("bare.png");
    let out = strahl()
        .args([
            "render",
            "--backend",
            "cpu",
            "--quiet",
            "--width",
            "48",
            "--height",
            "32",
            "--smooth",
            "--view",
            "iso",
            "-o",
        ])
        .arg(&bare)
        .arg(dir.join("p.ply"))
        .output()
        .unwrap();
    common::assert_success(&out);
    let sub = dir.join("scenes");
    std::fs::create_dir_all(&sub).unwrap();
    let toml = sub.join("p.toml");
    let out = strahl()
        .args([
            "scene", "--width", "48", "--height", "32", "--smooth", "--view", "iso", "-o",
        ])
        .arg(&toml)
        .arg(dir.join("p.ply"))
        .output()
        .unwrap();
    common::assert_success(&out);
    let text = std::fs::read_to_string(&toml).unwrap();
    assert!(
        text.contains("file = \"../p.ply\"") && text.contains("smooth = true"),
        "{text}"
    );
    let from_file = dir.join("file.png");
    let out = strahl()
        .args(["render", "--backend", "cpu", "--quiet", "-o"])
        .arg(&from_file)
        .arg(&toml)
        .output()
        .unwrap();
    common::assert_success(&out);
    let (a, b) = (common::load_png(&bare), common::load_png(&from_file));
    common::assert_images_close("bare-vs-scene", &a, &b, 0.0, 0, 1.0);
    // The model is lit and stands out from the background and ground.
    let distinct: std::collections::HashSet<[u8; 3]> =
        a.srgb8().chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    assert!(
        distinct.len() > 20,
        "a flat image: {} colours",
        distinct.len()
    );
    // A glTF with its own camera renders through it (its aspect sets the width).
    let mut g: Gltf = pyramid().gltf(Some(5123), false);
    let cam = g.camera(json!({"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1, "aspectRatio": 2.0}}));
    g.node(json!({"camera": cam, "translation": [0.0, 0.7, 5.0]}), true);
    let path = g.write(&dir, "cam", Storage::Glb);
    let scene = bare_scene(
        &path,
        &BareOptions {
            height: Some(40),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!((scene.image.width, scene.image.height), (80, 40));
    assert!((scene.camera.position - glam::Vec3::new(0.0, 0.7, 5.0)).length() < 1e-5);
}

#[test]
fn thumbnails_of_a_folder_with_a_broken_file_render_the_rest() {
    let dir = temp_dir("thumbs");
    let models = dir.join("models");
    std::fs::create_dir_all(&models).unwrap();
    let mesh = pyramid();
    std::fs::write(models.join("a.obj"), mesh.obj()).unwrap();
    std::fs::write(models.join("b.ply"), mesh.ply("binary_big_endian")).unwrap();
    mesh.gltf(None, true).write(&models, "c", Storage::Glb);
    std::fs::write(models.join("broken.glb"), b"glTF\x02\0\0\0garbage").unwrap();
    std::fs::write(models.join("notes.txt"), "not a model").unwrap();
    let out_dir = dir.join("out");
    let out = strahl()
        .args(["thumbnails", "--backend", "cpu", "--size", "24", "-o"])
        .arg(&out_dir)
        .arg(&models)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "one failure: {stdout}{stderr}");
    assert!(stderr.contains("broken.glb"), "{stderr}");
    assert!(
        stdout.contains("3 of 4 models rendered, 1 failed") && stdout.contains("models/s"),
        "{stdout}"
    );
    for name in ["a", "b", "c"] {
        let img = common::load_png(&out_dir.join(format!("{name}.png")));
        assert_eq!((img.width, img.height), (24, 24));
    }
    assert!(!out_dir.join("broken.png").exists());
}

/// `../shared/models` beside the repository, or `None` with the reason printed.
fn shared_models() -> Option<Vec<PathBuf>> {
    let dir = common::root().join("..").join("shared").join("models");
    if !dir.is_dir() {
        common::skip(&format!("shared models: {} is absent", dir.display()));
        return None;
    }
    strahl::thumbnails::expand(&[dir]).ok()
}

#[test]
fn shared_models_load_and_frame() {
    let Some(models) = shared_models() else {
        return;
    };
    for path in models {
        let scene = bare_scene(&path, &BareOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.triangle_count() > 0, "{}", path.display());
    }
}
