//! Closed-form checks of the scene vocabulary, pixel by pixel on the CPU and the GPU:
//! a mirror sphere reflecting a known checker, a glass slab shifting rays by Snell's law,
//! latitude/longitude texture placement on a rotated sphere, smooth shading from vertex
//! normals, and Lambert shading of a sphere and a capped cylinder under non-uniform scales.

use crate::common;

use glam::{DMat4, DVec3};
use strahl::cpu::Traversal;
use strahl::render::Backend;
use strahl::scene::Scene;

fn backends() -> Vec<(Backend<'static>, &'static str)> {
    let mut b = vec![(Backend::Cpu(Traversal::Bvh), "cpu")];
    if let Some(gpu) = common::gpu() {
        b.push((Backend::Gpu(gpu), "gpu"));
    }
    b
}

/// Render `scene` on every backend and compare each pixel with `expected` (None: not
/// checked) within 1/255; at least `min_checked` pixels must be checked.
fn check_pixels(
    name: &str,
    scene: &Scene,
    min_checked: usize,
    expected: impl Fn(u32, u32) -> Option<[u8; 3]>,
) {
    let (w, h) = (scene.image.width, scene.image.height);
    let want: Vec<Option<[u8; 3]>> = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| expected(i, j))
        .collect();
    let checked = want.iter().filter(|p| p.is_some()).count();
    assert!(
        checked >= min_checked,
        "{name}: only {checked} pixels checkable"
    );
    for (backend, label) in backends() {
        let image = common::render(scene, backend).srgb8();
        for (k, want) in want.iter().enumerate() {
            let Some(want) = want else { continue };
            let got = &image[3 * k..3 * k + 3];
            for c in 0..3 {
                assert!(
                    got[c].abs_diff(want[c]) <= 1,
                    "{name} on {label}: pixel ({}, {}) channel {c}: got {:?}, closed form {:?}",
                    k as u32 % w,
                    k as u32 / w,
                    got,
                    want
                );
            }
        }
    }
}

