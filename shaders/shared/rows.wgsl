// Packet traversal: the 8 lanes of a subgroup (one SIMD row on llvmpipe) walk the packed
// BVH together, one node at a time, each lane testing its own ray against the node's
// boxes, so that a node is loaded once per row instead of once per lane: lane k loads
// word k and broadcasts hand the words to the others. llvmpipe turns every word of a
// load with a per-lane address into a loop over the lanes, so a node costs one such loop
// instead of eight; with four pixels per lane a walk serves 32 rays (lavapipe Mesa 22.3,
// bunny / dragon: 7.2 / 8.6 Mrays/s per lane alone, 16.9 / 18.7 with the packets; see
// docs/performance.md).
//
// This module replaces shared/lanes.wgsl (each lane walks alone) where the host chose
// it (src/gpu/mod.rs: subgroups of exactly 8 lanes; the scene one mesh in world space,
// or flat: at most 128 analytic objects and 96 meshes, walked by shared/flat.wgsl, which
// comes with this module). One mesh without a ray tree:
// each lane traces four pixels, so that a row's walk serves 32 rays (`traverse_row4`).
// Otherwise each lane traces one pixel and its ray tree (`traverse_row1`). Its contract:
// every call of `traverse_row4` or `traverse_row1` is made by all 8 lanes of the
// subgroup together; a ray that does not exist rides along with `live` false.
// trace.wgsl (`main_quads`, `trace_radiance_row`) and shade.wgsl (`shade_quad`,
// `shade_row`) keep the lanes together for that.
// Twin: the per-ray walk in src/cpu/bvh.rs, whose hits it finds (it takes the children
// in the order most of the row's rays prefer).

const PACKETS: bool = true;

// What the row packets' entry points take (`main_rows`, `main_quads` in trace.wgsl,
// `main_hits`, `main_shade` in shared/wavefront.wgsl): workgroups of 64 invocations in
// one dimension (WGSL gives a lane its subgroup index only there), each 8 consecutive
// ones a row. shared/lanes.wgsl declares it without the lane.
struct RowInvocation {
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
    @builtin(subgroup_invocation_id) lane: u32,
}

// This lane's index in its row (0 to 7), from `row_enter`. It was the lane's rank in
// the row (`subgroupExclusiveAdd(1u)`), which llvmpipe computes as a loop over the lanes
// at every call: once per walk and light (1.1x to 1.2x frames on Mesa 22.3,
// docs/performance.md).
var<private> row_lane: u32;

// Start a row-packet entry point: note the lane, and return the invocation's place in
// an 8x8 workgroup (x the lane, y the row), as `@builtin(local_invocation_id)` gave it.
fn row_enter(inv: RowInvocation) -> vec3<u32> {
    row_lane = inv.lane;
    return vec3<u32>(inv.index & 7u, inv.index >> 3u, 0u);
}

// Lanes 0-7's `w`, the same in every lane: eight broadcasts of fixed lanes (register
// extracts on llvmpipe). How the row hands out what its lanes loaded a word each.
fn row_eight(w: u32) -> array<vec4<u32>, 2> {
    return array<vec4<u32>, 2>(
        vec4<u32>(subgroupBroadcast(w, 0u), subgroupBroadcast(w, 1u), subgroupBroadcast(w, 2u), subgroupBroadcast(w, 3u)),
        vec4<u32>(subgroupBroadcast(w, 4u), subgroupBroadcast(w, 5u), subgroupBroadcast(w, 6u), subgroupBroadcast(w, 7u)),
    );
}

// A 16-word record, the same in every lane, from lane k's words k (`w0`) and k + 8
// (`w1`) of it (`row_eight` of each).
fn row_record(w0: u32, w1: u32) -> array<vec4<u32>, 4> {
    let a = row_eight(w0);
    let b = row_eight(w1);
    return array<vec4<u32>, 4>(a[0], a[1], b[0], b[1]);
}

// Light `i` of the uniform light table (`light_table` in trace.wgsl, read as four words
// per light), the same in every lane, two words a lane (as `row_flat_box` in shared/flat.wgsl). Called by
// all lanes of the row together.
fn row_light(i: u32) -> Light {
    let lane = row_lane;
    return light_of_words(row_record(light_table[4u * i + (lane >> 2u)][lane & 3u], light_table[4u * i + 2u + (lane >> 2u)][lane & 3u]));
}

