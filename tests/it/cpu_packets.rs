//! The CPU twin's packets of four rays (`src/cpu/packet.rs`, `trace_quad`): each ray of
//! a packet finds exactly what it finds alone, live or not, closest hit or shadow, in
//! one frame or several, over the packed walk and the two-level one (instances, every
//! analytic shape); and a tile traced four pixels at a time (a partial group at the
//! row's end, several samples, AOVs) is the tile traced pixel by pixel, bit for bit.

use crate::bvh::{Rng, mixed_scene, random_triangles_obj};
use crate::common;
use glam::Vec3;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::cpu::intersect::{NO_HIT, T_INF};
use strahl::cpu::packet::{Rays4, trace4};
use strahl::cpu::shade::RayCounts;
use strahl::cpu::trace::{quads, trace_pixel, trace_pixels4};
use strahl::cpu::{SceneView, Traversal, trace_tile};
use strahl::scene::Scene;

/// One mesh of random triangles in world space, of material `material` (TOML).
fn mesh_scene(name: &str, material: &str, lights: &str) -> Scene {
    let dir = common::output_dir();
    let obj = dir.join(format!("cpu-packets-{name}.obj"));
    std::fs::write(&obj, random_triangles_obj(4000, 23)).unwrap();
    let text = format!(
        "[camera]\nposition = [0.0, 0.0, 8.0]\nlook_at = [0.0, 0.0, 0.0]\n\
         [materials.m]\n{material}\n{lights}\n\
         [[objects]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"m\"\n",
        obj.display()
    );
    Scene::from_toml(&text, &dir.join(format!("cpu-packets-{name}.toml"))).unwrap()
}

/// Packets of every kind against each ray's walk alone; `opaque` says whether shadow
/// answers must be equal bit for bit (a product of transparencies may round otherwise),
/// `two_level` which walk the scene takes.
fn check_packets(scene: &Scene, opaque: bool, two_level: bool) {
    let buffers = SceneBuffers::build(scene, &AccelOptions::default()).unwrap();
    let frame = strahl::frame::frame(scene, &buffers, 64, 64, 0, &scene.sampling);
    let view = SceneView::new(&buffers, &frame, Traversal::Bvh);
    assert_eq!(frame.features.two_level, two_level);
    assert!(two_level || frame.features.packed_nodes);
    assert_eq!(frame.features.transparent_shadows, !opaque);
    let mut rng = Rng(99);
    let (mut hits, mut blocked, mut dead) = (0, 0, 0);
    for p in 0..3000 {
        let live = [0, 1, 2, 3].map(|_| rng.next() < 0.85);
        // A third coherent (one origin, close directions: one frame), a third anywhere
        // (several frames), a third shadow rays to a point light.
        let kind = p % 3;
        let base = rng.vec() * 12.0 - 6.0 + Vec3::new(0.0, 0.0, 8.0);
        let aim = (rng.vec() * 3.0 - 1.5 - base).normalize();
        let light = Vec3::new(0.0, 6.0, 6.0);
        let mut rays = Rays4 {
            origin: [base; 4],
            dir: [aim; 4],
            t_max: [T_INF; 4],
            live,
        };
        for i in 0..4 {
            match kind {
                0 => rays.dir[i] = (aim + (rng.vec() - 0.5) * 0.02).normalize(),
                1 => (rays.origin[i], rays.dir[i]) = (rng.vec() * 12.0 - 6.0, rng.dir()),
                _ => {
                    rays.origin[i] = rng.vec() * 4.0 - 2.0;
                    rays.dir[i] = light - rays.origin[i];
                    rays.t_max[i] = 1.0;
                }
            }
        }
        let shadow = kind == 2;
        let got = trace4(&view, &rays, shadow);
        for i in 0..4 {
            let alone = view.trace(rays.origin[i], rays.dir[i], rays.t_max[i], shadow);
            if !live[i] {
                assert_eq!(got[i].hit.object, NO_HIT, "packet {p} ray {i}: not live");
                assert_eq!(got[i].transmittance, 1.0);
                dead += 1;
            } else if !shadow {
                assert_eq!(got[i].hit, alone.hit, "packet {p} ray {i}");
                hits += (alone.hit.object != NO_HIT) as u32;
            } else {
                let (a, b) = (got[i].transmittance, alone.transmittance);
                if opaque {
                    assert_eq!(a, b, "packet {p} shadow ray {i}");
                } else {
                    assert!(
                        (a - b).abs() <= 1e-6,
                        "packet {p} shadow ray {i}: {a} vs {b}"
                    );
                }
                blocked += (b < 1.0) as u32;
            }
        }
    }
    assert!(
        hits > 1000 && blocked > 300 && dead > 500,
        "{hits} hits, {blocked} blocked, {dead} dead"
    );
}

#[test]
fn packet_rays_find_what_they_find_alone() {
    check_packets(
        &mesh_scene("opaque", "diffuse = [0.5, 0.5, 0.5]", ""),
        true,
        false,
    );
}

#[test]
fn packet_rays_find_what_they_find_alone_in_instances_and_analytic_shapes() {
    check_packets(&mixed_scene("packets"), true, true);
}

