//! Mesh instances baked into the world mesh, so that a scene of a few instances is one
//! mesh plus analytic objects for the traversal: the row packets then walk one packed
//! BVH instead of the top level (see `Features::flat` in src/frame.rs).

use super::{Mesh, Scene, SceneObject, Shape};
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
    /// world space, with the instance's material where it has one), or as stored when it
    /// has no instances, more than `max_triangles` triangles (instances counted again),
    /// or more than [`FLATTEN_GROWTH`] times the triangles it stores (where instancing
    /// saves the memory).
    pub fn geometry_flattened(&self, max_triangles: u64) -> Geometry<'_> {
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
        if instances == 0 || all > max_triangles || all > FLATTEN_GROWTH * stored {
            return self.geometry();
        }
        let mut world = self.world_mesh.clone();
        let mut objects = Vec::with_capacity(self.objects.len() - instances);
        for o in &self.objects {
            let Shape::Instance { mesh } = o.shape else {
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
            meshes: &[],
            objects: Cow::Owned(objects),
        }
    }
}
