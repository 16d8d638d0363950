//! The flat walks' object table: a scene of at most [`FLAT_OBJECTS`] objects, listed for
//! the row packets (`flat_objects` in shaders/shared/flat.wgsl; twin `traverse_flat` in
//! src/cpu/bvh.rs), its analytic objects first and its meshes (the world mesh and any
//! instances) after them, each mesh with its BVH in the packed layout.

use super::SceneBuffers;
use crate::bvh::Aabb;
use crate::types::{FlatBox, OBJECT_MESH, Object, PACKED_LEAF, PACKED_NONE, PackedNode};

/// The most analytic objects a flat scene may have: the row walks test those whose box
/// some ray of the row enters, found 32 at a time as the bits of a word.
pub const FLAT_MAX_ANALYTIC: usize = 128;

/// The most meshes a flat scene may have (the world mesh and instances): the row walks
/// find the meshes entered a word of 32 at a time, and a ray tests every box.
pub const FLAT_MAX_MESHES: usize = 96;

/// Objects a flat scene has at most (analytic ones and meshes): the size of the row
/// packets' uniform object table (`FLAT_OBJECTS` in shaders/shared/flat.wgsl).
pub const FLAT_OBJECTS: usize = FLAT_MAX_ANALYTIC + FLAT_MAX_MESHES;

/// Meshes of the flat table under one group box: where a scene has more meshes than
/// [`FLAT_GROUPED_MESHES`], the row walks test a group's box first and its meshes' boxes
/// only where some ray of the row enters it (`FLAT_GROUP` in shaders/shared/flat.wgsl).
pub const FLAT_GROUP: usize = 8;

/// Group boxes of meshes ([`FlatTable::groups`] holds them first).
pub const FLAT_MESH_GROUPS: usize = FLAT_MAX_MESHES / FLAT_GROUP;

/// Group boxes in all ([`FlatTable::groups`]): [`FLAT_MESH_GROUPS`] of meshes, then those
/// of analytic objects.
pub const FLAT_GROUPS: usize = FLAT_MESH_GROUPS + FLAT_MAX_ANALYTIC / FLAT_GROUP;

/// Meshes (or analytic objects) a flat scene has at most for its walks to test every
/// one's box: with more, they test group boxes first (`Features::flat_grouped`,
/// `Features::flat_analytic_grouped`). Measured on Mesa 22.3 (docs/
/// performance.md, twelfth stop): 64 instances 1.17x faster with the groups, 25 0.98x,
/// and example.toml (3 analytic objects, one mesh) 0.88x with groups of both kinds.
pub const FLAT_GROUPED_MESHES: usize = 32;

// The flat walks find the entries a word of 32 at a time, and advance to a second word
// only where the table is grouped (shaders/shared/flat.wgsl): so grouped must mean more
// than one word.
const _: () = assert!(FLAT_GROUPED_MESHES == u32::BITS as usize);

/// The box of a group of the flat table's entries: the union of `boxes`, unbounded
/// where one of them is. A ray that enters some entry's box before `t_max` enters it
/// before `t_max` too, in floating point as well: each slab distance is monotonic in
/// the box's corner, so the group's interval holds the entry's.
pub fn group_box(boxes: &[FlatBox]) -> FlatBox {
    let mut g = FlatBox {
        lo: [f32::INFINITY, f32::INFINITY, f32::INFINITY, 0.0],
        hi: [f32::NEG_INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY, 0.0],
    };
    for b in boxes {
        for a in 0..3 {
            g.lo[a] = g.lo[a].min(b.lo[a]);
            g.hi[a] = g.hi[a].max(b.hi[a]);
        }
        if b.lo[3] != 0.0 {
            g.lo[3] = 1.0;
        }
    }
    g
}

