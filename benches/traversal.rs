//! Criterion benches of the CPU traversal over the flat BVH the GPU uses: closest-hit
//! and shadow rays through a procedural 100k-triangle scene (and the canonical bunny
//! scene when `../shared` is present).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use std::hint::black_box;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::cpu::intersect::T_INF;
use strahl::cpu::{SceneView, Traversal};
use strahl::scene::Scene;

/// A scene of one 100k-triangle torus, written as an OBJ under target/.
fn torus_scene() -> Scene {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target");
    let obj = dir.join("bench-torus.obj");
    if !obj.exists() {
        let (rows, cols) = (250usize, 200usize);
        let mut s = String::new();
        for r in 0..rows {
            for c in 0..cols {
                let (a, b) = (
                    std::f32::consts::TAU * c as f32 / cols as f32,
                    std::f32::consts::TAU * r as f32 / rows as f32,
                );
                s += &format!(
                    "v {} {} {}\n",
                    (0.7 + 0.3 * b.cos()) * a.cos(),
                    0.3 * b.sin(),
                    (0.7 + 0.3 * b.cos()) * a.sin()
                );
            }
        }
        for r in 0..rows {
            for c in 0..cols {
                let i = |r: usize, c: usize| (r % rows) * cols + (c % cols) + 1;
                s += &format!(
                    "f {} {} {}\nf {} {} {}\n",
                    i(r, c),
                    i(r, c + 1),
                    i(r + 1, c + 1),
                    i(r, c),
                    i(r + 1, c + 1),
                    i(r + 1, c)
                );
            }
        }
        std::fs::write(&obj, s).unwrap();
    }
    let text = format!(
        "[camera]\nposition = [0.0, 1.2, 2.0]\nlook_at = [0.0, 0.0, 0.0]\n[[lights]]\ntype = \"point\"\nposition = [1.0, 3.0, 1.0]\n[[objects]]\ntype = \"mesh\"\nfile = \"{}\"\n",
        obj.display()
    );
    Scene::from_toml(&text, &dir.join("bench-torus.toml")).unwrap()
}

/// Primary ray directions of a 128x96 image of the scene's camera.
fn camera_rays(scene: &Scene) -> Vec<(Vec3, Vec3)> {
    let c = &scene.camera;
    let r = c.right();
    let tan = (c.fov.to_radians() * 0.5).tan();
    (0..96)
        .flat_map(|j| (0..128).map(move |i| (i, j)))
        .map(|(i, j)| {
            let sx = 2.0 * (i as f32 + 0.5) / 128.0 - 1.0;
            let sy = 1.0 - 2.0 * (j as f32 + 0.5) / 96.0;
            (
                c.position,
                (c.forward + sx * tan * (4.0 / 3.0) * r + sy * tan * c.up).normalize(),
            )
        })
        .collect()
}

fn bench_scene(c: &mut Criterion, name: &str, scene: &Scene) {
    let buffers = SceneBuffers::build(scene, &AccelOptions::default()).unwrap();
    let frame = strahl::frame::frame(scene, &buffers, 128, 96, 0, &scene.sampling);
    let view = SceneView::new(&buffers, &frame, Traversal::Bvh);
    let rays = camera_rays(scene);
    let light = Vec3::new(1.0, 3.0, 1.0);
    let hits: Vec<Vec3> = rays
        .iter()
        .filter_map(|(o, d)| {
            let h = view.trace(*o, *d, T_INF, false).hit;
            (h.t < T_INF).then(|| *o + *d * h.t * 0.999)
        })
        .collect();
    let mut group = c.benchmark_group(format!("traversal_{name}"));
    group.sample_size(20);
    group.throughput(Throughput::Elements(rays.len() as u64));
    group.bench_function("closest", |b| {
        b.iter(|| {
            rays.iter()
                .map(|(o, d)| view.trace(*o, *d, T_INF, false).hit.t)
                .sum::<f32>()
        })
    });
    group.throughput(Throughput::Elements(hits.len() as u64));
    group.bench_function("shadow", |b| {
        b.iter(|| {
            hits.iter()
                .map(|p| {
                    view.trace(*p, black_box(light - *p), 1.0, true)
                        .transmittance
                })
                .sum::<f32>()
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_scene(c, "torus_100k", &torus_scene());
    let bunny = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/bench/bunny.toml");
    match Scene::load(&bunny) {
        Ok(scene) => bench_scene(c, "bunny", &scene),
        Err(_) => eprintln!("skipping the bunny: ../shared/bench/bunny.toml is not here"),
    }
}

criterion_group!(traversal, benches);
criterion_main!(traversal);
