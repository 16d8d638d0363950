// Traversal of the two-level BVH: one loop with a fixed private stack walks the
// top-level BVH over objects and, on reaching a mesh instance, that mesh's BVH in object
// space (the report's chapter 8). Twin: src/cpu/bvh.rs.

// Deep enough for a top-level BVH of depth 24 above a bottom-level BVH of depth 40.
const STACK_SIZE: u32 = 64u;

// The traversal stack, at module scope on purpose: naga gives every function-local `var`
// a zero initializer (WGSL's rule), so a local array is cleared on every call, and
// llvmpipe pays for that per lane: as a local, a frame's three traversals per pixel ran
// 20% (bunny) to 30% (dragon) slower. A private global is cleared once per invocation.
// `traverse` and `traverse_packed` never nest, so they share it.
var<private> stack: array<u32, STACK_SIZE>;
// With packed nodes: the distance at which the ray enters each postponed child's box,
// so that children behind the nearest hit so far are dropped without loading them
// (+4% bunny, +8% dragon on lavapipe; exact, since a child's box lies inside its
// parent's). The CPU twin loads and rejects them instead: there the check cost 11-14%.
var<private> stack_t: array<f32, STACK_SIZE>;

// Whether a ray that enters both children's boxes, at t_left and t_right, enters the
// left one first: closest-hit rays take the nearer, shadow rays the farther (what blocks
// a shadow ray lies away from the surface it leaves more often than next to it: +12%
// bunny, +1% dragon on lavapipe, paired). Twin: `enter_left_first` in src/cpu/bvh.rs.
fn enter_left_first(t_left: f32, t_right: f32, shadow: bool) -> bool {
    return (t_left <= t_right) != shadow;
}

struct Trace {
    // Closest-hit rays: the nearest hit.
    hit: Hit,
    // Shadow rays: the product of the transparencies of every surface crossed.
    transmittance: f32,
}

// A lane's four rays (with PACKETS a lane traces four pixels), each traced for t in
// (0, t_max) where `live`.
struct Rays4 {
    o0: vec3<f32>,
    d0: vec3<f32>,
    o1: vec3<f32>,
    d1: vec3<f32>,
    o2: vec3<f32>,
    d2: vec3<f32>,
    o3: vec3<f32>,
    d3: vec3<f32>,
    t_max: vec4<f32>,
    live: vec4<bool>,
}

// The traces of a lane's four rays.
struct Trace4 {
    a: Trace,
    b: Trace,
    c: Trace,
    d: Trace,
}

// Take a crossing `hit` (before the nearest so far) of a surface of `material`: a
// closest-hit ray keeps it as its nearest hit; a shadow ray multiplies in the surface's
// transparency (or is blocked at once when nothing in the scene is transparent) and
// returns true once fully blocked. Twin: `Trace::cross` in src/cpu/bvh.rs.
fn cross_surface(result: ptr<function, Trace>, shadow: bool, material: u32, hit: Hit) -> bool {
    if !shadow {
        (*result).hit = hit;
        return false;
    }
    if !TRANSPARENT_SHADOWS {
        (*result).transmittance = 0.0;
        return true;
    }
    (*result).transmittance *= material_at(material).transparency;
    return (*result).transmittance == 0.0;
}

// Test an analytic object; returns true when a shadow ray is fully blocked.
fn visit_analytic(index: u32, origin: vec3<f32>, dir: vec3<f32>, shadow: bool, result: ptr<function, Trace>) -> bool {
    return cross_analytic(object_at(index), index, origin, dir, shadow, result);
}

// `visit_analytic` for an object already loaded (`obj`, at `index`).
fn cross_analytic(obj: Object, index: u32, origin: vec3<f32>, dir: vec3<f32>, shadow: bool, result: ptr<function, Trace>) -> bool {
    let c = analytic_crossings(obj.kind, obj.flags, to_object_point(obj, origin), to_object_vector(obj, dir));
    // Only cylinders (with caps) cross more than twice: without them the loop's constant
    // count is 2, and the driver holds two copies of the crossing's test instead of four.
    for (var i = 0u; i < select(2u, 4u, CYLINDERS); i++) {
        let t = c.t[i];
        if ((t > 0.0) & (t < (*result).hit.t)) && cross_surface(result, shadow, obj.material, Hit(t, 0.0, 0.0, index, NO_HIT, c.part[i])) {
            return true;
        }
    }
    return false;
}

// The triangles [first, end) of a packed leaf reference (first in bits 0-26, the count
// in bits 27-30).
fn packed_leaf_range(leaf: u32) -> vec2<u32> {
    let first = leaf & 0x07ffffffu;
    return vec2<u32>(first, first + ((leaf >> 27u) & 15u));
}

