//! Traversal of the two-level BVH. Twin of `shaders/shared/bvh.wgsl`.

use super::SceneView;
use super::intersect::*;
use crate::types::{NO_MATERIAL, OBJECT_MESH};
use glam::Vec3;
use glam::Vec4Swizzles as _;

/// Deep enough for a top-level BVH of depth 24 above a bottom-level BVH of depth 40.
pub const STACK_SIZE: usize = 64;

/// What a traversal found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trace {
    /// Closest-hit rays: the nearest hit.
    pub hit: Hit,
    /// Shadow rays: the product of the transparencies of every surface crossed.
    pub transmittance: f32,
}

impl Trace {
    /// Take a crossing `hit` (before the nearest so far) of a surface of `material`: a
    /// closest-hit ray keeps it as its nearest hit; a shadow ray multiplies in the
    /// surface's transparency (or is blocked at once when nothing in the scene is
    /// transparent) and returns true once fully blocked. Twin of `cross_surface`.
    pub(super) fn cross(&mut self, scene: &SceneView, shadow: bool, material: u32, hit: Hit) -> bool {
        if !shadow {
            self.hit = hit;
            return false;
        }
        if !scene.features.transparent_shadows {
            self.transmittance = 0.0;
            return true;
        }
        self.transmittance *= scene.materials[material as usize].transparency;
        self.transmittance == 0.0
    }
}

/// Test triangle `k` of `object` along `ray` (set up in object space, and whether it is
/// a shadow ray); `material` overrides the triangle's own unless it is
/// `NO_MATERIAL`. Returns true when a shadow ray is fully blocked.
#[inline(always)]
pub(super) fn visit_triangle(
    scene: &SceneView,
    k: u32,
    object: u32,
    material: u32,
    ray: (&TriangleRay, bool),
    result: &mut Trace,
) -> bool {
    let (tr, shadow) = ray;
    let tri = &scene.triangles[k as usize];
    let r = tr.intersect(tri, result.hit.t);
    if r.x == T_INF {
        return false;
    }
    let m = if material != NO_MATERIAL {
        material
    } else {
        tri.material
    };
    let hit = Hit {
        t: r.x,
        u: r.y,
        v: r.z,
        object,
        prim: k,
        part: PART_SURFACE,
    };
    result.cross(scene, shadow, m, hit)
}

/// Test an analytic object; returns true when a shadow ray is fully blocked.
pub(super) fn visit_analytic(
    scene: &SceneView,
    index: u32,
    origin: Vec3,
    dir: Vec3,
    shadow: bool,
    result: &mut Trace,
) -> bool {
    let obj = &scene.objects[index as usize];
    let c = analytic_crossings(
        obj.kind,
        obj.flags,
        to_object_point(obj, origin),
        to_object_vector(obj, dir),
    );
    for i in 0..4 {
        let t = c.t[i];
        if t > 0.0 && t < result.hit.t {
            let hit = Hit {
                t,
                u: 0.0,
                v: 0.0,
                object: index,
                prim: NO_HIT,
                part: c.part[i],
            };
            if result.cross(scene, shadow, obj.material, hit) {
                return true;
            }
        }
    }
    false
}

/// Whether a ray that enters both children's boxes, at `t_left` and `t_right`, enters
/// the left one first: closest-hit rays take the nearer, shadow rays the farther (what
/// blocks a shadow ray lies away from the surface it leaves more often than next to it).
/// Twin of `enter_left_first` in `shaders/shared/bvh.wgsl`.
#[inline]
fn enter_left_first(t_left: f32, t_right: f32, shadow: bool) -> bool {
    (t_left <= t_right) != shadow
}