// Or and sum over the row's 8 lanes, in three butterfly steps of shuffles by a constant
// xor (a `vpermd` each on llvmpipe, where subgroupOr and subgroupAdd are loops over the
// lanes and eight broadcasts of fixed lanes took two instructions each).
fn row_or(x: u32) -> u32 {
    let a = x | subgroupShuffleXor(x, 1u);
    let b = a | subgroupShuffleXor(a, 2u);
    return b | subgroupShuffleXor(b, 4u);
}

fn row_sum(x: i32) -> i32 {
    let a = x + subgroupShuffleXor(x, 1u);
    let b = a + subgroupShuffleXor(a, 2u);
    return b + subgroupShuffleXor(b, 4u);
}

// Add the row's shadow rays to the count with one atomic (llvmpipe runs an atomic
// lane by lane). Called by all lanes of the row together.
fn add_shadow_rays(n: u32) {
    add_row_rays(0u, n);
}

// `add_shadow_rays` for the secondary rays.
fn add_secondary_rays(n: u32) {
    add_row_rays(1u, n);
}

// Add the row's `n` to ray counter `counter` with one atomic.
fn add_row_rays(counter: u32, n: u32) {
    let total = row_total(n);
    if row_first() {
        atomicAdd(&counters[counter], total);
    }
}

// Whether this is the row's first lane (the one that speaks for the row).
fn row_first() -> bool {
    return row_lane == 0u;
}

// Packed node `i`, the same in every lane, its boxes unpacked; `lane` is this lane's
// index in the row. Lane k loads word k and unpacks its two halves, and broadcasts hand
// out the floats: one conversion where unpacking in every lane took six.
struct RowNode {
    boxes: ChildBoxes,
    children: vec2<u32>,
}

fn row_node(i: u32, lane: u32) -> RowNode {
    let w = packed_node_word(i, lane);
    let f = unpack2x16float(w);
    let boxes = ChildBoxes(
        vec2<f32>(subgroupBroadcast(f.x, 0u), subgroupBroadcast(f.y, 0u)),
        vec2<f32>(subgroupBroadcast(f.x, 1u), subgroupBroadcast(f.y, 1u)),
        vec2<f32>(subgroupBroadcast(f.x, 2u), subgroupBroadcast(f.y, 2u)),
        vec2<f32>(subgroupBroadcast(f.x, 3u), subgroupBroadcast(f.y, 3u)),
        vec2<f32>(subgroupBroadcast(f.x, 4u), subgroupBroadcast(f.y, 4u)),
        vec2<f32>(subgroupBroadcast(f.x, 5u), subgroupBroadcast(f.y, 5u)),
    );
    return RowNode(boxes, vec2<u32>(subgroupBroadcast(w, 6u), subgroupBroadcast(w, 7u)));
}

// Triangle `i`, the same in every lane: lanes 0-7 load v0, v1 and the x and y of v2
// (words 0-2, 4-6, 8, 9 of its 12), then the last edge's z (word 10) and the material
// (word 3).
fn row_triangle(i: u32, lane: u32) -> Triangle {
    let w = bitcast<f32>(triangle_word(i, lane + lane / 3u));
    let w2 = triangle_word(i, select(10u, 3u, (lane & 1u) == 1u));
    return Triangle(
        vec3<f32>(subgroupBroadcast(w, 0u), subgroupBroadcast(w, 1u), subgroupBroadcast(w, 2u)),
        subgroupBroadcast(w2, 1u),
        vec3<f32>(subgroupBroadcast(w, 3u), subgroupBroadcast(w, 4u), subgroupBroadcast(w, 5u)),
        0u,
        vec3<f32>(subgroupBroadcast(w, 6u), subgroupBroadcast(w, 7u), bitcast<f32>(subgroupBroadcast(w2, 0u))),
        0u,
    );
}

// The row's stack of postponed nodes, the same in every lane: entry e in lane e % 8 of
// word e / 8, so that a push is a select per word and a pop one shuffle, where an array
// indexed by the stack pointer (which llvmpipe cannot tell is the row's) was a store and
// a load lane by lane, both run at every step (Mesa 22.3 runs every branch). 64 entries,
// as `stack`.
struct RowStack {
    w0: u32,
    w1: u32,
    w2: u32,
    w3: u32,
    w4: u32,
    w5: u32,
    w6: u32,
    w7: u32,
}

