//! Scenes built in code: a [`SceneBuilder`] takes the camera, materials, lights, shapes
//! and meshes from vertex arrays that a scene file would hold, and checks them as the
//! scene loader does when it builds.

use super::Scene;
use super::types::{Camera, Light, Material, MaterialId, Mesh, MeshId};
use crate::error::{Error, Location, Result};
use crate::scene::{self, Shape, frames};
use glam::{Mat4, Vec2, Vec3};
use std::path::PathBuf;

/// Builds a [`Scene`] in code; every value is checked by [`build`](Self::build), whose
/// error names the call (`spheres[1].radius`, `meshes[0].triangles[7]`).
#[derive(Clone, Debug)]
pub struct SceneBuilder {
    size: (u32, u32),
    background: [f32; 3],
    ambient: [f32; 3],
    max_depth: u32,
    spp: u32,
    camera: Camera,
    materials: Vec<Material>,
    lights: Vec<Light>,
    meshes: Vec<Mesh>,
    placed: Vec<Placed>,
}

/// A shape as added, checked at build time.
#[derive(Clone, Debug)]
enum Placed {
    Sphere(Vec3, f32, MaterialId),
    Cylinder(Vec3, Vec3, f32, bool, MaterialId),
    Quad(Vec3, Vec3, Vec3, MaterialId),
    Plane(Vec3, Vec3, MaterialId),
    Triangle([Vec3; 3], MaterialId),
    Instance(MeshId, Mat4, MaterialId),
}

impl Default for SceneBuilder {
    fn default() -> Self {
        Self::new()
    }
}

fn v3(a: impl Into<[f32; 3]>) -> Vec3 {
    Vec3::from_array(a.into())
}

impl SceneBuilder {
    /// An empty scene: 640 x 480, black background, no ambient light, depth 5, 1 sample
    /// per pixel, the default [`Camera`].
    pub fn new() -> Self {
        Self {
            size: (640, 480),
            background: [0.0; 3],
            ambient: [0.0; 3],
            max_depth: 5,
            spp: 1,
            camera: Camera::default(),
            materials: Vec::new(),
            lights: Vec::new(),
            meshes: Vec::new(),
            placed: Vec::new(),
        }
    }

    /// The image size in pixels.
    pub fn size(&mut self, width: u32, height: u32) -> &mut Self {
        self.size = (width, height);
        self
    }

    /// Linear RGB radiance of rays that hit nothing.
    pub fn background(&mut self, rgb: [f32; 3]) -> &mut Self {
        self.background = rgb;
        self
    }

    /// The ambient light's colour.
    pub fn ambient(&mut self, rgb: [f32; 3]) -> &mut Self {
        self.ambient = rgb;
        self
    }

    /// Most bounces of reflection and refraction (0 to 16).
    pub fn max_depth(&mut self, depth: u32) -> &mut Self {
        self.max_depth = depth;
        self
    }

    /// Samples per pixel (random positions when more than one, box filter).
    pub fn samples_per_pixel(&mut self, spp: u32) -> &mut Self {
        self.spp = spp;
        self
    }

    /// The camera.
    pub fn camera(&mut self, camera: Camera) -> &mut Self {
        self.camera = camera;
        self
    }

    /// Add a material for shapes to use.
    pub fn material(&mut self, material: Material) -> MaterialId {
        self.materials.push(material);
        MaterialId(self.materials.len() as u32 - 1)
    }

    /// Add a light.
    pub fn light(&mut self, light: Light) -> &mut Self {
        self.lights.push(light);
        self
    }

    /// A sphere.
    pub fn sphere(&mut self, center: impl Into<[f32; 3]>, radius: f32, m: MaterialId) -> &mut Self {
        self.placed.push(Placed::Sphere(v3(center), radius, m));
        self
    }

    /// A cylinder from `base` to `top`, closed at both ends when `caps`.
    pub fn cylinder(
        &mut self,
        base: impl Into<[f32; 3]>,
        top: impl Into<[f32; 3]>,
        radius: f32,
        caps: bool,
        m: MaterialId,
    ) -> &mut Self {
        self.placed
            .push(Placed::Cylinder(v3(base), v3(top), radius, caps, m));
        self
    }

    /// A parallelogram from `corner` spanned by `edge_u` and `edge_v`.
    pub fn quad(
        &mut self,
        corner: impl Into<[f32; 3]>,
        edge_u: impl Into<[f32; 3]>,
        edge_v: impl Into<[f32; 3]>,
        m: MaterialId,
    ) -> &mut Self {
        self.placed
            .push(Placed::Quad(v3(corner), v3(edge_u), v3(edge_v), m));
        self
    }

    /// An infinite plane through `point` with `normal`.
    pub fn plane(
        &mut self,
        point: impl Into<[f32; 3]>,
        normal: impl Into<[f32; 3]>,
        m: MaterialId,
    ) -> &mut Self {
        self.placed.push(Placed::Plane(v3(point), v3(normal), m));
        self
    }

