//! Emission, spot lights, normal maps and mip-mapped texture filtering, rendered on the
//! CPU and the GPU: closed forms where there are any, a high-spp reference for the
//! filtering, and the two backends against each other.

use crate::common;

use glam::DVec3;
use strahl::cpu::Traversal;
use strahl::render::Backend;
use strahl::scene::{Scene, TextureFilter};

fn scene(text: &str) -> Result<Scene, String> {
    Scene::from_toml(text, &common::root().join("scenes/shading.toml")).map_err(|e| e.to_string())
}

fn backends() -> Vec<(Backend<'static>, &'static str)> {
    let mut b = vec![(Backend::Cpu(Traversal::Bvh), "cpu")];
    if let Some(gpu) = common::gpu() {
        b.push((Backend::Gpu(gpu), "gpu"));
    }
    b
}

/// Render on every backend and compare each pixel's linear radiance with `expected`
/// (None: not checked) within `tolerance`; at least `min_checked` pixels are checked.
fn check_radiance(
    name: &str,
    s: &Scene,
    min_checked: usize,
    tolerance: f32,
    expected: impl Fn(u32, u32) -> Option<[f32; 3]>,
) {
    let w = s.image.width;
    let want: Vec<Option<[f32; 3]>> = (0..s.image.height)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| expected(i, j))
        .collect();
    let checked = want.iter().flatten().count();
    assert!(
        checked >= min_checked,
        "{name}: only {checked} pixels checked"
    );
    for (backend, label) in backends() {
        let image = common::render(s, backend);
        for (k, want) in want.iter().enumerate() {
            let Some(want) = want else { continue };
            let got = image.pixels[k];
            for c in 0..3 {
                assert!(
                    (got[c] - want[c]).abs() <= tolerance,
                    "{name} on {label}: pixel ({}, {}): got {got:?}, closed form {want:?}",
                    k as u32 % w,
                    k as u32 / w
                );
            }
        }
    }
}

/// The t > 0 where the ray from `o` along `d` meets the plane y = 0.
fn floor_hit(o: DVec3, d: DVec3) -> Option<DVec3> {
    let t = -o.y / d.y;
    (t > 0.0).then(|| o + t * d)
}

#[test]
fn an_emissive_sphere_without_lights_has_exactly_its_emission() {
    let s = scene(
        r#"
[image]
width = 48
height = 48
background = [0.0, 0.0, 0.0]
[camera]
position = [0.0, 0.0, 4.0]
look_at = [0.0, 0.0, 0.0]
[materials.glow]
emission = [0.25, 0.5, 0.75]
diffuse = [0.9, 0.9, 0.9]
specular = [1.0, 1.0, 1.0]
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "glow"
"#,
    )
    .unwrap();
    check_radiance("emission", &s, 1000, 1e-6, |i, j| {
        let (e, d) = common::pixel_ray(&s, i, j);
        // Distance of the ray from the centre: inside (with a margin) or clearly outside.
        let miss = e.cross(d).length();
        if (miss - 1.0).abs() < 0.03 {
            return None;
        }
        Some(if miss < 1.0 {
            [0.25, 0.5, 0.75]
        } else {
            [0.0; 3]
        })
    });
}

#[test]
fn a_spot_light_lights_its_inner_cone_fully_and_nothing_outside_its_outer_cone() {
    let (inner, outer) = (20.0f64, 30.0f64);
    let s = scene(&format!(
        r#"
[image]
width = 96
height = 96
[camera]
position = [0.0, 6.0, 0.001]
look_at = [0.0, 0.0, 0.0]
fov = 50.0
[materials.white]
diffuse = [1.0, 1.0, 1.0]
ambient = [0.0, 0.0, 0.0]
[[lights]]
type = "spot"
position = [0.0, 2.0, 0.0]
direction = [0.0, -1.0, 0.0]
inner_angle = {inner}
outer_angle = {outer}
[[objects]]
type = "plane"
material = "white"
"#
    ))
    .unwrap();
    let (cos_in, cos_out) = (inner.to_radians().cos(), outer.to_radians().cos());
    let mut zones = [0usize; 3];
    let expected = |i, j| {
        let (e, d) = common::pixel_ray(&s, i, j);
        let p = floor_hit(e, d)?;
        let to_light = DVec3::new(0.0, 2.0, 0.0) - p;
        let cos = to_light.normalize().y;
        let angle = cos.acos().to_degrees();
        if (angle - inner).abs() < 0.5 || (angle - outer).abs() < 0.5 {
            return None;
        }
        let f = ((cos - cos_out) / (cos_in - cos_out)).clamp(0.0, 1.0);
        // N·L is the same cosine on a floor under a light pointing straight down.
        Some([(cos * f * f) as f32; 3])
    };
    for j in 0..96 {
        for i in 0..96 {
            let (e, d) = common::pixel_ray(&s, i, j);
            if let (Some(p), Some(_)) = (floor_hit(e, d), expected(i, j)) {
                let angle = (DVec3::new(0.0, 2.0, 0.0) - p)
                    .normalize()
                    .y
                    .acos()
                    .to_degrees();
                zones[if angle < inner {
                    0
                } else if angle < outer {
                    1
                } else {
                    2
                }] += 1;
            }
        }
    }
    assert!(
        zones.iter().all(|&z| z > 300),
        "inner / between / outside pixels: {zones:?}"
    );
    check_radiance("spot", &s, 5000, 2e-5, expected);
}

