//! The public library API as a user's program meets it: scenes built in code equal the
//! same scene written as a file, errors name the call at fault, images save as the CLI
//! writes them, progress and cancellation work, and the GPU agrees with the CPU twin.

use crate::common;

use strahl::{Backend, Camera, Cancel, Light, Material, Mesh, RenderOptions, Renderer, Scene};

/// A unit tetrahedron as vertex arrays.
fn tetrahedron() -> Mesh {
    Mesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        ..Mesh::default()
    }
}

/// Every kind of shape, two lights, a mirror and glass, in code.
fn built(width: u32, height: u32) -> Scene {
    let mut b = Scene::builder();
    b.size(width, height)
        .background([0.1, 0.2, 0.3])
        .ambient([0.1, 0.1, 0.1])
        .max_depth(3)
        .camera(Camera {
            position: [0.0, 2.0, 7.0],
            look_at: [0.0, 0.5, 0.0],
            up: [0.0, 1.0, 0.0],
            fov: 45.0,
        });
    let red = b.material(Material::matte([0.8, 0.1, 0.1]));
    let grey = b.material(Material {
        specular: [0.5; 3],
        shininess: 20.0,
        ..Material::default()
    });
    let mirror = b.material(Material::mirror());
    let glass = b.material(Material::glass(1.5));
    b.light(Light::Point {
        position: [3.0, 5.0, 4.0],
        color: [0.8, 0.8, 0.8],
    })
    .light(Light::Directional {
        direction: [-1.0, -2.0, -1.0],
        color: [0.3, 0.3, 0.3],
    });
    b.sphere([-1.5, 1.0, 0.0], 1.0, red)
        .sphere([1.2, 0.7, 1.0], 0.7, glass)
        .cylinder([2.5, 0.0, -1.0], [2.5, 2.0, -1.0], 0.4, true, grey)
        .quad([-3.0, 0.0, -2.5], [6.0, 0.0, 0.0], [0.0, 3.0, 0.0], mirror)
        .plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], grey)
        .triangle([[-3.0, 0.0, 1.5], [-2.0, 0.0, 2.5], [-2.5, 1.5, 2.0]], red);
    let tet = b.mesh(tetrahedron());
    let place =
        glam::Mat4::from_translation(glam::vec3(0.0, 0.0, 2.0)) * glam::Mat4::from_rotation_y(0.5);
    b.instance(tet, place.to_cols_array_2d(), grey);
    b.build().unwrap()
}

