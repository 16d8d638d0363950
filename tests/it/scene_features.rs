//! The report's full scene vocabulary: every feature at once on both paths at every
//! max_depth, MTL materials, textures (64 of them, on Vulkan and GL), a thousand
//! instances of a 100k-triangle mesh, and bad input.

use crate::common;

use glam::Vec3;
use std::process::Command;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::render::Backend;
use strahl::scene::Scene;
use strahl::tile::RenderOptions;

#[test]
fn everything_at_once_matches_on_gpu_and_cpu_at_every_depth() {
    let Some(gpu) = common::gpu() else { return };
    let mut scene = common::scene("tests/data/everything.toml");
    for depth in 0..=8 {
        scene.image.max_depth = depth;
        let cpu = common::cpu(&scene);
        let gpu_image = common::render(&scene, Backend::Gpu(gpu));
        common::assert_images_close(
            &format!("everything-depth{depth}"),
            &gpu_image,
            &cpu,
            0.5,
            2,
            0.999,
        );
    }
}

#[test]
fn deeper_ray_trees_change_the_image() {
    let mut scene = common::scene("tests/data/everything.toml");
    let mut previous: Option<Vec<u8>> = None;
    for depth in [0, 1, 2] {
        scene.image.max_depth = depth;
        let image = common::cpu(&scene).srgb8();
        if let Some(p) = &previous {
            let changed = p.iter().zip(&image).filter(|(a, b)| a != b).count();
            assert!(changed > 300, "depth {depth} changed only {changed} values");
        }
        previous = Some(image);
    }
}

