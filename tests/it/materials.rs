//! Emission, spot lights, normal maps, texture transforms and texture filtering: the scene
//! keys and their checks, MTL emission and ignored MTL keys, and lighting warnings.

use crate::common;

use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use strahl::scene::{Light, Scene, TextureFilter};

fn scene(text: &str) -> Result<Scene, String> {
    Scene::from_toml(text, &common::root().join("scenes/materials.toml")).map_err(|e| e.to_string())
}

const CAMERA: &str = "[camera]\nposition = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n";

#[test]
fn new_material_and_light_keys_are_read() {
    let text = format!(
        r#"
[image]
texture_filter = "bilinear"
{CAMERA}
[materials.glow]
emission = [1.0, 0.5, 0.25]
normal_map = "../assets/checker.png"
normal_scale = 0.5
uv_scale = [2.0, 3.0]
uv_offset = [0.25, -0.5]
uv_rotation = 90.0
texture_filter = "trilinear"
[materials.plain]
[[lights]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -2.0, 0.0]
inner_angle = 20.0
outer_angle = 30.0
falloff = "inverse_square"
[[lights]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [1.0, 0.0, 0.0]
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "glow"
"#
    );
    let s = scene(&text).unwrap();
    assert_eq!(s.image.texture_filter, TextureFilter::Bilinear);
    let glow = s.materials.iter().find(|m| m.name == "glow").unwrap();
    assert_eq!(glow.desc.emission, Vec3::new(1.0, 0.5, 0.25));
    assert_eq!(glow.desc.normal_scale, 0.5);
    assert_eq!(glow.desc.uv_scale, Vec2::new(2.0, 3.0));
    assert_eq!(glow.desc.uv_offset, Vec2::new(0.25, -0.5));
    assert!((glow.desc.uv_rotation - PI / 2.0).abs() < 1e-6);
    assert_eq!(glow.desc.texture_filter, Some(TextureFilter::Trilinear));
    let normal_map = &s.textures[glow.normal_map.expect("normal map loaded")];
    assert!(!normal_map.srgb, "normal maps are linear data");
    let plain = s.materials.iter().find(|m| m.name == "plain").unwrap();
    assert_eq!(plain.desc.emission, Vec3::ZERO);
    assert_eq!(plain.desc.texture_filter, None);
    assert_eq!(plain.normal_map, None);
    match s.lights[0] {
        Light::Spot {
            direction,
            inner_angle,
            outer_angle,
            inverse_square,
            ..
        } => {
            assert_eq!(direction, Vec3::NEG_Y);
            assert!((inner_angle - 20f32.to_radians()).abs() < 1e-6);
            assert!((outer_angle - 30f32.to_radians()).abs() < 1e-6);
            assert!(inverse_square);
        }
        other => panic!("not a spot light: {other:?}"),
    }
    match s.lights[1] {
        Light::Spot {
            inner_angle,
            outer_angle,
            inverse_square,
            ..
        } => {
            assert_eq!(inner_angle, 0.0);
            assert!((outer_angle - PI / 4.0).abs() < 1e-6);
            assert!(!inverse_square);
        }
        other => panic!("not a spot light: {other:?}"),
    }
    // The default filter is trilinear.
    let s = scene(CAMERA).unwrap();
    assert_eq!(s.image.texture_filter, TextureFilter::Trilinear);
}

#[test]
fn bad_new_keys_are_refused_with_file_line_and_field() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "[materials.m]\nemission = [1.0, -1.0, 0.0]\n",
            "materials.m.emission",
            "negative",
        ),
        (
            "[materials.m]\nuv_offset = [nan, 0.0]\n",
            "materials.m.uv_offset",
            "finite",
        ),
        (
            "[materials.m]\nuv_rotation = inf\n",
            "materials.m.uv_rotation",
            "finite",
        ),
        (
            "[materials.m]\nnormal_map = \"no-such.png\"\n",
            "materials.m.normal_map",
            "no-such.png",
        ),
        (
            "[materials.m]\ntexture_filter = \"nearest\"\n",
            "materials.m.texture_filter",
            "trilinear, bilinear",
        ),
        (
            "[image]\ntexture_filter = \"box\"\n",
            "image.texture_filter",
            "unknown texture filter",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, 0.0]\ndirection = [0.0, 0.0, 0.0]\n",
            "lights[0].direction",
            "zero",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\nouter_angle = 180.0\n",
            "lights[0].outer_angle",
            "below 180",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ninner_angle = 40.0\nouter_angle = 30.0\n",
            "lights[0].inner_angle",
            "outer_angle",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\nfalloff = \"linear\"\n",
            "lights[0].falloff",
            "unknown falloff",
        ),
    ];
    for (body, field, words) in cases {
        let e = scene(&format!("{CAMERA}{body}")).expect_err(body);
        assert!(
            e.contains("materials.toml:") && e.contains(field) && e.contains(words),
            "{body}: {e}"
        );
    }
}

#[test]
fn scenes_without_lights_and_materials_that_are_never_lit_are_warned_about() {
    let dark = format!(
        "{CAMERA}[materials.black]\ndiffuse = [0.0, 0.0, 0.0]\n[materials.unused]\ndiffuse = [0.0, 0.0, 0.0]\n[materials.glow]\nemission = [1.0, 1.0, 1.0]\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"black\"\n[[objects]]\ntype = \"sphere\"\ncenter = [2.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"glow\"\n"
    );
    let w = strahl::scene::warnings::lighting_warnings(&scene(&dark).unwrap());
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].contains("materials.toml") && w[0].contains("no [[lights]]"),
        "{w:?}"
    );
    assert!(
        w[1].contains("`black`") && w[1].contains("never be lit"),
        "{w:?}"
    );
    // With a light, a diffuse material is lit and nothing is said.
    let lit = format!("{dark}[[lights]]\ntype = \"point\"\nposition = [0.0, 3.0, 3.0]\n");
    let w = strahl::scene::warnings::lighting_warnings(&scene(&lit).unwrap());
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("`black`"), "{w:?}");
    // The command line prints them.
    let dir = common::output_dir().join("lighting-warnings");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dark.toml");
    std::fs::write(&path, format!("[image]\nwidth = 8\nheight = 8\n{dark}")).unwrap();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(["render", "--backend", "cpu"])
        .arg(&path)
        .arg("-o")
        .arg(dir.join("dark.png"))
        .output()
        .unwrap();
    common::assert_success(&output);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("no [[lights]]") && stderr.contains("`black` can never be lit"),
        "{stderr}"
    );
}

#[test]
fn mtl_emission_maps_and_ignored_mtl_keys_are_named() {
    let dir = common::output_dir().join("mtl-keys");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("lamp.mtl"),
        "newmtl panel\nKd 0 0 0\nKe 17 12 4\nillum 2\nmap_Ke glow.png\nnewmtl other\nillum 1\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("lamp.obj"),
        "mtllib lamp.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl panel\nf 1 2 3\n",
    )
    .unwrap();
    let file = strahl::scene::obj::load(&dir.join("lamp.obj")).unwrap();
    assert_eq!(file.materials[0].desc.emission, Vec3::new(17.0, 12.0, 4.0));
    let keys = strahl::scene::obj::ignored_mtl_keys(&std::fs::read(dir.join("lamp.mtl")).unwrap());
    assert_eq!(
        keys,
        vec![("illum".to_string(), 4), ("map_Ke".to_string(), 5)]
    );
}