/// The same scene as a scene file (and an OBJ for the tetrahedron).
fn written(width: u32, height: u32) -> Scene {
    let dir = common::fresh_dir("api", "written");
    let mut obj = String::new();
    for p in tetrahedron().positions {
        obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for t in tetrahedron().triangles {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(dir.join("tet.obj"), obj).unwrap();
    let text = format!(
        r#"
[image]
width = {width}
height = {height}
background = [0.1, 0.2, 0.3]
ambient = [0.1, 0.1, 0.1]
max_depth = 3

[camera]
position = [0.0, 2.0, 7.0]
look_at = [0.0, 0.5, 0.0]
fov = 45.0

[materials.red]
ambient = [0.8, 0.1, 0.1]
diffuse = [0.8, 0.1, 0.1]
[materials.grey]
specular = [0.5, 0.5, 0.5]
shininess = 20.0
[materials.mirror]
ambient = [0.0, 0.0, 0.0]
diffuse = [0.0, 0.0, 0.0]
reflect = 1.0
[materials.glass]
ambient = [0.0, 0.0, 0.0]
diffuse = [0.0, 0.0, 0.0]
reflect = 0.1
transparency = 0.9
ior = 1.5

[meshes.tet]
file = "tet.obj"

[[lights]]
type = "point"
position = [3.0, 5.0, 4.0]
color = [0.8, 0.8, 0.8]
[[lights]]
type = "directional"
direction = [-1.0, -2.0, -1.0]
color = [0.3, 0.3, 0.3]

[[objects]]
type = "sphere"
center = [-1.5, 1.0, 0.0]
radius = 1.0
material = "red"
[[objects]]
type = "sphere"
center = [1.2, 0.7, 1.0]
radius = 0.7
material = "glass"
[[objects]]
type = "cylinder"
base = [2.5, 0.0, -1.0]
top = [2.5, 2.0, -1.0]
radius = 0.4
caps = true
material = "grey"
[[objects]]
type = "quad"
corner = [-3.0, 0.0, -2.5]
edge_u = [6.0, 0.0, 0.0]
edge_v = [0.0, 3.0, 0.0]
material = "mirror"
[[objects]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "grey"
[[objects]]
type = "triangle"
vertices = [[-3.0, 0.0, 1.5], [-2.0, 0.0, 2.5], [-2.5, 1.5, 2.0]]
material = "red"
[[objects]]
type = "instance"
mesh = "tet"
material = "grey"
transform = [{{ rotate = [0.0, {angle}, 0.0] }}, {{ translate = [0.0, 0.0, 2.0] }}]
"#,
        angle = 0.5f32.to_degrees()
    );
    Scene::from_toml(&text, dir.join("scene.toml")).unwrap()
}

#[test]
fn a_built_scene_renders_as_its_scene_file_does() {
    let cpu = Renderer::new(Backend::Cpu).unwrap();
    let a = cpu.render(&built(96, 64)).unwrap();
    let b = cpu.render(&written(96, 64)).unwrap();
    assert_eq!((a.width(), a.height()), (96, 64));
    // The tetrahedron's rotation goes through degrees in the file: allow float rounding.
    let close = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(p, q)| p.iter().zip(q.iter()).all(|(x, y)| (x - y).abs() < 1e-3))
        .count();
    assert!(close >= 96 * 64 - 4, "{close} of {} pixels agree", 96 * 64);
    // Something of every part shows: the red sphere, the background (top corner), and
    // pixels that are neither.
    let reddish = a
        .pixels()
        .iter()
        .filter(|p| p[0] > 2.0 * p[2] && p[0] > 0.2)
        .count();
    assert!(reddish > 100, "{reddish} red pixels");
    assert_eq!(a.pixel(0, 0), [0.1, 0.2, 0.3]);
}

#[test]
fn builder_errors_name_the_call() {
    let message = |f: &dyn Fn(&mut strahl::SceneBuilder)| {
        let mut b = Scene::builder();
        f(&mut b);
        b.build().unwrap_err().to_string()
    };
    let m = message(&|b| {
        let red = b.material(Material::default());
        b.sphere([0.0; 3], 1.0, red).sphere([0.0; 3], -1.0, red);
    });
    assert!(m.contains("spheres[1].radius"), "{m}");
    let m = message(&|b| {
        let red = b.material(Material::default());
        b.quad([0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], red);
    });
    assert!(
        m.contains("quads[0].edge_v") && m.contains("no area"),
        "{m}"
    );
    let m = message(&|b| {
        let red = b.material(Material::default());
        let mesh = b.mesh(Mesh {
            positions: vec![[0.0; 3]; 3],
            triangles: vec![[0, 1, 3]],
            ..Mesh::default()
        });
        b.instance(mesh, glam::Mat4::IDENTITY.to_cols_array_2d(), red);
    });
    assert!(
        m.contains("meshes[0].triangles[0]") && m.contains("index 3"),
        "{m}"
    );
    let m = message(&|b| {
        b.camera(Camera {
            position: [1.0; 3],
            look_at: [1.0; 3],
            ..Camera::default()
        });
    });
    assert!(m.contains("camera.look_at"), "{m}");
    let m = message(&|b| {
        let red = b.material(Material::default());
        let mesh = b.mesh(tetrahedron());
        b.instance(mesh, glam::Mat4::ZERO.to_cols_array_2d(), red);
    });
    assert!(m.contains("instances[0].transform"), "{m}");
    let m = message(&|b| {
        b.size(0, 10);
    });
    assert!(m.contains("size"), "{m}");
    // A material of another builder is refused, not rendered with the wrong colour.
    let mut other = Scene::builder();
    other.material(Material::default());
    let foreign = other.material(Material::default());
    let mut b = Scene::builder();
    b.material(Material::default());
    b.sphere([0.0; 3], 1.0, foreign);
    let m = b.build().unwrap_err().to_string();
    assert!(m.contains("spheres[0].material"), "{m}");
}

#[test]
fn saved_images_hold_what_the_image_holds() {
    let image = Renderer::new(Backend::Cpu)
        .unwrap()
        .render(&built(40, 30))
        .unwrap();
    let dir = common::fresh_dir("api", "save");
    let png = dir.join("out.png");
    image.save(&png).unwrap();
    let decoded = image::open(&png).unwrap().to_rgb8();
    assert_eq!(decoded.dimensions(), (40, 30));
    assert_eq!(decoded.into_raw(), image.to_srgb8());
    let exr = dir.join("out.exr");
    image.save(&exr).unwrap();
    let decoded = image::open(&exr).unwrap().to_rgb32f();
    let linear: Vec<f32> = image.pixels().iter().flatten().copied().collect();
    assert_eq!(decoded.into_raw(), linear);
    // A bad extension fails and leaves nothing behind.
    let bad = dir.join("out.bmp");
    assert!(image.save(&bad).is_err());
    assert!(!bad.exists());
}

#[test]
fn aovs_come_with_the_image() {
    let cpu = Renderer::new(Backend::Cpu).unwrap();
    let scene = built(32, 24);
    let plain = cpu.render(&scene).unwrap();
    assert!(!plain.has_aovs() && plain.depth().is_none());
    let image = cpu
        .render_with(
            &scene,
            RenderOptions {
                aovs: true,
                ..RenderOptions::default()
            },
        )
        .unwrap();
    let depth = image.depth().unwrap();
    assert_eq!(depth.len(), 32 * 24);
    // The top corner sees the sky; the middle sees the scene at a few units.
    assert!(depth[0].is_infinite() || depth[0] == 0.0, "{}", depth[0]);
    let middle = depth[12 * 32 + 16];
    assert!(middle > 1.0 && middle < 20.0, "{middle}");
    assert_eq!(image.pixels(), plain.pixels());
}

#[test]
fn progress_reaches_the_end_and_cancel_stops() {
    let cpu = Renderer::new(Backend::Cpu).unwrap();
    let scene = built(1200, 700);
    let mut seen = Vec::new();
    let mut progress = |f: f64| seen.push(f);
    cpu.render_with(
        &scene,
        RenderOptions {
            progress: Some(&mut progress),
            ..RenderOptions::default()
        },
    )
    .unwrap();
    assert!(seen.len() >= 2, "{seen:?}");
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert_eq!(*seen.last().unwrap(), 1.0);

    // Cancelled before it starts, and from the progress callback after the first tile.
    let cancel = Cancel::new();
    cancel.cancel();
    let early = cpu.render_with(
        &scene,
        RenderOptions {
            cancel: Some(cancel),
            ..RenderOptions::default()
        },
    );
    assert!(matches!(early, Err(strahl::Error::Cancelled)));
    let cancel = Cancel::new();
    let token = cancel.clone();
    let mut calls = 0;
    let mut stop = |_: f64| {
        calls += 1;
        token.cancel();
    };
    let late = cpu.render_with(
        &scene,
        RenderOptions {
            progress: Some(&mut stop),
            cancel: Some(cancel),
            ..RenderOptions::default()
        },
    );
    assert!(matches!(late, Err(strahl::Error::Cancelled)));
    assert!(
        calls < seen.len(),
        "stopped after {calls} of {} tiles",
        seen.len()
    );
}

#[test]
fn scene_files_and_their_settings() {
    let mut scene = Scene::load(common::root().join("scenes/example.toml")).unwrap();
    scene.set_size(80, 60).unwrap();
    scene.set_samples_per_pixel(2).unwrap();
    assert_eq!((scene.size(), scene.samples_per_pixel()), ((80, 60), 2));
    assert!(scene.set_size(0, 60).is_err());
    assert!(scene.set_samples_per_pixel(0).is_err());
    assert!(scene.set_max_depth(99).is_err());
    let image = Renderer::new(Backend::Cpu).unwrap().render(&scene).unwrap();
    assert_eq!((image.width(), image.height()), (80, 60));
    let missing = Scene::load("no/such/scene.toml").unwrap_err().to_string();
    assert!(missing.contains("no/such/scene.toml"), "{missing}");
}

#[test]
fn the_gpu_renders_what_the_cpu_twin_renders() {
    let gpu = match Renderer::new(Backend::Gpu) {
        Ok(r) => r,
        Err(e) if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") => {
            panic!("CI=true but no GPU: {e}")
        }
        Err(e) => return common::skip(&format!("GPU test: {e}")),
    };
    assert!(gpu.is_gpu());
    let scene = built(64, 48);
    let a = gpu.render(&scene).unwrap();
    let b = Renderer::new(Backend::Cpu).unwrap().render(&scene).unwrap();
    let close = a
        .to_srgb8()
        .iter()
        .zip(b.to_srgb8())
        .filter(|(x, y)| x.abs_diff(*y) <= 2)
        .count();
    assert!(close as f64 >= 0.995 * (64 * 48 * 3) as f64, "{close}");
}
