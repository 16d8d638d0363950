//! Packets of four rays: the CPU's form of the row packets (`traverse_packet4` in
//! `shaders/shared/rows.wgsl`), over the packed BVH of a one-mesh scene
//! ([`traverse_packet4`]) and over the two-level BVH of every other scene
//! ([`traverse4`]). The four rays walk the BVH together, one node at a time, their slab
//! tests in the four lanes of one SSE vector; a child is entered when any of the rays
//! that reached the node enters its box before that ray's nearest hit, and where several
//! enter both children, in the order most of them prefer. Unlike the shader, each child
//! carries the mask of the rays that entered it, so that a leaf's triangles are tested
//! only against those (side by side where the rays share a frame, [`SharedFrame`]).
//! Each ray finds the hit it finds alone ([`super::bvh::traverse_packed`],
//! [`super::bvh::traverse`]), bit for bit, but for ties: of two hits at exactly the same
//! t the first tested wins, and a packet may test them in another order (as may a shadow
//! ray's product of several transparencies).

use super::SceneView;
use super::bvh::{STACK_SIZE, Trace, visit_analytic, visit_triangle};
use super::intersect::{
    BOX_EXIT_SCALE, Hit, PART_SURFACE, TriangleRay, no_hit, safe_inverse, to_object_point,
    to_object_vector,
};
use crate::types::{BvhNode, NO_MATERIAL, OBJECT_MESH, PACKED_LEAF, PACKED_NONE, Triangle};
use glam::{Vec3, Vec4};

/// Four rays for [`traverse_packet4`]: a ray that does not exist has `live` false.
#[derive(Clone, Copy, Debug)]
pub struct Rays4 {
    /// Origins.
    pub origin: [Vec3; 4],
    /// Directions.
    pub dir: [Vec3; 4],
    /// Each ray's far end.
    pub t_max: [f32; 4],
    /// Which rays are traced.
    pub live: [bool; 4],
}

/// The lanes of `v` that compare true, as bits 0 to 3.
#[inline(always)]
fn bits(v: glam::BVec4A) -> u32 {
    v.bitmask()
}

/// The lanes that are `live`, as bits 0 to 3 (the inverse of [`live_of`]).
#[inline(always)]
fn live_mask(live: [bool; 4]) -> u32 {
    live.iter().enumerate().fold(0, |m, (i, &l)| m | (l as u32) << i)
}

/// Whether a node's left child goes first where the rays in `both` enter both children
/// at `near_left` and `near_right`: when at least half of them prefer it
/// (`enter_left_first`; `flip` is 0xf for shadow rays, which prefer the farther child).
#[inline(always)]
fn vote_left_first(near_left: Vec4, near_right: Vec4, both: u32, flip: u32) -> bool {
    let left = (bits(near_left.cmple(near_right)) ^ flip) & both;
    2 * left.count_ones() >= both.count_ones()
}

/// One coordinate of the four rays, lane by lane.
#[inline(always)]
fn lanes(v: &[Vec3; 4], axis: usize) -> Vec4 {
    Vec4::new(v[0][axis], v[1][axis], v[2][axis], v[3][axis])
}

