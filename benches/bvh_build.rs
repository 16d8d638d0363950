//! Criterion benches of BVH construction: binned SAH and the median split over a
//! procedural 100k-triangle mesh, and the Stanford bunny when `../shared/models` is
//! present (skipped with a note otherwise).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use strahl::bvh::{Aabb, BuildOptions, SplitMethod, build};

/// Triangle boxes of a torus of `rows * cols * 2` triangles.
pub fn torus_boxes(rows: usize, cols: usize) -> Vec<Aabb> {
    let p = |r: usize, c: usize| {
        let (a, b) = (
            std::f32::consts::TAU * c as f32 / cols as f32,
            std::f32::consts::TAU * r as f32 / rows as f32,
        );
        glam::Vec3::new(
            (0.7 + 0.3 * b.cos()) * a.cos(),
            0.3 * b.sin(),
            (0.7 + 0.3 * b.cos()) * a.sin(),
        )
    };
    let mut out = Vec::with_capacity(rows * cols * 2);
    for r in 0..rows {
        for c in 0..cols {
            let (a, b, d, e) = (p(r, c), p(r, c + 1), p(r + 1, c + 1), p(r + 1, c));
            out.push(Aabb::from_points(&[a, b, d]));
            out.push(Aabb::from_points(&[a, d, e]));
        }
    }
    out
}

fn bunny_boxes() -> Option<Vec<Aabb>> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/models/stanford-bunny.obj");
    let obj = strahl::scene::obj::load(&path).ok()?;
    Some(
        (0..obj.mesh.triangles.len())
            .map(|t| Aabb::from_points(&obj.mesh.corners(t)))
            .collect(),
    )
}

fn benches(c: &mut Criterion) {
    let torus = torus_boxes(250, 200);
    let mut group = c.benchmark_group("bvh_build");
    group.sample_size(20);
    group.bench_function("sah_torus_100k", |b| {
        b.iter(|| build(black_box(&torus), &BuildOptions::default()))
    });
    let median = BuildOptions {
        method: SplitMethod::Median,
        ..Default::default()
    };
    group.bench_function("median_torus_100k", |b| {
        b.iter(|| build(black_box(&torus), &median))
    });
    match bunny_boxes() {
        Some(bunny) => {
            group.bench_function("sah_bunny", |b| {
                b.iter(|| build(black_box(&bunny), &BuildOptions::default()))
            });
        }
        None => eprintln!("skipping the bunny: ../shared/models/stanford-bunny.obj is not here"),
    }
    group.finish();
}

criterion_group!(bvh, benches);
criterion_main!(bvh);
