//! A golden-image test of the kind a user's CI would write: render a scene, compare it
//! with a checked-in reference image through `strahl::diff`, fail on any visible change.
//! It runs with `cargo test` (`test = true` in Cargo.toml); after an intended change,
//! `STRAHL_BLESS=1 cargo test --release --example golden_test` rewrites the reference.

use std::path::Path;
use strahl::{Backend, Camera, Light, Material, Renderer, Scene};

/// The scene under test: a red ball and a mirror ball on a floor, lit from the side
/// (`light_x` moves the light).
fn scene_lit_from(light_x: f32) -> Scene {
    let mut b = Scene::builder();
    b.size(96, 64).ambient([0.1, 0.1, 0.1]).camera(Camera {
        position: [0.0, 1.5, 5.0],
        look_at: [0.0, 0.6, 0.0],
        ..Camera::default()
    });
    let floor = b.material(Material::matte([0.7, 0.7, 0.7]));
    let red = b.material(Material::matte([0.8, 0.1, 0.1]));
    let mirror = b.material(Material::mirror());
    b.light(Light::Point {
        position: [light_x, 4.0, 3.0],
        color: [1.0, 1.0, 1.0],
    });
    b.plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], floor)
        .sphere([-0.8, 0.7, 0.0], 0.7, red)
        .sphere([0.9, 0.6, -0.3], 0.6, mirror);
    b.build().expect("a valid scene")
}

fn scene() -> Scene {
    scene_lit_from(3.0)
}

/// Render the scene and compare it with the golden image; the error says what differs.
fn check() -> Result<(), String> {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/golden/spheres.png");
    // The CPU twin: the same image on every machine, no GPU driver needed.
    let cpu = Renderer::new(Backend::Cpu).map_err(|e| e.to_string())?;
    let image = cpu.render(&scene()).map_err(|e| e.to_string())?;
    if std::env::var("STRAHL_BLESS").is_ok_and(|v| v == "1") {
        return image.save(&golden).map_err(|e| e.to_string());
    }
    let d = strahl::diff::compare_with_file(&image, &golden, 2.0 / 255.0)
        .map_err(|e| format!("{e} (STRAHL_BLESS=1 writes the golden image)"))?;
    if d.over > 0 || d.rmse >= 0.5 / 255.0 {
        return Err(format!(
            "{} of {} pixels differ by more than 2/255, RMSE {:.5}, PSNR {:.1} dB",
            d.over, d.pixels, d.rmse, d.psnr
        ));
    }
    // The comparison sees a change: the light half a unit to the side fails it.
    let moved = cpu
        .render(&scene_lit_from(3.5))
        .map_err(|e| e.to_string())?;
    let d =
        strahl::diff::compare_with_file(&moved, &golden, 2.0 / 255.0).map_err(|e| e.to_string())?;
    if d.over == 0 {
        return Err("a moved light went unnoticed".into());
    }
    Ok(())
}

#[test]
fn the_render_matches_its_golden_image() {
    if let Err(e) = check() {
        panic!("{e}");
    }
}

/// `cargo run --release --example golden_test`: the same check as a program.
fn main() -> std::process::ExitCode {
    match check() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("golden image: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