/// The group boxes of a table's meshes and analytic objects (their boxes, each in
/// order): one for each [`FLAT_GROUP`] of meshes from 0, one for each of analytic objects
/// from [`FLAT_MESH_GROUPS`], [`FLAT_GROUPS`] in all (the others zero: no walk tests
/// them).
pub fn group_boxes(meshes: &[FlatBox], analytic: &[FlatBox]) -> Vec<FlatBox> {
    let mut groups = vec![FlatBox::default(); FLAT_GROUPS];
    for (g, chunk) in meshes.chunks(FLAT_GROUP).enumerate() {
        groups[g] = group_box(chunk);
    }
    for (g, chunk) in analytic.chunks(FLAT_GROUP).enumerate() {
        groups[FLAT_MESH_GROUPS + g] = group_box(chunk);
    }
    groups
}

/// Whether a scene with these objects may be listed in the flat table.
pub fn fits(objects: &[Object]) -> bool {
    let analytic = objects.iter().filter(|o| o.kind != OBJECT_MESH).count();
    !objects.is_empty()
        && objects.len() <= FLAT_OBJECTS
        && analytic <= FLAT_MAX_ANALYTIC
        && objects.len() - analytic <= FLAT_MAX_MESHES
}

/// The flat table's box of an object whose world box is `bounds` (`None`: unbounded),
/// grown a little so that no ray that reaches the object in its own space is culled by
/// the rounding of the world-space test.
pub fn flat_box(bounds: Option<Aabb>) -> FlatBox {
    let Some(b) = bounds else {
        return FlatBox {
            lo: [0.0, 0.0, 0.0, 1.0],
            hi: [0.0; 4],
        };
    };
    let pad = 1e-4 * (b.max - b.min).max_element() + 1e-5 * b.min.abs().max(b.max.abs()).max_element();
    let (lo, hi) = (b.min - pad, b.max + pad);
    FlatBox {
        lo: [lo.x, lo.y, lo.z, 0.0],
        hi: [hi.x, hi.y, hi.z, 0.0],
    }
}

/// Append the packed BVH `packed` (its root first, references relative to it) to `all`,
/// its interior references moved by where it lands; returns its root there.
pub fn append_packed(all: &mut Vec<PackedNode>, packed: Vec<PackedNode>) -> u32 {
    let base = all.len() as u32;
    all.extend(packed.into_iter().map(|mut n| {
        for r in &mut n.bounds_b_children[2..] {
            if *r & PACKED_LEAF == 0 {
                *r += base;
            }
        }
        n
    }));
    base
}

/// A scene's flat table ([`table`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlatTable {
    /// The entries: analytic objects, then meshes.
    pub objects: Vec<Object>,
    /// Each entry's world box ([`flat_box`]).
    pub boxes: Vec<FlatBox>,
    /// Analytic entries at the start.
    pub analytic: u32,
    /// The group boxes of the meshes and analytic objects ([`group_boxes`]).
    pub groups: Vec<FlatBox>,
}

/// The table of `objects` (as placed in the object buffer, each with its world box in
/// `bounds`): the analytic objects in their order, then the meshes in theirs. An
/// analytic entry keeps its object's fields, with `root` the object's index; a mesh
/// entry has `root` its packed root (`packed_roots[index]`) and `flags` the object's
/// index. `None` when the objects do not [`fits`] or a mesh has no packed BVH.
pub fn table(objects: &[Object], bounds: &[Option<Aabb>], packed_roots: &[u32]) -> Option<FlatTable> {
    if !fits(objects) {
        return None;
    }
    let mut t = FlatTable::default();
    for (i, o) in objects.iter().enumerate() {
        if o.kind != OBJECT_MESH {
            t.objects.push(Object { root: i as u32, ..*o });
            t.boxes.push(flat_box(bounds[i]));
        }
    }
    t.analytic = t.objects.len() as u32;
    for (i, o) in objects.iter().enumerate() {
        if o.kind == OBJECT_MESH {
            let root = packed_roots[i];
            if root == PACKED_NONE {
                return None;
            }
            t.objects.push(Object {
                root,
                flags: i as u32,
                ..*o
            });
            t.boxes.push(flat_box(bounds[i]));
        }
    }
    let (analytic, meshes) = t.boxes.split_at(t.analytic as usize);
    t.groups = group_boxes(meshes, analytic);
    Some(t)
}