fn scene(text: &str) -> Scene {
    Scene::from_toml(text, &common::root().join("scenes/closed-form.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The checker asset (8 x 8 squares of bytes 230 and 26 over 256 x 256 texels) at
/// texture coordinate (u, v): the byte, or None within `margin` texels of a square edge.
fn checker_at(u: f64, v: f64, margin: f64) -> Option<u8> {
    let x = u.rem_euclid(1.0) * 256.0;
    let y = (1.0 - v).rem_euclid(1.0) * 256.0;
    let (fx, fy) = (x % 32.0, y % 32.0);
    if fx.min(32.0 - fx) < margin || fy.min(32.0 - fy) < margin {
        return None;
    }
    let (i, j) = ((x / 32.0) as i32, (y / 32.0) as i32);
    Some(if (i + j) % 2 == 0 { 230 } else { 26 })
}

/// Where a ray from `o` along `d` meets the plane through `p` with normal `n`.
fn plane_hit(o: DVec3, d: DVec3, p: DVec3, n: DVec3) -> Option<(f64, DVec3)> {
    let denom = d.dot(n);
    if denom.abs() < 1e-9 {
        return None;
    }
    let t = (p - o).dot(n) / denom;
    (t > 1e-9).then(|| (t, o + t * d))
}

/// The nearer root t > 0 of |o + t d|^2 = 1, and the discriminant (for margins).
fn unit_sphere(o: DVec3, d: DVec3) -> Option<(f64, f64)> {
    let (a, b, c) = (d.dot(d), o.dot(d), o.dot(o) - 1.0);
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    (t > 0.0).then_some((t, disc / a / a))
}

fn refract(d: DVec3, n: DVec3, eta: f64) -> DVec3 {
    let cos_i = -d.dot(n);
    let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    assert!(k >= 0.0);
    (eta * d + (eta * cos_i - k.sqrt()) * n).normalize()
}

const CHECKER_FLOOR: &str = r#"
[materials.checker]
texture = "../assets/checker.png"
# The closed form reads single texels: unfiltered (full-size, bilinear) lookups.
texture_filter = "bilinear"
ambient = [1.0, 1.0, 1.0]
diffuse = [0.0, 0.0, 0.0]
uv_scale = [2.0, 2.0]
"#;

#[test]
fn mirror_sphere_reflects_the_checker_as_the_closed_form_says() {
    let text = format!(
        r#"
[image]
width = 128
height = 128
ambient = [1.0, 1.0, 1.0]
max_depth = 2
[camera]
position = [0.0, 0.6, 4.0]
look_at = [0.0, -0.2, 0.0]
fov = 40.0
[materials.mirror]
reflect = 1.0
diffuse = [0.0, 0.0, 0.0]
{CHECKER_FLOOR}
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "mirror"
[[objects]]
type = "quad"
corner = [-8.0, -1.0, 8.0]
edge_u = [16.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -16.0]
material = "checker"
"#
    );
    let s = scene(&text);
    let on_floor = |q: DVec3| -> Option<u8> {
        if q.x.abs() >= 8.0 || q.z.abs() >= 8.0 {
            return None;
        }
        let (b1, b2) = ((q.x + 8.0) / 16.0, (8.0 - q.z) / 16.0);
        checker_at(2.0 * b1, 2.0 * b2, 2.0)
    };
    let mut reflected = 0;
    let expected = |i, j| {
        let (e, d) = common::pixel_ray(&s, i, j);
        let byte = match unit_sphere(e, d) {
            Some((_, disc)) if disc < 1e-3 => return None,
            Some((t, _)) => {
                let p = e + t * d;
                let r = d - 2.0 * d.dot(p) * p;
                match plane_hit(p, r, DVec3::new(0.0, -1.0, 0.0), DVec3::Y) {
                    Some((_, q)) => on_floor(q)?,
                    None => 0,
                }
            }
            None => match plane_hit(e, d, DVec3::new(0.0, -1.0, 0.0), DVec3::Y) {
                Some((_, q)) => on_floor(q)?,
                None => 0,
            },
        };
        Some([common::through_linear(byte, 1.0); 3])
    };
    // Count the pixels whose value comes by way of the mirror.
    for j in 0..128 {
        for i in 0..128 {
            let (e, d) = common::pixel_ray(&s, i, j);
            if unit_sphere(e, d).is_some_and(|(_, disc)| disc >= 1e-3)
                && expected(i, j).is_some_and(|p| p[0] > 0)
            {
                reflected += 1;
            }
        }
    }
    assert!(reflected > 2000, "{reflected} reflected checker pixels");
    check_pixels("mirror", &s, 8000, expected);
}

#[test]
fn glass_slab_shifts_rays_by_snells_law() {
    let ior = 1.5;
    let text = format!(
        r#"
[image]
width = 128
height = 128
ambient = [1.0, 1.0, 1.0]
max_depth = 4
[camera]
position = [1.5, 1.0, 5.0]
look_at = [0.0, 0.0, -4.0]
fov = 40.0
[materials.glass]
transparency = 1.0
ior = {ior}
diffuse = [0.0, 0.0, 0.0]
[materials.checker]
texture = "../assets/checker.png"
# The closed form reads single texels: unfiltered (full-size, bilinear) lookups.
texture_filter = "bilinear"
ambient = [1.0, 1.0, 1.0]
diffuse = [0.0, 0.0, 0.0]
uv_scale = [4.0, 4.0]
# The slab: its front face at z = 0 faces +z, its back face at z = -2 faces -z.
[[objects]]
type = "quad"
corner = [-6.0, -6.0, 0.0]
edge_u = [12.0, 0.0, 0.0]
edge_v = [0.0, 12.0, 0.0]
material = "glass"
[[objects]]
type = "quad"
corner = [-6.0, -6.0, -2.0]
edge_u = [0.0, 12.0, 0.0]
edge_v = [12.0, 0.0, 0.0]
material = "glass"
[[objects]]
type = "quad"
corner = [-8.0, -8.0, -5.0]
edge_u = [16.0, 0.0, 0.0]
edge_v = [0.0, 16.0, 0.0]
material = "checker"
"#
    );
    let s = scene(&text);
    let target = |q: DVec3| -> Option<u8> {
        if q.x.abs() >= 8.0 || q.y.abs() >= 8.0 {
            return None;
        }
        checker_at(4.0 * (q.x + 8.0) / 16.0, 4.0 * (q.y + 8.0) / 16.0, 2.0)
    };
    let mut shifted = 0;
    let expected = |i, j| {
        let (e, d) = common::pixel_ray(&s, i, j);
        let (_, p1) = plane_hit(e, d, DVec3::ZERO, DVec3::Z)?;
        if p1.x.abs() >= 6.0 || p1.y.abs() >= 6.0 {
            return None;
        }
        let d1 = refract(d, DVec3::Z, 1.0 / ior);
        // Snell: sin(theta_t) = sin(theta_i) / ior.
        let (sin_i, sin_t) = (d.cross(DVec3::Z).length(), d1.cross(DVec3::Z).length());
        assert!((sin_i / sin_t - ior).abs() < 1e-9);
        let (_, p2) = plane_hit(p1, d1, DVec3::new(0.0, 0.0, -2.0), DVec3::Z)?;
        let d2 = refract(d1, DVec3::Z, ior);
        assert!((d2 - d).length() < 1e-9, "a slab keeps the direction");
        let (_, q) = plane_hit(p2, d2, DVec3::new(0.0, 0.0, -5.0), DVec3::Z)?;
        Some([common::through_linear(target(q)?, 1.0); 3])
    };
    // The slab must matter: some pixels would show the other square without it.
    for j in 0..128 {
        for i in 0..128 {
            let (e, d) = common::pixel_ray(&s, i, j);
            let straight =
                plane_hit(e, d, DVec3::new(0.0, 0.0, -5.0), DVec3::Z).and_then(|(_, q)| target(q));
            if let (Some(a), Some(b)) = (straight, expected(i, j)) {
                shifted += (common::through_linear(a, 1.0) != b[0]) as u32;
            }
        }
    }
    assert!(
        shifted > 1000,
        "only {shifted} pixels differ from the unrefracted view"
    );
    check_pixels("slab", &s, 5000, expected);
}

#[test]
fn latitude_longitude_puts_each_texel_where_the_formula_says() {
    // 64 x 32 texels in 8 x 4 blocks of distinct colours.
    let block = |bx: u32, by: u32| [(30 * bx + 20) as u8, (60 * by + 20) as u8, 128];
    let mut rgb = Vec::new();
    for y in 0..32 {
        for x in 0..64 {
            rgb.extend(block(x / 8, y / 8));
        }
    }
    let path = common::output_dir().join("latlong-blocks.png");
    image::save_buffer(&path, &rgb, 64, 32, image::ExtendedColorType::Rgb8).unwrap();
    let text = format!(
        r#"
[image]
width = 128
height = 128
ambient = [1.0, 1.0, 1.0]
[camera]
position = [0.0, 0.0, 3.5]
look_at = [0.0, 0.0, 0.0]
fov = 40.0
[materials.map]
texture = "{}"
ambient = [1.0, 1.0, 1.0]
diffuse = [0.0, 0.0, 0.0]
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "map"
transform = [{{ rotate = [20.0, 40.0, 0.0] }}]
"#,
        path.display()
    );
    let s = scene(&text);
    let rotation =
        DMat4::from_rotation_y(40f64.to_radians()) * DMat4::from_rotation_x(20f64.to_radians());
    let to_object = rotation.inverse();
    let expected = |i, j| {
        let (e, d) = common::pixel_ray(&s, i, j);
        let Some((t, disc)) = unit_sphere(e, d) else {
            return Some([0, 0, 0]);
        };
        if disc < 1e-2 {
            return None;
        }
        let q = to_object.transform_point3(e + t * d);
        let u = 0.5 + q.x.atan2(q.z) / std::f64::consts::TAU;
        let v = 0.5 + q.y.clamp(-1.0, 1.0).asin() / std::f64::consts::PI;
        let (x, y) = (u.rem_euclid(1.0) * 64.0, (1.0 - v).rem_euclid(1.0) * 32.0);
        let (fx, fy) = (x % 8.0, y % 8.0);
        // Away from block edges (bilinear filtering) and from the poles.
        if fx.min(8.0 - fx) < 1.5 || fy.min(8.0 - fy) < 1.5 || q.y.abs() > 0.9 {
            return None;
        }
        Some(block(x as u32 / 8, y as u32 / 8).map(|b| common::through_linear(b, 1.0)))
    };
    check_pixels("latlong", &s, 3000, expected);
}

/// Lambert shading in closed form: diffuse * color * max(n . l, 0), 8-bit sRGB.
fn lambert(n: DVec3, l: DVec3, diffuse: [f64; 3], color: [f64; 3]) -> [u8; 3] {
    let cos = n.dot(l).max(0.0);
    std::array::from_fn(|c| strahl::film::linear_to_srgb8((diffuse[c] * color[c] * cos) as f32))
}

const LIGHT_DIR: [f64; 3] = [-1.0, -0.6, -1.2];
const DIFFUSE: [f64; 3] = [0.7, 0.55, 0.4];

fn lambert_scene(objects: &str) -> Scene {
    scene(&format!(
        r#"
[image]
width = 128
height = 128
[camera]
position = [0.5, 0.8, 5.0]
look_at = [0.0, 0.0, 0.0]
fov = 45.0
[materials.matte]
ambient = [0.0, 0.0, 0.0]
diffuse = {DIFFUSE:?}
[[lights]]
type = "directional"
direction = {LIGHT_DIR:?}
color = [1.0, 1.0, 1.0]
{objects}
"#
    ))
}

#[test]
fn smooth_shading_uses_the_vertex_normals() {
    let dir = common::output_dir();
    let n = DVec3::new(0.5, 0.3, 1.0).normalize();
    let obj = |with_normals: bool| {
        let mut s = String::from("v -3 -3 0\nv 3 -3 0\nv 0 3 0\n");
        if with_normals {
            s += &format!("vn {} {} {}\nf 1//1 2//1 3//1\n", n.x, n.y, n.z);
        } else {
            s += "f 1 2 3\n";
        }
        s
    };
    let l = -DVec3::from(LIGHT_DIR).normalize();
    for (with_normals, normal) in [(true, n), (false, DVec3::Z)] {
        let path = dir.join(format!("smooth-{with_normals}.obj"));
        std::fs::write(&path, obj(with_normals)).unwrap();
        let s = lambert_scene(&format!(
            "[[objects]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"matte\"\n",
            path.display()
        ));
        let value = lambert(normal, l, DIFFUSE, [1.0; 3]);
        let expected = |i, j| {
            let (e, d) = common::pixel_ray(&s, i, j);
            let (_, p) = plane_hit(e, d, DVec3::ZERO, DVec3::Z)?;
            // Well inside the triangle.
            let inside = p.y > -2.8 && p.y < 2.0 && p.x.abs() < (3.0 - p.y) / 2.0 - 0.2;
            inside.then_some(value)
        };
        check_pixels(
            if with_normals { "smooth" } else { "flat" },
            &s,
            3000,
            expected,
        );
    }
    assert_ne!(
        lambert(n, l, DIFFUSE, [1.0; 3]),
        lambert(DVec3::Z, l, DIFFUSE, [1.0; 3])
    );
}

#[test]
fn non_uniformly_scaled_sphere_is_an_exact_ellipsoid() {
    let s = lambert_scene(
        r#"
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "matte"
transform = [{ scale = [1.6, 1.0, 0.6] }, { rotate = [0.0, 30.0, 10.0] }]
"#,
    );
    let m = DMat4::from_rotation_z(10f64.to_radians())
        * DMat4::from_rotation_y(30f64.to_radians())
        * DMat4::from_scale(DVec3::new(1.6, 1.0, 0.6));
    let inv = m.inverse();
    let l = -DVec3::from(LIGHT_DIR).normalize();
    let expected = |i, j| {
        let (e, d) = common::pixel_ray(&s, i, j);
        let (o, dd) = (inv.transform_point3(e), inv.transform_vector3(d));
        let Some((t, disc)) = unit_sphere(o, dd) else {
            return Some([0, 0, 0]);
        };
        if disc < 1e-2 {
            return None;
        }
        let n = inv.transpose().transform_vector3(o + t * dd).normalize();
        Some(lambert(n, l, DIFFUSE, [1.0; 3]))
    };
    check_pixels("ellipsoid", &s, 10000, expected);
}

#[test]
fn non_uniformly_scaled_capped_cylinder_is_exact() {
    let s = lambert_scene(
        r#"
[[objects]]
type = "cylinder"
base = [0.0, -0.8, 0.0]
top = [0.0, 0.8, 0.0]
radius = 0.6
caps = true
material = "matte"
transform = [{ scale = [1.5, 1.0, 0.8] }, { rotate = [25.0, 0.0, 15.0] }]
"#,
    );
    // Canonical cylinder (radius 1 along z from 0 to 1) -> this one.
    let frame = DMat4::from_cols(
        glam::DVec4::new(0.6, 0.0, 0.0, 0.0),
        glam::DVec4::new(0.0, 0.0, 0.6, 0.0),
        glam::DVec4::new(0.0, 1.6, 0.0, 0.0),
        glam::DVec4::new(0.0, -0.8, 0.0, 1.0),
    );
    let m = DMat4::from_rotation_z(15f64.to_radians())
        * DMat4::from_rotation_x(25f64.to_radians())
        * DMat4::from_scale(DVec3::new(1.5, 1.0, 0.8))
        * frame;
    let inv = m.inverse();
    let l = -DVec3::from(LIGHT_DIR).normalize();
    let expected = |i, j| {
        let (e, d) = common::pixel_ray(&s, i, j);
        let (o, dd) = (inv.transform_point3(e), inv.transform_vector3(d));
        // Candidates: side (with z in [0, 1]) and the two caps.
        let mut best: Option<(f64, DVec3, f64)> = None; // (t, normal, margin)
        let (a, b, c) = (
            dd.x * dd.x + dd.y * dd.y,
            o.x * dd.x + o.y * dd.y,
            o.x * o.x + o.y * o.y - 1.0,
        );
        let disc = b * b - a * c;
        if disc >= 0.0 {
            for t in [(-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a] {
                let p = o + t * dd;
                if t > 0.0 && (0.0..=1.0).contains(&p.z) && best.is_none_or(|(bt, _, _)| t < bt) {
                    let margin = (disc / a / a).min(p.z).min(1.0 - p.z);
                    best = Some((t, DVec3::new(p.x, p.y, 0.0), margin));
                }
            }
        }
        for z in [0.0, 1.0] {
            let t = (z - o.z) / dd.z;
            let p = o + t * dd;
            let r2 = p.x * p.x + p.y * p.y;
            if t > 0.0 && r2 <= 1.0 && best.is_none_or(|(bt, _, _)| t < bt) {
                best = Some((t, DVec3::Z, 1.0 - r2));
            }
        }
        let Some((_, n, margin)) = best else {
            return Some([0, 0, 0]);
        };
        if margin < 2e-2 {
            return None;
        }
        let mut n = inv.transpose().transform_vector3(n).normalize();
        if n.dot(d) > 0.0 {
            n = -n;
        }
        Some(lambert(n, l, DIFFUSE, [1.0; 3]))
    };
    check_pixels("cylinder", &s, 10000, expected);
}

#[test]
fn shadows_through_transparent_spheres_are_attenuated_per_crossing() {
    // Light straight down onto a floor; an opaque sphere and a half-transparent one.
    let s = scene(
        r#"
[image]
width = 160
height = 80
[camera]
position = [0.0, 6.0, 0.001]
look_at = [0.0, 0.0, 0.0]
fov = 60.0
[materials.floor]
ambient = [0.0, 0.0, 0.0]
diffuse = [0.8, 0.8, 0.8]
[materials.opaque]
diffuse = [0.5, 0.5, 0.5]
[materials.glass]
diffuse = [0.5, 0.5, 0.5]
transparency = 0.5
[[lights]]
type = "directional"
direction = [0.0, -1.0, 0.0]
[[objects]]
type = "plane"
material = "floor"
[[objects]]
type = "sphere"
center = [-3.0, 1.5, 0.0]
radius = 0.5
material = "opaque"
[[objects]]
type = "sphere"
center = [3.0, 1.5, 0.0]
radius = 0.5
material = "glass"
"#,
    );
    for (backend, label) in backends() {
        let image = common::render(&s, backend);
        // The floor point under each sphere, seen past its rim: pixel of world (x, 0, 0.75).
        let pixel_of = |x: f64, z: f64| -> [f32; 3] {
            let (mut best, mut best_d) = (0usize, f64::INFINITY);
            for j in 0..s.image.height {
                for i in 0..s.image.width {
                    let (e, d) = common::pixel_ray(&s, i, j);
                    let (_, p) = plane_hit(e, d, DVec3::ZERO, DVec3::Y).unwrap();
                    let dist = (p.x - x).hypot(p.z - z);
                    if dist < best_d {
                        (best, best_d) = (i as usize + j as usize * s.image.width as usize, dist);
                    }
                }
            }
            image.pixels[best]
        };
        let open = pixel_of(0.0, 0.45)[0];
        let under_opaque = pixel_of(-3.0, 0.3)[0];
        let under_glass = pixel_of(3.0, 0.3)[0];
        assert!((open - 0.8).abs() < 1e-4, "{label}: lit floor {open}");
        assert_eq!(under_opaque, 0.0, "{label}: opaque shadow");
        // Two crossings of a surface with transparency 0.5.
        assert!(
            (under_glass - 0.8 * 0.25).abs() < 1e-4,
            "{label}: glass shadow {under_glass}"
        );
    }
}
