//! The report's own measurements (chapter 8), reproduced:
//! `cargo bench --bench report -- [brute] [instances] [scale] [--gpu]`.
//!
//! * brute: the lamp of about 840 triangles rendered with and without the BVH (the
//!   report: 212 s without, 10 s with): identical images and the speedup.
//! * instances: 1, 4, 16, 64 and 256 instances of a 480-triangle torus spread over the
//!   image (the report: 5, 15, 22, 25 s): a table and `docs/report/instances.png`.
//! * scale: procedural scenes of 1M and 10M triangles, and 10M through instances:
//!   build and render times.

use glam::{Mat4, Vec2, Vec3};
use std::path::Path;
use std::time::Instant;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::cpu::Traversal;
use strahl::gpu::GpuContext;
use strahl::render::{Backend, render_scene};
use strahl::scene::{Mesh, Scene, SceneObject, Shape};
use strahl::tile::RenderOptions;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median render time of `runs` renders (after one warm-up on the GPU).
fn time_render(scene: &Scene, backend: Backend, runs: usize) -> (f64, Vec<[f32; 3]>) {
    let options = RenderOptions::default();
    let accel = AccelOptions::default();
    if matches!(backend, Backend::Gpu(_)) {
        render_scene(scene, &accel, backend, &options).expect("render");
    }
    let mut times = Vec::new();
    let mut image = Vec::new();
    for _ in 0..runs {
        let (film, stats, _) = render_scene(scene, &accel, backend, &options).expect("render");
        times.push(stats.seconds);
        image = film.radiance();
    }
    (median(times), image)
}

fn brute(gpu: Option<&GpuContext>) {
    let scene = Scene::load(&root().join("scenes/lamp.toml")).expect("scenes/lamp.toml");
    let triangles = scene.triangle_count();
    let (bvh_s, a) = time_render(&scene, Backend::Cpu(Traversal::Bvh), 5);
    let (brute_s, b) = time_render(&scene, Backend::Cpu(Traversal::BruteForce), 3);
    let differing = a.iter().zip(&b).filter(|(p, q)| p != q).count();
    println!("## Brute force against the BVH (lamp, {triangles} triangles, 320x240, CPU)\n");
    println!("| traversal | render s |\n|---|---:|");
    println!("| brute force | {brute_s:.3} |\n| BVH | {bvh_s:.4} |");
    println!(
        "\nspeedup {:.0}x; pixels that differ: {differing} of {}",
        brute_s / bvh_s,
        a.len()
    );
    if let Some(ctx) = gpu {
        let (gpu_s, _) = time_render(&scene, Backend::Gpu(ctx), 5);
        println!("(GPU with the BVH: {gpu_s:.4} s)");
    }
    println!();
}

/// A scene with `n` instances of the 480-triangle torus on a grid that fills the view.
fn instances_scene(n: usize) -> Scene {
    let mut scene = Scene::load(&root().join("scenes/lamp.toml")).expect("scenes/lamp.toml");
    let torus =
        strahl::scene::obj::load(&root().join("assets/torus.obj")).expect("assets/torus.obj");
    let mut mesh = torus.mesh;
    mesh.materials = vec![0; mesh.triangles.len()];
    scene.meshes = vec![mesh];
    scene.world_mesh = Mesh::default();
    scene.objects.clear();
    let side = (n as f32).sqrt().ceil() as usize;
    let spacing = 4.0 / side as f32;
    for k in 0..n {
        let (i, j) = ((k % side) as f32, (k / side) as f32);
        let position = Vec3::new(
            (i + 0.5) * spacing - 2.0,
            (j + 0.5) * spacing * 0.75 - 0.7,
            0.0,
        );
        let scale = spacing * 0.45;
        scene.objects.push(SceneObject {
            shape: Shape::Instance { mesh: 0 },
            object_to_world: Mat4::from_translation(position)
                * Mat4::from_rotation_x(1.2 + k as f32 * 0.37)
                * Mat4::from_rotation_z(k as f32 * 0.61)
                * Mat4::from_scale(Vec3::splat(scale)),
            material: Some(0),
            line: 0,
        });
    }
    scene.camera.position = Vec3::new(0.0, 0.0, 4.8);
    scene.camera.forward = -Vec3::Z;
    scene.camera.up = Vec3::Y;
    scene.image.width = 640;
    scene.image.height = 480;
    scene
}