/// Trace a ray for t in (0, t_max): the nearest hit, or for shadow rays the
/// transmittance (stopping at the first opaque surface).
pub fn traverse(scene: &SceneView, origin: Vec3, dir: Vec3, t_max: f32, shadow: bool) -> Trace {
    let p = scene.params;
    let mut result = Trace {
        hit: no_hit(t_max),
        transmittance: 1.0,
    };
    for i in p.unbounded_first..p.unbounded_first + p.unbounded_count {
        if visit_analytic(scene, i, origin, dir, shadow, &mut result) {
            return result;
        }
    }
    if p.tlas_size == 0 {
        return result;
    }
    let nodes = scene.nodes;
    let mut o = origin;
    let mut d = dir;
    let mut inv_d = safe_inverse(dir);
    let mut tri_ray = TriangleRay::new(o, d);
    let root = &nodes[0];
    if box_entry(
        root.aabb_min.into(),
        root.aabb_max.into(),
        o,
        inv_d,
        result.hit.t,
    ) == T_INF
    {
        return result;
    }
    let mut stack = [0u32; STACK_SIZE];
    let mut sp = 0usize;
    let mut blas_sp = usize::MAX;
    let mut instance = 0u32;
    let mut instance_material = NO_MATERIAL;
    let mut index = 0u32;
    loop {
        let node = &nodes[index as usize];
        if node.prim_count == 0 {
            let l = node.left_first;
            let left = &nodes[l as usize];
            let right = &nodes[l as usize + 1];
            let tl = box_entry(
                left.aabb_min.into(),
                left.aabb_max.into(),
                o,
                inv_d,
                result.hit.t,
            );
            let tr = box_entry(
                right.aabb_min.into(),
                right.aabb_max.into(),
                o,
                inv_d,
                result.hit.t,
            );
            if tl != T_INF || tr != T_INF {
                // The child the ray enters alone, or the one `enter_left_first` picks.
                let left_first = if tl != T_INF && tr != T_INF {
                    enter_left_first(tl, tr, shadow)
                } else {
                    tl <= tr
                };
                if left_first {
                    index = l;
                    if tr != T_INF {
                        stack[sp] = l + 1;
                        sp += 1;
                    }
                } else {
                    index = l + 1;
                    if tl != T_INF {
                        stack[sp] = l;
                        sp += 1;
                    }
                }
                continue;
            }
        } else if blas_sp != usize::MAX {
            for k in node.left_first..node.left_first + node.prim_count {
                let ray = (&tri_ray, shadow);
                if visit_triangle(scene, k, instance, instance_material, ray, &mut result) {
                    return result;
                }
            }
        } else {
            let k = node.left_first;
            let obj = &scene.objects[k as usize];
            if obj.kind == OBJECT_MESH {
                o = to_object_point(obj, origin);
                d = to_object_vector(obj, dir);
                inv_d = safe_inverse(d);
                tri_ray = TriangleRay::new(o, d);
                instance = k;
                instance_material = obj.material;
                blas_sp = sp;
                index = obj.root;
                continue;
            }
            if visit_analytic(scene, k, origin, dir, shadow, &mut result) {
                return result;
            }
        }
        if sp == blas_sp {
            o = origin;
            d = dir;
            inv_d = safe_inverse(dir);
            tri_ray = TriangleRay::new(o, d);
            blas_sp = usize::MAX;
        }
        if sp == 0 {
            break;
        }
        sp -= 1;
        index = stack[sp];
    }
    result
}

/// [`traverse`] without any BVH: every primitive of every object is tested (for tests
/// and the report's brute-force comparison). Same results, same transmittance rules.
pub fn traverse_brute_force(
    scene: &SceneView,
    origin: Vec3,
    dir: Vec3,
    t_max: f32,
    shadow: bool,
) -> Trace {
    let mut result = Trace {
        hit: no_hit(t_max),
        transmittance: 1.0,
    };
    for (k, obj) in scene.objects.iter().enumerate() {
        if obj.kind != OBJECT_MESH {
            if visit_analytic(scene, k as u32, origin, dir, shadow, &mut result) {
                return result;
            }
            continue;
        }
        let o = to_object_point(obj, origin);
        let d = to_object_vector(obj, dir);
        let ray = (&TriangleRay::new(o, d), shadow);
        let [first, end] = scene.mesh_ranges[k];
        for t in first..end {
            if visit_triangle(scene, t, k as u32, obj.material, ray, &mut result) {
                return result;
            }
        }
    }
    result
}

/// The range of triangles `[first, end)` under a bottom-level root (a mesh's triangles
/// are stored contiguously).
pub fn mesh_range(nodes: &[crate::types::BvhNode], root: u32) -> [u32; 2] {
    let mut range = [u32::MAX, 0];
    let mut stack = vec![root];
    while let Some(i) = stack.pop() {
        let n = &nodes[i as usize];
        if n.is_leaf() {
            range[0] = range[0].min(n.left_first);
            range[1] = range[1].max(n.left_first + n.prim_count);
        } else {
            stack.push(n.left_first);
            stack.push(n.left_first + 1);
        }
    }
    if range[0] > range[1] { [0, 0] } else { range }
}

