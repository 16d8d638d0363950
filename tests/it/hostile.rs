//! Hostile input at scale (issue 14): huge scene files, files that are not regular
//! files, reads past the documented limits, huge images, and the smaller cases.

use crate::common;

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

const SPHERE: &str = "[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n";

fn render_ok(dir: &Path, args: &[&str], envs: &[(&str, &str)]) -> String {
    let o = strahl_bounded(dir, args, envs);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {stderr}");
    stderr
}

#[test]
fn a_250_character_output_name_is_written() {
    let dir = case_dir("long-name");
    std::fs::write(dir.join("s.toml"), format!("{CAMERA}{SPHERE}")).unwrap();
    let name = format!("{}.png", "n".repeat(246));
    assert_eq!(name.len(), 250);
    render_ok(
        &dir,
        &["render", "s.toml", "--backend", "cpu", "-o", &name],
        &[],
    );
    assert!(dir.join(&name).is_file());
    // Its AOV siblings too (whose temporaries must not clash).
    let name = format!("{}.png", "m".repeat(236));
    render_ok(
        &dir,
        &[
            "render",
            "s.toml",
            "--backend",
            "cpu",
            "--aov",
            "depth,normal",
            "-o",
            &name,
        ],
        &[],
    );
    assert!(dir.join(format!("{}.depth.png", "m".repeat(236))).is_file());
}