    /// One triangle in world space.
    pub fn triangle(&mut self, corners: [[f32; 3]; 3], m: MaterialId) -> &mut Self {
        self.placed
            .push(Placed::Triangle(corners.map(Vec3::from_array), m));
        self
    }

    /// Add a mesh to place with [`instance`](Self::instance) (any number of times).
    pub fn mesh(&mut self, mesh: Mesh) -> MeshId {
        self.meshes.push(mesh);
        MeshId(self.meshes.len() - 1)
    }

    /// Place a mesh by a 4x4 column-major object-to-world matrix (affine, invertible).
    pub fn instance(
        &mut self,
        mesh: MeshId,
        object_to_world: [[f32; 4]; 4],
        m: MaterialId,
    ) -> &mut Self {
        self.placed.push(Placed::Instance(
            mesh,
            Mat4::from_cols_array_2d(&object_to_world),
            m,
        ));
        self
    }

    /// Check everything and resolve the scene.
    pub fn build(&self) -> Result<Scene> {
        let bad = |field: String, message: String| Error::Invalid {
            location: Location::file(std::path::Path::new("<scene builder>")),
            field,
            message,
        };
        let (width, height) = self.size;
        scene::check_image_size(width, height).map_err(|m| bad("size".into(), m))?;
        let spp =
            scene::check_spp(self.spp as i64).map_err(|m| bad("samples_per_pixel".into(), m))?;
        if self.max_depth > scene::MAX_DEPTH {
            return Err(bad(
                "max_depth".into(),
                format!("must be at most {}", scene::MAX_DEPTH),
            ));
        }
        let finite = |field: &str, values: &[f32]| -> Result<()> {
            match values.iter().all(|v| v.is_finite()) {
                true => Ok(()),
                false => Err(bad(field.into(), "must be finite".into())),
            }
        };
        let c = &self.camera;
        finite("camera", &[c.position, c.look_at, c.up].concat())?;
        let camera = frames::camera(
            v3(c.position),
            v3(c.look_at) - v3(c.position),
            v3(c.up),
            c.fov,
        )
        .map_err(|(f, m)| bad(format!("camera.{f}"), m))?;
        let mut materials = Vec::new();
        for (i, m) in self.materials.iter().enumerate() {
            let mut values = [m.ambient, m.diffuse, m.specular, m.emission].concat();
            values.extend([m.shininess, m.reflect, m.transparency, m.ior]);
            finite(&format!("materials[{i}]"), &values)?;
            if m.ior <= 0.0 {
                return Err(bad(
                    format!("materials[{i}].ior"),
                    "must be positive".into(),
                ));
            }
            materials.push(scene::Material {
                name: format!("materials[{i}]"),
                desc: scene::MaterialDesc {
                    ambient: v3(m.ambient),
                    diffuse: v3(m.diffuse),
                    specular: v3(m.specular),
                    shininess: m.shininess,
                    reflect: m.reflect.clamp(0.0, 1.0),
                    transparency: m.transparency.clamp(0.0, 1.0),
                    ior: m.ior,
                    emission: v3(m.emission),
                    ..Default::default()
                },
                texture: None,
                bump: None,
                normal_map: None,
            });
        }
        let material = |field: &str, id: MaterialId| -> Result<u32> {
            match (id.0 as usize) < materials.len() {
                true => Ok(id.0),
                false => Err(bad(
                    field.into(),
                    "names a material of another builder".into(),
                )),
            }
        };
        let mut lights = Vec::new();
        for (i, l) in self.lights.iter().enumerate() {
            lights.push(match *l {
                Light::Point { position, color } => {
                    finite(&format!("lights[{i}]"), &[position, color].concat())?;
                    scene::Light::Point {
                        position: v3(position),
                        color: v3(color),
                        inverse_square: false,
                    }
                }
                Light::Directional { direction, color } => {
                    finite(&format!("lights[{i}]"), &[direction, color].concat())?;
                    if v3(direction).length_squared() == 0.0 {
                        return Err(bad(
                            format!("lights[{i}].direction"),
                            "must not be zero".into(),
                        ));
                    }
                    scene::Light::Directional {
                        direction: v3(direction).normalize(),
                        color: v3(color),
                    }
                }
            });
        }
        let source = PathBuf::from("<scene builder>");
        let mut meshes = Vec::new();
        for (i, m) in self.meshes.iter().enumerate() {
            meshes.push(
                mesh(m, i, &source).map_err(|(f, msg)| bad(format!("meshes[{i}].{f}"), msg))?,
            );
        }
        let mut world_mesh = scene::Mesh {
            source: source.clone(),
            ..Default::default()
        };
        let mut objects = Vec::new();
        let mut counts = [0usize; 6];
        for p in &self.placed {
            let (kind, k) = match p {
                Placed::Sphere(..) => ("spheres", 0),
                Placed::Cylinder(..) => ("cylinders", 1),
                Placed::Quad(..) => ("quads", 2),
                Placed::Plane(..) => ("planes", 3),
                Placed::Triangle(..) => ("triangles", 4),
                Placed::Instance(..) => ("instances", 5),
            };
            let name = format!("{kind}[{}]", counts[k]);
            counts[k] += 1;
            let framed = |r: std::result::Result<Mat4, frames::FrameError>| {
                r.map_err(|(f, m)| bad(format!("{name}.{f}"), m))
            };
            let positive = |field: &str, r: f32| match r.is_finite() && r > 0.0 {
                true => Ok(r),
                false => Err(bad(
                    format!("{name}.{field}"),
                    format!("must be positive (got {r})"),
                )),
            };
            let (shape, frame, m) = match *p {
                Placed::Sphere(c, r, m) => {
                    finite(&name, &c.to_array())?;
                    (Shape::Sphere, frames::sphere(c, positive("radius", r)?), m)
                }
                Placed::Cylinder(b, t, r, caps, m) => {
                    finite(&name, &[b.to_array(), t.to_array()].concat())?;
                    let frame = framed(frames::cylinder(b, t, positive("radius", r)?))?;
                    (Shape::Cylinder { caps }, frame, m)
                }
                Placed::Quad(c, u, v, m) => {
                    finite(&name, &[c.to_array(), u.to_array(), v.to_array()].concat())?;
                    (Shape::Quad, framed(frames::quad(c, u, v))?, m)
                }
                Placed::Plane(pt, n, m) => {
                    finite(&name, &[pt.to_array(), n.to_array()].concat())?;
                    (Shape::Plane, framed(frames::plane(pt, n))?, m)
                }
                Placed::Triangle(corners, m) => {
                    finite(&name, &corners.map(|c| c.to_array()).concat())?;
                    let m = material(&format!("{name}.material"), m)?;
                    let base = world_mesh.positions.len() as u32;
                    world_mesh.positions.extend(corners);
                    world_mesh.normals.extend([Vec3::ZERO; 3]);
                    world_mesh.uvs.extend([Vec2::ZERO; 3]);
                    world_mesh.triangles.push([base, base + 1, base + 2]);
                    world_mesh.materials.push(m);
                    continue;
                }
                Placed::Instance(mesh, frame, m) => {
                    if mesh.0 >= meshes.len() {
                        return Err(bad(
                            format!("{name}.mesh"),
                            "names a mesh of another builder".into(),
                        ));
                    }
                    use crate::scene::transform::{is_affine, is_invertible};
                    if !frame.is_finite() || !is_affine(&frame) || !is_invertible(&frame) {
                        return Err(bad(
                            format!("{name}.transform"),
                            "must be a finite, affine and invertible matrix".into(),
                        ));
                    }
                    (Shape::Instance { mesh: mesh.0 }, frame, m)
                }
            };
            objects.push(scene::SceneObject {
                shape,
                object_to_world: frame,
                material: Some(material(&format!("{name}.material"), m)?),
                line: 0,
            });
        }
        let sampling = crate::film::SamplingSettings {
            spp,
            sampler: if spp > 1 {
                crate::film::SamplerKind::Random
            } else {
                crate::film::SamplerKind::Center
            },
            ..Default::default()
        };
        Ok(Scene {
            inner: scene::Scene {
                path: source,
                image: scene::ImageSettings {
                    width,
                    height,
                    background: v3(self.background),
                    ambient: v3(self.ambient),
                    max_depth: self.max_depth,
                    texture_filter: Default::default(),
                },
                camera,
                sampling,
                materials,
                textures: Vec::new(),
                lights,
                world_mesh,
                meshes,
                objects,
            },
        })
    }
}