/// Write a PNG of one RGB colour, `size` x `size`, to the test output folder.
fn solid_png(name: &str, rgb: [u8; 3], size: u32) -> std::path::PathBuf {
    let path = common::output_dir().join(name);
    let pixels: Vec<u8> = (0..size * size).flat_map(|_| rgb).collect();
    image::save_buffer(&path, &pixels, size, size, image::ExtendedColorType::Rgb8).unwrap();
    path
}

#[test]
fn a_constant_normal_map_tilts_the_normal_along_the_uv_tangent_frame() {
    let bytes = [204u8, 128, 230];
    let map = solid_png("normal-map-tilt.png", bytes, 4);
    let m = bytes.map(|b| 2.0 * b as f64 / 255.0 - 1.0);
    let light = DVec3::new(-0.5, -1.0, 0.6).normalize();
    for (rotation, tangent, bitangent) in [
        // The quad's u runs along +x and its v along -z ...
        (0.0, DVec3::X, DVec3::NEG_Z),
        // ... and turning the texture coordinates by 90 degrees turns the frame.
        (90.0, DVec3::Z, DVec3::X),
    ] {
        let s = scene(&format!(
            r#"
[image]
width = 32
height = 32
[camera]
position = [0.0, 3.0, 0.001]
look_at = [0.0, 0.0, 0.0]
fov = 30.0
[materials.bumpy]
diffuse = [1.0, 1.0, 1.0]
ambient = [0.0, 0.0, 0.0]
normal_map = "{}"
uv_rotation = {rotation}
[[lights]]
type = "directional"
direction = [{}, {}, {}]
[[objects]]
type = "quad"
corner = [-2.0, 0.0, 2.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -4.0]
material = "bumpy"
"#,
            map.display(),
            light.x,
            light.y,
            light.z
        ))
        .unwrap();
        let n = (m[0] * tangent + m[1] * bitangent + m[2] * DVec3::Y).normalize();
        let want = n.dot(-light).max(0.0) as f32;
        let flat = DVec3::Y.dot(-light) as f32;
        assert!((want - flat).abs() > 0.05, "the map must matter");
        check_radiance(&format!("normal map {rotation}"), &s, 1000, 1e-4, |_, _| {
            Some([want; 3])
        });
    }
}

/// Mean absolute difference of two renders' linear radiance over rows `rows`.
fn mean_error(a: &common::Rendered, b: &common::Rendered, rows: std::ops::Range<u32>) -> f64 {
    let w = a.width as usize;
    let (mut sum, mut n) = (0.0f64, 0usize);
    for j in rows {
        for i in 0..w {
            let k = j as usize * w + i;
            for c in 0..3 {
                sum += (a.pixels[k][c] - b.pixels[k][c]).abs() as f64;
                n += 1;
            }
        }
    }
    sum / n as f64
}