/// [`super::bvh::traverse_packed`] for four rays at once, in the space of the mesh whose
/// packed root and instance material (or `NO_MATERIAL`) are `mesh`.
pub fn traverse_packet4(
    scene: &SceneView,
    mesh: (u32, u32),
    rays: &Rays4,
    shadow: bool,
) -> [Trace; 4] {
    let mut result = rays.t_max.map(|t| Trace {
        hit: no_hit(t),
        transmittance: 1.0,
    });
    let inv_d = rays.dir.map(safe_inverse);
    let tri_rays: [TriangleRay; 4] =
        std::array::from_fn(|i| TriangleRay::new(rays.origin[i], rays.dir[i]));
    let o = [0, 1, 2].map(|k| lanes(&rays.origin, k));
    let inv = [0, 1, 2].map(|k| lanes(&inv_d, k));
    let shared = SharedFrame::new(&tri_rays, rays.live);
    let mut t = Vec4::from_array(rays.t_max);
    let mut alive = live_mask(rays.live);
    // Shadow rays take the farther child first (`enter_left_first`): their votes flip.
    let flip = if shadow { 0xf } else { 0 };
    let nodes = scene.decoded_nodes();
    let mut stack = [(0u32, 0u32); STACK_SIZE];
    let mut sp = 0usize;
    let mut current = mesh.0;
    let mut mask = alive;
    'walk: loop {
        while current & PACKED_LEAF == 0 {
            let n = &nodes[current as usize];
            let mut near = [Vec4::ZERO; 2];
            let mut far = [t; 2];
            for axis in 0..3 {
                let s = n.slabs[axis];
                for (c, (lo, hi)) in [(s.x, s.z), (s.y, s.w)].into_iter().enumerate() {
                    let a = (Vec4::splat(lo) - o[axis]) * inv[axis];
                    let b = (Vec4::splat(hi) - o[axis]) * inv[axis];
                    near[c] = near[c].max(a.min(b));
                    far[c] = far[c].min(a.max(b));
                }
            }
            let children = n.children;
            let hit = [0, 1].map(|c| {
                let m = bits(near[c].cmple(far[c])) & mask;
                if children[c] == PACKED_NONE { 0 } else { m }
            });
            if hit[0] != 0 && hit[1] != 0 {
                let left_first = vote_left_first(near[0], near[1], hit[0] & hit[1], flip);
                let (first, second) = if left_first { (0, 1) } else { (1, 0) };
                stack[sp] = (children[second], hit[second]);
                sp += 1;
                current = children[first];
                mask = hit[first];
            } else if hit[0] != 0 || hit[1] != 0 {
                let c = if hit[0] != 0 { 0 } else { 1 };
                current = children[c];
                mask = hit[c];
            } else if !pop(&stack, &mut sp, alive, &mut current, &mut mask) {
                break 'walk;
            }
        }
        if current == PACKED_NONE {
            break;
        }
        let first = current & 0x07ff_ffff;
        let count = (current >> 27) & 15;
        let leaf = Leaf {
            triangles: first..first + count,
            object: 0,
            material: mesh.1,
            mask,
        };
        let lanes = Lanes {
            tri: &tri_rays,
            shared: &shared,
            t: &mut t,
            alive: &mut alive,
        };
        test_leaf(scene, &leaf, lanes, shadow, &mut result);
        if alive == 0 || !pop(&stack, &mut sp, alive, &mut current, &mut mask) {
            break;
        }
    }
    result
}

/// A leaf's triangles, the instance they belong to (its object index and material, or
/// `NO_MATERIAL`), and the rays that entered it.
struct Leaf {
    triangles: std::ops::Range<u32>,
    object: u32,
    material: u32,
    mask: u32,
}

/// What a leaf test reads and updates of the four rays: their set-ups, their nearest
/// hits so far (lane by lane) and which of them are still traced.
struct Lanes<'a> {
    tri: &'a [TriangleRay; 4],
    shared: &'a Option<SharedFrame>,
    t: &'a mut Vec4,
    alive: &'a mut u32,
}

/// Test the triangles of `leaf` against its live rays: side by side where they share a
/// frame and more than one is left, else ray by ray ([`visit_triangle`]).
#[inline(always)]
fn test_leaf(scene: &SceneView, leaf: &Leaf, lanes: Lanes, shadow: bool, result: &mut [Trace; 4]) {
    for k in leaf.triangles.clone() {
        let m = leaf.mask & *lanes.alive;
        if m.count_ones() > 1
            && let Some(shared) = lanes.shared
        {
            let tri = &scene.triangles[k as usize];
            let (mut hits, h) = shared.intersect(tri, *lanes.t);
            hits &= m;
            while hits != 0 {
                let i = hits.trailing_zeros() as usize;
                hits &= hits - 1;
                let material = if leaf.material != NO_MATERIAL {
                    leaf.material
                } else {
                    tri.material
                };
                let hit = Hit {
                    t: h[0][i],
                    u: h[1][i],
                    v: h[2][i],
                    object: leaf.object,
                    prim: k,
                    part: PART_SURFACE,
                };
                if result[i].cross(scene, shadow, material, hit) {
                    *lanes.alive &= !(1 << i);
                }
                lanes.t[i] = result[i].hit.t;
            }
            continue;
        }
        let mut m = m;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let ray = (&lanes.tri[i], shadow);
            if visit_triangle(scene, k, leaf.object, leaf.material, ray, &mut result[i]) {
                *lanes.alive &= !(1 << i);
            }
            lanes.t[i] = result[i].hit.t;
        }
    }
}