#[test]
fn the_diff_image_takes_the_format_of_its_extension() {
    let dir = case_dir("diff-image");
    image::RgbImage::from_pixel(8, 8, image::Rgb([10, 20, 30]))
        .save(dir.join("a.png"))
        .unwrap();
    image::RgbImage::from_pixel(8, 8, image::Rgb([12, 20, 30]))
        .save(dir.join("b.png"))
        .unwrap();
    for (name, magic) in [
        ("d.exr", &[0x76u8, 0x2f, 0x31, 0x01][..]),
        ("d.png", b"\x89PNG"),
    ] {
        let o = strahl_bounded(&dir, &["diff", "a.png", "b.png", "--diff-image", name], &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(dir.join(name)).unwrap();
        assert_eq!(&bytes[..4], magic, "{name}");
    }
    let d = image::open(dir.join("d.exr")).unwrap().to_rgb32f();
    assert!(
        (d.get_pixel(0, 0)[0] - 16.0 / 255.0).abs() < 0.01,
        "{:?}",
        d.get_pixel(0, 0)
    );
}

#[test]
fn bad_environment_values_are_errors() {
    let dir = case_dir("environment");
    std::fs::write(dir.join("s.toml"), format!("{CAMERA}{SPHERE}")).unwrap();
    let args = ["render", "s.toml", "-o", "o.png"];
    for value in ["abc", "-1", "17592186044416"] {
        let o = strahl_bounded(&dir, &args, &[("STRAHL_MAX_BINDING_MIB", value)]);
        let e = one_error(value, &o);
        assert!(
            e.contains("STRAHL_MAX_BINDING_MIB") && e.contains("not a whole number of MiB"),
            "{e}"
        );
    }
    let o = strahl_bounded(&dir, &args, &[("WGPU_BACKEND", "bogus")]);
    let e = one_error("WGPU_BACKEND", &o);
    assert!(
        e.contains("WGPU_BACKEND=\"bogus\": unknown backend `bogus`"),
        "{e}"
    );
}

#[test]
fn a_tiny_gaussian_sigma_warns() {
    let dir = case_dir("sigma");
    // A light, so that the only warning left to expect is sigma's.
    let text = format!(
        "{CAMERA}[sampling]\nfilter = \"gaussian\"\nsigma = 1e-30\n{SPHERE}[[lights]]\ntype = \"point\"\nposition = [0, 3, 3]\ncolor = [1, 1, 1]\n"
    );
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let stderr = render_ok(
        &dir,
        &["render", "s.toml", "--backend", "cpu", "-o", "o.png"],
        &[],
    );
    assert!(
        stderr.contains("warning: sigma 1e-30 is below 0.02 pixels"),
        "{stderr}"
    );
    let stderr = render_ok(
        &dir,
        &[
            "render",
            "s.toml",
            "--backend",
            "cpu",
            "--sigma",
            "0.5",
            "-o",
            "o.png",
        ],
        &[],
    );
    assert!(!stderr.contains("warning"), "{stderr}");
}

#[test]
fn small_scales_are_not_singular() {
    let path = Path::new("s.toml");
    for scale in ["1e-5", "1e-10", "[1e-6, 1, 1e6]"] {
        let text = format!("{CAMERA}{SPHERE}transform = [{{ scale = {scale} }}]\n");
        assert!(Scene::from_toml(&text, path).is_ok(), "{scale}");
    }
    for scale in ["0", "[1, 0, 1]", "1e-40"] {
        let text = format!("{CAMERA}{SPHERE}transform = [{{ scale = {scale} }}]\n");
        let e = Scene::from_toml(&text, path).unwrap_err().to_string();
        assert!(e.contains("singular"), "{scale}: {e}");
    }
}

#[test]
fn usage_errors_exit_1_as_documented() {
    let dir = case_dir("usage");
    let o = strahl_bounded(&dir, &["render", "--no-such-flag"], &[]);
    assert_eq!(o.status.code(), Some(1));
    let o = strahl_bounded(&dir, &["frobnicate"], &[]);
    assert_eq!(o.status.code(), Some(1));
    // `strahl diff` keeps 1 for "over --max-rmse": its usage errors exit 2.
    let o = strahl_bounded(&dir, &["diff", "--no-such-flag"], &[]);
    assert_eq!(o.status.code(), Some(2));
    let o = strahl_bounded(&dir, &["--help"], &[]);
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn an_11000_texel_texture_becomes_8192_and_says_why_on_the_cpu() {
    let dir = case_dir("texture-11000");
    image::RgbImage::from_pixel(11_000, 4, image::Rgb([200, 100, 50]))
        .save(dir.join("wide.png"))
        .unwrap();
    let text = texture_scene("wide.png");
    let scene = Scene::from_toml(&text, &dir.join("scene.toml")).unwrap();
    assert_eq!(
        (scene.textures[0].width, scene.textures[0].height),
        (8192, 3)
    );
    std::fs::write(dir.join("scene.toml"), &text).unwrap();
    let stderr = render_ok(
        &dir,
        &["render", "scene.toml", "--backend", "cpu", "-o", "o.png"],
        &[],
    );
    assert!(stderr.contains("downscaled to 8192x3"), "{stderr}");
    assert!(!stderr.contains("GPU memory"), "{stderr}");
}

/// A 16384 x 16384 RGB PNG (768 MiB decoded, over the image library's default 512 MiB),
/// written once for the tests that need it.
fn png_16384() -> &'static Path {
    static PNG: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PNG.get_or_init(|| {
        use image::ImageEncoder;
        let side = 16_384u32;
        let path = common::output_dir().join("hostile").join("side16384.png");
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        let mut rgb = vec![0u8; (side * side * 3) as usize];
        for (i, row) in rgb.chunks_mut(side as usize * 3).enumerate() {
            row.iter_mut().for_each(|b| *b = (i / 64) as u8);
        }
        let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        image::codecs::png::PngEncoder::new_with_quality(
            file,
            image::codecs::png::CompressionType::Fast,
            image::codecs::png::FilterType::NoFilter,
        )
        .write_image(&rgb, side, side, image::ExtendedColorType::Rgb8)
        .unwrap();
        path
    })
}

#[test]
fn images_of_16384_squared_are_decoded() {
    let png = png_16384();
    // strahl diff reads two of them (the same file twice: identical).
    let dir = case_dir("diff-16384");
    let o = strahl_bounded(
        &dir,
        &["diff", png.to_str().unwrap(), png.to_str().unwrap()],
        &[],
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.starts_with("rmse 0.000000") && stdout.contains("of 268435456 pixels"),
        "{stdout}"
    );
    // As a texture: downscaled to 8192 a side, as documented.
    let texture =
        strahl::scene::Texture::load(png, true, &strahl::error::Location::file("s.toml")).unwrap();
    assert_eq!((texture.width, texture.height), (8192, 8192));
}
