//! Row packets on flat scenes (a few objects): every shape (sphere, cylinder with caps,
//! quad, plane, triangles), instances baked into the world mesh and instances kept, transparent shadows, an image whose edges are no multiple of the 8x4 pixel block
//! of a row (partial rows); and the same scene's ray tree to max_depth 8. The packet
//! images must be the per-lane walk's exactly and the CPU twin's within the usual
//! bounds; ray counts likewise.

use crate::common;

use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::gpu::GpuContext;
use strahl::render::{Backend, render_scene};
use strahl::scene::Scene;
use strahl::tile::RenderOptions;

/// Every shape, a mirror sphere, a glass sphere and a glass cylinder between two mirror
/// quads (rays bounce between them to `max_depth`), over a reflective plane, with the
/// torus as a world mesh; `extra` is appended to the file (more objects). No two surfaces
/// coincide (the cylinder's cap stands just above the floor): where they do, which one a
/// ray hits depends on the order the walk tests them in, which the flat walk (objects in
/// order) and the top-level walk (planes first) do not share. The camera stands just off
/// the torus's plane of symmetry, on which camera rays run exactly along its edges.
fn scene_text(max_depth: u32, extra: &str) -> String {
    let torus = common::root().join("assets/torus.obj");
    format!(
        r#"
[image]
width = 45
height = 29
background = [0.2, 0.3, 0.4]
ambient = [0.2, 0.2, 0.2]
max_depth = {max_depth}

[camera]
position = [0.01, 2.0, 6.5]
look_at = [0.0, 0.6, 0.0]
fov = 50.0

[materials.torus]
ambient = [0.3, 0.1, 0.1]
diffuse = [0.8, 0.2, 0.1]
specular = [0.4, 0.4, 0.4]
shininess = 20.0

[materials.mirror]
diffuse = [0.1, 0.1, 0.1]
reflect = 0.9

[materials.glass]
diffuse = [0.1, 0.1, 0.1]
reflect = 0.1
transparency = 0.8
ior = 1.5

[materials.floor]
ambient = [0.2, 0.2, 0.2]
diffuse = [0.5, 0.6, 0.5]
reflect = 0.3

[[lights]]
type = "point"
position = [3.0, 4.0, 2.0]
color = [1.0, 1.0, 1.0]

[[lights]]
type = "directional"
direction = [-0.2, -1.0, -0.4]
color = [0.5, 0.5, 0.5]

[[objects]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "floor"

[[objects]]
type = "mesh"
file = "{torus}"
material = "torus"
transform = [{{ rotate = [70.0, 0.0, 0.0] }}, {{ translate = [0.0, 0.6, 0.0] }}]

[[objects]]
type = "sphere"
center = [-1.6, 0.7, 0.5]
radius = 0.7
material = "mirror"

[[objects]]
type = "sphere"
center = [1.5, 0.6, 1.0]
radius = 0.6
material = "glass"

[[objects]]
type = "cylinder"
base = [0.3, 0.02, 2.0]
top = [0.3, 1.0, 2.0]
radius = 0.3
caps = true
material = "glass"

[[objects]]
type = "quad"
corner = [-3.0, 0.0, -1.5]
edge_u = [0.0, 0.0, 4.0]
edge_v = [0.0, 2.5, 0.0]
material = "mirror"

[[objects]]
type = "quad"
corner = [3.0, 0.0, -1.5]
edge_u = [0.0, 2.5, 0.0]
edge_v = [0.0, 0.0, 4.0]
material = "mirror"

[[objects]]
type = "triangle"
vertices = [[-1.0, 0.0, -2.0], [1.0, 0.0, -2.0], [0.0, 2.0, -2.0]]
material = "torus"
{extra}
"#,
        torus = torus.display()
    )
}

pub(crate) fn scene(max_depth: u32, extra: &str) -> Scene {
    Scene::from_toml(
        &scene_text(max_depth, extra),
        &common::root().join("flat.toml"),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Whether `ctx` traces `scene` with the row packets, and whether the scene is flat.
/// The features of `scene` at its own size, depth and sampling.
fn features(scene: &Scene) -> strahl::frame::Features {
    let buffers = SceneBuffers::build(scene, &AccelOptions::default()).unwrap();
    let frame = strahl::frame::frame(
        scene,
        &buffers,
        scene.image.width,
        scene.image.height,
        scene.image.max_depth,
        &scene.sampling,
    );
    frame.features
}

fn packets_and_flat(ctx: &GpuContext, scene: &Scene) -> (bool, bool) {
    let features = features(scene);
    (ctx.packets_for(&features), features.flat)
}

/// Render `scene` on the packets, the per-lane walk and the CPU twin; compare images
/// (packets against the per-lane walk exactly) and ray counts.
fn compare(name: &str, scene: &Scene, gpu: &GpuContext, lanes: &GpuContext) {
    let options = RenderOptions {
        tile_size: 16,
        batch_spp: 2,
    };
    let run = |backend| {
        let (film, stats, _) = render_scene(scene, &AccelOptions::default(), backend, &options)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let image = common::Rendered {
            width: scene.image.width,
            height: scene.image.height,
            pixels: film.radiance(),
        };
        (image, stats.rays)
    };
    let (packets, packet_rays) = run(Backend::Gpu(gpu));
    let (per_lane, lane_rays) = run(Backend::Gpu(lanes));
    let (cpu, cpu_rays) = run(Backend::Cpu(strahl::cpu::Traversal::Bvh));
    // 99.9% of 1305 pixels would allow one; at depth 8 between two mirrors a pixel whose
    // ray a float difference moves across a quad's edge stays different for every bounce.
    let within = if scene.image.max_depth > 1 {
        0.995
    } else {
        0.999
    };
    common::assert_images_close(&format!("flat-{name}"), &packets, &cpu, 0.5, 2, within);
    common::assert_images_close(
        &format!("flat-{name}-lanes"),
        &packets,
        &per_lane,
        0.0,
        0,
        1.0,
    );
    assert_eq!(packet_rays.primary, cpu_rays.primary, "{name}");
    assert_eq!(packet_rays.shadow, lane_rays.shadow, "{name}: shadow rays");
    assert_eq!(
        packet_rays.secondary, lane_rays.secondary,
        "{name}: secondary rays"
    );
    // A 45x29 image has few rays, and a mirror or glass surface sends a ray that a float
    // difference flipped at an edge on to more: 0.5% (packets and per-lane walk: exact,
    // above).
    for (what, c, g) in [
        ("shadow", cpu_rays.shadow, packet_rays.shadow),
        ("secondary", cpu_rays.secondary, packet_rays.secondary),
    ] {
        // A ray tree to depth 8 between two mirrors passes each flipped ray on to every
        // bounce after it: 2% there.
        let share = if scene.image.max_depth > 1 { 50 } else { 200 };
        let tolerance = c / share + 2;
        assert!(
            c.abs_diff(g) <= tolerance,
            "{name}: {what} rays: CPU {c}, GPU {g}"
        );
    }
    if scene.image.max_depth > 0 {
        assert!(packet_rays.secondary > 0, "{name}: no secondary rays");
    }
}

/// The packet contexts, or None (with the reason printed) where there are no 8-lane
/// subgroups.
fn contexts() -> Option<(&'static GpuContext, GpuContext)> {
    let gpu = common::gpu()?;
    if !gpu.packets() {
        common::skip(&format!(
            "the flat packet comparison: {} has no 8-lane subgroups",
            gpu.info.name
        ));
        return None;
    }
    Some((gpu, GpuContext::new().unwrap().without_packets()))
}

#[test]
fn flat_scenes_with_every_shape_take_the_packets_and_match() {
    let Some((gpu, lanes)) = contexts() else {
        return;
    };
    let mut scene = scene(0, "");
    scene.sampling.spp = 2;
    assert_eq!(packets_and_flat(gpu, &scene), (true, true));
    assert_eq!(packets_and_flat(&lanes, &scene), (false, true));
    compare("depth0", &scene, gpu, &lanes);
}

/// The same scene without its ray tree in the row packets' quads (four pixels a lane,
/// the measuring form `--against-switch flat-quads=1`), at 2 spp over
/// partial rows and quads: the per-lane walk's image exactly, the twin's within bounds.
/// With a ray tree the scene does not fit them.
#[test]
fn flat_scenes_in_quads_match() {
    let Some((gpu, lanes)) = contexts() else {
        return;
    };
    let quads = GpuContext::new().unwrap().with_flat_quads(true);
    let mut scene = scene(0, "");
    scene.sampling.spp = 2;
    let f = features(&scene);
    assert!(f.fits_flat_quads() && !f.quads, "flat, not one world mesh");
    assert!(
        quads.quads_for(&f),
        "the quads where the context takes them"
    );
    if std::env::var_os("STRAHL_FLAT_QUADS").is_none() {
        assert!(!gpu.quads_for(&f), "not by default");
    }
    assert!(
        !features(&self::scene(1, "")).fits_flat_quads(),
        "a ray tree"
    );
    compare("quads", &scene, &quads, &lanes);
}

/// The same scene with its ray tree (mirrors and glass to depth 1 and 8): flat, the row
/// packets with one pixel per lane (each lane's ray tree in the row's walks).
#[test]
fn ray_trees_to_depth_8_match() {
    let Some((gpu, lanes)) = contexts() else {
        return;
    };
    for depth in [1, 8] {
        let scene = scene(depth, "");
        assert_eq!(packets_and_flat(gpu, &scene), (true, true), "depth {depth}");
        compare(&format!("depth{depth}"), &scene, gpu, &lanes);
    }
}

/// Instances of a mesh (under non-uniform transforms, one with its own material) are
/// baked into the world mesh, so the scene is flat and takes the packets.
#[test]
fn flattened_instances_take_the_packets_and_match() {
    let Some((gpu, lanes)) = contexts() else {
        return;
    };
    let torus = common::root().join("assets/torus.obj");
    let extra = format!(
        "[meshes.ring]\nfile = \"{}\"\n\n[[objects]]\ntype = \"instance\"\nmesh = \"ring\"\ntransform = [{{ scale = [0.5, 1.0, 0.3] }}, {{ translate = [-1.0, 1.8, 0.5] }}]\n\n[[objects]]\ntype = \"instance\"\nmesh = \"ring\"\nmaterial = \"floor\"\ntransform = [{{ rotate = [0.0, 40.0, 20.0] }}, {{ translate = [1.2, 1.7, 0.0] }}]\n",
        torus.display()
    );
    let scene = scene(0, &extra);
    let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
    assert_eq!(buffers.instances, 0, "instances baked into the world mesh");
    assert!(buffers.triangles.len() > 2 * scene.meshes[0].triangles.len());
    assert_eq!(packets_and_flat(gpu, &scene), (true, true));
    compare("instances", &scene, gpu, &lanes);
}

/// `n` instances of the torus in a row above the scene, under rotations and non-uniform
/// scales, one of glass and one a mirror (instance materials), the rest the mesh's own.
pub(crate) fn torus_instances(n: usize) -> String {
    let torus = common::root().join("assets/torus.obj");
    let mut extra = format!("[meshes.ring]\nfile = \"{}\"\n", torus.display());
    for k in 0..n {
        let x = -2.4 + 4.8 * k as f32 / n.max(2) as f32;
        let material = match k % 4 {
            1 => "material = \"glass\"\n",
            2 => "material = \"mirror\"\n",
            _ => "",
        };
        extra.push_str(&format!(
            "\n[[objects]]\ntype = \"instance\"\nmesh = \"ring\"\n{material}transform = [{{ scale = [0.3, 0.45, 0.2] }}, {{ rotate = [{}, {}, 0.0] }}, {{ translate = [{x}, 2.4, -0.6] }}]\n",
            20.0 + 17.0 * k as f32,
            40.0 * k as f32
        ));
    }
    extra
}

/// Mesh instances that are not baked (10 of the torus: more than 4x the stored
/// triangles) in a flat scene: with the instance lists (on whatever the driver) the row
/// walks each instance's packed BVH in its space, at depth 0 and with the ray tree;
/// without them each lane walks the top level.
#[test]
fn instances_that_stay_instances_take_the_packets_and_match() {
    let Some((_, lanes)) = contexts() else {
        return;
    };
    let lists = GpuContext::new().unwrap().with_instance_lists(true);
    let no_lists = GpuContext::new().unwrap().with_instance_lists(false);
    for depth in [0, 3] {
        let scene = scene(depth, &torus_instances(10));
        let buffers = SceneBuffers::build(&scene, &AccelOptions::default()).unwrap();
        assert_eq!(buffers.instances, 10, "the instances are not baked");
        assert_eq!(
            packets_and_flat(&lists, &scene),
            (true, true),
            "depth {depth}"
        );
        assert_eq!(packets_and_flat(&no_lists, &scene), (false, true));
        assert!(
            !features(&scene).flat_grouped,
            "10 meshes: every box tested"
        );
        compare(&format!("kept-instances-{depth}"), &scene, &lists, &lanes);
    }
    // More meshes than one word of the row walks' bits (the meshes entered are found a
    // word of 32 at a time), with a ray tree: still flat, the same image. Over
    // FLAT_GROUPED_MESHES, so the row walks test the group boxes first.
    let wide = scene(2, &torus_instances(40));
    assert_eq!(packets_and_flat(&lists, &wide), (true, true));
    assert!(features(&wide).flat_grouped, "40 meshes: group boxes first");
    compare("kept-instances-40", &wide, &lists, &lanes);
    // More meshes than the flat table holds: the top-level walk.
    let many = scene(0, &torus_instances(strahl::frame::FLAT_MAX_MESHES));
    assert_eq!(packets_and_flat(&lists, &many), (false, false));
}

/// Analytic objects only (no world mesh): the packet walk has no BVH to walk.
#[test]
fn flat_scenes_without_a_mesh_match() {
    let Some((gpu, lanes)) = contexts() else {
        return;
    };
    let text = scene_text(0, "");
    let text: String = {
        // Drop the mesh and the triangle: everything left is analytic.
        let mut out = Vec::new();
        for block in text.split("\n[[objects]]") {
            if !block.contains("type = \"mesh\"") && !block.contains("type = \"triangle\"") {
                out.push(block);
            }
        }
        out.join("\n[[objects]]")
    };
    let scene = Scene::from_toml(&text, &common::root().join("flat.toml")).unwrap();
    assert_eq!(packets_and_flat(gpu, &scene), (true, true));
    compare("analytic-only", &scene, gpu, &lanes);
}

/// More analytic objects than a flat scene may list: the top-level walk, per lane.
#[test]
fn scenes_over_the_flat_limit_walk_the_top_level() {
    let Some((gpu, lanes)) = contexts() else {
        return;
    };
    let spheres = |n: usize| {
        let mut extra = String::new();
        for k in 0..n {
            let x = -2.0 + 0.13 * k as f32;
            extra.push_str(&format!(
                "\n[[objects]]\ntype = \"sphere\"\ncenter = [{x}, 2.2, 0.0]\nradius = 0.06\nmaterial = \"torus\"\n"
            ));
        }
        extra
    };
    let base = SceneBuffers::build(&scene(0, ""), &AccelOptions::default()).unwrap();
    // One word of the flat walks' bits and a few of the next (the analytic objects
    // entered are found a word of 32 at a time), over FLAT_GROUPED_MESHES, so that the
    // row walks test the group boxes first: still flat, the same image, with and
    // without the ray tree.
    let two_words = 40 - base.flat_analytic as usize;
    for depth in [0, 3] {
        let scene_two = scene(depth, &spheres(two_words));
        assert_eq!(packets_and_flat(gpu, &scene_two), (true, true));
        assert!(
            features(&scene_two).flat_analytic_grouped,
            "40 analytic objects: groups first"
        );
        compare(&format!("two-words-{depth}"), &scene_two, gpu, &lanes);
    }
    assert!(
        !features(&scene(0, &spheres(1))).flat_analytic_grouped,
        "few: every box tested"
    );
    // Exactly as many analytic objects as the flat table holds (every bit of its last
    // word set): still flat, the same image, with the ray tree.
    let full = strahl::frame::FLAT_MAX_ANALYTIC - base.flat_analytic as usize;
    let scene_full = scene(2, &spheres(full));
    let buffers = SceneBuffers::build(&scene_full, &AccelOptions::default()).unwrap();
    assert_eq!(
        buffers.flat_analytic as usize,
        strahl::frame::FLAT_MAX_ANALYTIC
    );
    assert_eq!(packets_and_flat(gpu, &scene_full), (true, true));
    compare("full-word", &scene_full, gpu, &lanes);
    let scene = scene(0, &spheres(strahl::frame::FLAT_MAX_ANALYTIC));
    assert_eq!(packets_and_flat(gpu, &scene), (false, false));
    compare("over-the-limit", &scene, gpu, &lanes);
}

/// The depth, normal and albedo AOVs of the row packets' one pixel per lane (a flat
/// scene, with and without its ray tree) are the CPU twin's.
#[test]
fn flat_row_aovs_match_the_cpu_twin() {
    let Some(_) = contexts() else {
        return;
    };
    for depth in [0, 3] {
        crate::packets::assert_aovs_match(&format!("flat-aovs-{depth}"), &scene_text(depth, ""));
    }
}

/// More lights than the uniform light table holds (`LIGHT_TABLE_SIZE`): the stage reads
/// them from the storage buffer instead, with the same images; with fewer, the table.
#[test]
fn more_lights_than_the_light_table_holds_match() {
    let Some((gpu, lanes)) = contexts() else {
        return;
    };
    let features = |scene: &Scene| {
        let buffers = SceneBuffers::build(scene, &AccelOptions::default()).unwrap();
        let (w, h) = (scene.image.width, scene.image.height);
        strahl::frame::frame(scene, &buffers, w, h, 0, &scene.sampling).features
    };
    assert!(features(&scene(0, "")).light_table);
    let mut extra = String::new();
    for k in 0..strahl::frame::LIGHT_TABLE_SIZE + 1 {
        let x = -3.0 + 6.0 * k as f32 / strahl::frame::LIGHT_TABLE_SIZE as f32;
        extra += &format!(
            "\n[[lights]]\ntype = \"point\"\nposition = [{x}, 3.0, {}]\ncolor = [0.004, 0.004, 0.004]\n",
            1.0 + (k % 3) as f32
        );
    }
    let scene = scene(0, &extra);
    assert_eq!(scene.lights.len(), strahl::frame::LIGHT_TABLE_SIZE + 3);
    assert!(!features(&scene).light_table);
    assert_eq!(packets_and_flat(gpu, &scene), (true, true));
    compare("many-lights", &scene, gpu, &lanes);
}