#[test]
fn mtl_keys_map_to_materials() {
    let scene = common::scene("tests/data/everything.toml");
    let find = |name: &str| {
        scene
            .materials
            .iter()
            .find(|m| m.name == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let painted = find("cube.obj:painted");
    assert_eq!(painted.desc.ambient, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(painted.desc.diffuse, Vec3::new(0.4, 0.5, 0.6));
    assert_eq!(painted.desc.specular, Vec3::new(0.7, 0.8, 0.9));
    assert_eq!(painted.desc.shininess, 42.0);
    assert_eq!(painted.desc.bump_strength, 0.5);
    let tex = &scene.textures[painted.texture.expect("map_Kd")];
    assert!(tex.source.ends_with("checker.png") && tex.srgb);
    let bump = &scene.textures[painted.bump.expect("bump")];
    assert!(bump.source.ends_with("tiles_height.png") && !bump.srgb);
    let glassy = find("cube.obj:glassy");
    assert_eq!(glassy.desc.transparency, 0.75, "d 0.25");
    assert_eq!(glassy.desc.ior, 1.45);
    assert_eq!(glassy.desc.shininess, 200.0);
    // Both materials are used by the cube's triangles.
    let used: std::collections::HashSet<u32> = scene.world_mesh.materials.iter().copied().collect();
    for name in ["cube.obj:painted", "cube.obj:glassy"] {
        let index = scene.materials.iter().position(|m| m.name == name).unwrap() as u32;
        assert!(used.contains(&index), "{name} unused");
    }
}

#[test]
fn tr_maps_to_transparency_and_scene_materials_override_mtl() {
    let text = |material: &str| {
        format!(
            "[camera]\nposition = [0.0, 0.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[materials.red]\ndiffuse = [1.0, 0.0, 0.0]\n[[objects]]\ntype = \"mesh\"\nfile = \"tr.obj\"\n{material}"
        )
    };
    let path = common::root().join("tests/data/tr.toml");
    let own = Scene::from_toml(&text(""), &path).unwrap();
    let m = own.world_mesh.materials[0] as usize;
    assert_eq!(own.materials[m].name, "tr.obj:clear");
    assert!((own.materials[m].desc.transparency - 0.6).abs() < 1e-6);
    let overridden = Scene::from_toml(&text("material = \"red\"\n"), &path).unwrap();
    let m = overridden.world_mesh.materials[0] as usize;
    assert_eq!(overridden.materials[m].name, "red");
}

/// A scene with 64 spheres, each with its own texture of a different size.
fn many_textures_scene() -> Scene {
    let dir = common::output_dir().join("textures64");
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from(
        "[image]\nwidth = 96\nheight = 96\nambient = [1.0, 1.0, 1.0]\n[camera]\nposition = [0.0, 0.0, 12.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 60.0\n",
    );
    for k in 0..64u32 {
        let (w, h) = (1 + (k * 37) % 200, 1 + (k * 53) % 120);
        let mut rgb = Vec::with_capacity((w * h * 3) as usize);
        for y in 0..h {
            for x in 0..w {
                rgb.extend([(x * 255 / w) as u8, (y * 255 / h) as u8, (k * 4) as u8]);
            }
        }
        let file = dir.join(format!("t{k}.png"));
        image::save_buffer(&file, &rgb, w, h, image::ExtendedColorType::Rgb8).unwrap();
        let (x, y) = ((k % 8) as f32 * 1.5 - 5.25, (k / 8) as f32 * 1.5 - 5.25);
        text += &format!(
            "[materials.m{k}]\ntexture = \"{}\"\nambient = [1.0, 1.0, 1.0]\ndiffuse = [0.0, 0.0, 0.0]\n[[objects]]\ntype = \"sphere\"\ncenter = [{x}, {y}, 0.0]\nradius = 0.7\nmaterial = \"m{k}\"\n",
            file.display()
        );
    }
    let path = dir.join("scene.toml");
    std::fs::write(&path, &text).unwrap();
    Scene::load(&path).unwrap()
}

#[test]
fn sixty_four_textures_render_on_vulkan_and_gl() {
    let scene = many_textures_scene();
    assert_eq!(scene.textures.len(), 64);
    let cpu = common::cpu(&scene);
    if let Some(gpu) = common::gpu() {
        let gpu_image = common::render(&scene, Backend::Gpu(gpu));
        common::assert_images_close("textures64-vulkan", &gpu_image, &cpu, 0.5, 2, 0.999);
    }
    // The GL backend, through the command line (one process per backend).
    let out = common::output_dir().join("textures64-gl.png");
    let _ = std::fs::remove_file(&out);
    let output = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(["render", "--backend", "gpu", "-o"])
        .arg(&out)
        .arg(&scene.path)
        .env("WGPU_BACKEND", "gl")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true");
        assert!(!ci, "the GL backend failed in CI: {stderr}");
        common::skip(&format!("the GL half: {stderr}"));
        return;
    }
    let gl = image::open(&out).unwrap().to_rgb8();
    let gl = common::Rendered {
        width: gl.width(),
        height: gl.height(),
        pixels: gl
            .pixels()
            .map(|p| p.0.map(|c| strahl::film::srgb_to_linear(c as f32 / 255.0)))
            .collect(),
    };
    common::assert_images_close("textures64-gl", &gl, &cpu, 0.5, 2, 0.999);
}

/// An OBJ torus of `rows * cols * 2` triangles.
fn torus_obj(rows: usize, cols: usize) -> String {
    let mut s = String::with_capacity(rows * cols * 60);
    for r in 0..rows {
        for c in 0..cols {
            let (a, b) = (
                std::f32::consts::TAU * c as f32 / cols as f32,
                std::f32::consts::TAU * r as f32 / rows as f32,
            );
            let (x, y, z) = (
                (0.7 + 0.3 * b.cos()) * a.cos(),
                0.3 * b.sin(),
                (0.7 + 0.3 * b.cos()) * a.sin(),
            );
            s += &format!("v {x:.5} {y:.5} {z:.5}\n");
        }
    }
    for r in 0..rows {
        for c in 0..cols {
            let i = |r: usize, c: usize| (r % rows) * cols + (c % cols) + 1;
            let (p, q, u, v) = (i(r, c), i(r, c + 1), i(r + 1, c + 1), i(r + 1, c));
            s += &format!("f {p} {q} {u}\nf {p} {u} {v}\n");
        }
    }
    s
}

#[test]
fn a_thousand_instances_of_a_100k_triangle_mesh_fit_a_128_mib_binding() {
    let dir = common::output_dir();
    let obj = dir.join("torus100k.obj");
    std::fs::write(&obj, torus_obj(200, 250)).unwrap();
    let mut text = format!(
        "[image]\nwidth = 96\nheight = 72\nambient = [0.2, 0.2, 0.2]\n[camera]\nposition = [0.0, 30.0, 40.0]\nlook_at = [0.0, 0.0, 0.0]\n[meshes.torus]\nfile = \"{}\"\n[[lights]]\ntype = \"directional\"\ndirection = [-1.0, -2.0, -0.5]\n",
        obj.display()
    );
    for k in 0..1000 {
        let (x, z) = ((k % 40) as f32 * 2.0 - 39.0, (k / 40) as f32 * 2.0 - 25.0);
        text += &format!(
            "[[objects]]\ntype = \"instance\"\nmesh = \"torus\"\ntransform = [{{ rotate = [{}, {}, 0.0] }}, {{ translate = [{x}, 0.0, {z}] }}]\n",
            k * 7 % 360,
            k * 13 % 360
        );
    }
    let scene = Scene::from_toml(&text, &dir.join("instances.toml")).unwrap();
    assert_eq!(scene.triangle_count(), 100_000_000);
    let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
    assert_eq!(buffers.triangles.len(), 100_000, "triangles stored once");
    let limit = 128usize << 20;
    let sizes = [
        ("nodes", std::mem::size_of_val(buffers.nodes.as_slice())),
        (
            "triangles",
            std::mem::size_of_val(buffers.triangles.as_slice()),
        ),
        ("shading", std::mem::size_of_val(buffers.shading.as_slice())),
        ("objects", std::mem::size_of_val(buffers.objects.as_slice())),
    ];
    for (name, bytes) in sizes {
        assert!(bytes < limit, "{name}: {bytes} bytes");
    }
    let total: usize = sizes.iter().map(|s| s.1).sum();
    assert!(total < 16 << 20, "{total} bytes in all");
    let cpu = common::render_with(
        &scene,
        Backend::Cpu(strahl::cpu::Traversal::Bvh),
        &RenderOptions::default(),
    );
    let lit = cpu.pixels.iter().filter(|p| p[0] > 0.05).count();
    assert!(lit > 1000, "{lit} pixels show instances");
    if let Some(gpu) = common::gpu() {
        let gpu_image = common::render(&scene, Backend::Gpu(gpu));
        common::assert_images_close("instances1000", &gpu_image, &cpu, 0.5, 2, 0.999);
    }
}

fn scene_error(text: &str) -> String {
    match Scene::from_toml(text, &common::root().join("tests/data/bad.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const CAMERA: &str = "[camera]\nposition = [0.0, 0.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n";

#[test]
fn bad_textures_and_materials_are_refused_clearly() {
    let material = |keys: &str| format!("{CAMERA}[materials.m]\n{keys}\n");
    let e = scene_error(&material("texture = \"no-such.png\""));
    assert!(
        e.contains("bad.toml:4") && e.contains("materials.m.texture") && e.contains("no-such.png"),
        "{e}"
    );
    let e = scene_error(&material("bump = \"cube.obj\""));
    assert!(
        e.contains("materials.m.bump") && e.contains("not a readable image"),
        "{e}"
    );
    let e = scene_error(&material("texture = \".\""));
    assert!(e.contains("materials.m.texture"), "{e}");
    let e = scene_error(&material("reflect = 0.6\ntransparency = 0.6"));
    assert!(
        e.contains("reflect + transparency must be at most 1"),
        "{e}"
    );
    for ior in ["0.0", "-1.5"] {
        let e = scene_error(&material(&format!("ior = {ior}")));
        assert!(
            e.contains("bad.toml:5") && e.contains("materials.m.ior") && e.contains("positive"),
            "{e}"
        );
    }
    let e = scene_error(&material("transparency = 1.5"));
    assert!(e.contains("materials.m.transparency"), "{e}");
    let e = scene_error(&format!(
        "{CAMERA}[[objects]]\ntype = \"instance\"\nmesh = \"ghost\"\n"
    ));
    assert!(
        e.contains("bad.toml:6") && e.contains("unknown mesh `ghost`"),
        "{e}"
    );
    let e = scene_error(&format!("{CAMERA}[meshes.m]\nfile = \"nothing.obj\"\n"));
    assert!(
        e.contains("meshes.m.file") && e.contains("nothing.obj"),
        "{e}"
    );
    let e = scene_error(&format!(
        "{CAMERA}[[objects]]\ntype = \"quad\"\ncorner = [0.0, 0.0, 0.0]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [2.0, 0.0, 0.0]\n"
    ));
    assert!(
        e.contains("objects[0].edge_v") && e.contains("parallel"),
        "{e}"
    );
    let e = scene_error(&format!(
        "{CAMERA}[[objects]]\ntype = \"cylinder\"\nbase = [0.0, 0.0, 0.0]\ntop = [0.0, 0.0, 0.0]\nradius = 1.0\n"
    ));
    assert!(e.contains("objects[0].top"), "{e}");
    let e = scene_error(&format!(
        "{CAMERA}[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\ntransform = [{{ scale = 0.0 }}]\n"
    ));
    assert!(
        e.contains("objects[0].transform") && e.contains("singular"),
        "{e}"
    );
}

#[test]
fn oversized_textures_are_downscaled_to_fit() {
    let dir = common::output_dir().join("big-texture");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("wide.png");
    image::save_buffer(
        &file,
        &vec![200u8; 9000 * 4 * 3],
        9000,
        4,
        image::ExtendedColorType::Rgb8,
    )
    .unwrap();
    let text = format!(
        "{CAMERA}[materials.m]\ntexture = \"{}\"\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"m\"\n",
        file.display()
    );
    let scene = Scene::from_toml(&text, &dir.join("scene.toml")).unwrap();
    let t = &scene.textures[0];
    assert!(
        t.width <= strahl::scene::texture::MAX_TEXTURE_SIDE && t.height >= 1,
        "{}x{}",
        t.width,
        t.height
    );
    assert_eq!(t.texels.len(), (t.width * t.height) as usize);
}

/// Geometry over the binding limit is split over several bindings: with bindings capped
/// at 1 MiB (`STRAHL_MAX_BINDING_MIB`), an 80k-triangle mesh and a thousand instances
/// need several chunks per array, and still render as the CPU does.
#[test]
fn geometry_over_the_binding_limit_is_split() {
    if common::gpu().is_none() {
        return;
    }
    let dir = common::output_dir().join("split");
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("torus80k.obj");
    std::fs::write(&obj, torus_obj(200, 200)).unwrap();
    let single = format!(
        "[image]\nwidth = 96\nheight = 72\nambient = [0.2, 0.2, 0.2]\n[camera]\nposition = [0.0, 1.5, 2.2]\nlook_at = [0.0, 0.0, 0.0]\n[[lights]]\ntype = \"directional\"\ndirection = [-1.0, -2.0, -0.5]\n[[objects]]\ntype = \"mesh\"\nfile = \"{}\"\n",
        obj.display()
    );
    let instanced = format!(
        "[image]\nwidth = 96\nheight = 72\n[camera]\nposition = [0.0, 3.0, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n[meshes.t]\nfile = \"{}\"\n[[lights]]\ntype = \"point\"\nposition = [1.0, 5.0, 2.0]\n{}",
        obj.display(),
        (0..9)
            .map(|k| format!("[[objects]]\ntype = \"instance\"\nmesh = \"t\"\ntransform = [{{ translate = [{}, 0.0, {}] }}]\n", (k % 3) as f32 * 1.8 - 1.8, (k / 3) as f32 * 1.8 - 1.8))
            .collect::<String>()
    );
    for (name, text) in [("single", single), ("instanced", instanced)] {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, &text).unwrap();
        let scene = Scene::load(&path).unwrap();
        let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
        let layout = strahl::gpu::split::SplitLayout::for_buffers(&buffers, 1 << 20);
        assert!(
            layout.arrays[1].1 >= 3,
            "{name}: triangles in {} chunks",
            layout.arrays[1].1
        );
        let out = |b: &str| dir.join(format!("{name}-{b}.png"));
        for backend in ["gpu", "cpu"] {
            let output = Command::new(env!("CARGO_BIN_EXE_strahl"))
                .args(["render", "--backend", backend, "-q", "-o"])
                .arg(out(backend))
                .arg(&path)
                .env("STRAHL_MAX_BINDING_MIB", "1")
                .output()
                .unwrap();
            assert!(
                output.status.success(),
                "{name} {backend}: {}",
                String::from_utf8_lossy(&output.stderr)
            );
        }
        let load = |b: &str| common::load_png(&out(b));
        common::assert_images_close(
            &format!("split-{name}"),
            &load("gpu"),
            &load("cpu"),
            0.5,
            2,
            0.999,
        );
    }
}