/// A packed node with its half-precision boxes widened to f32 (exactly: every f16 is an
/// f32), so that the CPU does not convert on every visit: per axis the left and right
/// children's min and max as one SIMD vector `(lo_left, lo_right, hi_left, hi_right)`.
/// Same boxes, same references.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DecodedNode {
    /// Per axis: (lo left, lo right, hi left, hi right).
    pub slabs: [glam::Vec4; 3],
    /// Child references, as in `PackedNode`.
    pub children: [u32; 2],
}

/// Widen every packed node.
pub fn decode_packed(nodes: &[crate::types::PackedNode]) -> Vec<DecodedNode> {
    nodes
        .iter()
        .map(|n| {
            let [(llo, lhi), (rlo, rhi)] = crate::bvh::packed::unpack_boxes(n);
            DecodedNode {
                slabs: [0, 1, 2].map(|k| glam::Vec4::new(llo[k], rlo[k], lhi[k], rhi[k])),
                children: [n.bounds_b_children[2], n.bounds_b_children[3]],
            }
        })
        .collect()
}

/// Intersect a packed leaf reference's triangles; returns true when a shadow ray is
/// fully blocked.
fn visit_packed_leaf(
    scene: &SceneView,
    leaf: u32,
    material: u32,
    ray: (&TriangleRay, bool),
    result: &mut Trace,
) -> bool {
    let first = leaf & 0x07ff_ffff;
    let count = (leaf >> 27) & 15;
    for k in first..first + count {
        if visit_triangle(scene, k, 0, material, ray, result) {
            return true;
        }
    }
    false
}

/// [`traverse`] for a scene that is one mesh in world space, over its packed BVH: the
/// twin of `traverse_packed` in `shaders/shared/bvh.wgsl`. The shader also drops postponed
/// children whose boxes start behind the nearest hit before loading them; here loading and
/// rejecting them is faster, with the same result.
pub fn traverse_packed(
    scene: &SceneView,
    origin: Vec3,
    dir: Vec3,
    t_max: f32,
    shadow: bool,
) -> Trace {
    let mut stack = [0u32; STACK_SIZE];
    let mesh = (scene.params.packed_root, NO_MATERIAL);
    traverse_packed_with(scene, mesh, origin, dir, t_max, shadow, &mut stack)
}

/// [`traverse_packed`] of the mesh whose packed root and instance material (or
/// [`NO_MATERIAL`]) are `mesh`, the ray in that mesh's space.
fn traverse_packed_with(
    scene: &SceneView,
    mesh: (u32, u32),
    origin: Vec3,
    dir: Vec3,
    t_max: f32,
    shadow: bool,
    stack: &mut [u32; STACK_SIZE],
) -> Trace {
    use crate::types::{PACKED_LEAF, PACKED_NONE};
    let mut result = Trace {
        hit: no_hit(t_max),
        transmittance: 1.0,
    };
    let inv_d = safe_inverse(dir);
    let tri_ray = TriangleRay::new(origin, dir);
    let o = [0, 1, 2].map(|k| glam::Vec4::splat(origin[k]));
    let inv = [0, 1, 2].map(|k| glam::Vec4::splat(inv_d[k]));
    let mut sp = 0usize;
    let mut current = mesh.0;
    let nodes = scene.decoded_nodes();
    loop {
        // Descend until this ray holds a leaf (on the GPU, lanes then test leaves together).
        while current & PACKED_LEAF == 0 {
            let n = &nodes[current as usize];
            // Lanes 0 and 1: the left and right child (as .x and .y in the shader).
            let mut near = glam::Vec4::ZERO;
            let mut far = glam::Vec4::splat(result.hit.t);
            for axis in 0..3 {
                let t = (n.slabs[axis] - o[axis]) * inv[axis];
                let swapped = t.zwxy();
                near = near.max(t.min(swapped));
                far = far.min(t.max(swapped));
            }
            let children = n.children;
            let hit = [
                near.x <= far.x && children[0] != PACKED_NONE,
                near.y <= far.y && children[1] != PACKED_NONE,
            ];
            if hit[0] && hit[1] {
                let left_first = enter_left_first(near.x, near.y, shadow);
                let (first, second) = if left_first {
                    (children[0], children[1])
                } else {
                    (children[1], children[0])
                };
                current = first;
                stack[sp] = second;
                sp += 1;
            } else if hit[0] || hit[1] {
                current = if hit[0] { children[0] } else { children[1] };
            } else if sp == 0 {
                current = PACKED_NONE;
            } else {
                sp -= 1;
                current = stack[sp];
            }
        }
        if current == PACKED_NONE {
            break;
        }
        if visit_packed_leaf(scene, current, mesh.1, (&tri_ray, shadow), &mut result) {
            return result;
        }
        if sp == 0 {
            break;
        }
        sp -= 1;
        current = stack[sp];
    }
    result
}

