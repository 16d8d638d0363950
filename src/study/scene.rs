//! The study's built-in scene.

use crate::film::SamplingSettings;
use crate::scene::{
    Camera, ImageSettings, Light, Material, MaterialDesc, Mesh, Scene, SceneObject, Shape, Texture,
};
use glam::{Mat4, Vec2, Vec3};

/// The study's default scene: fine horizontal lines, finer towards the bottom, on a dark
/// wall, and a checker-textured sphere, where aliasing shows.
pub fn default_scene() -> Scene {
    let checker = crate::assets::checker();
    let texture = Texture::from_rgba8(
        "checker (generated)".into(),
        checker.width,
        checker.height,
        &checker.rgba,
        true,
    );
    let material = |name: &str, desc: MaterialDesc, texture: Option<usize>| Material {
        name: name.into(),
        desc,
        texture,
        bump: None,
        normal_map: None,
    };
    let matte = |c: f32| MaterialDesc {
        ambient: Vec3::splat(c),
        diffuse: Vec3::splat(c),
        ..MaterialDesc::default()
    };
    let materials = vec![
        material("wall", matte(0.08), None),
        material("line", matte(0.9), None),
        material(
            "globe",
            MaterialDesc {
                ambient: Vec3::ONE,
                diffuse: Vec3::ONE,
                specular: Vec3::splat(0.2),
                shininess: 30.0,
                uv_scale: Vec2::new(3.0, 2.0),
                ..MaterialDesc::default()
            },
            Some(0),
        ),
    ];
    let quad = |corner: Vec3, u: Vec3, v: Vec3, material: u32| SceneObject {
        shape: Shape::Quad,
        object_to_world: Mat4::from_cols(
            u.extend(0.0),
            v.extend(0.0),
            u.cross(v).normalize().extend(0.0),
            corner.extend(1.0),
        ),
        material: Some(material),
        line: 0,
    };
    let mut objects = vec![quad(
        Vec3::new(-4.0, -3.0, -0.1),
        Vec3::new(8.0, 0.0, 0.0),
        Vec3::new(0.0, 6.0, 0.0),
        0,
    )];
    // 32 lines, each spacing 0.88 of the one above: from about 5 pixels to a fifth of one.
    let (mut y, mut spacing) = (2.4f32, 0.55f32);
    for _ in 0..32 {
        objects.push(quad(
            Vec3::new(-3.6, y - spacing * 0.5, 0.0),
            Vec3::new(3.4, 0.0, 0.0),
            Vec3::new(0.0, spacing * 0.5, 0.0),
            1,
        ));
        y -= spacing;
        spacing *= 0.88;
    }
    objects.push(SceneObject {
        shape: Shape::Sphere,
        object_to_world: Mat4::from_translation(Vec3::new(1.7, 0.0, 0.3))
            * Mat4::from_rotation_x(0.4)
            * Mat4::from_scale(Vec3::splat(1.35)),
        material: Some(2),
        line: 0,
    });
    Scene {
        path: "study (built in)".into(),
        image: ImageSettings {
            width: 64,
            height: 48,
            background: Vec3::ZERO,
            ambient: Vec3::splat(0.25),
            max_depth: 0,
            // The study compares samplers on the unfiltered texture (as it always has).
            texture_filter: crate::scene::TextureFilter::Bilinear,
        },
        camera: Camera {
            position: Vec3::new(0.0, 0.0, 10.0),
            forward: -Vec3::Z,
            up: Vec3::Y,
            fov: 30.0,
        },
        sampling: SamplingSettings::default(),
        materials,
        textures: vec![texture],
        lights: vec![Light::Directional {
            direction: Vec3::new(-0.3, -0.4, -1.0).normalize(),
            color: Vec3::splat(0.8),
        }],
        world_mesh: Mesh::default(),
        meshes: Vec::new(),
        objects,
    }
}
