//! Helpers shared by the integration tests: the GPU (or a reasoned skip), rendering a
//! scene on either backend, and declared image comparisons that leave evidence behind.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use strahl::buffers::AccelOptions;
use strahl::cpu::Traversal;
use strahl::gpu::GpuContext;
use strahl::render::{Backend, render_scene};
use strahl::scene::Scene;
use strahl::tile::RenderOptions;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Run the `strahl` binary from the repository root.
pub fn strahl(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

/// Run the `strahl` binary and require success (its stderr in the failure message).
pub fn strahl_ok(args: &[&str]) -> std::process::Output {
    let out = strahl(args);
    assert!(
        out.status.success(),
        "strahl {args:?}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A fresh, empty folder `group/name` under the test output folder.
pub fn fresh_dir(group: &str, name: &str) -> PathBuf {
    let d = output_dir().join(group).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A path as `&str` (the tests' paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The GPU shared by a test binary, or `None` (with the reason printed) when there is
/// none. With `CI=true` a missing adapter fails the test instead.
pub fn gpu() -> Option<&'static GpuContext> {
    static GPU: OnceLock<Result<GpuContext, String>> = OnceLock::new();
    match GPU.get_or_init(|| GpuContext::new().map_err(|e| e.to_string())) {
        Ok(ctx) => Some(ctx),
        Err(e) => {
            if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") {
                panic!("CI=true but no GPU adapter: {e} (install mesa-vulkan-drivers)");
            }
            skip(&format!("GPU test: {e}"));
            None
        }
    }
}

/// Say that (and why) a test skips its work. Written to the process's stderr directly,
/// not through `eprintln!`, so that the reason shows even while the harness captures
/// test output.
pub fn skip(reason: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "skipping {reason}");
}

/// An image file (PNG, EXR or HDR) read back as linear RGB.
pub fn load_png(path: &Path) -> Rendered {
    strahl::image::Image::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Fail with the command's stderr unless it exited successfully.
pub fn assert_success(output: &std::process::Output) {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// Load a scene from the repository (path relative to the root).
pub fn scene(path: &str) -> Scene {
    Scene::load(&root().join(path)).unwrap_or_else(|e| panic!("{e}"))
}

/// Linear RGB pixels of a render.
pub type Rendered = strahl::image::Image;

/// The pixels of `image` that are not black in 8-bit sRGB (on a black background: the
/// pixels that show something).
pub fn lit_pixels(image: &Rendered) -> usize {
    image
        .srgb8()
        .chunks(3)
        .filter(|p| p.iter().any(|&c| c > 0))
        .count()
}

pub fn render(scene: &Scene, backend: Backend) -> Rendered {
    render_with(scene, backend, &RenderOptions::default())
}

pub fn render_with(scene: &Scene, backend: Backend, options: &RenderOptions) -> Rendered {
    let (film, _, _) = render_scene(scene, &AccelOptions::default(), backend, options)
        .unwrap_or_else(|e| panic!("{e}"));
    Rendered {
        width: scene.image.width,
        height: scene.image.height,
        pixels: film.radiance(),
    }
}

pub fn cpu(scene: &Scene) -> Rendered {
    render(scene, Backend::Cpu(Traversal::Bvh))
}

/// Where failing tests leave their images.
pub fn output_dir() -> PathBuf {
    let dir = root().join("target").join("test-output");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn save_png(path: &Path, width: u32, height: u32, rgb8: &[u8]) {
    image::save_buffer(path, rgb8, width, height, image::ExtendedColorType::Rgb8).unwrap();
}

/// Compare two renders' 8-bit sRGB images: the mean absolute difference must be at most
/// `mean_bound` (in 1/255 units) and at least `fraction` of the pixels must be within
/// `pixel_bound` in every channel. On failure both images and a difference image
/// (magnified 16x) are written to `target/test-output/NAME-*.png`.
pub fn assert_images_close(
    name: &str,
    a: &Rendered,
    b: &Rendered,
    mean_bound: f64,
    pixel_bound: u8,
    fraction: f64,
) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let (pa, pb) = (a.srgb8(), b.srgb8());
    let total: u64 = pa.iter().zip(&pb).map(|(x, y)| x.abs_diff(*y) as u64).sum();
    let mean = total as f64 / pa.len() as f64;
    let within = pa
        .chunks(3)
        .zip(pb.chunks(3))
        .filter(|(x, y)| {
            x.iter()
                .zip(y.iter())
                .all(|(p, q)| p.abs_diff(*q) <= pixel_bound)
        })
        .count();
    let share = within as f64 / (a.width as f64 * a.height as f64);
    if mean > mean_bound || share < fraction {
        let dir = output_dir();
        save_png(&dir.join(format!("{name}-a.png")), a.width, a.height, &pa);
        save_png(&dir.join(format!("{name}-b.png")), b.width, b.height, &pb);
        let diff: Vec<u8> = pa
            .iter()
            .zip(&pb)
            .map(|(x, y)| x.abs_diff(*y).saturating_mul(16))
            .collect();
        save_png(
            &dir.join(format!("{name}-difference.png")),
            a.width,
            a.height,
            &diff,
        );
        panic!(
            "{name}: mean |diff| {mean:.4}/255 (bound {mean_bound}), {:.4}% of pixels within {pixel_bound}/255 (need {:.2}%); images in {}",
            share * 100.0,
            fraction * 100.0,
            dir.display()
        );
    }
}

/// The camera ray through the centre of pixel (i, j), in f64, from the scene's camera
/// as documented (independent of the renderer's code).
pub fn pixel_ray(scene: &Scene, i: u32, j: u32) -> (glam::DVec3, glam::DVec3) {
    let c = &scene.camera;
    let (w, h) = (scene.image.width as f64, scene.image.height as f64);
    let f = c.forward.as_dvec3().normalize();
    let r = f.cross(c.up.as_dvec3()).normalize();
    let u = r.cross(f);
    let tan = ((c.fov as f64).to_radians() * 0.5).tan();
    let sx = 2.0 * (i as f64 + 0.5) / w - 1.0;
    let sy = 1.0 - 2.0 * (j as f64 + 0.5) / h;
    let d = (f + sx * tan * (w / h) * r + sy * tan * u).normalize();
    (c.position.as_dvec3(), d)
}

/// The 8-bit value a texel byte comes out as after sRGB decoding, scaling by `k` and
/// encoding again.
pub fn through_linear(byte: u8, k: f64) -> u8 {
    let lin = strahl::film::srgb_to_linear(byte as f32 / 255.0) as f64 * k;
    strahl::film::linear_to_srgb8(lin as f32)
}