#[test]
fn packet_shadow_rays_multiply_transparencies_as_alone() {
    let glass = "diffuse = [0.5, 0.5, 0.5]\ntransparency = 0.4\nior = 1.0";
    check_packets(&mesh_scene("transparent", glass, ""), false, false);
}

/// `scene` at 37x23 (the last group of each row has one pixel), 3 samples per pixel,
/// AOVs on, ray trees to `max_depth`: traced four pixels at a time as pixel by pixel, and
/// as brute force traces it.
fn check_tile(name: &str, mut scene: Scene, max_depth: u32) {
    let (w, h) = (37, 23);
    scene.image.width = w;
    scene.image.height = h;
    scene.sampling.spp = 3;
    let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
    let frame =
        strahl::frame::frame_with_aovs(&scene, &buffers, w, h, max_depth, &scene.sampling, true);
    let bvh = SceneView::new(&buffers, &frame, Traversal::Bvh);
    assert!(quads(&bvh), "{name}: the BVH view traces quads");
    let ray_tree = frame.features.ray_tree;
    assert!(
        ray_tree || max_depth == 0,
        "{name}: a ray tree to depth {max_depth}"
    );
    let window = strahl::tile::Window {
        x: 0,
        y: 0,
        width: w,
        height: h,
    };
    let tile = strahl::tile::tile_batch(&window, &window, 0, 3);
    let (a, ca) = trace_tile(&bvh, &tile);
    let n = (w * h * 3) as usize;
    assert_eq!((a.samples.len(), a.aovs.len()), (n, n));
    let mut samples = vec![Default::default(); n];
    let mut aovs = vec![Default::default(); n];
    let mut counts = RayCounts::default();
    for y in 0..h {
        for x in 0..w {
            let k = ((y * w + x) * 3) as usize..((y * w + x + 1) * 3) as usize;
            trace_pixel(
                &bvh,
                &tile,
                x,
                y,
                &mut samples[k.clone()],
                &mut aovs[k],
                &mut counts,
            );
        }
    }
    assert_eq!(
        (ca.shadow, ca.secondary),
        (counts.shadow, counts.secondary),
        "{name}"
    );
    assert_eq!(counts.secondary > 0, ray_tree, "{name}");
    assert!(
        counts.shadow > n as u64 / 4,
        "{name}: {} shadow rays",
        counts.shadow
    );
    assert_eq!(a.samples, samples, "{name}");
    assert_eq!(a.aovs, aovs, "{name}");
    let lit = a.aovs.iter().filter(|s| s.depth > 0.0).count();
    assert!(lit > n / 10, "{name}: {lit} samples hit something");
    // A group of fewer than four at the end of a row writes only its own pixels.
    let mut out = vec![Default::default(); 3];
    let mut aov = vec![Default::default(); 3];
    trace_pixels4(
        &bvh,
        &tile,
        (w - 1, 5, w),
        &mut out,
        &mut aov,
        &mut RayCounts::default(),
    );
    let last = ((5 * w + w - 1) * 3) as usize;
    assert_eq!(out[..], a.samples[last..last + 3]);
    // And brute force agrees on every pixel.
    let brute = SceneView::new(&buffers, &frame, Traversal::BruteForce);
    assert!(!quads(&brute));
    let (b, _) = trace_tile(&brute, &tile);
    let apart = a
        .samples
        .iter()
        .zip(&b.samples)
        .filter(|(p, q)| (p.r - q.r).abs() > 1e-3)
        .count();
    assert_eq!(apart, 0, "{name}: samples apart from brute force");
}

/// Two lights: a point light and a directional one.
fn two_lights(scene: &mut Scene) {
    use strahl::scene::Light;
    scene.lights = vec![
        Light::Point {
            position: Vec3::new(3.0, 5.0, 6.0),
            color: Vec3::ONE,
            inverse_square: false,
        },
        Light::Directional {
            direction: Vec3::new(0.3, -1.0, -0.5).normalize(),
            color: Vec3::splat(0.5),
        },
    ];
}

#[test]
fn tiles_traced_four_pixels_at_a_time_match_pixel_by_pixel() {
    let material = "diffuse = [0.5, 0.6, 0.7]\nspecular = [0.3, 0.3, 0.3]";
    let mut mesh = mesh_scene("tile", material, "");
    two_lights(&mut mesh);
    check_tile("one mesh", mesh, 0);
    let mut mixed = mixed_scene("packets-tile");
    two_lights(&mut mixed);
    check_tile("instances and shapes", mixed, 0);
}

/// Ray trees to depth 8 through mirrors and glass, textures and bump maps, instances and
/// every analytic shape, four pixels at a time.
#[test]
fn ray_trees_traced_four_pixels_at_a_time_match_pixel_by_pixel() {
    let files = [
        "scenes/reflection.toml",
        "scenes/room.toml",
        "scenes/water.toml",
    ];
    for file in files.into_iter().chain(["benches/scenes/analytic.toml"]) {
        check_tile(file, common::scene(file), 8);
    }
}
