//! Every BVH variant finds exactly what brute force finds: for thousands of seeded random
//! rays, the same object and primitive at the same t (within 1e-4 relative), and the same
//! shadow-ray answers.

use crate::common;

use glam::Vec3;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::bvh::{BuildOptions, SplitMethod};
use strahl::cpu::intersect::{NO_HIT, T_INF};
use strahl::cpu::{SceneView, Traversal};
use strahl::scene::Scene;

pub(crate) struct Rng(pub(crate) u32);
impl Rng {
    pub(crate) fn next(&mut self) -> f32 {
        self.0 = strahl::rng::pcg_hash(self.0);
        strahl::rng::unit_float(self.0)
    }
    pub(crate) fn vec(&mut self) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next())
    }
    pub(crate) fn dir(&mut self) -> Vec3 {
        loop {
            let v = self.vec() * 2.0 - 1.0;
            if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

/// An OBJ of `n` random small triangles in [-2, 2]^3.
pub(crate) fn random_triangles_obj(n: usize, seed: u32) -> String {
    let mut rng = Rng(seed);
    let mut s = String::new();
    for i in 0..n {
        let c = rng.vec() * 4.0 - 2.0;
        for _ in 0..3 {
            let p = c + (rng.vec() - 0.5) * 0.6;
            s += &format!("v {} {} {}\n", p.x, p.y, p.z);
        }
        s += &format!("f {} {} {}\n", 3 * i + 1, 3 * i + 2, 3 * i + 3);
    }
    s
}

/// A scene with a world mesh of random triangles, instances of the torus under
/// non-uniform transforms, spheres, a cylinder, a quad and a plane.
pub(crate) fn mixed_scene(name: &str) -> Scene {
    let dir = common::output_dir();
    let obj = dir.join(format!("bvh-{name}.obj"));
    std::fs::write(&obj, random_triangles_obj(3000, 7)).unwrap();
    let torus = common::root().join("assets/torus.obj");
    let text = format!(
        r#"
[camera]
position = [0.0, 0.0, 8.0]
look_at = [0.0, 0.0, 0.0]
[meshes.torus]
file = "{torus}"
[[objects]]
type = "mesh"
file = "{obj}"
[[objects]]
type = "instance"
mesh = "torus"
transform = [{{ scale = [1.0, 2.0, 0.5] }}, {{ rotate = [30.0, 10.0, 0.0] }}, {{ translate = [2.5, 0.0, 0.0] }}]
[[objects]]
type = "instance"
mesh = "torus"
transform = [{{ rotate = [90.0, 0.0, 0.0] }}, {{ translate = [-2.5, 1.0, 0.5] }}]
[[objects]]
type = "sphere"
center = [0.0, 2.5, 0.0]
radius = 0.7
transform = [{{ scale = [2.0, 1.0, 1.0] }}]
[[objects]]
type = "cylinder"
base = [0.0, -3.0, 0.0]
top = [1.0, -2.0, 0.5]
radius = 0.4
caps = true
[[objects]]
type = "quad"
corner = [-3.0, -3.0, -3.0]
edge_u = [2.0, 0.0, 0.0]
edge_v = [0.0, 1.0, 1.0]
[[objects]]
type = "plane"
point = [0.0, -4.0, 0.0]
"#,
        torus = torus.display(),
        obj = obj.display()
    );
    Scene::from_toml(&text, &dir.join("bvh.toml")).unwrap()
}

fn check_against_brute_force(scene: &Scene, accel: &AccelOptions, rays: usize) {
    let buffers = SceneBuffers::build(scene, accel).unwrap();
    let frame = strahl::frame::frame(scene, &buffers, 64, 64, 0, &scene.sampling);
    let bvh = SceneView::new(&buffers, &frame, Traversal::Bvh);
    check_walk_against_brute_force(&buffers, &frame, rays, |o, d, t, shadow| {
        bvh.trace(o, d, t, shadow)
    });
}

/// [`check_against_brute_force`] for any walk of the scene in `buffers`.
fn check_walk_against_brute_force(
    buffers: &SceneBuffers,
    frame: &strahl::frame::Frame,
    rays: usize,
    walk: impl Fn(Vec3, Vec3, f32, bool) -> strahl::cpu::bvh::Trace,
) {
    let brute = SceneView::new(buffers, frame, Traversal::BruteForce);
    let mut rng = Rng(12345);
    let (mut hits, mut t_sum_bvh, mut t_sum_brute) = (0, 0.0f64, 0.0f64);
    for i in 0..rays {
        let origin = rng.vec() * 12.0 - 6.0;
        // Half the rays aim at the scene's middle, half go anywhere.
        let dir = if i % 2 == 0 {
            (rng.vec() * 4.0 - 2.0 - origin).normalize()
        } else {
            rng.dir()
        };
        let a = walk(origin, dir, T_INF, false).hit;
        let b = brute.trace(origin, dir, T_INF, false).hit;
        assert_eq!(
            (a.object, a.prim, a.part),
            (b.object, b.prim, b.part),
            "ray {i}: BVH hit {a:?}, brute force {b:?}"
        );
        if b.object != NO_HIT {
            hits += 1;
            assert!(
                (a.t - b.t).abs() <= 1e-4 * b.t.abs().max(1e-3),
                "ray {i}: t {} vs {}",
                a.t,
                b.t
            );
            t_sum_bvh += a.t as f64;
            t_sum_brute += b.t as f64;
        }
        // Shadow rays to a point 5 units along: any hit in between?
        let sa = walk(origin, dir * 5.0, 1.0, true).transmittance;
        let sb = brute.trace(origin, dir * 5.0, 1.0, true).transmittance;
        assert_eq!(sa, sb, "shadow ray {i}");
    }
    assert!(hits > rays / 4, "too few hits ({hits}) to test anything");
    assert!((t_sum_bvh - t_sum_brute).abs() <= 1e-5 * t_sum_brute);
}

/// The flat walk (the analytic objects in a list, then the world mesh's packed BVH, with
/// the torus instances baked into it): the CPU twin of the row packets' `traverse_flat4`.
#[test]
fn flat_walk_matches_brute_force() {
    let scene = mixed_scene("flat");
    let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
    assert_eq!(buffers.instances, 0, "the instances are baked");
    let frame = strahl::frame::frame(&scene, &buffers, 64, 64, 0, &scene.sampling);
    assert!(frame.features.flat && frame.features.packed_nodes);
    assert!(!frame.features.flat_instances);
    let view = SceneView::new(&buffers, &frame, Traversal::Bvh);
    check_walk_against_brute_force(&buffers, &frame, 4000, |o, d, t, shadow| {
        strahl::cpu::bvh::traverse_flat(&view, o, d, t, shadow)
    });
}

/// The flat walk with the torus instances kept (not baked): the world mesh and each
/// instance walked in its own space over its packed BVH, the twin of the row packets'
/// `traverse_flat1` on scenes of a few instances.
#[test]
fn flat_walk_of_instances_matches_brute_force() {
    let scene = mixed_scene("flat-instances");
    let accel = AccelOptions {
        flatten_triangles: 0,
        ..AccelOptions::default()
    };
    let buffers = SceneBuffers::build(&scene, &accel).unwrap();
    assert_eq!(buffers.instances, 2, "the instances are kept");
    assert_eq!(buffers.flat_objects.len(), buffers.objects.len());
    assert_eq!(buffers.flat_analytic, 4, "sphere, cylinder, quad, plane");
    let frame = strahl::frame::frame(&scene, &buffers, 64, 64, 0, &scene.sampling);
    assert!(frame.features.flat && frame.features.packed_nodes);
    assert_eq!(
        frame.params.flat_meshes, 3,
        "the world mesh and two instances"
    );
    assert!(frame.features.flat_instances);
    let view = SceneView::new(&buffers, &frame, Traversal::Bvh);
    check_walk_against_brute_force(&buffers, &frame, 4000, |o, d, t, shadow| {
        strahl::cpu::bvh::traverse_flat(&view, o, d, t, shadow)
    });
}

#[test]
fn sah_bvh_matches_brute_force() {
    check_against_brute_force(&mixed_scene("sah"), &AccelOptions::default(), 4000);
}

#[test]
fn median_bvh_matches_brute_force() {
    let median = BuildOptions {
        method: SplitMethod::Median,
        ..Default::default()
    };
    let accel = AccelOptions {
        blas: median,
        tlas: BuildOptions {
            max_leaf_size: 1,
            max_depth: 24,
            ..median
        },
        // Instances stay in the two-level BVH, which this test is about.
        flatten_triangles: 0,
    };
    check_against_brute_force(&mixed_scene("median"), &accel, 4000);
}

#[test]
fn single_triangle_leaves_match_brute_force() {
    let mut accel = AccelOptions::default();
    accel.blas.max_leaf_size = 1;
    accel.blas.bins = 8;
    check_against_brute_force(&mixed_scene("leaf1"), &accel, 2000);
}

/// A scene that is one mesh in world space: traced over the packed (half-precision)
/// BVH that the GPU uses.
fn single_mesh_scene(name: &str, triangles: usize) -> Scene {
    let dir = common::output_dir();
    let obj = dir.join(format!("bvh-{name}.obj"));
    std::fs::write(&obj, random_triangles_obj(triangles, 11)).unwrap();
    let text = format!(
        "[camera]\nposition = [0.0, 0.0, 8.0]\nlook_at = [0.0, 0.0, 0.0]\n[[objects]]\ntype = \"mesh\"\nfile = \"{}\"\n",
        obj.display()
    );
    Scene::from_toml(&text, &dir.join("bvh-single.toml")).unwrap()
}

#[test]
fn packed_bvh_matches_brute_force() {
    let scene = single_mesh_scene("packed", 5000);
    for max_leaf in [1, 4, 8] {
        let mut accel = AccelOptions::default();
        accel.blas.max_leaf_size = max_leaf;
        let buffers = SceneBuffers::build(&scene, &accel).unwrap();
        let frame = strahl::frame::frame(&scene, &buffers, 64, 64, 0, &scene.sampling);
        assert!(
            frame.features.packed_nodes && !frame.features.two_level,
            "the packed path is taken"
        );
        check_against_brute_force(&scene, &accel, 4000);
    }
}

/// The report's check (chapter 8.1): the lamp renders the same with and without the BVH.
#[test]
fn the_lamp_renders_the_same_with_and_without_the_bvh() {
    let mut scene = common::scene("scenes/lamp.toml");
    scene.image.width = 96;
    scene.image.height = 72;
    let with = common::render(&scene, strahl::render::Backend::Cpu(Traversal::Bvh));
    let without = common::render(&scene, strahl::render::Backend::Cpu(Traversal::BruteForce));
    common::assert_images_close("lamp-brute-force", &without, &with, 0.0, 0, 1.0);
}
