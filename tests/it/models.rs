//! glTF and PLY import, all on files the tests write: every accessor layout (indexed or
//! not, u8/u16/u32 indices, interleaved views, external/data-URI/GLB buffers), a node
//! hierarchy with a mirroring transform, cameras and each light type, materials, the same
//! mesh as OBJ, PLY and glTF rendering identically, and GPU against CPU.

use crate::common;
use crate::model_data;

use glam::{Mat4, Vec3};
use model_data::{Storage, checker_png, pyramid, scene_around, temp_dir};
use serde_json::json;
use std::path::Path;
use strahl::render::Backend;
use strahl::scene::{Light, Scene};

fn load(path: &Path) -> Scene {
    Scene::load(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Each triangle as its three (position, normal, uv) corners, rounded, in a canonical order.
fn corners(scene: &Scene) -> Vec<Vec<[i64; 8]>> {
    let m = &scene.world_mesh;
    let q = |x: f32| (x * 1e4).round() as i64;
    let mut tris: Vec<Vec<[i64; 8]>> = m
        .triangles
        .iter()
        .map(|t| {
            let mut c: Vec<[i64; 8]> = t
                .iter()
                .map(|&i| {
                    let (p, n, uv) = (
                        m.positions[i as usize],
                        m.normals[i as usize],
                        m.uvs[i as usize],
                    );
                    [
                        q(p.x),
                        q(p.y),
                        q(p.z),
                        q(n.x),
                        q(n.y),
                        q(n.z),
                        q(uv.x),
                        q(uv.y),
                    ]
                })
                .collect();
            // Rotate so the smallest corner leads (keeps the winding).
            let k = (0..3).min_by_key(|&k| c[k]).unwrap();
            c.rotate_left(k);
            c
        })
        .collect();
    tris.sort();
    tris
}

#[test]
fn every_accessor_layout_loads_the_same_triangles() {
    let dir = temp_dir("layouts");
    let mesh = pyramid();
    std::fs::write(dir.join("p.obj"), mesh.obj()).unwrap();
    let reference = corners(&load(&scene_around(
        &dir,
        "obj",
        "type = \"mesh\"\nfile = \"p.obj\"",
        "",
    )));
    assert_eq!(reference.len(), 6);
    let mut n = 0;
    for component in [None, Some(5121), Some(5123), Some(5125)] {
        for interleaved in [false, true] {
            for storage in [Storage::External, Storage::DataUri, Storage::Glb] {
                let name = format!("p{n}");
                n += 1;
                let file = mesh
                    .gltf(component, interleaved)
                    .write(&dir, &name, storage);
                let object = format!(
                    "type = \"mesh\"\nfile = \"{}\"",
                    file.file_name().unwrap().to_string_lossy()
                );
                let scene = load(&scene_around(&dir, &name, &object, ""));
                assert_eq!(
                    corners(&scene),
                    reference,
                    "indices {component:?}, interleaved {interleaved}, {storage:?}"
                );
            }
        }
    }
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        std::fs::write(dir.join(format!("{format}.ply")), mesh.ply(format)).unwrap();
        let object = format!("type = \"mesh\"\nfile = \"{format}.ply\"");
        let scene = load(&scene_around(&dir, format, &object, ""));
        assert_eq!(corners(&scene), reference, "PLY {format}");
    }
}

/// A glTF with the pyramid under a parent node (translated) and a child that mirrors it
/// (scale -1 in x, then rotated and moved).
fn mirrored(dir: &Path) -> std::path::PathBuf {
    let mut g = pyramid().gltf(Some(5123), false);
    // Move the mesh from the root node to a mirrored child of a translated parent.
    g.root["nodes"] = json!([
        {"translation": [0.5, 0.0, 0.0], "children": [1]},
        {"mesh": 0, "scale": [-1.0, 1.0, 1.0], "rotation": [0.0, 0.3826834, 0.0, 0.9238795], "translation": [0.0, 0.2, 0.0]}
    ]);
    g.root["scenes"] = json!([{"nodes": [0]}]);
    g.write(dir, "mirrored", Storage::Glb)
}

#[test]
fn a_node_hierarchy_with_a_mirroring_transform() {
    let dir = temp_dir("mirror");
    let file = mirrored(&dir);
    let scene = load(&scene_around(
        &dir,
        "m",
        &format!("type = \"mesh\"\nfile = \"{}\"", file.display()),
        "",
    ));
    let m = &scene.world_mesh;
    let world = Mat4::from_translation(Vec3::new(0.5, 0.0, 0.0))
        * Mat4::from_translation(Vec3::new(0.0, 0.2, 0.0))
        * Mat4::from_rotation_y(45f32.to_radians())
        * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    let mesh = pyramid();
    assert_eq!(m.triangles.len(), 6);
    for p in &mesh.positions {
        let want = world.transform_point3(Vec3::from(*p));
        assert!(
            m.positions.iter().any(|q| q.distance(want) < 1e-5),
            "{want} missing"
        );
    }
    for t in 0..m.triangles.len() {
        let [a, b, c] = m.corners(t);
        let geometric = (b - a).cross(c - a).normalize();
        let centroid = (a + b + c) / 3.0;
        let apex_base_center = world.transform_point3(Vec3::new(0.0, 0.5, 0.0));
        // The pyramid's winding faces outward, and so must it after the mirror ...
        assert!(
            geometric.dot(centroid - apex_base_center) > 0.0,
            "triangle {t} turned inward"
        );
        // ... in agreement with the vertex normals (inverse transpose).
        for &v in &m.triangles[t] {
            assert!(m.normals[v as usize].dot(geometric) > 0.0, "triangle {t}");
        }
    }
}

/// cos 45° = sin 45°, for quarter-turn quaternions.
const H: f32 = std::f32::consts::FRAC_1_SQRT_2;

/// A glTF with the pyramid, two cameras and one light of each type.
fn camera_and_lights(dir: &Path) -> std::path::PathBuf {
    let mut g = pyramid().gltf(Some(5125), false);
    let c0 = g.camera(json!({"name": "near", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 1.5}}));
    let c1 = g.camera(
        json!({"name": "far", "type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}),
    );
    // Looking down -z from +z: at (0, 0.7, 4).
    g.node(json!({"camera": c0, "translation": [0.0, 0.7, 4.0]}), true);
    // Turned 90 degrees about y: looks down -x from +x.
    g.node(
        json!({"camera": c1, "translation": [6.0, 0.7, 0.0], "rotation": [0.0, H, 0.0, H]}),
        true,
    );
    let point = g.light(json!({"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 4.0}));
    let sun = g.light(json!({"type": "directional", "intensity": 0.5}));
    let spot = g.light(json!({"type": "spot", "intensity": 2.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}));
    g.node(json!({"translation": [1.0, 3.0, 2.0], "extensions": {"KHR_lights_punctual": {"light": point}}}), true);
    // Rotated -90 degrees about x: shines down (-y).
    let down = [-H, 0.0, 0.0, H];
    g.node(
        json!({"rotation": down, "extensions": {"KHR_lights_punctual": {"light": sun}}}),
        true,
    );
    g.node(json!({"translation": [0.0, 4.0, 0.0], "rotation": down, "extensions": {"KHR_lights_punctual": {"light": spot}}}), true);
    g.write(dir, "lit", Storage::External)
}

#[test]
fn gltf_cameras_and_every_light_type() {
    let dir = temp_dir("camera");
    camera_and_lights(&dir);
    let text =
        "[image]\nwidth = 48\nheight = 32\n\n[[objects]]\ntype = \"gltf\"\nfile = \"lit.gltf\"\n";
    std::fs::write(dir.join("first.toml"), text).unwrap();
    let scene = load(&dir.join("first.toml"));
    let c = &scene.camera;
    assert!((c.position - Vec3::new(0.0, 0.7, 4.0)).length() < 1e-5);
    assert!((c.forward - -Vec3::Z).length() < 1e-5);
    assert!((c.fov - 0.8f32.to_degrees()).abs() < 1e-3);
    assert_eq!(scene.lights.len(), 3);
    match scene.lights[0] {
        Light::Point {
            position,
            color,
            inverse_square,
        } => {
            assert!((position - Vec3::new(1.0, 3.0, 2.0)).length() < 1e-5);
            assert!((color - Vec3::new(4.0, 2.0, 1.0)).length() < 1e-5);
            assert!(inverse_square);
        }
        other => panic!("{other:?}"),
    }
    match scene.lights[1] {
        Light::Directional { direction, color } => {
            assert!((direction - -Vec3::Y).length() < 1e-5, "{direction}");
            assert!((color - Vec3::splat(0.5)).length() < 1e-6);
        }
        other => panic!("{other:?}"),
    }
    match scene.lights[2] {
        Light::Spot {
            position,
            direction,
            inner_angle,
            outer_angle,
            ..
        } => {
            assert!((position - Vec3::new(0.0, 4.0, 0.0)).length() < 1e-5);
            assert!((direction - -Vec3::Y).length() < 1e-5);
            assert!((inner_angle - 0.2).abs() < 1e-6 && (outer_angle - 0.5).abs() < 1e-6);
        }
        other => panic!("{other:?}"),
    }
    // By name, and moved with the object's transform.
    let text = "[image]\nwidth = 48\nheight = 32\n\n[[objects]]\ntype = \"gltf\"\nfile = \"lit.gltf\"\ncamera = \"far\"\ntransform = [{ translate = [0.0, 10.0, 0.0] }]\n";
    std::fs::write(dir.join("far.toml"), text).unwrap();
    let scene = load(&dir.join("far.toml"));
    assert!((scene.camera.position - Vec3::new(6.0, 10.7, 0.0)).length() < 1e-4);
    assert!((scene.camera.forward - -Vec3::X).length() < 1e-5);
    match scene.lights[0] {
        Light::Point { position, .. } => {
            assert!((position - Vec3::new(1.0, 13.0, 2.0)).length() < 1e-4)
        }
        other => panic!("{other:?}"),
    }
    let text = "[[objects]]\ntype = \"gltf\"\nfile = \"lit.gltf\"\ncamera = \"nope\"\n";
    std::fs::write(dir.join("nope.toml"), text).unwrap();
    let e = Scene::load(&dir.join("nope.toml")).unwrap_err().to_string();
    assert!(e.contains("nope") && e.contains("near, far"), "{e}");
}

/// A GLB whose material has a base colour texture with KHR_texture_transform, a normal
/// texture, metallic/roughness, emission, transmission and ior.
fn textured(dir: &Path) -> std::path::PathBuf {
    let mut g = pyramid().gltf(Some(5123), false);
    let colour = g.png_texture(&checker_png(4, [230, 60, 40], [240, 240, 240]));
    let normal = g.png_texture(&checker_png(2, [128, 128, 255], [160, 128, 230]));
    for e in [
        "KHR_texture_transform",
        "KHR_materials_transmission",
        "KHR_materials_ior",
    ] {
        g.use_extension(e);
    }
    let m = g.material(json!({
        "name": "painted",
        "pbrMetallicRoughness": {
            "baseColorFactor": [1.0, 0.8, 0.6, 1.0],
            "baseColorTexture": {"index": colour, "extensions": {"KHR_texture_transform": {"offset": [0.25, 0.0], "rotation": 0.5, "scale": [2.0, 3.0]}}},
            "metallicFactor": 0.2,
            "roughnessFactor": 0.5
        },
        "normalTexture": {"index": normal, "scale": 0.7},
        "emissiveFactor": [0.1, 0.0, 0.05],
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 0.3}, "KHR_materials_ior": {"ior": 1.33}}
    }));
    g.root["meshes"][0]["primitives"][0]["material"] = json!(m);
    g.write(dir, "textured", Storage::Glb)
}

#[test]
fn gltf_materials_map_onto_strahls() {
    let dir = temp_dir("materials");
    textured(&dir);
    let scene = load(&scene_around(
        &dir,
        "t",
        "type = \"mesh\"\nfile = \"textured.glb\"",
        "",
    ));
    let m = scene
        .materials
        .iter()
        .find(|m| m.name == "textured.glb:painted")
        .expect("the glTF material");
    let d = &m.desc;
    let base = Vec3::new(1.0, 0.8, 0.6);
    assert!((d.diffuse - base * 0.8).length() < 1e-5);
    assert!(d.shininess > 1.0 && d.shininess < 100.0);
    assert!(d.specular.min_element() > 0.04);
    assert!((d.reflect - 0.2 * 0.25).abs() < 1e-6);
    assert!((d.transparency - 0.3 * 0.8).abs() < 1e-6);
    assert!((d.ior - 1.33).abs() < 1e-6);
    assert!((d.emission - Vec3::new(0.1, 0.0, 0.05)).length() < 1e-6);
    assert!((d.normal_scale - 0.7).abs() < 1e-6);
    let texture = &scene.textures[m.texture.expect("colour texture")];
    assert!(texture.srgb && texture.width == 16);
    let normal = &scene.textures[m.normal_map.expect("normal map")];
    assert!(!normal.srgb && normal.width == 8);
    // KHR_texture_transform, turned into strahl's v-up texture space: a glTF uv maps to
    // the same texel either way.
    let (r, s, t) = (
        0.5f32,
        glam::Vec2::new(2.0, 3.0),
        glam::Vec2::new(0.25, 0.0),
    );
    for uv_gltf in [glam::Vec2::new(0.1, 0.2), glam::Vec2::new(0.7, 0.9)] {
        let rot = |a: f32, v: glam::Vec2| {
            glam::Vec2::new(
                a.cos() * v.x + a.sin() * v.y,
                -a.sin() * v.x + a.cos() * v.y,
            )
        };
        let gltf_out = t + rot(r, s * uv_gltf);
        let uv_strahl = glam::Vec2::new(uv_gltf.x, 1.0 - uv_gltf.y);
        let strahl_out = d.uv_offset + rot(d.uv_rotation, d.uv_scale * uv_strahl);
        assert!((strahl_out.x - gltf_out.x).abs() < 1e-5);
        assert!((1.0 - strahl_out.y - gltf_out.y).abs() < 1e-5);
    }
}

#[test]
fn the_same_mesh_as_obj_ply_and_gltf_renders_identically() {
    let dir = temp_dir("identical");
    let mesh = pyramid();
    std::fs::write(dir.join("p.obj"), mesh.obj()).unwrap();
    std::fs::write(dir.join("p.ply"), mesh.ply("binary_little_endian")).unwrap();
    mesh.gltf(Some(5123), true).write(&dir, "p", Storage::Glb);
    std::fs::write(
        dir.join("checker.png"),
        checker_png(4, [200, 40, 30], [230, 230, 230]),
    )
    .unwrap();
    let material = "[materials.m]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [0.3, 0.3, 0.3]\ntexture = \"checker.png\"\n";
    let render = |file: &str| {
        let object = format!("type = \"mesh\"\nfile = \"{file}\"\nmaterial = \"m\"");
        let scene = load(&scene_around(&dir, file, &object, material));
        common::cpu(&scene)
    };
    let obj = render("p.obj");
    for other in ["p.ply", "p.glb"] {
        let image = render(other);
        common::assert_images_close(&format!("identical-{other}"), &image, &obj, 0.0, 0, 1.0);
    }
}

#[test]
fn gltf_scenes_match_on_gpu_and_cpu() {
    let Some(gpu) = common::gpu() else { return };
    let dir = temp_dir("gpu");
    mirrored(&dir);
    camera_and_lights(&dir);
    textured(&dir);
    let scenes = [
        scene_around(
            &dir,
            "mirror",
            "type = \"mesh\"\nfile = \"mirrored.glb\"",
            "",
        ),
        {
            let text = "[image]\nwidth = 64\nheight = 48\n\n[[objects]]\ntype = \"gltf\"\nfile = \"lit.gltf\"\n";
            std::fs::write(dir.join("lit.toml"), text).unwrap();
            dir.join("lit.toml")
        },
        scene_around(
            &dir,
            "textured",
            "type = \"mesh\"\nfile = \"textured.glb\"",
            "",
        ),
    ];
    for path in scenes {
        let scene = load(&path);
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let cpu = common::cpu(&scene);
        let gpu_image = common::render(&scene, Backend::Gpu(gpu));
        common::assert_images_close(&format!("gltf-{name}"), &gpu_image, &cpu, 0.5, 2, 0.999);
    }
}

#[test]
fn smooth_normals_are_computed_for_meshes_without_them() {
    let dir = temp_dir("smooth");
    let mesh = pyramid();
    let flat: String = mesh
        .obj()
        .lines()
        .filter(|l| !l.starts_with("vn"))
        .map(|l| {
            if let Some(rest) = l.strip_prefix("f ") {
                let c: Vec<String> = rest
                    .split_whitespace()
                    .map(|w| w.rsplit_once('/').unwrap().0.to_string())
                    .collect();
                format!("f {}\n", c.join(" "))
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(dir.join("flat.obj"), flat).unwrap();
    let plain = load(&scene_around(
        &dir,
        "plain",
        "type = \"mesh\"\nfile = \"flat.obj\"",
        "",
    ));
    assert!(plain.world_mesh.normals.iter().all(|n| *n == Vec3::ZERO));
    let smooth = load(&scene_around(
        &dir,
        "smooth",
        "type = \"mesh\"\nfile = \"flat.obj\"\nsmooth = true",
        "",
    ));
    assert!(
        smooth
            .world_mesh
            .normals
            .iter()
            .all(|n| (n.length() - 1.0).abs() < 1e-4)
    );
    // The apex is shared by four faces: its smooth normal points straight up.
    let apex = smooth
        .world_mesh
        .positions
        .iter()
        .position(|p| p.y > 1.0)
        .unwrap();
    assert!(smooth.world_mesh.normals[apex].dot(Vec3::Y) > 0.999);
    // A crease angle below the 90-ish degrees between base and sides keeps the base flat.
    let creased = load(&scene_around(
        &dir,
        "creased",
        "type = \"mesh\"\nfile = \"flat.obj\"\nsmooth = true\nsmooth_angle = 60.0",
        "",
    ));
    let m = &creased.world_mesh;
    // Neighbouring sides meet at 72°, sides and base at 123°: with 60° every corner keeps
    // its own face's normal, the apex split four ways and each base corner three ways.
    for t in 0..m.triangles.len() {
        let [a, b, c] = m.corners(t);
        let face = (b - a).cross(c - a).normalize();
        for &v in &m.triangles[t] {
            let n = m.normals[v as usize];
            assert!(
                n.dot(face) > 0.999,
                "triangle {t} corner {v}: {n} against {face}"
            );
        }
    }
    assert_eq!(m.positions.len(), 4 + 4 * 3);
    let bad = scene_around(
        &dir,
        "bad",
        "type = \"mesh\"\nfile = \"flat.obj\"\nsmooth_angle = 30.0",
        "",
    );
    let e = Scene::load(&bad).unwrap_err().to_string();
    assert!(
        e.contains("smooth_angle") && e.contains("smooth = true"),
        "{e}"
    );
}
