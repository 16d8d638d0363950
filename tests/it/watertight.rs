//! Watertight triangles and robust ray offsets: a flat disc of long thin fan triangles
//! (all meeting at the centre) lit from above must be lit everywhere, with no ray slipping
//! between triangles, at any size and far from the origin, on every backend and without
//! a BVH; the GPU must agree with the CPU twin.

use crate::common;

use glam::Vec3;
use std::fmt::Write as _;
use strahl::cpu::Traversal;
use strahl::cpu::intersect::{T_INF, intersect_triangle};
use strahl::render::Backend;
use strahl::scene::Scene;
use strahl::types::Triangle;

/// Image side: odd, so that the centre pixel's centre looks at the disc's centre.
const SIDE: u32 = 33;
/// The disc's material: ambient 0.2 under ambient light 1, diffuse 0.8, light from above.
const AMBIENT_ONLY: f32 = 0.2;
const LIT: f32 = 1.0;

/// A flat disc of radius `scale` at height 0.5 `scale` (both moved by `offset`), made of
/// `n` fan triangles around the centre vertex (`f 1 i i+1`), seen from above, lit from
/// straight above by a directional light: every pixel sees the disc.
fn fan_scene(name: &str, n: usize, scale: f32, offset: Vec3) -> Scene {
    let dir = common::output_dir().join(format!("watertight-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let at = |x: f32, y: f32, z: f32| offset + scale * Vec3::new(x, y, z);
    let mut obj = String::new();
    let c = at(0.0, 0.5, 0.0);
    writeln!(obj, "v {} {} {}", c.x, c.y, c.z).unwrap();
    for i in 0..n {
        let a = i as f64 / n as f64 * std::f64::consts::TAU;
        let p = at(a.cos() as f32, 0.5, a.sin() as f32);
        writeln!(obj, "v {} {} {}", p.x, p.y, p.z).unwrap();
    }
    for i in 0..n {
        // Counter-clockwise seen from above (+y).
        let (a, b) = (2 + i, 2 + (i + 1) % n);
        writeln!(obj, "f 1 {b} {a}").unwrap();
    }
    std::fs::write(dir.join("fan.obj"), obj).unwrap();
    let eye = at(0.0, 3.0, 0.0);
    let look = at(0.0, 0.5, 0.0);
    let toml = format!(
        "[image]\nwidth = {SIDE}\nheight = {SIDE}\nbackground = [0.0, 0.0, 0.0]\n\
         ambient = [1.0, 1.0, 1.0]\n\
         [sampling]\nspp = 1\n\
         [camera]\nposition = [{}, {}, {}]\nlook_at = [{}, {}, {}]\nup = [0.0, 0.0, -1.0]\nfov = 20.0\n\
         [materials.disc]\nambient = [{AMBIENT_ONLY}, {AMBIENT_ONLY}, {AMBIENT_ONLY}]\n\
         diffuse = [0.8, 0.8, 0.8]\nspecular = [0.0, 0.0, 0.0]\n\
         [[lights]]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\ncolor = [1.0, 1.0, 1.0]\n\
         [[objects]]\ntype = \"mesh\"\nfile = \"fan.obj\"\nmaterial = \"disc\"\n",
        eye.x, eye.y, eye.z, look.x, look.y, look.z
    );
    let path = dir.join("fan.toml");
    std::fs::write(&path, toml).unwrap();
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn backends() -> Vec<(Backend<'static>, &'static str)> {
    let mut b = vec![
        (Backend::Cpu(Traversal::Bvh), "cpu"),
        (Backend::Cpu(Traversal::BruteForce), "cpu --bvh none"),
    ];
    match common::gpu() {
        Some(gpu) => b.push((Backend::Gpu(gpu), "gpu")),
        None => common::skip("the GPU half of the watertight tests"),
    }
    b
}

/// Every pixel is lit: none black (a ray through the disc) and none ambient only (a
/// shadow ray blocked by the disc itself). Returns the image for comparisons.
fn assert_all_lit(label: &str, scene: &Scene, backend: Backend) -> common::Rendered {
    let image = common::render(scene, backend);
    let mut black = 0;
    let mut shadowed = 0;
    for p in &image.pixels {
        let v = p[0];
        if v < 0.5 * AMBIENT_ONLY {
            black += 1;
        } else if v < 0.5 * (AMBIENT_ONLY + LIT) {
            shadowed += 1;
        }
    }
    assert!(
        black == 0 && shadowed == 0,
        "{label}: {black} black and {shadowed} self-shadowed of {} pixels",
        image.pixels.len()
    );
    for p in &image.pixels {
        assert!(
            (p[0] - LIT).abs() < 0.01,
            "{label}: pixel {p:?}, expected {LIT}"
        );
    }
    image
}

#[test]
fn fan_discs_are_lit_everywhere() {
    for n in [2_000, 5_000, 10_000, 100_000] {
        let scene = fan_scene(&format!("fan{n}"), n, 1.0, Vec3::ZERO);
        let mut images = Vec::new();
        for (backend, label) in backends() {
            if n == 100_000 && label == "cpu --bvh none" {
                continue;
            }
            images.push((
                label,
                assert_all_lit(&format!("fan {n}, {label}"), &scene, backend),
            ));
        }
        let (_, cpu) = &images[0];
        for (label, other) in &images[1..] {
            common::assert_images_close(&format!("fan{n}-{label}"), other, cpu, 0.5, 2, 0.999);
        }
    }
}

#[test]
fn fan_discs_are_lit_at_every_scale_and_far_from_the_origin() {
    let cases = [
        ("tiny", 1e-4, Vec3::ZERO),
        ("small", 1e-2, Vec3::ZERO),
        ("large", 1e3, Vec3::ZERO),
        ("huge", 1e5, Vec3::ZERO),
        ("far", 1.0, Vec3::new(1e5, 1e5, -1e5)),
        ("far-huge", 1e3, Vec3::new(-1e5, 1e5, 1e5)),
    ];
    for (name, scale, offset) in cases {
        let scene = fan_scene(name, 5_000, scale, offset);
        let mut images = Vec::new();
        for (backend, label) in backends() {
            images.push(assert_all_lit(&format!("{name}, {label}"), &scene, backend));
        }
        for other in &images[1..] {
            common::assert_images_close(&format!("scale-{name}"), other, &images[0], 0.5, 2, 0.999);
        }
    }
}

fn triangle(v0: Vec3, v1: Vec3, v2: Vec3) -> Triangle {
    Triangle {
        v0: v0.to_array(),
        v1: v1.to_array(),
        v2: v2.to_array(),
        ..Default::default()
    }
}

/// Rays aimed exactly at the shared centre vertex of a fan, and at points on its shared
/// edges, from many directions, hit at least one of the fan's triangles.
#[test]
fn rays_at_shared_vertices_and_edges_hit() {
    let n = 10_000;
    let centre = Vec3::new(0.3, 0.5, -0.2);
    let rim: Vec<Vec3> = (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            centre + Vec3::new(a.cos() as f32, 0.0, a.sin() as f32)
        })
        .collect();
    let tris: Vec<Triangle> = (0..n)
        .map(|i| triangle(centre, rim[(i + 1) % n], rim[i]))
        .collect();
    let mut rng = 0x1234_5678u32;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        rng as f32 / u32::MAX as f32
    };
    let mut misses = 0;
    let mut tried = 0;
    for k in 0..2_000 {
        // Targets: the centre, or a point along a shared edge.
        let target = if k % 2 == 0 {
            centre
        } else {
            let e = (next() * n as f32) as usize % n;
            centre + next() * (rim[e] - centre)
        };
        let dir = Vec3::new(next() - 0.5, 0.2 + next(), next() - 0.5).normalize();
        let o = target + 2.0 * dir;
        let d = -dir;
        tried += 1;
        if tris
            .iter()
            .all(|t| intersect_triangle(t, o, d, T_INF).x == T_INF)
        {
            misses += 1;
        }
    }
    assert_eq!(
        misses, 0,
        "{misses} of {tried} rays slipped through the fan"
    );
}

/// Slivers (one edge a million times shorter than the others) are hit inside, missed
/// outside, with an accurate distance, and a ray leaving the sliver's plane from just
/// above it does not hit it again.
#[test]
fn slivers_are_hit_accurately() {
    for scale in [1e-4f32, 1.0, 1e5] {
        let a = Vec3::new(0.0, 0.0, 0.0) * scale;
        let b = Vec3::new(1.0, 0.0, 0.0) * scale;
        let c = Vec3::new(0.5, 1e-6, 0.0) * scale;
        let tri = triangle(a, b, c);
        let inside = Vec3::new(0.5, 0.25e-6, 0.0) * scale;
        let o = inside + Vec3::new(0.0, 0.0, 1.0) * scale;
        let r = intersect_triangle(&tri, o, -Vec3::Z, T_INF);
        assert!(r.x != T_INF, "scale {scale}: sliver missed");
        assert!(
            (r.x / scale - 1.0).abs() < 1e-5,
            "scale {scale}: t = {}",
            r.x / scale
        );
        let outside = Vec3::new(0.5, 2e-6, 0.0) * scale + Vec3::Z * scale;
        assert_eq!(intersect_triangle(&tri, outside, -Vec3::Z, T_INF).x, T_INF);
        // From the hit point moved off the plane by the shading code's offset, a ray
        // along the plane (grazing) or away from it does not find the sliver again.
        let p = o - r.x * Vec3::Z;
        let m = o.abs() + (r.x * Vec3::Z).abs();
        let q = strahl::cpu::shade::offset_origin(p, Vec3::Z, m);
        for d in [Vec3::new(1.0, 0.0, 0.01), Vec3::new(0.3, 0.1, 1.0)] {
            let d = d.normalize();
            assert_eq!(
                intersect_triangle(&tri, q, d, T_INF).x,
                T_INF,
                "scale {scale}: self-hit along {d}"
            );
        }
    }
}

/// The dark pixel the issue found at the torus silhouette of `scenes/example.toml`
/// (532, 205) on the CPU, a shadow ray that hit the torus it left: now lit like its
/// neighbour (before: sRGB 63, 56, 25 beside 231, 204, 123).
#[test]
fn the_torus_silhouette_pixel_is_lit() {
    let scene = common::scene("scenes/example.toml");
    let image = common::cpu(&scene).srgb8();
    let at = |x: usize, y: usize| {
        let k = 3 * (y * scene.image.width as usize + x);
        [image[k], image[k + 1], image[k + 2]]
    };
    let (pixel, left) = (at(532, 205), at(531, 205));
    for c in 0..3 {
        assert!(
            pixel[c].abs_diff(left[c]) <= 8,
            "(532, 205) is {pixel:?}, its left neighbour {left:?}"
        );
    }
}