/// Take the next postponed child that a live ray entered; false once there is none.
#[inline(always)]
fn pop(
    stack: &[(u32, u32)],
    sp: &mut usize,
    alive: u32,
    current: &mut u32,
    mask: &mut u32,
) -> bool {
    while *sp > 0 {
        *sp -= 1;
        let (node, m) = stack[*sp];
        if m & alive != 0 {
            *current = node;
            *mask = m & alive;
            return true;
        }
    }
    false
}

/// Four rays' set-up for the watertight test ([`TriangleRay`]) where all of them share
/// one frame (dominant axis and winding), as the rays of a packet mostly do: their tests
/// then run side by side, lane by lane the same operations as
/// [`TriangleRay::intersect`], so the same bits.
struct SharedFrame {
    axes: [usize; 3],
    /// The origins' coordinates in the frame.
    o: [Vec4; 3],
    sx: Vec4,
    sy: Vec4,
    sz: Vec4,
}

impl SharedFrame {
    /// The shared frame of the `live` rays, if they share one (rays not live take the
    /// first live ray's set-up).
    fn new(rays: &[TriangleRay; 4], live: [bool; 4]) -> Option<Self> {
        let first = live.iter().position(|&l| l)?;
        let axes = rays[first].axes;
        if (0..4).any(|i| live[i] && rays[i].axes != axes) {
            return None;
        }
        let r = [0, 1, 2, 3].map(|i| &rays[if live[i] { i } else { first }]);
        let lane = |f: &dyn Fn(&TriangleRay) -> f32| Vec4::new(f(r[0]), f(r[1]), f(r[2]), f(r[3]));
        Some(Self {
            axes,
            o: axes.map(|a| lane(&|t| t.o[a])),
            sx: lane(&|t| t.sx),
            sy: lane(&|t| t.sy),
            sz: lane(&|t| t.sz),
        })
    }

    /// Vertex `v` relative to the four origins, in the frame: x, y, z.
    #[inline(always)]
    fn frame(&self, v: [f32; 3]) -> [Vec4; 3] {
        let [i, j, k] = self.axes;
        [
            Vec4::splat(v[i]) - self.o[0],
            Vec4::splat(v[j]) - self.o[1],
            Vec4::splat(v[k]) - self.o[2],
        ]
    }

    /// The four rays' tests of `tri`, each up to its `t_max`: the lanes that hit (bits 0
    /// to 3), and t and the barycentrics b1, b2 per lane.
    #[inline(always)]
    fn intersect(&self, tri: &Triangle, t_max: Vec4) -> (u32, [Vec4; 3]) {
        let (sx, sy, sz) = (self.sx, self.sy, self.sz);
        let [a, b, c] = [tri.v0, tri.v1, tri.v2].map(|v| self.frame(v));
        let ax = a[0] - sx * a[2];
        let ay = a[1] - sy * a[2];
        let bx = b[0] - sx * b[2];
        let by = b[1] - sy * b[2];
        let cx = c[0] - sx * c[2];
        let cy = c[1] - sy * c[2];
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let zero = Vec4::ZERO;
        let negative = u.cmplt(zero) | v.cmplt(zero) | w.cmplt(zero);
        let positive = u.cmpgt(zero) | v.cmpgt(zero) | w.cmpgt(zero);
        let det = u + v + w;
        let t_scaled = u * (sz * a[2]) + v * (sz * b[2]) + w * (sz * c[2]);
        let inv_det = Vec4::ONE / det;
        let t = t_scaled * inv_det;
        let hit = !(negative & positive) & det.cmpne(zero) & t.cmpgt(zero) & t.cmplt(t_max);
        (bits(hit), [t, v * inv_det, w * inv_det])
    }
}