#[test]
fn trilinear_filtering_turns_the_reflection_scenes_horizon_grey_at_one_sample() {
    let mut s = common::scene("scenes/reflection.toml");
    (s.image.width, s.image.height) = (160, 120);
    let render = |filter: TextureFilter, spp: u32| {
        let mut s = s.clone();
        s.image.texture_filter = filter;
        s.sampling.spp = spp;
        common::cpu(&s)
    };
    // The reference: many samples of the unfiltered texture per pixel.
    let reference = render(TextureFilter::Bilinear, 64);
    let bilinear = render(TextureFilter::Bilinear, 1);
    let trilinear = render(TextureFilter::Trilinear, 1);
    // The floor's far part: from the horizon (row 45 of 120 at this camera) down 20 rows.
    let band = 45..65;
    let (e_bi, e_tri) = (
        mean_error(&bilinear, &reference, band.clone()),
        mean_error(&trilinear, &reference, band.clone()),
    );
    let (all_bi, all_tri) = (
        mean_error(&bilinear, &reference, 0..120),
        mean_error(&trilinear, &reference, 0..120),
    );
    eprintln!(
        "mean |error| against 64 spp: horizon band bilinear {e_bi:.4}, trilinear {e_tri:.4}; whole image bilinear {all_bi:.4}, trilinear {all_tri:.4}"
    );
    assert!(
        e_tri < 0.6 * e_bi,
        "horizon: trilinear {e_tri:.4} not clearly below bilinear {e_bi:.4}"
    );
    assert!(
        all_tri < all_bi,
        "whole image: trilinear {all_tri:.4} not below bilinear {all_bi:.4}"
    );
    // And the GPU agrees with the CPU on the filtered image.
    if let Some(gpu) = common::gpu() {
        let mut t = s.clone();
        t.sampling.spp = 1;
        let image = common::render(&t, Backend::Gpu(gpu));
        common::assert_images_close("trilinear-reflection", &image, &trilinear, 0.5, 2, 0.99);
    }
}

#[test]
fn every_new_feature_renders_alike_on_gpu_and_cpu() {
    let Some(gpu) = common::gpu() else { return };
    // A normal map of stripes: the normal leans left and right across u.
    let dir = common::output_dir();
    let mut stripes = Vec::new();
    for _y in 0..16 {
        for x in 0..16 {
            stripes.extend(if (x / 4) % 2 == 0 {
                [200u8, 128, 220]
            } else {
                [56, 128, 220]
            });
        }
    }
    let map = dir.join("normal-map-stripes.png");
    image::save_buffer(&map, &stripes, 16, 16, image::ExtendedColorType::Rgb8).unwrap();
    let s = scene(&format!(
        r#"
[image]
width = 96
height = 72
ambient = [0.05, 0.05, 0.05]
background = [0.1, 0.12, 0.2]
max_depth = 3
[camera]
position = [0.0, 1.5, 6.0]
look_at = [0.0, 0.7, 0.0]
[materials.floor]
texture = "../assets/checker.png"
uv_scale = [0.5, 0.5]
uv_offset = [0.3, 0.1]
uv_rotation = 30.0
reflect = 0.2
[materials.bumpy]
diffuse = [0.8, 0.3, 0.2]
specular = [0.5, 0.5, 0.5]
normal_map = "{}"
normal_scale = 0.8
uv_scale = [4.0, 2.0]
[materials.glow]
emission = [1.0, 0.8, 0.3]
diffuse = [0.0, 0.0, 0.0]
[materials.mirror]
reflect = 0.9
diffuse = [0.2, 0.2, 0.2]
[materials.flat]
texture = "../assets/checker.png"
texture_filter = "bilinear"
[[lights]]
type = "spot"
position = [1.0, 4.0, 2.0]
direction = [-0.3, -1.0, -0.5]
inner_angle = 15.0
outer_angle = 35.0
[[lights]]
type = "spot"
position = [-3.0, 2.0, 1.0]
direction = [1.0, -0.3, -0.2]
inner_angle = 25.0
outer_angle = 25.0
falloff = "inverse_square"
color = [6.0, 6.0, 6.0]
[[objects]]
type = "plane"
material = "floor"
[[objects]]
type = "sphere"
center = [-1.3, 0.8, 0.0]
radius = 0.8
material = "bumpy"
[[objects]]
type = "sphere"
center = [1.3, 0.7, -0.3]
radius = 0.7
material = "mirror"
[[objects]]
type = "sphere"
center = [0.1, 0.3, 1.2]
radius = 0.3
material = "glow"
[[objects]]
type = "quad"
corner = [-3.0, 0.0, -2.0]
edge_u = [6.0, 0.0, 0.0]
edge_v = [0.0, 2.5, 0.0]
material = "flat"
"#,
        map.display()
    ))
    .unwrap();
    let cpu = common::cpu(&s);
    let gpu_image = common::render(&s, Backend::Gpu(gpu));
    common::assert_images_close("new-features", &gpu_image, &cpu, 0.5, 2, 0.99);
}

