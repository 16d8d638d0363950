//! Optional tests over the real meshes in `../shared/models` (see its README) and the
//! canonical benchmark scenes in `../shared/bench`. A fresh clone has neither: then
//! every test here prints why it was skipped and passes.

use crate::common;

use glam::Vec3;
use std::path::PathBuf;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::cpu::intersect::{NO_HIT, T_INF};
use strahl::cpu::{SceneView, Traversal};
use strahl::render::Backend;
use strahl::scene::Scene;

/// `../shared/NAME` beside the repository, or `None` with the reason printed.
fn shared(name: &str) -> Option<PathBuf> {
    let dir = common::root().join("..").join("shared").join(name);
    if dir.is_dir() {
        Some(dir)
    } else {
        common::skip(&format!(
            "{}: not here (only checkouts beside shared/ have it)",
            dir.display()
        ));
        None
    }
}

/// The bounds of an OBJ file's vertices, read independently of the loader.
fn obj_bounds(text: &str) -> (Vec3, Vec3) {
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for line in text.lines() {
        let mut words = line.split_whitespace();
        if words.next() == Some("v") {
            let p: Vec<f32> = words.take(3).map(|w| w.parse().unwrap()).collect();
            let p = Vec3::new(p[0], p[1], p[2]);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    (lo, hi)
}

/// A small xorshift generator for ray directions.
struct Rng(u32);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        (self.0 >> 8) as f32 / (1u32 << 24) as f32
    }
    fn vec(&mut self) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next())
    }
}

/// Every model loads (polygons triangulated, MTL files and textures resolved) and its
/// packed BVH finds exactly what brute force finds, for rays from all around aimed at
/// points inside the model's bounds.
#[test]
fn real_meshes_trace_the_same_with_and_without_the_bvh() {
    let Some(models) = shared("models") else {
        return;
    };
    let files = [
        "stanford-bunny.obj",
        "dragon.obj",
        "beast.obj",
        "suzanne.obj",
        "spot_triangulated.obj",
        "cornell_box.obj",
        "teapot.obj",
    ];
    for file in files {
        let path = models.join(file);
        let Ok(text) = std::fs::read_to_string(&path) else {
            common::skip(&format!("{}: not readable", path.display()));
            continue;
        };
        let (lo, hi) = obj_bounds(&text);
        let (centre, size) = ((lo + hi) * 0.5, (hi - lo).length());
        let eye = centre + Vec3::new(0.3, 0.4, 1.0) * size * 2.0;
        let toml = format!(
            "[camera]\nposition = {:?}\nlook_at = {:?}\n[[objects]]\ntype = \"mesh\"\nfile = {:?}\n",
            eye.to_array(),
            centre.to_array(),
            path.display().to_string()
        );
        let scene = Scene::from_toml(&toml, &common::output_dir().join("shared-models.toml"))
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
        let frame = strahl::frame::frame(&scene, &buffers, 64, 64, 0, &scene.sampling);
        assert!(
            frame.features.packed_nodes,
            "{file}: the packed path is taken"
        );
        let bvh = SceneView::new(&buffers, &frame, Traversal::Bvh);
        let brute = SceneView::new(&buffers, &frame, Traversal::BruteForce);
        let mut rng = Rng(0x9e37_79b9);
        let rays = 300;
        let mut hits = 0;
        for i in 0..rays {
            let origin = centre + (rng.vec() * 2.0 - 1.0).normalize_or_zero() * size * 1.5;
            let target = lo + rng.vec() * (hi - lo);
            let dir = (target - origin).normalize();
            let a = bvh.trace(origin, dir, T_INF, false).hit;
            let b = brute.trace(origin, dir, T_INF, false).hit;
            // Coincident triangles may tie: the distance must agree, the triangle only
            // where the distances differ.
            assert_eq!(a.object == NO_HIT, b.object == NO_HIT, "{file} ray {i}");
            if b.object != NO_HIT {
                hits += 1;
                assert!(
                    (a.t - b.t).abs() <= 1e-4 * b.t.abs(),
                    "{file} ray {i}: BVH t {} against brute force {}",
                    a.t,
                    b.t
                );
            }
        }
        assert!(hits > rays / 5, "{file}: only {hits} of {rays} rays hit");
    }
}

/// The canonical benchmark scenes render the same on the GPU as on the CPU twin.
#[test]
fn benchmark_scenes_match_on_gpu_and_cpu() {
    let Some(bench) = shared("bench") else {
        return;
    };
    if shared("models").is_none() {
        return;
    }
    let Some(gpu) = common::gpu() else { return };
    for name in ["bunny", "dragon"] {
        let mut scene = Scene::load(&bench.join(format!("{name}.toml")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        scene.image.width = 256;
        scene.image.height = 192;
        let cpu = common::cpu(&scene);
        let gpu_image = common::render(&scene, Backend::Gpu(gpu));
        common::assert_images_close(&format!("shared-{name}"), &gpu_image, &cpu, 0.5, 2, 0.999);
    }
}
