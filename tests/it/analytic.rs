//! Closed-form checks: a diffuse sphere under a directional light (no ambient) matches
//! Lambert's law pixel by pixel within 1/255, on the CPU and the GPU.

use crate::common;

use glam::DVec3;
use strahl::render::Backend;
use strahl::scene::Scene;

const SIZE: u32 = 96;
const DIFFUSE: [f64; 3] = [0.7, 0.5, 0.3];
const LIGHT: [f64; 3] = [0.9, 0.8, 1.0];

fn lambert_scene() -> Scene {
    let text = format!(
        r#"
[image]
width = {SIZE}
height = {SIZE}
background = [0.0, 0.0, 0.0]
ambient = [0.0, 0.0, 0.0]
[camera]
position = [0.3, 0.4, 4.0]
look_at = [0.0, 0.0, 0.0]
fov = 35.0
[materials.matte]
ambient = [0.0, 0.0, 0.0]
diffuse = {DIFFUSE:?}
specular = [0.0, 0.0, 0.0]
[[lights]]
type = "directional"
direction = [-1.0, -0.5, -1.0]
color = {LIGHT:?}
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "matte"
"#
    );
    Scene::from_toml(&text, std::path::Path::new("lambert.toml")).unwrap()
}

/// The exact 8-bit sRGB value of pixel (i, j), or `None` near the silhouette.
fn expected(i: u32, j: u32) -> Option<[u8; 3]> {
    let e = DVec3::new(0.3, 0.4, 4.0);
    let f = (-e).normalize();
    let r = f.cross(DVec3::Y).normalize();
    let u = r.cross(f);
    let tan = (35.0f64.to_radians() / 2.0).tan();
    let sx = 2.0 * (i as f64 + 0.5) / SIZE as f64 - 1.0;
    let sy = 1.0 - 2.0 * (j as f64 + 0.5) / SIZE as f64;
    let d = (f + sx * tan * r + sy * tan * u).normalize();
    // |e + t d| = 1
    let b = e.dot(d);
    let disc = b * b - (e.dot(e) - 1.0);
    if disc.abs() < 2e-3 {
        return None;
    }
    if disc < 0.0 {
        return Some([0, 0, 0]);
    }
    let t = -b - disc.sqrt();
    let n = (e + t * d).normalize();
    let l = -DVec3::new(-1.0, -0.5, -1.0).normalize();
    let cos = n.dot(l).max(0.0);
    Some(std::array::from_fn(|c| {
        strahl::film::linear_to_srgb8((DIFFUSE[c] * LIGHT[c] * cos) as f32)
    }))
}

fn check(backend: Backend, name: &str) {
    let scene = lambert_scene();
    let image = common::render(&scene, backend).srgb8();
    let (mut checked, mut lit) = (0, 0);
    for j in 0..SIZE {
        for i in 0..SIZE {
            let Some(want) = expected(i, j) else { continue };
            let k = 3 * (j * SIZE + i) as usize;
            let got = &image[k..k + 3];
            for c in 0..3 {
                assert!(
                    got[c].abs_diff(want[c]) <= 1,
                    "{name}: pixel ({i}, {j}) channel {c}: got {}, closed form {}",
                    got[c],
                    want[c]
                );
            }
            checked += 1;
            lit += (want[0] > 0) as u32;
        }
    }
    assert!(
        checked > (SIZE * SIZE * 9 / 10) as usize && lit > 1000,
        "{checked} pixels checked, {lit} lit"
    );
}

#[test]
fn lambert_sphere_on_cpu() {
    check(Backend::Cpu(strahl::cpu::Traversal::Bvh), "cpu");
}

#[test]
fn lambert_sphere_on_gpu() {
    if let Some(gpu) = common::gpu() {
        check(Backend::Gpu(gpu), "gpu");
    }
}
