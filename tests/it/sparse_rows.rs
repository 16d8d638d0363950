//! Rows in which few lanes need a part of the trace: the GPU path skips the surface,
//! texture, bump, shading and shadow walks of a row of 8 lanes (llvmpipe's SIMD row) where
//! no lane needs them (`row_any` in shaders/shared/row_tree.wgsl, shade.wgsl and
//! trace.wgsl's `trace_quad`). Small objects of every kind, far apart on a black
//! background, leave most rows with none or one lane on each: whatever a row skips must
//! still reach the one lane that needs it, so the GPU renders what the CPU twin does.

use crate::common;

use strahl::render::Backend;
use strahl::scene::Scene;

/// The two lights of both scenes: a point light and a directional one.
const LIGHTS: &str = r#"[[lights]]
type = "point"
position = [3.0, 4.0, 8.0]
color = [0.9, 0.9, 0.9]
[[lights]]
type = "directional"
direction = [0.4, -0.6, -1.0]
color = [0.5, 0.5, 0.5]"#;

/// A grid of small objects: textured and bump-mapped spheres, cylinders, quads, meshes
/// (the lamp and the torus of assets/) and a plane tilted so that it shows only in the bottom rows, lit by a
/// point and a directional light; reflective to depth 3 when `mirror`.
fn sparse_scene(mirror: bool) -> Scene {
    let reflect = if mirror { 0.5 } else { 0.0 };
    let mut text = format!(
        r#"
[image]
width = 96
height = 64
background = [0.0, 0.0, 0.0]
ambient = [0.1, 0.1, 0.1]
max_depth = 3
[camera]
position = [0.0, 0.0, 12.0]
look_at = [0.0, 0.0, 0.0]
fov = 50.0
[materials.textured]
diffuse = [0.8, 0.7, 0.6]
specular = [0.4, 0.4, 0.4]
shininess = 30.0
texture = "assets/checker.png"
reflect = {reflect}
[materials.bumped]
diffuse = [0.6, 0.7, 0.8]
texture = "assets/bricks.png"
bump = "assets/bricks_height.png"
bump_strength = 3.0
[materials.plain]
diffuse = [0.9, 0.3, 0.2]
specular = [0.5, 0.5, 0.5]
shininess = 10.0
reflect = {reflect}
{LIGHTS}
[[objects]]
type = "plane"
point = [0.0, -5.2, 0.0]
normal = [0.0, 1.0, -0.4]
material = "plain"
"#
    );
    let materials = ["textured", "bumped", "plain"];
    for j in 0..4 {
        for i in 0..6 {
            let (x, y) = (-7.5 + 3.0 * i as f32, -3.6 + 2.4 * j as f32);
            let material = materials[(i + j) % 3];
            let body = match (i + 2 * j) % 5 {
                0 => format!("type = \"sphere\"\ncenter = [{x}, {y}, 0.0]\nradius = 0.3"),
                1 => format!(
                    "type = \"cylinder\"\nbase = [{x}, {}, 0.0]\ntop = [{}, {}, 0.2]\nradius = 0.2\ncaps = true",
                    y - 0.3,
                    x + 0.1,
                    y + 0.3
                ),
                2 => format!(
                    "type = \"quad\"\ncorner = [{x}, {y}, 0.0]\nedge_u = [0.5, 0.1, 0.0]\nedge_v = [0.0, 0.5, -0.2]"
                ),
                3 => format!(
                    "type = \"mesh\"\nfile = \"assets/lamp.obj\"\ntransform = [{{ scale = 0.3 }}, {{ translate = [{x}, {}, 0.0] }}]",
                    y - 0.3
                ),
                _ => format!(
                    "type = \"mesh\"\nfile = \"assets/torus.obj\"\ntransform = [{{ scale = 0.3 }}, {{ rotate = [60.0, 0.0, 0.0] }}, {{ translate = [{x}, {y}, 0.0] }}]"
                ),
            };
            text += &format!("[[objects]]\n{body}\nmaterial = \"{material}\"\n");
        }
    }
    Scene::from_toml(&text, &common::root().join("sparse.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// With and without a ray tree, the sparse grid on the GPU path matches the twin, and the
/// objects are there but cover little of the image.
#[test]
fn sparse_rows_match_on_gpu_and_cpu() {
    let Some(gpu) = common::gpu() else { return };
    for mirror in [false, true] {
        let scene = sparse_scene(mirror);
        let cpu = common::cpu(&scene);
        let pixels = (scene.image.width * scene.image.height) as usize;
        let lit = common::lit_pixels(&cpu);
        assert!(
            lit > 200 && lit < pixels / 3,
            "{lit} of {pixels} pixels show an object"
        );
        let gpu_image = common::render(&scene, Backend::Gpu(gpu));
        common::assert_images_close(&format!("sparse-{mirror}"), &gpu_image, &cpu, 0.1, 2, 0.999);
    }
}

/// A small mesh alone in world space: the row packets' quads (`main_quads`, four pixels a
/// lane), where a row skips the surfaces of the k-th rays and the shadow walks no lane
/// needs.
#[test]
fn a_small_mesh_alone_matches_on_gpu_and_cpu() {
    let Some(gpu) = common::gpu() else { return };
    let text = format!(
        r#"
[image]
width = 96
height = 64
background = [0.0, 0.0, 0.0]
ambient = [0.1, 0.1, 0.1]
[camera]
position = [1.5, 1.0, 5.0]
look_at = [0.0, 0.0, 0.0]
fov = 50.0
{LIGHTS}
[[objects]]
type = "mesh"
file = "assets/torus.obj"
"#
    );
    let scene = Scene::from_toml(&text, &common::root().join("small_mesh.toml")).unwrap();
    let buffers = strahl::buffers::SceneBuffers::build(&scene, &Default::default()).unwrap();
    let frame = strahl::frame::frame(&scene, &buffers, 96, 64, 1, &scene.sampling);
    assert!(frame.features.quads, "not the quads' path");
    let cpu = common::cpu(&scene);
    let lit = common::lit_pixels(&cpu);
    assert!(lit > 100 && lit < 6144 / 4, "{lit} pixels show the mesh");
    let gpu_image = common::render(&scene, Backend::Gpu(gpu));
    common::assert_images_close("small-mesh", &gpu_image, &cpu, 0.1, 2, 0.999);
}

/// Every kind of light, each field of it used (inverse-square falloff, a spot light's
/// cones), on the rows' path with a ray tree (a mirror sphere on a plane) and on the
/// quads' (the torus alone): the row reads each light two words a lane and hands the
/// words out with broadcasts (`row_light`), and the images match the twin's.
#[test]
fn every_kind_of_light_read_by_the_row_matches() {
    let Some(gpu) = common::gpu() else { return };
    let lights = r#"[[lights]]
type = "point"
position = [2.0, 3.0, 2.0]
color = [4.0, 3.0, 2.0]
falloff = "inverse_square"
[[lights]]
type = "spot"
position = [-1.0, 3.0, 1.0]
direction = [0.3, -1.0, -0.2]
inner_angle = 15.0
outer_angle = 35.0
color = [0.6, 0.8, 1.0]
[[lights]]
type = "directional"
direction = [-0.3, -1.0, -0.5]
color = [0.3, 0.3, 0.2]"#;
    let sphere_on_plane = "[materials.mirror]\ndiffuse = [0.3, 0.2, 0.1]\nreflect = 0.5\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.6, 0.0]\nradius = 0.6\nmaterial = \"mirror\"\n[[objects]]\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]";
    let torus = "[[objects]]\ntype = \"mesh\"\nfile = \"assets/torus.obj\"";
    for (name, objects, quads) in [("rows", sphere_on_plane, false), ("quads", torus, true)] {
        let text = format!(
            "[image]\nwidth = 96\nheight = 64\nbackground = [0.0, 0.0, 0.0]\nambient = [0.05, 0.05, 0.05]\nmax_depth = 2\n[camera]\nposition = [1.5, 1.6, 4.0]\nlook_at = [0.0, 0.3, 0.0]\nfov = 50.0\n{lights}\n{objects}\n"
        );
        let scene = Scene::from_toml(&text, &common::root().join("lights.toml")).unwrap();
        let buffers = strahl::buffers::SceneBuffers::build(&scene, &Default::default()).unwrap();
        let frame = strahl::frame::frame(&scene, &buffers, 96, 64, 2, &scene.sampling);
        assert_eq!(frame.features.quads, quads, "{name}: the path");
        assert!(
            frame.features.light_table,
            "{name}: the lights in the table"
        );
        assert!(frame.features.allows_packets(), "{name}: the row packets");
        let cpu = common::cpu(&scene);
        let lit = common::lit_pixels(&cpu);
        assert!(lit > 300, "{name}: {lit} pixels lit");
        let gpu_image = common::render(&scene, Backend::Gpu(gpu));
        common::assert_images_close(&format!("lights-{name}"), &gpu_image, &cpu, 0.1, 2, 0.999);
    }
}
