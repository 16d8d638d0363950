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

/// A textured, lit scene of the given analytic objects (TOML `[[objects]]` bodies
/// without their material), reflective to depth 2 when `mirror`.
fn kinds_scene(objects: &[&str], mirror: bool) -> Scene {
    let mut text = String::from(
        r#"
[image]
width = 64
height = 48
background = [0.0, 0.0, 0.0]
ambient = [0.1, 0.1, 0.1]
max_depth = 2
[camera]
position = [0.5, 1.5, 5.0]
look_at = [0.0, 0.3, 0.0]
fov = 45.0
[materials.checker]
diffuse = [0.8, 0.7, 0.6]
specular = [0.3, 0.3, 0.3]
shininess = 20.0
texture = "assets/checker.png"
reflect = REFLECT
[[lights]]
type = "point"
position = [2.0, 4.0, 3.0]
color = [1.0, 1.0, 1.0]
"#,
    );
    text = text.replace("REFLECT", if mirror { "0.4" } else { "0.0" });
    for body in objects {
        text += &format!("[[objects]]\n{body}\nmaterial = \"checker\"\n");
    }
    Scene::from_toml(&text, &common::root().join("kinds.toml")).unwrap_or_else(|e| panic!("{e}"))
}

const SPHERE: &str = "type = \"sphere\"\ncenter = [-0.8, 0.5, 0.0]\nradius = 0.7";
const CYLINDER: &str = "type = \"cylinder\"\nbase = [0.4, -0.2, 0.5]\ntop = [0.6, 1.2, 0.3]\nradius = 0.4\ncaps = true";
const QUAD: &str = "type = \"quad\"\ncorner = [-1.5, -0.3, -1.5]\nedge_u = [3.0, 0.0, 0.0]\nedge_v = [0.0, 2.0, -0.5]";
const PLANE: &str = "type = \"plane\"\npoint = [0.0, -0.3, 0.0]\nnormal = [0.0, 1.0, 0.0]";

/// The features of `kinds_scene(objects)` without mirrors.
fn features_of(objects: &[&str]) -> strahl::frame::Features {
    let scene = kinds_scene(objects, false);
    let buffers = strahl::buffers::SceneBuffers::build(&scene, &Default::default()).unwrap();
    strahl::frame::frame(&scene, &buffers, 8, 8, 2, &scene.sampling).features
}

#[test]
fn the_analytic_kinds_are_the_scenes() {
    use strahl::types::{OBJECT_CYLINDER, OBJECT_PLANE, OBJECT_QUAD, OBJECT_SPHERE};
    let kinds = |objects: &[&str]| features_of(objects).analytic_kinds;
    assert_eq!(kinds(&[SPHERE]), 1 << OBJECT_SPHERE);
    assert_eq!(
        kinds(&[CYLINDER, PLANE]),
        1 << OBJECT_CYLINDER | 1 << OBJECT_PLANE
    );
    assert_eq!(
        kinds(&[QUAD, SPHERE, PLANE, CYLINDER]),
        1 << OBJECT_QUAD | 1 << OBJECT_SPHERE | 1 << OBJECT_PLANE | 1 << OBJECT_CYLINDER
    );
    assert_eq!(kinds(&[]), 0);
}

/// `Features::meshes` (the `MESHES` constant, which compiles the triangle surface code
/// out) is off exactly where a scene has analytic objects alone.
#[test]
fn the_meshes_feature_is_the_scenes() {
    let meshes = |objects: &[&str]| features_of(objects).meshes;
    let torus = "type = \"mesh\"\nfile = \"assets/torus.obj\"";
    assert!(!meshes(&[SPHERE, PLANE]));
    assert!(!meshes(&[QUAD]));
    assert!(meshes(&[torus]));
    assert!(meshes(&[SPHERE, torus]));
}

/// Each analytic kind alone, pairs of them and all four, with and without a ray tree:
/// the GPU path (whose shader keeps only the scene's kinds: `SPHERES`, `CYLINDERS`,
/// `QUAD_SHAPES`, `PLANES`) renders what the CPU twin does, and the objects are there.
#[test]
fn each_analytic_kind_alone_matches_on_gpu_and_cpu() {
    let Some(gpu) = common::gpu() else { return };
    let cases: [(&str, &[&str]); 7] = [
        ("sphere", &[SPHERE]),
        ("cylinder", &[CYLINDER]),
        ("quad", &[QUAD]),
        ("plane", &[PLANE]),
        ("cylinder-quad", &[CYLINDER, QUAD]),
        ("plane-cylinder", &[PLANE, CYLINDER]),
        ("all", &[SPHERE, CYLINDER, QUAD, PLANE]),
    ];
    for (name, objects) in cases {
        for mirror in [false, true] {
            let scene = kinds_scene(objects, mirror);
            let cpu = common::cpu(&scene);
            let lit = common::lit_pixels(&cpu);
            assert!(lit > 150, "{name}: only {lit} pixels show an object");
            let gpu_image = common::render(&scene, Backend::Gpu(gpu));
            common::assert_images_close(
                &format!("kinds-{name}-{mirror}"),
                &gpu_image,
                &cpu,
                0.5,
                2,
                0.995,
            );
        }
    }
}