// Put `v` at entry `sp` of the row's stack. Called by all lanes of the row together.
fn row_push(st: ptr<function, RowStack>, sp: u32, v: u32) {
    let e = sp - row_lane;
    (*st).w0 = select((*st).w0, v, e == 0u);
    (*st).w1 = select((*st).w1, v, e == 8u);
    (*st).w2 = select((*st).w2, v, e == 16u);
    (*st).w3 = select((*st).w3, v, e == 24u);
    (*st).w4 = select((*st).w4, v, e == 32u);
    (*st).w5 = select((*st).w5, v, e == 40u);
    (*st).w6 = select((*st).w6, v, e == 48u);
    (*st).w7 = select((*st).w7, v, e == 56u);
}

// Entry `sp` of the row's stack, in every lane. Called by all lanes of the row together.
fn row_pop(st: ptr<function, RowStack>, sp: u32) -> u32 {
    let j = sp >> 3u;
    var w = (*st).w0;
    w = select(w, (*st).w1, j == 1u);
    w = select(w, (*st).w2, j == 2u);
    w = select(w, (*st).w3, j == 3u);
    w = select(w, (*st).w4, j == 4u);
    w = select(w, (*st).w5, j == 5u);
    w = select(w, (*st).w6, j == 6u);
    w = select(w, (*st).w7, j == 7u);
    return subgroupShuffle(w, sp & 7u);
}

