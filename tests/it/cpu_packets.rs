//! The CPU twin's packets of four rays (`src/cpu/packet.rs`, `trace_quad`): each ray of
//! a packet finds exactly what it finds alone, live or not, closest hit or shadow, in
//! one frame or several; and a tile traced four pixels at a time (a partial group at the
//! row's end, several samples, AOVs) matches brute force.

use crate::bvh::{Rng, random_triangles_obj};
use crate::common;
use glam::Vec3;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::cpu::bvh::traverse_packed;
use strahl::cpu::intersect::{NO_HIT, T_INF};
use strahl::cpu::packet::{Rays4, traverse_packet4};
use strahl::cpu::{SceneView, Traversal, trace::quads, trace_tile};
use strahl::scene::Scene;
use strahl::types::NO_MATERIAL;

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
/// answers must be equal bit for bit (a product of transparencies may round otherwise).
fn check_packets(scene: &Scene, opaque: bool) {
    let buffers = SceneBuffers::build(scene, &AccelOptions::default()).unwrap();
    let frame = strahl::frame::frame(scene, &buffers, 64, 64, 0, &scene.sampling);
    let view = SceneView::new(&buffers, &frame, Traversal::Bvh);
    assert!(frame.features.packed_nodes && !frame.features.two_level);
    assert_eq!(frame.features.transparent_shadows, !opaque);
    let mesh = (frame.params.packed_root, NO_MATERIAL);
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
        let got = traverse_packet4(&view, mesh, &rays, shadow);
        for i in 0..4 {
            let alone = traverse_packed(&view, rays.origin[i], rays.dir[i], rays.t_max[i], shadow);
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
    check_packets(&mesh_scene("opaque", "diffuse = [0.5, 0.5, 0.5]", ""), true);
}

#[test]
fn packet_shadow_rays_multiply_transparencies_as_alone() {
    let glass = "diffuse = [0.5, 0.5, 0.5]\ntransparency = 0.4\nior = 1.0";
    check_packets(&mesh_scene("transparent", glass, ""), false);
}

/// A 37x23 tile (the last group of each row has one pixel), 3 samples per pixel, AOVs
/// on, two lights: traced four pixels at a time, as brute force traces it.
#[test]
fn tiles_traced_four_pixels_at_a_time_match_brute_force() {
    let lights = "[[lights]]\ntype = \"point\"\nposition = [3.0, 5.0, 6.0]\n\
                  [[lights]]\ntype = \"directional\"\ndirection = [0.3, -1.0, -0.5]\ncolor = [0.5, 0.5, 0.5]\n\
                  [sampling]\nspp = 3\nsampler = \"stratified\"";
    let mut scene = mesh_scene(
        "tile",
        "diffuse = [0.5, 0.6, 0.7]\nspecular = [0.3, 0.3, 0.3]",
        lights,
    );
    let (w, h) = (37, 23);
    scene.image.width = w;
    scene.image.height = h;
    let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
    let frame = strahl::frame::frame_with_aovs(&scene, &buffers, w, h, 0, &scene.sampling, true);
    let bvh = SceneView::new(&buffers, &frame, Traversal::Bvh);
    let brute = SceneView::new(&buffers, &frame, Traversal::BruteForce);
    assert!(quads(&bvh) && !quads(&brute), "the BVH view traces quads");
    let window = strahl::tile::Window {
        x: 0,
        y: 0,
        width: w,
        height: h,
    };
    let tile = strahl::tile::tile_batch(&window, &window, 0, 3);
    let (a, ca) = trace_tile(&bvh, &tile);
    let (b, cb) = trace_tile(&brute, &tile);
    assert_eq!(
        (ca.primary, ca.shadow, ca.secondary),
        (cb.primary, cb.shadow, cb.secondary)
    );
    assert_eq!(a.samples.len(), (w * h * 3) as usize);
    assert_eq!(a.samples, b.samples);
    assert_eq!(a.aovs.len(), a.samples.len());
    assert_eq!(a.aovs, b.aovs);
    let lit = a.aovs.iter().filter(|s| s.depth > 0.0).count();
    assert!(lit > a.aovs.len() / 10, "{lit} samples hit the mesh");
}