fn instances(gpu: Option<&GpuContext>) {
    println!(
        "## Render time against primitive count (instances of a 480-triangle torus, 640x480)\n"
    );
    println!("| instances | triangles | CPU s | GPU s |\n|---:|---:|---:|---:|");
    let mut cpu_points = Vec::new();
    let mut gpu_points = Vec::new();
    for n in [1usize, 4, 16, 64, 256] {
        let scene = instances_scene(n);
        let (cpu_s, _) = time_render(&scene, Backend::Cpu(Traversal::Bvh), 3);
        let gpu_s = gpu.map(|ctx| time_render(&scene, Backend::Gpu(ctx), 3).0);
        let tris = scene.triangle_count();
        println!(
            "| {n} | {tris} | {cpu_s:.3} | {} |",
            gpu_s.map_or("-".into(), |s| format!("{s:.3}"))
        );
        cpu_points.push((tris as f64, cpu_s));
        if let Some(s) = gpu_s {
            gpu_points.push((tris as f64, s));
        }
    }
    let mut series = vec![strahl::study::plot::Series {
        label: "CPU".into(),
        color: strahl::study::plot::PALETTE[0],
        points: cpu_points,
    }];
    if !gpu_points.is_empty() {
        series.push(strahl::study::plot::Series {
            label: "GPU (lavapipe here)".into(),
            color: strahl::study::plot::PALETTE[1],
            points: gpu_points,
        });
    }
    let image = strahl::study::plot::loglog_plot(
        "Render time against triangles (1 to 256 instances of a 480-triangle torus)",
        "triangles",
        "render s",
        &series,
        800,
        560,
    );
    let dir = root().join("docs/report");
    std::fs::create_dir_all(&dir).expect("docs/report");
    image
        .save(dir.join("instances.png"))
        .expect("writing docs/report/instances.png");
    println!("\n(plot: docs/report/instances.png)\n");
}

/// A grid of `rows` x `cols` quads (two triangles each) bent into a torus, as one mesh.
fn torus_mesh(rows: usize, cols: usize) -> Mesh {
    let mut mesh = Mesh::default();
    for r in 0..rows {
        for c in 0..cols {
            let (a, b) = (
                std::f32::consts::TAU * c as f32 / cols as f32,
                std::f32::consts::TAU * r as f32 / rows as f32,
            );
            mesh.positions.push(Vec3::new(
                (0.7 + 0.3 * b.cos()) * a.cos(),
                0.3 * b.sin(),
                (0.7 + 0.3 * b.cos()) * a.sin(),
            ));
        }
    }
    mesh.normals = vec![Vec3::ZERO; mesh.positions.len()];
    mesh.uvs = vec![Vec2::ZERO; mesh.positions.len()];
    for r in 0..rows {
        for c in 0..cols {
            let i = |r: usize, c: usize| ((r % rows) * cols + (c % cols)) as u32;
            let (p, q, u, v) = (i(r, c), i(r, c + 1), i(r + 1, c + 1), i(r + 1, c));
            mesh.triangles.push([p, q, u]);
            mesh.triangles.push([p, u, v]);
        }
    }
    mesh.materials = vec![0; mesh.triangles.len()];
    mesh
}

fn scale(gpu: Option<&GpuContext>) {
    println!("## Scale (640x480, one point light; build = BVHs and buffers)\n");
    println!(
        "| scene | triangles | build s | CPU render s | GPU render s |\n|---|---:|---:|---:|---:|"
    );
    let base = Scene::load(&root().join("scenes/lamp.toml")).expect("scenes/lamp.toml");
    let cases: [(&str, usize, usize, usize); 3] = [
        ("one mesh, 1M", 500, 1000, 1),
        ("one mesh, 10M", 2000, 2500, 1),
        ("1000 instances of 10k", 50, 100, 1000),
    ];
    for (name, rows, cols, copies) in cases {
        let mut scene = base.clone();
        scene.image.width = 640;
        scene.image.height = 480;
        scene.objects.clear();
        let mesh = torus_mesh(rows, cols);
        if copies == 1 {
            scene.world_mesh = mesh;
        } else {
            scene.world_mesh = Mesh::default();
            scene.meshes = vec![mesh];
            let side = (copies as f32).sqrt().ceil() as usize;
            for k in 0..copies {
                let (i, j) = ((k % side) as f32, (k / side) as f32);
                scene.objects.push(SceneObject {
                    shape: Shape::Instance { mesh: 0 },
                    object_to_world: Mat4::from_translation(Vec3::new(
                        i * 0.13 - 2.0,
                        j * 0.1 - 1.2,
                        -((k % 7) as f32) * 0.2,
                    )) * Mat4::from_rotation_x(k as f32)
                        * Mat4::from_scale(Vec3::splat(0.06)),
                    material: Some(0),
                    line: 0,
                });
            }
        }
        let t = Instant::now();
        let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).expect("build");
        let build_s = t.elapsed().as_secs_f64();
        drop(buffers);
        let (cpu_s, _) = time_render(&scene, Backend::Cpu(Traversal::Bvh), 1);
        let gpu_s = gpu.map(|ctx| {
            match render_scene(
                &scene,
                &AccelOptions::default(),
                Backend::Gpu(ctx),
                &RenderOptions::default(),
            ) {
                Ok((_, stats, _)) => format!("{:.3}", stats.seconds),
                Err(e) => format!("({e})"),
            }
        });
        println!(
            "| {name} | {} | {build_s:.2} | {cpu_s:.3} | {} |",
            scene.triangle_count(),
            gpu_s.unwrap_or_else(|| "-".into())
        );
    }
    println!();
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let want =
        |name: &str| args.iter().all(|a| a.starts_with("--")) || args.iter().any(|a| a == name);
    let gpu = if args.iter().any(|a| a == "--gpu") {
        GpuContext::new().ok()
    } else {
        None
    };
    if want("brute") {
        brute(gpu.as_ref());
    }
    if want("instances") {
        instances(gpu.as_ref());
    }
    if want("scale") {
        scale(gpu.as_ref());
    }
}
