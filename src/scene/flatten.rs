//! Mesh instances and quads baked into the world mesh, so that a scene of a few
//! instances is one mesh plus analytic objects for the traversal and a mesh on a quad
//! floor one mesh: the row packets then walk one packed BVH instead of the top level
//! (see `Features::flat` in src/frame.rs), four pixels a lane where nothing else is left.

use super::{Mesh, Scene, SceneObject, Shape};
use glam::{Vec2, Vec3};
use std::borrow::Cow;

/// The most a scene's stored triangles may grow by when its instances are baked.
pub const FLATTEN_GROWTH: u64 = 4;

/// A scene's geometry as the acceleration structure sees it: the world mesh, the meshes
/// instances refer to, and the objects.
#[derive(Clone, Debug)]
pub struct Geometry<'a> {
    /// Triangles in world space.
    pub world_mesh: Cow<'a, Mesh>,
    /// Meshes in their own space (empty once every instance is baked).
    pub meshes: &'a [Mesh],
    /// Analytic primitives and the instances left.
    pub objects: Cow<'a, [SceneObject]>,
}

impl Scene {
    /// This scene's geometry as it is stored.
    pub fn geometry(&self) -> Geometry<'_> {
        Geometry {
            world_mesh: Cow::Borrowed(&self.world_mesh),
            meshes: &self.meshes,
            objects: Cow::Borrowed(&self.objects),
        }
    }

    /// This scene's geometry with every mesh instance appended to the world mesh (in
    /// world space, with the instance's material where it has one), unless it has more
    /// than `max_triangles` triangles (instances counted again) or more than
    /// [`FLATTEN_GROWTH`] times the triangles it stores (where instancing saves the
    /// memory); and with `quads`, every quad as two triangles of the world mesh
    /// ([`quad_mesh`]) where every quad is untextured, no other object is left and the
    /// world mesh stays within `max_triangles`. As stored where neither applies.
    pub fn geometry_flattened(&self, max_triangles: u64, quads: bool) -> Geometry<'_> {
        let instances = self
            .objects
            .iter()
            .filter(|o| matches!(o.shape, Shape::Instance { .. }))
            .count();
        let stored: u64 = self.world_mesh.triangles.len() as u64
            + self
                .meshes
                .iter()
                .map(|m| m.triangles.len() as u64)
                .sum::<u64>();
        let all = self.triangle_count();
        let bake_instances = instances > 0 && all <= max_triangles && all <= FLATTEN_GROWTH * stored;
        // Untextured quads, only where nothing else is left: the scene becomes the one
        // world mesh. Beside other analytic objects a world mesh of quads costs the row a
        // walk more, and a textured quad's triangles load their uvs (vertices) where the
        // analytic quad computes them (docs/performance.md, fifteenth stop).
        let bakes = |o: &SceneObject| {
            o.shape == Shape::Quad && o.material.is_some_and(|m| !self.materials[m as usize].textured())
        };
        let quad_count = self.objects.iter().filter(|o| bakes(o)).count() as u64;
        let left = self.objects.iter().any(|o| match o.shape {
            Shape::Quad => !bakes(o),
            Shape::Instance { .. } => !bake_instances,
            _ => true,
        });
        let bake_quads = quads
            && quad_count > 0
            && !left
            && self.world_mesh.triangles.len() as u64 + 2 * quad_count <= max_triangles;
        if !bake_instances && !bake_quads {
            return self.geometry();
        }
        let mut world = self.world_mesh.clone();
        let mut objects = Vec::with_capacity(self.objects.len());
        for o in &self.objects {
            if let (true, Some(m)) = (bake_quads && bakes(o), o.material) {
                world.append_transformed(&quad_mesh(m), &o.object_to_world);
                continue;
            }
            let (Shape::Instance { mesh }, true) = (o.shape, bake_instances) else {
                objects.push(o.clone());
                continue;
            };
            let source = &self.meshes[mesh];
            match o.material {
                Some(m) => {
                    let mut recoloured = source.clone();
                    recoloured.materials.iter_mut().for_each(|x| *x = m);
                    world.append_transformed(&recoloured, &o.object_to_world);
                }
                None => world.append_transformed(source, &o.object_to_world),
            }
        }
        Geometry {
            world_mesh: Cow::Owned(world),
            meshes: if bake_instances { &[] } else { &self.meshes },
            objects: Cow::Owned(objects),
        }
    }
}

/// A quad's two triangles in its canonical space (the unit square of z = 0, as
/// `frames::quad` places it), of `material`, with the quad's normal (edge_u x edge_v).
/// Their uvs are the quad's (u along edge_u, v along edge_v) but not used
/// (`has_uvs` false: no vertex data), as their material reads no texture.
pub fn quad_mesh(material: u32) -> Mesh {
    let corners = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
    Mesh {
        positions: corners.iter().map(|c| c.extend(0.0)).collect(),
        normals: vec![Vec3::ZERO; 4],
        uvs: corners.to_vec(),
        has_uvs: false,
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        materials: vec![material; 2],
        ..Default::default()
    }
}