// Intersect a packed leaf reference's triangles; returns true when a shadow ray is
// fully blocked.
fn visit_packed_leaf(leaf: u32, o: vec3<f32>, d: vec3<f32>, shadow: bool, result: ptr<function, Trace>) -> bool {
    let range = packed_leaf_range(leaf);
    for (var k = range.x; k < range.y; k++) {
        let tri = triangle_at(k);
        let r = intersect_triangle(tri, o, d, (*result).hit.t);
        if r.x != T_INF && cross_surface(result, shadow, tri.material, Hit(r.x, r.y, r.z, 0u, k, PART_SURFACE)) {
            return true;
        }
    }
    return false;
}

// Where a ray enters the boxes of a packed node's two children (`near`), and whether it
// does so within [0, t_max] (`hit`, false for a missing child).
struct ChildEntry {
    near: vec2<f32>,
    hit: vec2<bool>,
}

// The boxes of a packed node's two children, unpacked: x for the left child, y for the
// right one.
struct ChildBoxes {
    lo_x: vec2<f32>,
    lo_y: vec2<f32>,
    lo_z: vec2<f32>,
    hi_x: vec2<f32>,
    hi_y: vec2<f32>,
    hi_z: vec2<f32>,
}

fn enter_children(n: PackedNode, origin: vec3<f32>, inv_d: vec3<f32>, t_max: f32) -> ChildEntry {
    let b = ChildBoxes(
        unpack2x16float(n.bounds_a.x),
        unpack2x16float(n.bounds_a.y),
        unpack2x16float(n.bounds_a.z),
        unpack2x16float(n.bounds_a.w),
        unpack2x16float(n.bounds_b_children.x),
        unpack2x16float(n.bounds_b_children.y),
    );
    return enter_boxes(b, n.bounds_b_children.zw, origin, inv_d, t_max);
}

// `enter_children` for the unpacked boxes `b` of children `children`.
fn enter_boxes(b: ChildBoxes, children: vec2<u32>, origin: vec3<f32>, inv_d: vec3<f32>, t_max: f32) -> ChildEntry {
    let tx0 = (b.lo_x - origin.x) * inv_d.x;
    let tx1 = (b.hi_x - origin.x) * inv_d.x;
    let ty0 = (b.lo_y - origin.y) * inv_d.y;
    let ty1 = (b.hi_y - origin.y) * inv_d.y;
    let tz0 = (b.lo_z - origin.z) * inv_d.z;
    let tz1 = (b.hi_z - origin.z) * inv_d.z;
    let near = max2_of(max2_of(min2_of(tx0, tx1), min2_of(ty0, ty1)), max2_of(min2_of(tz0, tz1), vec2<f32>(0.0)));
    let far = min2_of(min2_of(max2_of(tx0, tx1), max2_of(ty0, ty1)), min2_of(max2_of(tz0, tz1), vec2<f32>(t_max)));
    return ChildEntry(near, (near <= far) & (children != vec2<u32>(PACKED_NONE)));
}

// One step down a packed node whose children the ray (or the row of rays) enters as
// `entered` says (bit 0: left, bit 1: right): into the only child entered; into the first
// of both (`left_first`) with the other postponed on the stack; or, entering neither, to
// the child postponed last (PACKED_NONE when none is left). The per-lane walk's descent
// below; the row packets take the same step over the row's stack in registers
// (`row_descend` in shared/rows.wgsl).
fn descend(children: vec2<u32>, entered: u32, left_first: bool, sp: ptr<function, u32>) -> u32 {
    if entered == 3u {
        stack[*sp] = select(children.x, children.y, left_first);
        *sp += 1u;
        return select(children.y, children.x, left_first);
    }
    if entered != 0u {
        return select(children.y, children.x, entered == 1u);
    }
    if *sp == 0u {
        return PACKED_NONE;
    }
    *sp -= 1u;
    return stack[*sp];
}

// `traverse` for a scene that is one mesh in world space, over its packed BVH: each
// step loads one 32-byte node, tests both children's boxes at once, intersects leaf
// children straight away and descends into the nearer interior child.
fn traverse_packed(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool) -> Trace {
    var result = Trace(no_hit(t_max), 1.0);
    let inv_d = safe_inverse(dir);
    var sp = 0u;
    var current = params.packed_root;
    loop {
        // Descend until this lane holds a leaf; lanes in lockstep then test leaves together.
        loop {
            if (current & PACKED_LEAF) != 0u {
                break;
            }
            let n = packed_node_at(current);
            let entry = enter_children(n, origin, inv_d, result.hit.t);
            let near = entry.near;
            let entered = u32(entry.hit.x) | (u32(entry.hit.y) << 1u);
            if entered == 3u {
                stack_t[sp] = max(near.x, near.y);
            }
            let left_first = enter_left_first(near.x, near.y, shadow);
            current = descend(n.bounds_b_children.zw, entered, left_first, &sp);
        }
        if current == PACKED_NONE {
            break;
        }
        if visit_packed_leaf(current, origin, dir, shadow, &result) {
            return result;
        }
        // The next postponed child the ray enters before its nearest hit so far.
        current = PACKED_NONE;
        loop {
            if sp == 0u {
                break;
            }
            sp -= 1u;
            if stack_t[sp] < result.hit.t {
                current = stack[sp];
                break;
            }
        }
        if current == PACKED_NONE {
            break;
        }
    }
    return result;
}

