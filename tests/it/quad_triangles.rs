//! Untextured quads baked into the world mesh as two triangles each (`scene::flatten`):
//! a mesh on a quad floor (lamp.toml's form) becomes one mesh in world space, which the
//! row packets trace four pixels a lane, with the analytic quad's image and ray counts;
//! anything else beside the quads, or a texture on one, keeps them analytic, and so
//! does `flatten_triangles: 0`.

use crate::common;
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::render::{Backend, render_scene};
use strahl::scene::Scene;
use strahl::tile::RenderOptions;
use strahl::types::OBJECT_QUAD;

/// lamp.toml with `extra` appended (more objects) and `floor` as the floor's material.
fn lamp(extra: &str, floor: &str) -> Scene {
    let path = common::root().join("scenes/lamp.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replace(
        "[materials.floor]\n",
        &format!("[materials.floor]\n{floor}"),
    );
    Scene::from_toml(&format!("{text}\n{extra}"), &path).unwrap()
}

fn analytic_quads() -> AccelOptions {
    AccelOptions {
        flatten_triangles: 0,
        ..AccelOptions::default()
    }
}

fn quads_in(buffers: &SceneBuffers) -> usize {
    buffers
        .objects
        .iter()
        .filter(|o| o.kind == OBJECT_QUAD)
        .count()
}

fn features(scene: &Scene, buffers: &SceneBuffers) -> strahl::frame::Features {
    let (w, h) = (scene.image.width, scene.image.height);
    strahl::frame::frame(scene, buffers, w, h, scene.image.max_depth, &scene.sampling).features
}

#[test]
fn a_mesh_on_an_untextured_quad_becomes_one_world_mesh() {
    let scene = lamp("", "");
    let baked = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
    let kept = SceneBuffers::build(&scene, &analytic_quads()).unwrap();
    assert_eq!((quads_in(&baked), quads_in(&kept)), (0, 1));
    assert_eq!(
        baked.triangles.len(),
        kept.triangles.len() + 2,
        "the quad's two triangles"
    );
    let f = features(&scene, &baked);
    assert!(
        !f.two_level && f.packed_nodes && f.quads,
        "one world mesh, four pixels a lane: {f:?}"
    );
    assert!(features(&scene, &kept).flat);
    // A sphere beside them, or a texture on the quad: the quad stays analytic.
    let sphere = "[[objects]]\ntype = \"sphere\"\ncenter = [1.5, 0.3, 0.0]\nradius = 0.3\n";
    let with_sphere = SceneBuffers::build(&lamp(sphere, ""), &AccelOptions::default()).unwrap();
    assert_eq!(quads_in(&with_sphere), 1);
    let textured = lamp("", "texture = \"../assets/checker.png\"\n");
    let textured = SceneBuffers::build(&textured, &AccelOptions::default()).unwrap();
    assert_eq!(quads_in(&textured), 1);
}

/// The baked quad renders as the analytic one did, on the GPU (row packets' four pixels
/// a lane against the flat walk) and on the CPU twin.
#[test]
fn a_baked_quad_renders_as_the_analytic_one() {
    let scene = lamp("", "");
    let options = RenderOptions {
        tile_size: 32,
        batch_spp: 1,
    };
    let run = |accel: &AccelOptions, backend| {
        let (film, stats, _) = render_scene(&scene, accel, backend, &options).unwrap();
        let image = common::Rendered {
            width: scene.image.width,
            height: scene.image.height,
            pixels: film.radiance(),
        };
        (image, stats.rays)
    };
    let cpu = Backend::Cpu(strahl::cpu::Traversal::Bvh);
    let mut backends = vec![("cpu", cpu)];
    if let Some(gpu) = common::gpu() {
        backends.push(("gpu", Backend::Gpu(gpu)));
    }
    for (name, backend) in backends {
        let (baked, baked_rays) = run(&AccelOptions::default(), backend);
        let (kept, kept_rays) = run(&analytic_quads(), backend);
        common::assert_images_close(
            &format!("quad-triangles-{name}"),
            &baked,
            &kept,
            0.05,
            1,
            0.999,
        );
        assert_eq!(baked_rays.primary, kept_rays.primary, "{name}");
        let (a, b) = (baked_rays.shadow as f64, kept_rays.shadow as f64);
        assert!(
            (a - b).abs() <= 1e-3 * b,
            "{name}: shadow rays {a} against {b}"
        );
    }
}