/// A builder mesh as the renderer's, checked; errors name the field under `meshes[i]`.
fn mesh(
    m: &Mesh,
    _index: usize,
    source: &std::path::Path,
) -> std::result::Result<scene::Mesh, (String, String)> {
    let n = m.positions.len();
    if !m.positions.iter().flatten().all(|v| v.is_finite()) {
        return Err(("positions".into(), "must be finite".into()));
    }
    for (t, tri) in m.triangles.iter().enumerate() {
        if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
            return Err((
                format!("triangles[{t}]"),
                format!("index {i} is past the {n} positions"),
            ));
        }
    }
    for (field, len) in [("normals", m.normals.len()), ("uvs", m.uvs.len())] {
        if len != 0 && len != n {
            return Err((field.into(), format!("has {len} entries for {n} positions")));
        }
    }
    let has_normals = !m.normals.is_empty();
    let has_uvs = !m.uvs.is_empty();
    Ok(scene::Mesh {
        source: source.to_path_buf(),
        positions: m.positions.iter().map(|&p| Vec3::from_array(p)).collect(),
        normals: if has_normals {
            m.normals
                .iter()
                .map(|&v| Vec3::from_array(v).normalize_or_zero())
                .collect()
        } else {
            vec![Vec3::ZERO; n]
        },
        uvs: if has_uvs {
            m.uvs.iter().map(|&v| Vec2::from_array(v)).collect()
        } else {
            vec![Vec2::ZERO; n]
        },
        has_normals,
        has_uvs,
        triangles: m.triangles.clone(),
        materials: vec![0; m.triangles.len()],
    })
}