// Four rays traced one after the other, each where it is live.
fn traverse_each4(r: Rays4, shadow: bool) -> Trace4 {
    return Trace4(
        traverse_live(r.o0, r.d0, r.t_max.x, shadow, r.live.x),
        traverse_live(r.o1, r.d1, r.t_max.y, shadow, r.live.y),
        traverse_live(r.o2, r.d2, r.t_max.z, shadow, r.live.z),
        traverse_live(r.o3, r.d3, r.t_max.w, shadow, r.live.w),
    );
}

// `traverse` where `live`; no hit (and full transmittance) otherwise.
fn traverse_live(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool, live: bool) -> Trace {
    if !live {
        return Trace(no_hit(t_max), 1.0);
    }
    return traverse(origin, dir, t_max, shadow);
}

// Trace a ray through the scene for t in (0, t_max). Closest-hit rays return the
// nearest hit; shadow rays (`shadow`) return the transmittance and stop at the first
// opaque surface. `dir` need not be unit length: t is measured in units of it.
fn traverse(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool) -> Trace {
    if !TWO_LEVEL && PACKED_NODES {
        return traverse_packed(origin, dir, t_max, shadow);
    }
    var result = Trace(no_hit(t_max), 1.0);
    if ANALYTIC {
        for (var i = params.unbounded_first; i < params.unbounded_first + params.unbounded_count; i++) {
            if visit_analytic(i, origin, dir, shadow, &result) {
                return result;
            }
        }
    }
    if params.tlas_size == 0u {
        return result;
    }
    var o = origin;
    var d = dir;
    var inv_d = safe_inverse(dir);
    if box_entry(node_at(0).aabb_min, node_at(0).aabb_max, o, inv_d, result.hit.t) == T_INF {
        return result;
    }
    var sp = 0u;
    // The stack depth at which the current mesh instance was entered (NO_HIT: in the
    // top level), and that instance.
    var blas_sp = NO_HIT;
    var instance = 0u;
    var instance_material = NO_MATERIAL;
    var index = 0u;
    if !TWO_LEVEL {
        // One mesh in world space: straight into its BVH, never back out.
        blas_sp = 0u;
        index = object_at(0).root;
    }
    loop {
        let node = node_at(index);
        if node.prim_count == 0u {
            let l = node.left_first;
            let left = node_at(l);
            let right = node_at(l + 1u);
            let tl = box_entry(left.aabb_min, left.aabb_max, o, inv_d, result.hit.t);
            let tr = box_entry(right.aabb_min, right.aabb_max, o, inv_d, result.hit.t);
            if (tl != T_INF) | (tr != T_INF) {
                // Enter the child the ray enters alone, or the one `enter_left_first`
                // picks; keep the other for later.
                let left_first = select(tl <= tr, enter_left_first(tl, tr, shadow), (tl != T_INF) & (tr != T_INF));
                if left_first {
                    index = l;
                    if tr != T_INF {
                        stack[sp] = l + 1u;
                        sp += 1u;
                    }
                } else {
                    index = l + 1u;
                    if tl != T_INF {
                        stack[sp] = l;
                        sp += 1u;
                    }
                }
                continue;
            }
        } else if MESHES && (!TWO_LEVEL || blas_sp != NO_HIT) {
            for (var k = node.left_first; k < node.left_first + node.prim_count; k++) {
                let tri = triangle_at(k);
                let r = intersect_triangle(tri, o, d, result.hit.t);
                if r.x != T_INF {
                    let m = select(tri.material, instance_material, instance_material != NO_MATERIAL);
                    if cross_surface(&result, shadow, m, Hit(r.x, r.y, r.z, instance, k, PART_SURFACE)) {
                        return result;
                    }
                }
            }
        } else {
            // A top-level leaf holds one object.
            let k = node.left_first;
            let obj = object_at(k);
            if MESHES && obj.kind == OBJECT_MESH {
                o = to_object_point(obj, origin);
                d = to_object_vector(obj, dir);
                inv_d = safe_inverse(d);
                instance = k;
                instance_material = obj.material;
                blas_sp = sp;
                index = obj.root;
                continue;
            }
            if ANALYTIC && visit_analytic(k, origin, dir, shadow, &result) {
                return result;
            }
        }
        if TWO_LEVEL && sp == blas_sp {
            // The instance's BVH is done: back to the world ray.
            o = origin;
            d = dir;
            inv_d = safe_inverse(dir);
            blas_sp = NO_HIT;
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        index = stack[sp];
    }
    return result;
}