/// Whether a ray enters a flat table entry's box (`SceneBuffers::flat_boxes`) before
/// `t_max`; every ray enters an unbounded one. Twin of `enters_flat` in
/// `shaders/shared/rows.wgsl`.
fn enters_flat(b: &crate::types::FlatBox, origin: Vec3, inv_d: Vec3, t_max: f32) -> bool {
    let (lo, hi) = (Vec3::from_slice(&b.lo[..3]), Vec3::from_slice(&b.hi[..3]));
    b.lo[3] != 0.0 || box_entry(lo, hi, origin, inv_d, t_max) != T_INF
}

/// [`traverse`] for a flat scene (`Features::flat`: few objects, listed in
/// `SceneBuffers::flat_objects`): every analytic object in the table's order whose box
/// the ray enters, then each mesh's packed BVH (the ray in the mesh's space) whose box
/// it enters before the nearest hit so far, joined as [`join_flat`] says. Twin of the
/// row packets' `traverse_flat1` and `traverse_flat4` in `shaders/shared/flat.wgsl`
/// (which test an entry when some ray of the row enters its box: the same hits).
pub fn traverse_flat(
    scene: &SceneView,
    origin: Vec3,
    dir: Vec3,
    t_max: f32,
    shadow: bool,
) -> Trace {
    let p = scene.params;
    let mut result = Trace {
        hit: no_hit(t_max),
        transmittance: 1.0,
    };
    let (analytic, meshes) = scene.flat_objects.split_at(p.flat_analytic as usize);
    let (analytic_boxes, mesh_boxes) = scene.flat_boxes.split_at(analytic.len());
    let inv_d = safe_inverse(dir);
    for (obj, b) in analytic.iter().zip(analytic_boxes) {
        if !enters_flat(b, origin, inv_d, result.hit.t) {
            continue;
        }
        if visit_analytic(scene, obj.root, origin, dir, shadow, &mut result) {
            return result;
        }
    }
    if !scene.features.packed_nodes {
        return result;
    }
    let mut stack = [0u32; STACK_SIZE];
    if !scene.features.flat_instances {
        // The world mesh alone, in world space.
        let w = &meshes[0];
        let m = traverse_packed_with(
            scene,
            (w.root, NO_MATERIAL),
            origin,
            dir,
            result.hit.t,
            shadow,
            &mut stack,
        );
        return join_flat(result, m, w.flags);
    }
    for (obj, b) in meshes[..p.flat_meshes as usize].iter().zip(mesh_boxes) {
        if !enters_flat(b, origin, inv_d, result.hit.t) {
            continue;
        }
        let (o, d) = (to_object_point(obj, origin), to_object_vector(obj, dir));
        let mesh = (obj.root, obj.material);
        let m = traverse_packed_with(scene, mesh, o, d, result.hit.t, shadow, &mut stack);
        result = join_flat(result, m, obj.flags);
        if shadow && result.transmittance == 0.0 {
            return result;
        }
    }
    result
}

/// The trace `a` joined with a mesh's `mesh` (traced up to `a`'s hit): the mesh's hit
/// where it found one (as a hit of object `object`), the product of both transmittances.
/// Twin of `join_flat`.
fn join_flat(a: Trace, mesh: Trace, object: u32) -> Trace {
    let mut r = a;
    if mesh.hit.prim != NO_HIT {
        r.hit = mesh.hit;
        r.hit.object = object;
    }
    r.transmittance = a.transmittance * mesh.transmittance;
    r
}