/// The slab test of [`super::intersect::box_entry`] for four rays (origins `o` and inverse
/// directions `inv` by axis, nearest hits so far `t`), lane by lane the same operations:
/// each ray's entry distance, and the rays that enter (bits 0 to 3).
#[inline(always)]
fn box_entry4(node: &BvhNode, o: &[Vec4; 3], inv: &[Vec4; 3], t: Vec4) -> (Vec4, u32) {
    let mut near = [Vec4::ZERO; 3];
    let mut far = [Vec4::ZERO; 3];
    for k in 0..3 {
        let t0 = (Vec4::splat(node.aabb_min[k]) - o[k]) * inv[k];
        let t1 = (Vec4::splat(node.aabb_max[k]) - o[k]) * inv[k];
        near[k] = t0.min(t1);
        far[k] = t0.max(t1);
    }
    let t_enter = near[0].max(near[1]).max(near[2].max(Vec4::ZERO));
    let t_exit = (far[0].min(far[1]).min(far[2]) * Vec4::splat(BOX_EXIT_SCALE)).min(t);
    (t_enter, bits(t_enter.cmple(t_exit)))
}

/// Four rays as the slab tests take them: origins and inverse directions by axis.
struct Slabs {
    o: [Vec4; 3],
    inv: [Vec4; 3],
}

impl Slabs {
    /// Rays (`origin`, `dir`), lane by lane.
    #[inline(always)]
    fn new(origin: &[Vec3; 4], dir: &[Vec3; 4]) -> Self {
        let inv_d = dir.map(safe_inverse);
        Self {
            o: [0, 1, 2].map(|k| lanes(origin, k)),
            inv: [0, 1, 2].map(|k| lanes(&inv_d, k)),
        }
    }
}

/// The four rays in a mesh instance's space, for its nodes and triangles.
struct Space {
    slabs: Slabs,
    tri: [TriangleRay; 4],
    shared: Option<SharedFrame>,
}

impl Space {
    /// Rays (`origin`, `dir`), of which those `live` count for the shared frame.
    fn new(origin: [Vec3; 4], dir: [Vec3; 4], live: [bool; 4]) -> Self {
        let tri: [TriangleRay; 4] = std::array::from_fn(|i| TriangleRay::new(origin[i], dir[i]));
        Self {
            slabs: Slabs::new(&origin, &dir),
            shared: SharedFrame::new(&tri, live),
            tri,
        }
    }
}

/// The lanes set in `mask`.
fn live_of(mask: u32) -> [bool; 4] {
    [0, 1, 2, 3].map(|i| mask & (1 << i) != 0)
}

