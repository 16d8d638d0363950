//! The command line: the example scene renders on every backend choice, `auto` falls
//! back to the CPU with a warning, `info` lists adapters, and the scene keys spelled out
//! in the issues parse as written.

use crate::common;

use std::process::Command;

fn strahl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_strahl"))
}

#[test]
fn auto_falls_back_to_the_cpu_with_a_warning() {
    let out = common::output_dir().join("cli-fallback.png");
    // No adapter exists for a backend this platform lacks.
    let output = strahl()
        .args([
            "render",
            "scenes/example.toml",
            "--width",
            "64",
            "--height",
            "48",
            "-o",
        ])
        .arg(&out)
        .env("WGPU_BACKEND", if cfg!(windows) { "metal" } else { "dx12" })
        .current_dir(common::root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning:") && stderr.contains("CPU"),
        "{stderr}"
    );
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (64, 48));
}

#[test]
fn gpu_backend_without_an_adapter_is_an_error() {
    let out = common::output_dir().join("cli-nogpu.png");
    let _ = std::fs::remove_file(&out);
    let output = strahl()
        .args(["render", "scenes/example.toml", "--backend", "gpu", "-o"])
        .arg(&out)
        .env("WGPU_BACKEND", if cfg!(windows) { "metal" } else { "dx12" })
        .current_dir(common::root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.starts_with("error: GPU:"), "{stderr}");
    assert!(!out.exists());
}

#[test]
fn wgpu_adapter_name_that_matches_nothing_is_an_error() {
    let output = strahl()
        .args([
            "render",
            "scenes/example.toml",
            "--backend",
            "gpu",
            "-o",
            "/tmp/never.png",
        ])
        .env("WGPU_ADAPTER_NAME", "no such adapter anywhere")
        .current_dir(common::root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("WGPU_ADAPTER_NAME"), "{stderr}");
}

#[test]
fn info_lists_adapters() {
    let output = strahl().arg("info").output().unwrap();
    assert!(output.status.success());
    let stdout = String::from_utf8_lossy(&output.stdout);
    if common::gpu().is_some() {
        let name = &common::gpu().unwrap().info.name;
        assert!(stdout.contains(name.as_str()), "{stdout}");
    }
}

#[test]
fn cpu_and_gpu_flags_render_the_example() {
    for backend in ["cpu", "gpu"] {
        if backend == "gpu" && common::gpu().is_none() {
            continue;
        }
        let out = common::output_dir().join(format!("cli-{backend}.png"));
        let status = strahl()
            .args([
                "render",
                "scenes/example.toml",
                "-q",
                "--width",
                "80",
                "--height",
                "60",
                "--backend",
                backend,
                "-o",
            ])
            .arg(&out)
            .current_dir(common::root())
            .status()
            .unwrap();
        assert!(status.success());
        assert_eq!(image::open(&out).unwrap().width(), 80);
    }
}

/// The scene snippet of the first issue, as written (with its mesh pointing at one of ours).
#[test]
fn the_issue_scene_keys_parse_as_written() {
    let text = r#"
[image]
width = 640
height = 480
background = [0.05, 0.05, 0.08]   # linear RGB
ambient = [0.1, 0.1, 0.1]         # ambient light colour E_ambient
max_depth = 5                     # bound on secondary rays (used by later issues)

[camera]
position = [0.0, 1.0, 5.0]
look_at = [0.0, 0.5, 0.0]
up = [0.0, 1.0, 0.0]
fov = 40.0                        # vertical field of view, degrees

[materials.grey]
ambient = [0.2, 0.2, 0.2]
diffuse = [0.8, 0.8, 0.8]
specular = [0.3, 0.3, 0.3]
shininess = 32.0

[[lights]]
type = "point"                    # no distance falloff unless falloff = "inverse_square"
position = [2.0, 4.0, 3.0]
color = [1.0, 1.0, 1.0]

[[lights]]
type = "directional"
direction = [-1.0, -1.0, -0.5]    # the direction the light travels
color = [0.5, 0.5, 0.5]

[[objects]]
type = "sphere"
center = [0.0, 1.0, 0.0]
radius = 1.0
material = "grey"

[[objects]]
type = "mesh"
file = "assets/torus.obj"
material = "grey"                 # optional for meshes with an .mtl
transform = [{ scale = [2.0, 2.0, 2.0] }, { rotate = [0.0, 30.0, 0.0] }, { translate = [0.0, 0.0, 1.0] }]

[[objects]]
type = "triangle"
vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]

