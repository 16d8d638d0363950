//! Build a scene in code (materials, lights, analytic shapes, a mesh from vertex arrays
//! placed twice) and render it on the CPU twin.
//!
//! `cargo run --release --example build_scene -- built.png`

use strahl::{Backend, Camera, Light, Material, Mesh, Renderer, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let output = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "built.png".into());

    let mut b = Scene::builder();
    b.size(480, 320)
        .background([0.05, 0.07, 0.1])
        .ambient([0.1, 0.1, 0.1])
        .samples_per_pixel(4)
        .camera(Camera {
            position: [0.0, 2.5, 8.0],
            look_at: [0.0, 0.8, 0.0],
            ..Camera::default()
        });
    let floor = b.material(Material::matte([0.6, 0.6, 0.55]));
    let red = b.material(Material {
        specular: [0.6; 3],
        shininess: 60.0,
        ..Material::matte([0.8, 0.15, 0.1])
    });
    let mirror = b.material(Material::mirror());
    let glass = b.material(Material::glass(1.5));
    b.light(Light::Point {
        position: [4.0, 6.0, 5.0],
        color: [0.9, 0.9, 0.85],
    });
    b.plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], floor)
        .sphere([-1.8, 1.0, 0.0], 1.0, red)
        .sphere([0.4, 0.8, 1.2], 0.8, glass)
        .cylinder([2.4, 0.0, -0.8], [2.4, 1.6, -0.8], 0.5, true, mirror);

    // A pyramid from vertex arrays, placed twice.
    let pyramid = b.mesh(Mesh {
        positions: vec![
            [-0.5, 0.0, -0.5],
            [0.5, 0.0, -0.5],
            [0.5, 0.0, 0.5],
            [-0.5, 0.0, 0.5],
            [0.0, 1.0, 0.0],
        ],
        triangles: vec![
            [0, 1, 4],
            [1, 2, 4],
            [2, 3, 4],
            [3, 0, 4],
            [0, 2, 1],
            [0, 3, 2],
        ],
        ..Mesh::default()
    });
    for (x, z) in [(-0.6, -2.0), (1.2, -2.4)] {
        let m = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [x, 0.0, z, 1.0],
        ];
        b.instance(pyramid, m, red);
    }

    let image = Renderer::new(Backend::Cpu)?.render(&b.build()?)?;
    image.save(&output)?;
    println!("wrote {output} ({}x{})", image.width(), image.height());
    Ok(())
}