/// The packed BVHs of a scene's meshes and its flat table.
pub struct PackedMeshes {
    /// Every packed BVH, the world mesh's first.
    pub nodes: Vec<PackedNode>,
    /// The world mesh's packed root (0 where there is one).
    pub world_root: u32,
    /// The flat table ([`table`]), empty where the scene is not flat.
    pub table: FlatTable,
}

/// Pack the meshes of `buffers` (its nodes and objects placed): the world mesh's BVH
/// (`world`, of the BVHs whose nodes are `ranges`) when its coordinates fit half floats,
/// and in a scene with instances that fits the flat table every instanced mesh's too
/// (`object_blas`: each object's BVH); then the flat table (`bounds`: each object's
/// world box).
pub fn pack_meshes(
    buffers: &SceneBuffers,
    ranges: &[std::ops::Range<usize>],
    world: Option<usize>,
    object_blas: &[Option<usize>],
    bounds: &[Option<Aabb>],
) -> PackedMeshes {
    let pack = |b: usize| {
        let range = ranges[b].clone();
        let bounds = crate::bvh::node_box(&buffers.nodes[range.start]);
        let extent = bounds.min.abs().max(bounds.max.abs()).max_element();
        (extent <= 60000.0)
            .then(|| crate::bvh::packed::pack(&buffers.nodes, range))
            .flatten()
    };
    let mut root_of = vec![PACKED_NONE; ranges.len()];
    let mut nodes = Vec::new();
    let mut world_root = 0;
    if let Some(packed) = world.and_then(pack) {
        world_root = append_packed(&mut nodes, packed);
        root_of[world.expect("packed")] = world_root;
    }
    if buffers.instances > 0 && fits(&buffers.objects) {
        for &b in object_blas.iter().flatten() {
            if root_of[b] == PACKED_NONE {
                if let Some(packed) = pack(b) {
                    root_of[b] = append_packed(&mut nodes, packed);
                }
            }
        }
    }
    let roots: Vec<u32> = object_blas
        .iter()
        .map(|b| b.map_or(PACKED_NONE, |b| root_of[b]))
        .collect();
    PackedMeshes {
        nodes,
        world_root,
        table: table(&buffers.objects, bounds, &roots).unwrap_or_default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::OBJECT_SPHERE;
    use glam::Vec3;

    fn node(refs: [u32; 2]) -> PackedNode {
        PackedNode {
            bounds_a: [0; 4],
            bounds_b_children: [0, 0, refs[0], refs[1]],
        }
    }

    #[test]
    fn appended_bvhs_keep_leaves_and_move_interior_references() {
        let mut all = vec![node([1, PACKED_LEAF | 3])];
        let leaf = PACKED_LEAF | 2 << 27 | 7;
        let root = append_packed(&mut all, vec![node([1, leaf]), node([leaf, PACKED_NONE])]);
        assert_eq!(root, 1);
        assert_eq!(all[1].bounds_b_children[2..], [2, leaf]);
        assert_eq!(all[2].bounds_b_children[2..], [leaf, PACKED_NONE]);
        assert_eq!(all[0].bounds_b_children[2..], [1, PACKED_LEAF | 3]);
    }

    #[test]
    fn the_table_lists_analytic_objects_then_meshes_with_their_indices() {
        let mesh = |material| Object {
            kind: OBJECT_MESH,
            material,
            root: 99,
            ..Default::default()
        };
        let sphere = Object {
            kind: OBJECT_SPHERE,
            flags: 1,
            ..Default::default()
        };
        let objects = [mesh(5), sphere, mesh(6), sphere];
        let unit = |x: f32| {
            Some(Aabb {
                min: Vec3::splat(x),
                max: Vec3::splat(x + 1.0),
            })
        };
        let bounds = [unit(0.0), unit(1.0), unit(2.0), None];
        let t = table(&objects, &bounds, &[0, PACKED_NONE, 40, PACKED_NONE]).unwrap();
        let o = &t.objects;
        assert_eq!(t.analytic, 2);
        assert_eq!((o[0].root, o[0].flags, o[1].root), (1, 1, 3));
        assert_eq!((o[2].root, o[2].flags, o[2].material), (0, 0, 5));
        assert_eq!((o[3].root, o[3].flags, o[3].material), (40, 2, 6));
        // Each entry's box is its object's, a little larger; unbounded ones are marked.
        let b = t.boxes.iter().map(|b| (b.lo, b.hi)).collect::<Vec<_>>();
        assert!(b[0].0[0] < 1.0 && b[0].0[0] > 0.999 && b[0].1[0] > 2.0 && b[0].1[0] < 2.001);
        assert_eq!((b[0].0[3], b[1].0[3]), (0.0, 1.0));
        assert!(b[2].0[0] < 0.0 && b[3].0[0] < 2.0 && b[3].1[0] > 3.0);
        let no_bounds = [None; 4];
        assert!(table(&objects, &no_bounds, &[0, PACKED_NONE, PACKED_NONE, PACKED_NONE]).is_none());
        let many = vec![sphere; FLAT_MAX_ANALYTIC + 1];
        assert!(table(&many, &vec![None; many.len()], &vec![PACKED_NONE; many.len()]).is_none());
        let meshes = vec![mesh(1); FLAT_MAX_MESHES + 1];
        let roots = vec![0; meshes.len()];
        assert!(table(&meshes, &vec![None; meshes.len()], &roots).is_none());
        assert!(table(&meshes[1..], &vec![None; meshes.len() - 1], &roots[1..]).is_some());
        assert!(table(&[], &[], &[]).is_none());
    }

    #[test]
    fn group_boxes_hold_their_meshes_boxes() {
        let boxes: Vec<FlatBox> = (0..20)
            .map(|i| {
                let c = Vec3::new(i as f32 * 1.5 - 9.0, (i % 3) as f32, -(i as f32) * 0.25);
                flat_box(Some(Aabb {
                    min: c - 0.3,
                    max: c + Vec3::splat(0.2 + i as f32 * 0.01),
                }))
            })
            .collect();
        // The first 20 as meshes, the last 11 as analytic objects.
        let groups = group_boxes(&boxes, &boxes[9..]);
        assert_eq!(groups.len(), FLAT_GROUPS);
        for (i, b) in boxes.iter().enumerate() {
            let g = &groups[i / FLAT_GROUP];
            for a in 0..3 {
                assert!(g.lo[a] <= b.lo[a] && g.hi[a] >= b.hi[a], "mesh {i}, axis {a}");
            }
        }
        for (i, b) in boxes[9..].iter().enumerate() {
            let g = &groups[FLAT_MESH_GROUPS + i / FLAT_GROUP];
            for a in 0..3 {
                assert!(g.lo[a] <= b.lo[a] && g.hi[a] >= b.hi[a], "analytic {i}, axis {a}");
            }
        }
        // Each group is the tightest box around its entries: a corner of it is one of theirs.
        assert_eq!(groups[2].lo[0], boxes[16].lo[0]);
        assert_eq!(groups[2].hi[0], boxes[19].hi[0]);
        assert_eq!(groups[3], FlatBox::default(), "no meshes past the 20th");
        assert_eq!(groups[FLAT_MESH_GROUPS + 1].lo[0], boxes[17].lo[0]);
        assert_eq!(groups[FLAT_MESH_GROUPS + 1].hi[0], boxes[19].hi[0]);
        assert_eq!(groups[FLAT_MESH_GROUPS + 2], FlatBox::default(), "11 analytic: 2 groups");
        let unbounded = group_box(&[boxes[0], flat_box(None)]);
        assert_eq!(unbounded.lo[3], 1.0, "a group with an unbounded entry is unbounded");
    }
}