[[objects]]
type = "plane"
"#;
    let scene = strahl::scene::Scene::from_toml(text, &common::root().join("issue.toml")).unwrap();
    assert_eq!(
        (scene.image.width, scene.image.height, scene.image.max_depth),
        (640, 480, 5)
    );
    assert_eq!(scene.lights.len(), 2);
    assert_eq!(scene.world_mesh.triangles.len(), 480 + 1);
    assert_eq!(scene.objects.len(), 2, "sphere and plane");
    // The mesh went through scale 2, rotate 30° about y, translate z by 1: its
    // vertices lie within 2 * (0.7 + 0.3) of (0, 0, 1).
    let far = scene
        .world_mesh
        .positions
        .iter()
        .map(|p| (*p - glam::Vec3::new(0.0, 0.0, 1.0)).length())
        .fold(0.0f32, f32::max);
    assert!((far - 2.0).abs() < 1e-3, "{far}");
}

/// `assets/` holds exactly what `strahl assets` makes.
#[test]
fn assets_are_the_generators_output() {
    for mesh in strahl::assets::meshes() {
        let committed =
            std::fs::read_to_string(common::root().join("assets").join(mesh.name)).unwrap();
        assert!(
            committed == mesh.text,
            "assets/{} differs from `strahl assets` output",
            mesh.name
        );
    }
}

#[test]
fn bench_against_shaders_prints_a_paired_row() {
    if common::gpu().is_none() {
        return;
    }
    let output = strahl()
        .args([
            "bench",
            "scenes/example.toml",
            "--backend",
            "gpu",
            "--frames",
            "2",
            "--against-shaders",
            "shaders",
            "--json",
        ])
        .current_dir(common::root())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    common::assert_success(&output);
    let rows: Vec<&str> = stdout.lines().collect();
    assert_eq!(rows.len(), 2, "{stdout}");
    let field = |row: &str, key: &str| -> String {
        let start = row
            .find(&format!("\"{key}\":"))
            .unwrap_or_else(|| panic!("{key} in {row}"));
        let rest = &row[start + key.len() + 3..];
        rest[..rest.find([',', '}']).unwrap()].to_string()
    };
    assert_eq!(field(rows[0], "shaders"), "null");
    assert_eq!(field(rows[1], "shaders"), "\"shaders\"");
    assert_eq!(field(rows[0], "paired_speedup"), "null");
    let speedup: f64 = field(rows[1], "paired_speedup").parse().unwrap();
    assert!(speedup > 0.2 && speedup < 5.0, "{speedup}");
    for key in ["rays_primary", "rays_shadow", "rays_secondary"] {
        assert_eq!(field(rows[0], key), field(rows[1], key), "{key}");
    }
}

#[test]
fn against_shaders_needs_the_gpu_backend() {
    let output = strahl()
        .args([
            "bench",
            "scenes/example.toml",
            "--backend",
            "cpu",
            "--against-shaders",
            "shaders",
        ])
        .current_dir(common::root())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--against-shaders"), "{stderr}");
}

#[test]
fn a_missing_shader_dir_is_an_error_even_with_auto() {
    let out = common::output_dir().join("cli-no-shader-dir.png");
    let _ = std::fs::remove_file(&out);
    let output = strahl()
        .args([
            "render",
            "scenes/example.toml",
            "--width",
            "32",
            "--height",
            "24",
            "-o",
        ])
        .arg(&out)
        .env("STRAHL_SHADER_DIR", "no/such/shader/dir")
        .current_dir(common::root())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("no/such/shader/dir"), "{stderr}");
    assert!(!out.exists());
}
