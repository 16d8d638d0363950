//! `strahl view` on a virtual display (Xvfb): the scripted screenshot equals `strahl
//! render` of the same camera, scripted and real (xdotool) input move the camera as the
//! README says and `C` prints a block that renders the same view, saves reload the
//! scene (errors keep the last image), and without a display the viewer exits 1.
//! Without Xvfb these skip with a reason; with `CI=true` they fail instead.

use crate::common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// Longest a viewer may run in these tests.
const TIMEOUT: Duration = Duration::from_secs(120);
/// The GPU-against-CPU tolerance of tests/it/gpu_vs_cpu.rs.
const MEAN_BOUND: f64 = 0.5;
const PIXEL_BOUND: u8 = 2;
const FRACTION: f64 = 0.999;

fn strahl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_strahl"))
}

fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

/// A virtual X display, stopped on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Start Xvfb on a free display, or `None` (skip reason printed; a failure in CI).
fn xvfb() -> Option<Xvfb> {
    static NEXT: AtomicU32 = AtomicU32::new(0);
    if Command::new("Xvfb").arg("-help").output().is_err() {
        let reason = "Xvfb is not installed (apt-get install xvfb)";
        assert!(!in_ci(), "CI=true but {reason}");
        common::skip(&format!("view test: {reason}"));
        return None;
    }
    let base = 200 + (std::process::id() % 100) * 20;
    for _ in 0..20 {
        let n = base + NEXT.fetch_add(1, Ordering::SeqCst);
        if Path::new(&format!("/tmp/.X{n}-lock")).exists() {
            continue;
        }
        let Ok(child) = Command::new("Xvfb")
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                "320x240x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
        else {
            continue;
        };
        let mut x = Xvfb {
            child,
            display: format!(":{n}"),
        };
        let socket = format!("/tmp/.X11-unix/X{n}");
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(10) {
            if Path::new(&socket).exists() {
                return Some(x);
            }
            if let Ok(Some(_)) = x.child.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
    panic!("could not start Xvfb on any display");
}

/// A fresh folder for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = common::output_dir().join(format!("view-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small scene: two spheres on a plane, stratified samples and a Gaussian filter.
fn scene_text(red: &str, camera: &str) -> String {
    format!(
        r#"[image]
width = 64
height = 48
background = [0.1, 0.1, 0.15]
ambient = [0.1, 0.1, 0.1]
max_depth = 2

{camera}
[sampling]
sampler = "stratified"
spp = 4
filter = "gaussian"
radius = 1.5

[materials.red]
diffuse = {red}
specular = [0.4, 0.4, 0.4]

[materials.blue]
diffuse = [0.1, 0.3, 0.8]
reflect = 0.3

[materials.ground]
diffuse = [0.6, 0.6, 0.6]

[[lights]]
type = "point"
position = [3.0, 5.0, 4.0]

[[objects]]
type = "sphere"
center = [0.0, 0.6, 0.0]
radius = 0.6
material = "red"

[[objects]]
type = "sphere"
center = [1.2, 0.4, -0.5]
radius = 0.4
material = "blue"

[[objects]]
type = "plane"
material = "ground"
"#
    )
}

const CAMERA: &str = "[camera]
position = [0.0, 1.0, 5.0]
look_at = [0.0, 0.5, 0.0]
up = [0.0, 1.0, 0.0]
fov = 40.0
";

/// Write a file the way editors save: a temporary file renamed over it.
fn save_atomically(path: &Path, text: &str) {
    let tmp = path.with_extension("tmp~");
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

/// Wait for a child with a timeout, collecting its output.
fn wait_output(mut child: Child) -> Output {
    let start = Instant::now();
    loop {
        if let Ok(Some(_)) = child.try_wait() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "the viewer ran past {TIMEOUT:?}; stderr:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// `strahl view` on the display with these arguments, to completion.
fn view(x: &Xvfb, args: &[&str]) -> Output {
    let child = strahl()
        .arg("view")
        .args(args)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let out = wait_output(child);
    common::assert_success(&out);
    out
}

fn render(scene: &Path, out: &Path, backend: &str) {
    let o = strahl()
        .args([
            "render",
            "--quiet",
            "--backend",
            backend,
            "--spp",
            "4",
            "-o",
        ])
        .arg(out)
        .arg(scene)
        .output()
        .unwrap();
    common::assert_success(&o);
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn the_screenshot_equals_strahl_render_on_both_backends() {
    let Some(x) = xvfb() else { return };
    if common::gpu().is_none() {
        return;
    }
    let dir = scratch("screenshot");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, scene_text("[0.8, 0.2, 0.1]", CAMERA)).unwrap();
    for backend in ["gpu", "cpu"] {
        let shot = dir.join(format!("view-{backend}.png"));
        let reference = dir.join(format!("render-{backend}.png"));
        view(
            &x,
            &[
                p(&scene),
                "--backend",
                backend,
                "--exit-after-spp",
                "4",
                "--screenshot",
                p(&shot),
            ],
        );
        render(&scene, &reference, backend);
        let (a, b) = (common::load_png(&shot), common::load_png(&reference));
        assert_eq!((a.width, a.height), (64, 48), "the window's size");
        common::assert_images_close(
            &format!("view-{backend}"),
            &a,
            &b,
            MEAN_BOUND,
            PIXEL_BOUND,
            FRACTION,
        );
    }
}

/// The numbers of `key = [x, y, z]` in a printed camera block.
fn vec3(block: &str, key: &str) -> glam::Vec3 {
    let line = block
        .lines()
        .find(|l| l.starts_with(&format!("{key} =")))
        .unwrap_or_else(|| panic!("no `{key}` in\n{block}"));
    let inner = line.split('[').nth(1).unwrap().trim_end_matches(']');
    let v: Vec<f32> = inner
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    glam::Vec3::new(v[0], v[1], v[2])
}

#[test]
fn scripted_input_moves_the_camera_as_documented_and_c_prints_the_same_view() {
    let Some(x) = xvfb() else { return };
    if common::gpu().is_none() {
        return;
    }
    let dir = scratch("script");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, scene_text("[0.8, 0.2, 0.1]", CAMERA)).unwrap();
    let script = dir.join("input.txt");
    // A drag of a quarter of the 64-pixel width orbits 45 degrees; one wheel line
    // dollies 10% of the way in. They come after the first image, so the refinement
    // restarts on the renderer already built (new camera constants, no new upload).
    std::fs::write(&script, "wait-spp 1\ndrag orbit 16 0\nwheel 1\nkey c\n").unwrap();
    let shot = dir.join("view.png");
    let out = view(
        &x,
        &[
            p(&scene),
            "--script",
            p(&script),
            "--exit-after-spp",
            "4",
            "--screenshot",
            p(&shot),
        ],
    );
    let block = String::from_utf8(out.stdout).unwrap();
    assert!(block.starts_with("[camera]\n"), "{block}");
    let target = glam::Vec3::new(0.0, 0.5, 0.0);
    let start = glam::Vec3::new(0.0, 1.0, 5.0) - target;
    let turned = glam::Quat::from_rotation_y(-std::f32::consts::FRAC_PI_4) * start * 0.9;
    let position = vec3(&block, "position");
    assert!(
        (position - (target + turned)).length() < 1e-3,
        "{position} vs {}",
        target + turned
    );
    assert!((vec3(&block, "look_at") - target).length() < 1e-5);
    // The block, pasted into the scene, renders what the window showed.
    let pasted = dir.join("pasted.toml");
    std::fs::write(&pasted, scene_text("[0.8, 0.2, 0.1]", &block)).unwrap();
    let reference = dir.join("render.png");
    render(&pasted, &reference, "gpu");
    common::assert_images_close(
        "view-script",
        &common::load_png(&shot),
        &common::load_png(&reference),
        MEAN_BOUND,
        PIXEL_BOUND,
        FRACTION,
    );
    // And it differs from the scene's own view.
    let original = dir.join("original.png");
    render(&scene, &original, "gpu");
    assert_ne!(
        common::load_png(&original).srgb8(),
        common::load_png(&shot).srgb8()
    );
}

#[test]
fn real_mouse_and_keys_orbit_and_print_the_camera() {
    let Some(x) = xvfb() else { return };
    if common::gpu().is_none() {
        return;
    }
    if Command::new("xdotool").arg("version").output().is_err() {
        let reason = "xdotool is not installed (apt-get install xdotool)";
        assert!(!in_ci(), "CI=true but {reason}");
        common::skip(&format!("view test: {reason}"));
        return;
    }
    let dir = scratch("xdotool");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, scene_text("[0.8, 0.2, 0.1]", CAMERA)).unwrap();
    let mut child = strahl()
        .args(["view", p(&scene), "--spp-max", "1"])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let xdo = |args: &[&str]| {
        let o = Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &x.display)
            .output()
            .unwrap();
        assert!(o.status.success(), "xdotool {args:?}: {o:?}");
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    };
    let window = xdo(&["search", "--sync", "--onlyvisible", "--name", "strahl view"]);
    let window = window.lines().next().unwrap().to_string();
    // Press C before and after a rightwards left-button drag of 16 pixels.
    let lines = std::sync::mpsc::channel();
    let stdout = child.stdout.take().unwrap();
    let sender = lines.0;
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = sender.send(line);
        }
    });
    let block = |rx: &std::sync::mpsc::Receiver<String>| -> String {
        let mut text = String::new();
        while !text.contains("fov =") {
            let line = rx
                .recv_timeout(Duration::from_secs(30))
                .expect("a [camera] block on stdout");
            text += &(line + "\n");
        }
        text
    };
    // Without a window manager the keyboard goes to the focused window; the window
    // sits at the screen's top left, so screen and window coordinates agree.
    xdo(&["windowfocus", "--sync", &window]);
    let pause = || std::thread::sleep(Duration::from_millis(200));
    xdo(&["mousemove", "20", "20"]);
    pause();
    xdo(&["key", "c"]);
    let before = block(&lines.1);
    xdo(&["mousedown", "1"]);
    pause();
    for step in 1..=4 {
        xdo(&["mousemove", &(20 + 4 * step).to_string(), "20"]);
        pause();
    }
    xdo(&["mouseup", "1"]);
    xdo(&["key", "c"]);
    let after = block(&lines.1);
    xdo(&["key", "Escape"]);
    let out = wait_output(child);
    assert!(out.status.success(), "{out:?}");
    let (p0, p1) = (vec3(&before, "position"), vec3(&after, "position"));
    let target = vec3(&before, "look_at");
    assert!((vec3(&after, "look_at") - target).length() < 1e-5);
    // 16 pixels of the 64-pixel width: 45 degrees about the up axis, to the left.
    let expected =
        target + glam::Quat::from_rotation_y(-std::f32::consts::FRAC_PI_4) * (p0 - target);
    assert!(
        (p1 - expected).length() < 1e-3,
        "orbit moved the eye from {p0} to {p1}, expected {expected}"
    );
}