/// [`super::bvh::traverse`] (the two-level BVH, analytic objects and mesh instances) for
/// four rays at once: the top level and each instance's bottom level walked as
/// [`traverse_packet4`] walks the packed nodes, an instance's rays moved into its space
/// once for the four; analytic objects tested ray by ray.
pub fn traverse4(scene: &SceneView, rays: &Rays4, shadow: bool) -> [Trace; 4] {
    let p = scene.params;
    let mut result = rays.t_max.map(|t| Trace {
        hit: no_hit(t),
        transmittance: 1.0,
    });
    let mut alive = live_mask(rays.live);
    for k in p.unbounded_first..p.unbounded_first + p.unbounded_count {
        visit_analytic4(scene, k, rays, alive, shadow, &mut result, &mut alive);
    }
    if p.tlas_size == 0 || alive == 0 {
        return result;
    }
    let nodes = scene.nodes;
    let world = Slabs::new(&rays.origin, &rays.dir);
    let mut space = None::<Space>;
    let mut t = Vec4::from_array(result.map(|r| r.hit.t));
    let flip = if shadow { 0xf } else { 0 };
    let mut mask = box_entry4(&nodes[0], &world.o, &world.inv, t).1 & alive;
    if mask == 0 {
        return result;
    }
    let mut stack = [(0u32, 0u32); STACK_SIZE];
    let mut sp = 0usize;
    let mut blas_sp = usize::MAX;
    let (mut instance, mut instance_material) = (0u32, NO_MATERIAL);
    let mut index = 0u32;
    loop {
        let node = &nodes[index as usize];
        if node.prim_count == 0 {
            let s = space.as_ref().map_or(&world, |s| &s.slabs);
            let l = node.left_first;
            let (tl, hl) = box_entry4(&nodes[l as usize], &s.o, &s.inv, t);
            let (tr, hr) = box_entry4(&nodes[l as usize + 1], &s.o, &s.inv, t);
            let (hl, hr) = (hl & mask, hr & mask);
            if hl != 0 || hr != 0 {
                let both = hl & hr;
                let left_first = if both != 0 {
                    vote_left_first(tl, tr, both, flip)
                } else {
                    hl != 0
                };
                let (first, second) = if left_first { (l, l + 1) } else { (l + 1, l) };
                let (m_first, m_second) = if left_first { (hl, hr) } else { (hr, hl) };
                if m_second != 0 {
                    stack[sp] = (second, m_second);
                    sp += 1;
                }
                // The child taken first is always one that a ray entered.
                (index, mask) = (first, m_first);
                continue;
            }
        } else if let Some(s) = &space {
            let leaf = Leaf {
                triangles: node.left_first..node.left_first + node.prim_count,
                object: instance,
                material: instance_material,
                mask,
            };
            let lanes = Lanes {
                tri: &s.tri,
                shared: &s.shared,
                t: &mut t,
                alive: &mut alive,
            };
            test_leaf(scene, &leaf, lanes, shadow, &mut result);
        } else {
            let k = node.left_first;
            let obj = &scene.objects[k as usize];
            if obj.kind == OBJECT_MESH {
                let o = rays.origin.map(|p| to_object_point(obj, p));
                let d = rays.dir.map(|v| to_object_vector(obj, v));
                space = Some(Space::new(o, d, live_of(mask & alive)));
                (instance, instance_material) = (k, obj.material);
                blas_sp = sp;
                index = obj.root;
                continue;
            }
            visit_analytic4(scene, k, rays, mask, shadow, &mut result, &mut alive);
            t = Vec4::from_array(result.map(|r| r.hit.t));
        }
        // The next postponed node that a live ray entered, back in world space once the
        // instance's nodes are done (a node may be passed over on the way).
        loop {
            if sp == blas_sp {
                space = None;
                blas_sp = usize::MAX;
            }
            if alive == 0 || sp == 0 {
                return result;
            }
            sp -= 1;
            let (next, m) = stack[sp];
            (index, mask) = (next, m & alive);
            if mask != 0 {
                break;
            }
        }
    }
}

/// Test analytic object `k` against the rays in `mask` that are `alive`, ray by ray
/// ([`visit_analytic`]); a shadow ray that is fully blocked leaves `alive`.
fn visit_analytic4(
    scene: &SceneView,
    k: u32,
    rays: &Rays4,
    mask: u32,
    shadow: bool,
    result: &mut [Trace; 4],
    alive: &mut u32,
) {
    let mut m = mask & *alive;
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        if visit_analytic(scene, k, rays.origin[i], rays.dir[i], shadow, &mut result[i]) {
            *alive &= !(1 << i);
        }
    }
}

/// Trace four rays as the view's BVH walk traces each (`SceneView::trace`), in one
/// packet: the packed walk for one mesh in world space, else the two-level walk.
pub fn trace4(scene: &SceneView, rays: &Rays4, shadow: bool) -> [Trace; 4] {
    if !scene.features.two_level && scene.features.packed_nodes {
        let mesh = (scene.params.packed_root, NO_MATERIAL);
        return traverse_packet4(scene, mesh, rays, shadow);
    }
    traverse4(scene, rays, shadow)
}
