//! Row packets (shared/rows.wgsl): where the device has subgroups of 8 lanes (lavapipe),
//! one-mesh scenes without secondary rays are traced by rows of 8 lanes walking the BVH
//! together. Their images and ray counts must be the CPU twin's and the per-lane walk's,
//! also in rows that are only partly live: lanes beyond the image's edge, camera rays that
//! miss, lights behind the surface, transparent shadows, materials without local colour.

use crate::common;

use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::gpu::GpuContext;
use strahl::render::{Backend, render_scene};
use strahl::scene::Scene;
use strahl::tile::RenderOptions;

/// A torus over a floor (half of it: the image shows its edge) at an image size that is no multiple of 8, seen from where
/// much of the image is background, lit from the side (half the torus faces away from
/// the point light) and from above; `floor` is the floor's material.
pub(crate) fn scene(floor: &str) -> Scene {
    Scene::from_toml(&scene_text(floor), &common::root().join("packets.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The text of [`scene`]'s file (its mesh found from the repository root).
fn scene_text(floor: &str) -> String {
    let torus = common::root().join("assets/torus.obj");
    format!(
        r#"
[image]
width = 45
height = 29
background = [0.2, 0.3, 0.4]
ambient = [0.2, 0.2, 0.2]
max_depth = 0

[camera]
position = [0.0, 2.2, 5.5]
look_at = [0.0, 0.3, 0.0]
fov = 45.0

[materials.torus]
ambient = [0.3, 0.1, 0.1]
diffuse = [0.8, 0.2, 0.1]
specular = [0.4, 0.4, 0.4]
shininess = 20.0

[materials.floor]
{floor}

[[lights]]
type = "point"
position = [4.0, 1.0, 0.5]
color = [1.0, 1.0, 1.0]

[[lights]]
type = "directional"
direction = [-0.2, -1.0, -0.4]
color = [0.5, 0.5, 0.5]

[[objects]]
type = "mesh"
file = "{torus}"
material = "torus"
transform = [{{ rotate = [70.0, 0.0, 0.0] }}, {{ translate = [0.0, 0.6, 0.0] }}]

[[objects]]
type = "triangle"
vertices = [[-50.0, 0.0, -50.0], [50.0, 0.0, 50.0], [50.0, 0.0, -50.0]]
material = "floor"
"#,
        torus = torus.display()
    )
}

const FLOORS: [(&str, &str); 3] = [
    (
        "opaque",
        "ambient = [0.2, 0.2, 0.2]\ndiffuse = [0.6, 0.6, 0.6]",
    ),
    (
        "transparent",
        "ambient = [0.2, 0.2, 0.2]\ndiffuse = [0.6, 0.6, 0.6]\ntransparency = 0.5",
    ),
    // No local colour at max_depth 0: the pixel is black, its shadow rays not traced.
    ("mirror", "reflect = 1.0"),
];

/// Whether `ctx` traces `scene` with the row packets.
fn takes_packets(ctx: &GpuContext, scene: &Scene) -> bool {
    let buffers = SceneBuffers::build(scene, &AccelOptions::default()).unwrap();
    let frame = strahl::frame::frame(
        scene,
        &buffers,
        scene.image.width,
        scene.image.height,
        0,
        &scene.sampling,
    );
    ctx.packets_for(&frame.features)
}

#[test]
fn row_packets_match_the_cpu_twin_and_the_per_lane_walk() {
    let Some(gpu) = common::gpu() else { return };
    let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
    if gpu.info.name.contains("llvmpipe") && ci {
        assert!(
            gpu.packets(),
            "lavapipe has 8-lane subgroups: packets should be on"
        );
    }
    if !gpu.packets() {
        common::skip(&format!(
            "the row packet comparison: {} has no 8-lane subgroups",
            gpu.info.name
        ));
        return;
    }
    let lanes = GpuContext::new().unwrap().without_packets();
    let options = RenderOptions {
        tile_size: 16,
        batch_spp: 2,
    };
    for (name, floor) in FLOORS {
        let mut scene = scene(floor);
        scene.sampling.spp = 2;
        assert!(takes_packets(gpu, &scene), "{name}: packets not taken");
        assert!(!takes_packets(&lanes, &scene));
        let run = |backend| {
            let (film, stats, _) =
                render_scene(&scene, &AccelOptions::default(), backend, &options)
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
            let image = common::Rendered {
                width: scene.image.width,
                height: scene.image.height,
                pixels: film.radiance(),
            };
            (image, stats.rays)
        };
        let (packets, packet_rays) = run(Backend::Gpu(gpu));
        let (per_lane, lane_rays) = run(Backend::Gpu(&lanes));
        let (cpu, cpu_rays) = run(Backend::Cpu(strahl::cpu::Traversal::Bvh));
        common::assert_images_close(&format!("packets-{name}"), &packets, &cpu, 0.5, 2, 0.999);
        common::assert_images_close(
            &format!("packets-{name}-lanes"),
            &packets,
            &per_lane,
            0.0,
            0,
            1.0,
        );
        let background = packets
            .pixels
            .iter()
            .filter(|p| (p[2] - 0.4).abs() < 1e-6)
            .count();
        assert!(background > 100, "{name}: {background} background pixels");
        assert_eq!(packet_rays.primary, cpu_rays.primary, "{name}");
        assert_eq!(packet_rays.shadow, lane_rays.shadow, "{name}: shadow rays");
        let tolerance = cpu_rays.shadow / 1000 + 2;
        assert!(
            packet_rays.shadow.abs_diff(cpu_rays.shadow) <= tolerance,
            "{name}: shadow rays: CPU {}, GPU {}",
            cpu_rays.shadow,
            packet_rays.shadow
        );
        assert_eq!(packet_rays.secondary, 0, "{name}");
    }
}

/// The trace stage reads the geometry arrays from textures or from storage buffers
/// (`GpuContext::with_geometry_textures`, on by default only where lavapipe loads storage
/// lane by lane): the same values, so the same images and ray counts, on the row
/// packets' quads (one mesh), flat rows (example.toml, bump.toml's textures and bump
/// maps) and ray tree (a mirror floor at depth 3), and on lanes walking the top level
/// alone. With them the reconstruction stage reads its samples from a texture too
/// (`gpu::sample_words`: bump.toml's Gaussian filter, two batches of two samples, tiles
/// of 16 pixels).
#[test]
fn geometry_textures_give_the_same_images() {
    let Some(gpu) = common::gpu() else { return };
    let mut example = common::scene("scenes/example.toml");
    example.image.width = 41;
    example.image.height = 27;
    let mut mirror = scene(FLOORS[2].1);
    mirror.image.max_depth = 3;
    let options = RenderOptions {
        tile_size: 16,
        batch_spp: 2,
    };
    let contexts = |packets: bool| {
        let ctx = || {
            let c = GpuContext::new().unwrap();
            if packets { c } else { c.without_packets() }
        };
        (
            ctx().with_geometry_textures(true),
            ctx().with_geometry_textures(false),
        )
    };
    // Colour textures and a bump map (the texture table and texels).
    let mut bump = common::scene("scenes/bump.toml");
    bump.image.width = 41;
    bump.image.height = 27;
    let mut cases = vec![
        ("example, lanes alone", example.clone(), contexts(false)),
        ("bump, lanes alone", bump.clone(), contexts(false)),
    ];
    if gpu.packets() {
        cases.push(("bump", bump, contexts(true)));
        cases.push(("one mesh", scene(FLOORS[1].1), contexts(true)));
        cases.push(("example", example, contexts(true)));
        cases.push(("mirror floor", mirror, contexts(true)));
    } else {
        common::skip(&format!(
            "geometry textures in row packets: {} has none",
            gpu.info.name
        ));
    }
    for (name, scene, (textures, storage)) in cases {
        let run = |ctx: &GpuContext| {
            let (film, stats, _) = render_scene(
                &scene,
                &AccelOptions::default(),
                Backend::Gpu(ctx),
                &options,
            )
            .unwrap_or_else(|e| panic!("{name}: {e}"));
            (film.radiance(), stats.rays)
        };
        let (a, a_rays) = run(&textures);
        let (b, b_rays) = run(&storage);
        assert!(a == b, "{name}: the images differ");
        assert_eq!(a_rays, b_rays, "{name}");
        assert!(a.iter().any(|p| p[0] > 0.05), "{name}: a black image");
    }
}

/// `strahl bench` says which rows took the row packets: on lavapipe the GPU row of a
/// one-mesh scene and of a flat one (example.toml: a mesh, spheres, a plane), never a
/// CPU row nor a scene with more analytic objects than a flat scene lists.
#[test]
fn bench_rows_say_whether_they_took_packets() {
    let Some(gpu) = common::gpu() else { return };
    let dir = common::output_dir().join("packets-bench");
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = dir.join("torus.toml");
    std::fs::write(&mesh, scene_text(FLOORS[0].1)).unwrap();
    let many = dir.join("spheres.toml");
    let mut text = String::from(
        "[camera]\nposition = [0.0, 0.0, 8.0]\nlook_at = [0.0, 0.0, 0.0]\n[[lights]]\ntype = \"point\"\nposition = [0.0, 5.0, 5.0]\n",
    );
    for k in 0..=strahl::frame::FLAT_MAX_ANALYTIC {
        text.push_str(&format!(
            "[[objects]]\ntype = \"sphere\"\ncenter = [{}, 0.0, 0.0]\nradius = 0.05\n",
            -2.0 + 0.1 * k as f32
        ));
    }
    std::fs::write(&many, text).unwrap();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
        .arg("bench")
        .arg(&mesh)
        .arg(common::root().join("scenes/example.toml"))
        .arg(&many)
        .args(["--backend", "both", "--frames", "1", "--json"])
        .output()
        .unwrap();
    common::assert_success(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let rows: Vec<&str> = stdout.lines().collect();
    assert_eq!(rows.len(), 6, "{stdout}");
    for row in rows {
        let want =
            !row.contains("spheres.toml") && row.contains("\"backend\":\"gpu\"") && gpu.packets();
        assert!(
            row.contains(&format!("\"packets\":{want}")),
            "packets should be {want}: {row}"
        );
    }
}

/// The depth, normal and albedo AOVs of both pixels a lane traces with packets are the
/// CPU twin's.
#[test]
fn row_packet_aovs_match_the_cpu_twin() {
    let Some(gpu) = common::gpu() else { return };
    if !gpu.packets() {
        common::skip("the row packet AOVs: no 8-lane subgroups");
        return;
    }
    assert_aovs_match("packets-aovs", &scene_text(FLOORS[0].1));
}

/// Render the scene of `text` with the depth, normal and albedo AOVs on the GPU and the
/// CPU twin (through `strahl render`, files under `target/test-output/NAME`) and hold
/// each GPU AOV to the twin's.
pub(crate) fn assert_aovs_match(name: &str, text: &str) {
    let dir = common::output_dir().join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let render = |backend: &str| {
        let out = dir.join(format!("{backend}.png"));
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
            .args([
                "render",
                "--backend",
                backend,
                "-q",
                "--aov",
                "depth,normal,albedo",
            ])
            .arg("-o")
            .arg(&out)
            .arg(&scene)
            .output()
            .unwrap();
        common::assert_success(&output);
        out
    };
    let (gpu_out, cpu_out) = (render("gpu"), render("cpu"));
    for aov in ["depth", "normal", "albedo"] {
        let load =
            |png: &std::path::Path| common::load_png(&strahl::output::sibling_path(png, aov));
        common::assert_images_close(
            &format!("{name}-{aov}"),
            &load(&gpu_out),
            &load(&cpu_out),
            0.5,
            2,
            0.999,
        );
    }
}