/// Wait until a file exists.
fn wait_for(path: &Path, child: &mut Child) {
    let start = Instant::now();
    while !path.exists() {
        if let Ok(Some(status)) = child.try_wait() {
            panic!(
                "the viewer exited ({status}) before writing {}",
                path.display()
            );
        }
        assert!(start.elapsed() < TIMEOUT, "no {}", path.display());
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn saving_the_scene_reloads_it_and_a_broken_scene_keeps_the_last_image() {
    let Some(x) = xvfb() else { return };
    if common::gpu().is_none() {
        return;
    }
    let dir = scratch("reload");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, scene_text("[0.8, 0.2, 0.1]", CAMERA)).unwrap();
    let script = dir.join("input.txt");
    let shots: Vec<PathBuf> = (0..4).map(|k| dir.join(format!("shot{k}.png"))).collect();
    std::fs::write(
        &script,
        format!(
            "wait-spp 2\nscreenshot {}\nwait-reload\nwait-spp 2\nscreenshot {}\nwait-reload\nscreenshot {}\nwait-reload\nwait-spp 2\nscreenshot {}\n",
            p(&shots[0]),
            p(&shots[1]),
            p(&shots[2]),
            p(&shots[3])
        ),
    )
    .unwrap();
    let mut child = strahl()
        .args([
            "view",
            p(&scene),
            "--script",
            p(&script),
            "--exit-after-spp",
            "2",
        ])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&shots[0], &mut child);
    save_atomically(&scene, &scene_text("[0.1, 0.8, 0.2]", CAMERA));
    wait_for(&shots[1], &mut child);
    save_atomically(&scene, "[image\nwidth = 64\n");
    wait_for(&shots[2], &mut child);
    save_atomically(&scene, &scene_text("[0.9, 0.9, 0.1]", CAMERA));
    let out = wait_output(child);
    common::assert_success(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let image = |k: usize| common::load_png(&shots[k]).srgb8();
    assert_ne!(image(0), image(1), "the new colour shows");
    assert_eq!(image(1), image(2), "a broken scene keeps the last image");
    assert_ne!(image(2), image(3), "the fixed scene shows");
    assert!(
        stderr.contains(&format!("error: {}:1", scene.display())),
        "the error names the file and line:\n{stderr}"
    );
    assert_eq!(stderr.matches("reloaded").count(), 2, "{stderr}");
}

#[test]
fn without_a_display_the_viewer_exits_1_with_one_line() {
    let dir = scratch("headless");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, scene_text("[0.8, 0.2, 0.1]", CAMERA)).unwrap();
    let out = strahl()
        .args(["view", p(&scene)])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("needs a display"), "{stderr}");
    // The rest of strahl needs none.
    let o = strahl()
        .args(["render", "--quiet", "--backend", "cpu", "-o"])
        .arg(dir.join("out.png"))
        .arg(&scene)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    common::assert_success(&o);
}