#[test]
fn a_far_minified_checker_is_the_linear_mean_of_its_texels() {
    let text = |filter: &str| {
        format!(
            r#"
[image]
width = 48
height = 48
ambient = [1.0, 1.0, 1.0]
[camera]
position = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]
fov = 30.0
[materials.checker]
texture = "../assets/checker.png"
texture_filter = "{filter}"
ambient = [1.0, 1.0, 1.0]
diffuse = [0.0, 0.0, 0.0]
uv_scale = [512.0, 512.0]
[[objects]]
type = "quad"
corner = [-3.0, -3.0, 0.0]
edge_u = [6.0, 0.0, 0.0]
edge_v = [0.0, 6.0, 0.0]
material = "checker"
"#
        )
    };
    // Hundreds of texels per pixel: the lookup reads the 1x1 level, the mean in linear
    // light of the checker's two bytes (230 and 26, as many of each), stored as a byte.
    let s = scene(&text("trilinear")).unwrap();
    let lin = |b: u8| strahl::film::srgb_to_linear(b as f32 / 255.0);
    let byte = strahl::film::linear_to_srgb8(0.5 * (lin(230) + lin(26)));
    let want = lin(byte);
    check_radiance("minified", &s, 48 * 48, 1e-5, |_, _| Some([want; 3]));
    // Unfiltered, the same view is noise.
    let s = scene(&text("bilinear")).unwrap();
    let image = common::cpu(&s);
    let (lo, hi) = image
        .pixels
        .iter()
        .fold((f32::MAX, f32::MIN), |(lo, hi), p| {
            (lo.min(p[0]), hi.max(p[0]))
        });
    assert!(hi - lo > 0.3, "bilinear from {lo} to {hi}");
}

#[test]
fn uv_offset_and_rotation_move_the_texture_as_documented() {
    // Left half red, right half blue (sRGB bytes 255 and 0: linear 1 and 0).
    let path = common::output_dir().join("halves.png");
    let mut rgb = Vec::new();
    for _y in 0..64 {
        for x in 0..64 {
            rgb.extend(if x < 32 { [255u8, 0, 0] } else { [0, 0, 255] });
        }
    }
    image::save_buffer(&path, &rgb, 64, 64, image::ExtendedColorType::Rgb8).unwrap();
    for (offset, rotation) in [([0.0, 0.0], 0.0f64), ([0.5, 0.0], 0.0), ([0.0, 0.0], 90.0)] {
        let s = scene(&format!(
            r#"
[image]
width = 48
height = 48
ambient = [1.0, 1.0, 1.0]
[camera]
position = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]
fov = 30.0
[materials.halves]
texture = "{}"
ambient = [1.0, 1.0, 1.0]
diffuse = [0.0, 0.0, 0.0]
uv_offset = [{}, {}]
uv_rotation = {rotation}
[[objects]]
type = "quad"
corner = [-1.0, -1.0, 0.0]
edge_u = [2.0, 0.0, 0.0]
edge_v = [0.0, 2.0, 0.0]
material = "halves"
"#,
            path.display(),
            offset[0],
            offset[1]
        ))
        .unwrap();
        let (c, r) = (rotation.to_radians().cos(), rotation.to_radians().sin());
        check_radiance(
            &format!("uv {offset:?} {rotation}"),
            &s,
            400,
            1e-5,
            |i, j| {
                let (e, d) = common::pixel_ray(&s, i, j);
                let p = e + (-e.z / d.z) * d;
                let (b1, b2) = ((p.x + 1.0) / 2.0, (p.y + 1.0) / 2.0);
                if !(0.0..1.0).contains(&b1) || !(0.0..1.0).contains(&b2) {
                    return None;
                }
                // uv' = offset + R (u, v), R counter-clockwise.
                let u = c * b1 - r * b2 + offset[0];
                let f = u - u.floor();
                // Away from the halves' edges (bilinear blends one texel across them).
                if (f - 0.5).abs() < 0.05 || !(0.05..0.95).contains(&f) {
                    return None;
                }
                Some(if f < 0.5 {
                    [1.0, 0.0, 0.0]
                } else {
                    [0.0, 0.0, 1.0]
                })
            },
        );
    }
}