// `descend` (shared/bvh.wgsl) with the row's stack.
fn row_descend(children: vec2<u32>, entered: u32, left_first: bool, st: ptr<function, RowStack>, sp: ptr<function, u32>) -> u32 {
    if entered == 3u {
        row_push(st, *sp, select(children.x, children.y, left_first));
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
    return row_pop(st, *sp);
}

// One ray's part of a node step: the children it enters (bit 0 left, bit 1 right) and
// its vote for the order (+1 left first, -1 right first, 0 unless it enters both).
fn ray_children(n: RowNode, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, alive: bool, shadow: bool) -> vec2<i32> {
    let e = enter_boxes(n.boxes, n.children, o, inv_d, t_max);
    let hit = e.hit & vec2<bool>(alive);
    let vote = select(0i, select(-1i, 1i, enter_left_first(e.near.x, e.near.y, shadow)), hit.x & hit.y);
    return vec2<i32>(select(0i, 1i, hit.x) | select(0i, 2i, hit.y), vote);
}

// One ray's test of leaf triangle `k` (of a mesh instance with `material`, or
// NO_MATERIAL for the triangles' own); a shadow ray that is blocked stops being `alive`.
fn ray_triangle(tri: Triangle, k: u32, material: u32, o: vec3<f32>, d: vec3<f32>, shadow: bool, result: ptr<function, Trace>, alive: ptr<function, bool>) {
    let h = intersect_triangle(tri, o, d, (*result).hit.t);
    let m = select(tri.material, material, material != NO_MATERIAL);
    if (*alive & (h.x != T_INF)) && cross_surface(result, shadow, m, Hit(h.x, h.y, h.z, 0u, k, PART_SURFACE)) {
        *alive = false;
    }
}

// `traverse_packed` for the whole row, four rays per lane (a lane traces four pixels):
// descend together until a leaf (a child is entered when any ray of the row enters its
// box before that ray's nearest hit; where both are, in the order most rays prefer),
// then test the leaf's triangles against every ray. Shadow rays leave the walk once
// blocked, the row once all of its rays are. More rays per lane share each node's load
// and the row's decisions, though the row walks more nodes: two rays per lane were about
// +30% over one, four about +20% to +25% over two (4 interleaved runs each, bunny and
// dragon). `root` is the mesh's packed root, `material` its instance's material (or
// NO_MATERIAL); the rays are in the mesh's space.
fn traverse_packet4(root: u32, material: u32, r: Rays4, shadow: bool) -> Trace4 {
    var t0 = Trace(no_hit(r.t_max.x), 1.0);
    var t1 = Trace(no_hit(r.t_max.y), 1.0);
    var t2 = Trace(no_hit(r.t_max.z), 1.0);
    var t3 = Trace(no_hit(r.t_max.w), 1.0);
    let inv0 = safe_inverse(r.d0);
    let inv1 = safe_inverse(r.d1);
    let inv2 = safe_inverse(r.d2);
    let inv3 = safe_inverse(r.d3);
    var alive0 = r.live.x;
    var alive1 = r.live.y;
    var alive2 = r.live.z;
    var alive3 = r.live.w;
    let lane = row_lane;
    var sp = 0u;
    var st: RowStack;
    var current = root;
    loop {
        loop {
            if (current & PACKED_LEAF) != 0u {
                break;
            }
            let n = row_node(current, lane);
            let c0 = ray_children(n, r.o0, inv0, t0.hit.t, alive0, shadow);
            let c1 = ray_children(n, r.o1, inv1, t1.hit.t, alive1, shadow);
            let c2 = ray_children(n, r.o2, inv2, t2.hit.t, alive2, shadow);
            let c3 = ray_children(n, r.o3, inv3, t3.hit.t, alive3, shadow);
            // Bit 0: some ray enters the left child, bit 1: the right one (the same for
            // the whole row, so the vote below runs on every lane or none).
            let entered = row_or(u32(c0.x | c1.x | c2.x | c3.x));
            let left_first = (entered == 3u) & (row_sum(c0.y + c1.y + c2.y + c3.y) >= 0i);
            current = row_descend(n.children, entered, left_first, &st, &sp);
        }
        if current == PACKED_NONE {
            break;
        }
        let range = packed_leaf_range(current);
        for (var k = range.x; k < range.y; k++) {
            let tri = row_triangle(k, lane);
            ray_triangle(tri, k, material, r.o0, r.d0, shadow, &t0, &alive0);
            ray_triangle(tri, k, material, r.o1, r.d1, shadow, &t1, &alive1);
            ray_triangle(tri, k, material, r.o2, r.d2, shadow, &t2, &alive2);
            ray_triangle(tri, k, material, r.o3, r.d3, shadow, &t3, &alive3);
        }
        if shadow & (row_or(u32(alive0 | alive1 | alive2 | alive3)) == 0u) {
            break;
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        current = row_pop(&st, sp);
    }
    return Trace4(t0, t1, t2, t3);
}

// Trace this lane's four rays. Called by all lanes of the row together (see the top of
// this module).
fn traverse_row4(r: Rays4, shadow: bool) -> Trace4 {
    if !TWO_LEVEL && PACKED_NODES {
        return traverse_packet4(params.packed_root, NO_MATERIAL, r, shadow);
    }
    if FLAT {
        return traverse_flat4(r, shadow);
    }
    // Not a scene the host chooses packets for (the condition is constant, so only one
    // of the walks is compiled).
    return traverse_each4(r, shadow);
}

// `traverse_packet4` with one ray per lane (the ray tree's form).
fn traverse_packet1(root: u32, material: u32, o: vec3<f32>, d: vec3<f32>, t_max: f32, live: bool, shadow: bool) -> Trace {
    var t = Trace(no_hit(t_max), 1.0);
    let inv = safe_inverse(d);
    var alive = live;
    let lane = row_lane;
    var sp = 0u;
    var st: RowStack;
    var current = root;
    loop {
        loop {
            if (current & PACKED_LEAF) != 0u {
                break;
            }
            let n = row_node(current, lane);
            let c = ray_children(n, o, inv, t.hit.t, alive, shadow);
            let entered = row_or(u32(c.x));
            let left_first = (entered == 3u) & (row_sum(c.y) >= 0i);
            current = row_descend(n.children, entered, left_first, &st, &sp);
        }
        if current == PACKED_NONE {
            break;
        }
        let range = packed_leaf_range(current);
        for (var k = range.x; k < range.y; k++) {
            ray_triangle(row_triangle(k, lane), k, material, o, d, shadow, &t, &alive);
        }
        if shadow & !row_any(alive) {
            break;
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        current = row_pop(&st, sp);
    }
    return t;
}

// One ray per lane (the ray tree's form). Called by all lanes of the row together.
fn traverse_row1(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool, live: bool) -> Trace {
    if !TWO_LEVEL && PACKED_NODES {
        return traverse_packet1(params.packed_root, NO_MATERIAL, origin, dir, t_max, live, shadow);
    }
    if FLAT {
        return traverse_flat1(origin, dir, t_max, live, shadow);
    }
    return traverse_live(origin, dir, t_max, shadow, live);
}

// Whether `b` holds in some lane of the row.
fn row_any(b: bool) -> bool {
    return row_or(u32(b)) != 0u;
}

// The sum of `n` over the row, in every lane.
fn row_total(n: u32) -> u32 {
    return u32(row_sum(i32(n)));
}
