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
// or flat: at most 128 analytic objects and 96 meshes). One mesh without a ray tree:
// each lane traces four pixels, so that a row's walk serves 32 rays (`traverse_row4`).
// Otherwise each lane traces one pixel and its ray tree (`traverse_row1`). Its contract:
// every call of `traverse_row4` or `traverse_row1` is made by all 8 lanes of the
// subgroup together; a ray that does not exist rides along with `live` false.
// trace.wgsl (`main_quads`, `trace_radiance_row`) and shade.wgsl (`shade_quad`,
// `shade_row`) keep the lanes together for that.
// Twin: the per-ray walk in src/cpu/bvh.rs, whose hits it finds (it takes the children
// in the order most of the row's rays prefer).

const PACKETS: bool = true;

// The objects of a flat scene (at most FLAT_OBJECTS; src/buffers/flat.rs): its
// `params.flat_analytic` analytic objects, each with `root` its index in `objects`, then
// its `params.flat_meshes` meshes (the world mesh, instances), each with `root` its packed
// root and `flags` its index in `objects`. A uniform buffer, for the flat walks' loops,
// whose index is the same in every lane: Mesa 22.3's llvmpipe reads a storage buffer
// with a loop over the lanes per word (`emit_load_mem`; the two loads per object of the
// earlier `object_words` view were 15% of room.toml's camera rays) and a uniform buffer
// lane by lane at a loop's index (one scalar load per word probably only at a constant
// offset: `nir_src_is_always_uniform`). So the row reads an entry two words a lane and hands
// them out (`row_flat_object`; docs/performance.md, twelfth stop).
const FLAT_OBJECTS: u32 = 224u;
// Four words per object.
@group(0) @binding(99) var<uniform> flat_objects: array<vec4<u32>, 4u * FLAT_OBJECTS>;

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

// Entry `i` of the flat table, the same in every lane (`lane`: this lane's index in the
// row), loaded two words a lane (see `row_flat_box`). Called by all lanes together.
fn row_flat_object(i: u32, lane: u32) -> Object {
    let r = row_record(flat_objects[4u * i + (lane >> 2u)][lane & 3u], flat_objects[4u * i + 2u + (lane >> 2u)][lane & 3u]);
    return Object(array<vec4<f32>, 3>(bitcast<vec4<f32>>(r[0]), bitcast<vec4<f32>>(r[1]), bitcast<vec4<f32>>(r[2])), r[3].x, r[3].y, r[3].z, r[3].w);
}
// The world box of each entry (`SceneBuffers::flat_boxes`): the flat walks test an entry
// only where some ray of the row enters its box. On Mesa 22.3, whose llvmpipe runs every
// branch (docs/performance.md), a test skipped with an `if` still costs its pass; the
// walks instead loop over the bits of the entries entered, one pass for each.
// After the entries' boxes, FLAT_GROUPS group boxes (`SceneBuffers::flat_groups`), each
// holding the boxes of FLAT_GROUP meshes (for FLAT_GROUPED) or analytic objects (for
// FLAT_ANALYTIC_GROUPED; `entered_grouped`).
const FLAT_GROUP: u32 = 8u;
const FLAT_GROUPS: u32 = 28u;
// The group boxes of meshes come first, then those of analytic objects.
const FLAT_MESH_GROUPS: u32 = 12u;
// The boxes as `FlatBox`es of two words each (`lo`, `hi`), read by `row_flat_box`.
@group(0) @binding(95) var<uniform> flat_boxes: array<vec4<f32>, 2u * (FLAT_OBJECTS + FLAT_GROUPS)>;

// Box `i`, the same in every lane (`lane`: this lane's index in the row): lane k loads
// word k and broadcasts hand the words to the others, as `row_node` does. The walks'
// loops index the table by their counter, which Mesa 22.3's llvmpipe cannot tell is the
// same in every lane, so it loads each word lane by lane; a whole box cost about as
// much as its slab test (docs/performance.md, twelfth stop).
fn row_flat_box(i: u32, lane: u32) -> FlatBox {
    let r = row_eight(bitcast<u32>(flat_boxes[2u * i + (lane >> 2u)][lane & 3u]));
    return FlatBox(bitcast<vec4<f32>>(r[0]), bitcast<vec4<f32>>(r[1]));
}

// Whether a ray (where `live`) enters entry `i`'s box before `t_max`. Called by all
// lanes of the row together (`row_flat_box`). Twin: `enters_flat` in src/cpu/bvh.rs.
fn enters_flat(i: u32, lane: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> bool {
    let b = row_flat_box(i, lane);
    return live && (b.lo.w != 0.0 || box_entry(b.lo.xyz, b.hi.xyz, o, inv_d, t_max) != T_INF);
}

// The entries [first, first + n) (n at most 32) whose box this lane's ray enters: bit k
// for entry first + k. Called by all lanes of the row together (`row_flat_box`).
fn entered_flat(first: u32, n: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let lane = subgroupExclusiveAdd(1u) & 7u;
    var bits = 0u;
    for (var k = 0u; k < n; k++) {
        bits |= select(0u, 1u << k, enters_flat(first + k, lane, o, inv_d, t_max, live));
    }
    return bits;
}

// `entered_flat` for entries [first, first + n) (n at most 32) of the groups from `group`
// (FLAT_GROUPED, FLAT_ANALYTIC_GROUPED): only the entries of groups whose box some ray of
// the row enters are tested. A group's box holds its meshes' boxes, so the bits are `entered_flat`'s (on
// Mesa 22.3, the box tests of 64 instances that a camera ray missed cost more than its
// walk of the floor; docs/performance.md). Called by all lanes of the row together.
fn entered_grouped(first: u32, n: u32, group: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let lane = subgroupExclusiveAdd(1u) & 7u;
    var groups = 0u;
    for (var g = 0u; g * FLAT_GROUP < n; g++) {
        groups |= select(0u, 1u << g, enters_flat(FLAT_OBJECTS + group + g, lane, o, inv_d, t_max, live));
    }
    groups = row_or(groups);
    var bits = 0u;
    loop {
        if groups == 0u {
            break;
        }
        let g = firstTrailingBit(groups);
        groups &= groups - 1u;
        for (var k = g * FLAT_GROUP; k < min(n, (g + 1u) * FLAT_GROUP); k++) {
            bits |= select(0u, 1u << k, enters_flat(first + k, lane, o, inv_d, t_max, live));
        }
    }
    return bits;
}

// The lowest entry of `bits` (31 when there is none, so that a pass over none reads
// inside the table).
fn first_entered(bits: u32) -> u32 {
    return min(firstTrailingBit(bits), 31u);
}

// The flat table's meshes this lane's ray enters, 32 to a `word`.
fn entered_meshes(word: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let first = 32u * word;
    let n = min(params.flat_meshes - first, 32u);
    if FLAT_GROUPED {
        return entered_grouped(params.flat_analytic + first, n, (32u / FLAT_GROUP) * word, o, inv_d, t_max, live);
    }
    return entered_flat(params.flat_analytic + first, n, o, inv_d, t_max, live);
}

// The number of 32-mesh words of the flat table.
fn mesh_words() -> u32 {
    return (params.flat_meshes + 31u) / 32u;
}

// The flat table's analytic objects this lane's ray enters, 32 to a `word`.
fn entered_analytic(word: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let first = 32u * word;
    let n = analytic_in_word(word);
    if FLAT_ANALYTIC_GROUPED {
        return entered_grouped(first, n, FLAT_MESH_GROUPS + (32u / FLAT_GROUP) * word, o, inv_d, t_max, live);
    }
    return entered_flat(first, n, o, inv_d, t_max, live);
}

// `entered_analytic` for a lane's four rays: the analytic objects any of them enters.
fn entered_analytic4(word: u32, r: Rays4, inv0: vec3<f32>, inv1: vec3<f32>, inv2: vec3<f32>, inv3: vec3<f32>, t_max: vec4<f32>, live: vec4<bool>) -> u32 {
    return entered_analytic(word, r.o0, inv0, t_max.x, live.x) | entered_analytic(word, r.o1, inv1, t_max.y, live.y)
        | entered_analytic(word, r.o2, inv2, t_max.z, live.z) | entered_analytic(word, r.o3, inv3, t_max.w, live.w);
}

// The number of 32-entry words of the flat table's analytic objects (at least one).
fn analytic_words() -> u32 {
    return max((params.flat_analytic + 31u) / 32u, 1u);
}

// The flat table's analytic objects in `word` (32 at most).
fn analytic_in_word(word: u32) -> u32 {
    return min(params.flat_analytic - min(32u * word, params.flat_analytic), 32u);
}

// `entered_flat` for a lane's four rays: the entries any of them enters.
fn entered_flat4(first: u32, n: u32, r: Rays4, inv0: vec3<f32>, inv1: vec3<f32>, inv2: vec3<f32>, inv3: vec3<f32>, t_max: vec4<f32>, live: vec4<bool>) -> u32 {
    return entered_flat(first, n, r.o0, inv0, t_max.x, live.x) | entered_flat(first, n, r.o1, inv1, t_max.y, live.y)
        | entered_flat(first, n, r.o2, inv2, t_max.z, live.z) | entered_flat(first, n, r.o3, inv3, t_max.w, live.w);
}

// `entered_meshes` for a lane's four rays: the meshes any of them enters.
fn entered_meshes4(word: u32, r: Rays4, inv0: vec3<f32>, inv1: vec3<f32>, inv2: vec3<f32>, inv3: vec3<f32>, t_max: vec4<f32>, live: vec4<bool>) -> u32 {
    return entered_meshes(word, r.o0, inv0, t_max.x, live.x) | entered_meshes(word, r.o1, inv1, t_max.y, live.y)
        | entered_meshes(word, r.o2, inv2, t_max.z, live.z) | entered_meshes(word, r.o3, inv3, t_max.w, live.w);
}

// Light `i` of the uniform light table (`light_table` in trace.wgsl, read as four words
// per light), the same in every lane, two words a lane (see `row_flat_box`). Called by
// all lanes of the row together.
fn row_light(i: u32) -> Light {
    let lane = subgroupExclusiveAdd(1u) & 7u;
    return light_of_words(row_record(light_table[4u * i + (lane >> 2u)][lane & 3u], light_table[4u * i + 2u + (lane >> 2u)][lane & 3u]));
}

// Or and sum over the row's 8 lanes, from broadcasts of fixed lanes (register extracts
// on llvmpipe, where subgroupOr and subgroupAdd are loops over the lanes: 5% slower).
fn row_or(x: u32) -> u32 {
    return subgroupBroadcast(x, 0u) | subgroupBroadcast(x, 1u) | subgroupBroadcast(x, 2u) | subgroupBroadcast(x, 3u)
        | subgroupBroadcast(x, 4u) | subgroupBroadcast(x, 5u) | subgroupBroadcast(x, 6u) | subgroupBroadcast(x, 7u);
}

fn row_sum(x: i32) -> i32 {
    return subgroupBroadcast(x, 0u) + subgroupBroadcast(x, 1u) + subgroupBroadcast(x, 2u) + subgroupBroadcast(x, 3u)
        + subgroupBroadcast(x, 4u) + subgroupBroadcast(x, 5u) + subgroupBroadcast(x, 6u) + subgroupBroadcast(x, 7u);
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
    return subgroupExclusiveAdd(1u) == 0u;
}

// Packed node `i`, the same in every lane; `lane` is this lane's index in the row.
fn row_node(i: u32, lane: u32) -> PackedNode {
    let r = row_eight(packed_node_word(i, lane));
    return PackedNode(r[0], r[1]);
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

// One ray's part of a node step: the children it enters (bit 0 left, bit 1 right) and
// its vote for the order (+1 left first, -1 right first, 0 unless it enters both).
fn ray_children(n: PackedNode, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, alive: bool, shadow: bool) -> vec2<i32> {
    let e = enter_children(n, o, inv_d, t_max);
    let hit = e.hit & vec2<bool>(alive);
    let vote = select(0i, select(-1i, 1i, enter_left_first(e.near.x, e.near.y, shadow)), hit.x && hit.y);
    return vec2<i32>(select(0i, 1i, hit.x) | select(0i, 2i, hit.y), vote);
}

// One ray's test of leaf triangle `k` (of a mesh instance with `material`, or
// NO_MATERIAL for the triangles' own); a shadow ray that is blocked stops being `alive`.
fn ray_triangle(tri: Triangle, k: u32, material: u32, o: vec3<f32>, d: vec3<f32>, shadow: bool, result: ptr<function, Trace>, alive: ptr<function, bool>) {
    let h = intersect_triangle(tri, o, d, (*result).hit.t);
    let m = select(tri.material, material, material != NO_MATERIAL);
    if *alive && h.x != T_INF && cross_surface(result, shadow, m, Hit(h.x, h.y, h.z, 0u, k, PART_SURFACE)) {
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
    // Every lane of the row is here: its rank is its index.
    let lane = subgroupExclusiveAdd(1u) & 7u;
    var sp = 0u;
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
            let left_first = entered == 3u && row_sum(c0.y + c1.y + c2.y + c3.y) >= 0i;
            current = descend(n.bounds_b_children.zw, entered, left_first, &sp);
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
        if shadow && row_or(u32(alive0 || alive1 || alive2 || alive3)) == 0u {
            break;
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        current = stack[sp];
    }
    return Trace4(t0, t1, t2, t3);
}

// A flat scene (FLAT) for the whole row, four rays per lane: each lane tests its rays
// against every analytic object (the same object in every lane at a time), then the row
// walks each mesh's packed BVH (in the mesh's space) up to each ray's nearest hit so far.
// Shadow rays that are blocked ride along dead. Twin: `traverse_flat` in src/cpu/bvh.rs.
fn traverse_flat4(r: Rays4, shadow: bool) -> Trace4 {
    let lane = subgroupExclusiveAdd(1u) & 7u;
    var a0 = Trace(no_hit(r.t_max.x), 1.0);
    var a1 = Trace(no_hit(r.t_max.y), 1.0);
    var a2 = Trace(no_hit(r.t_max.z), 1.0);
    var a3 = Trace(no_hit(r.t_max.w), 1.0);
    var live = r.live;
    let inv0 = safe_inverse(r.d0);
    let inv1 = safe_inverse(r.d1);
    let inv2 = safe_inverse(r.d2);
    let inv3 = safe_inverse(r.d3);
    // The analytic objects some ray of the row enters, one pass each (at least one: the
    // loop's exit test is at its end, see `trace_radiance_row`).
    // A word of 32 at a time, each found as the walk reaches its word.
    var aword = 0u;
    var bits = row_or(entered_analytic4(0u, r, inv0, inv1, inv2, inv3, r.t_max, live));
    loop {
        if bits != 0u {
            let i = 32u * aword + first_entered(bits);
            let obj = row_flat_object(i, lane);
            live.x = live.x && !cross_analytic(obj, obj.root, r.o0, r.d0, shadow, &a0);
            live.y = live.y && !cross_analytic(obj, obj.root, r.o1, r.d1, shadow, &a1);
            live.z = live.z && !cross_analytic(obj, obj.root, r.o2, r.d2, shadow, &a2);
            live.w = live.w && !cross_analytic(obj, obj.root, r.o3, r.d3, shadow, &a3);
        }
        bits &= bits - 1u;
        loop {
            if bits != 0u || aword + 1u >= analytic_words() {
                break;
            }
            aword += 1u;
            bits = row_or(entered_analytic4(aword, r, inv0, inv1, inv2, inv3, vec4<f32>(a0.hit.t, a1.hit.t, a2.hit.t, a3.hit.t), live));
        }
        continuing {
            break if bits == 0u || (shadow && !row_any(any(live)));
        }
    }
    if !PACKED_NODES {
        return Trace4(a0, a1, a2, a3);
    }
    if !FLAT_INSTANCES {
        // The world mesh alone, in world space.
        let w = row_flat_object(params.flat_analytic, lane);
        let t_max = vec4<f32>(a0.hit.t, a1.hit.t, a2.hit.t, a3.hit.t);
        let m = traverse_packet4(w.root, NO_MATERIAL, Rays4(r.o0, r.d0, r.o1, r.d1, r.o2, r.d2, r.o3, r.d3, t_max, live), shadow);
        return Trace4(join_flat(a0, m.a, w.flags), join_flat(a1, m.b, w.flags), join_flat(a2, m.c, w.flags), join_flat(a3, m.d, w.flags));
    }
    // The meshes some ray of the row enters before its nearest hit so far, a word of 32
    // at a time (as in `traverse_flat1`).
    var word = 0u;
    var meshes = row_or(entered_meshes4(0u, r, inv0, inv1, inv2, inv3, vec4<f32>(a0.hit.t, a1.hit.t, a2.hit.t, a3.hit.t), live));
    loop {
        if meshes != 0u {
            let obj = row_flat_object(params.flat_analytic + 32u * word + first_entered(meshes), lane);
            let t_max = vec4<f32>(a0.hit.t, a1.hit.t, a2.hit.t, a3.hit.t);
            let o0 = to_object_point(obj, r.o0);
            let o1 = to_object_point(obj, r.o1);
            let o2 = to_object_point(obj, r.o2);
            let o3 = to_object_point(obj, r.o3);
            let d0 = to_object_vector(obj, r.d0);
            let d1 = to_object_vector(obj, r.d1);
            let d2 = to_object_vector(obj, r.d2);
            let d3 = to_object_vector(obj, r.d3);
            let m = traverse_packet4(obj.root, obj.material, Rays4(o0, d0, o1, d1, o2, d2, o3, d3, t_max, live), shadow);
            a0 = join_flat(a0, m.a, obj.flags);
            a1 = join_flat(a1, m.b, obj.flags);
            a2 = join_flat(a2, m.c, obj.flags);
            a3 = join_flat(a3, m.d, obj.flags);
            if shadow {
                live = live & vec4<bool>(a0.transmittance != 0.0, a1.transmittance != 0.0, a2.transmittance != 0.0, a3.transmittance != 0.0);
            }
        }
        meshes &= meshes - 1u;
        loop {
            if meshes != 0u || word + 1u >= mesh_words() {
                break;
            }
            word += 1u;
            meshes = row_or(entered_meshes4(word, r, inv0, inv1, inv2, inv3, vec4<f32>(a0.hit.t, a1.hit.t, a2.hit.t, a3.hit.t), live));
        }
        continuing {
            break if meshes == 0u || (shadow && !row_any(any(live)));
        }
    }
    return Trace4(a0, a1, a2, a3);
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
    let lane = subgroupExclusiveAdd(1u) & 7u;
    var sp = 0u;
    var current = root;
    loop {
        loop {
            if (current & PACKED_LEAF) != 0u {
                break;
            }
            let n = row_node(current, lane);
            let c = ray_children(n, o, inv, t.hit.t, alive, shadow);
            let entered = row_or(u32(c.x));
            let left_first = entered == 3u && row_sum(c.y) >= 0i;
            current = descend(n.bounds_b_children.zw, entered, left_first, &sp);
        }
        if current == PACKED_NONE {
            break;
        }
        let range = packed_leaf_range(current);
        for (var k = range.x; k < range.y; k++) {
            ray_triangle(row_triangle(k, lane), k, material, o, d, shadow, &t, &alive);
        }
        if shadow && !row_any(alive) {
            break;
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        current = stack[sp];
    }
    return t;
}

// `traverse_flat4` with one ray per lane.
fn traverse_flat1(o: vec3<f32>, d: vec3<f32>, t_max: f32, live: bool, shadow: bool) -> Trace {
    let lane = subgroupExclusiveAdd(1u) & 7u;
    var a = Trace(no_hit(t_max), 1.0);
    var alive = live;
    let inv_d = safe_inverse(d);
    // The analytic objects some ray of the row enters, one pass each (at least one: the
    // loop's exit test is at its end, see `trace_radiance_row`).
    // A word of 32 at a time, each found as the walk reaches its word.
    var aword = 0u;
    var bits = row_or(entered_analytic(0u, o, inv_d, t_max, alive));
    loop {
        if bits != 0u {
            let obj = row_flat_object(32u * aword + first_entered(bits), lane);
            alive = alive && !cross_analytic(obj, obj.root, o, d, shadow, &a);
        }
        bits &= bits - 1u;
        loop {
            if bits != 0u || aword + 1u >= analytic_words() {
                break;
            }
            aword += 1u;
            bits = row_or(entered_analytic(aword, o, inv_d, a.hit.t, alive));
        }
        // Shadow rays leave once the row's are all blocked (1.03x to 1.08x, paired).
        continuing {
            break if bits == 0u || (shadow && !row_any(alive));
        }
    }
    if !PACKED_NODES {
        return a;
    }
    if !FLAT_INSTANCES {
        // The world mesh alone, in world space.
        let w = row_flat_object(params.flat_analytic, lane);
        return join_flat(a, traverse_packet1(w.root, NO_MATERIAL, o, d, a.hit.t, alive, shadow), w.flags);
    }
    // The meshes some ray of the row enters before its nearest hit so far, one word of
    // 32 at a time, each found as the walk reaches its word.
    var word = 0u;
    var meshes = row_or(entered_meshes(0u, o, inv_d, a.hit.t, alive));
    loop {
        if meshes != 0u {
            let obj = row_flat_object(params.flat_analytic + 32u * word + first_entered(meshes), lane);
            let m = traverse_packet1(obj.root, obj.material, to_object_point(obj, o), to_object_vector(obj, d), a.hit.t, alive, shadow);
            a = join_flat(a, m, obj.flags);
            alive = alive && !(shadow && a.transmittance == 0.0);
        }
        meshes &= meshes - 1u;
        loop {
            if meshes != 0u || word + 1u >= mesh_words() {
                break;
            }
            word += 1u;
            meshes = row_or(entered_meshes(word, o, inv_d, a.hit.t, alive));
        }
        continuing {
            break if meshes == 0u || (shadow && !row_any(alive));
        }
    }
    return a;
}

// The trace `a` joined with a mesh's `mesh` (traced up to `a`'s hit): the mesh's hit
// where it found one (as a hit of object `object`), the product of both transmittances.
fn join_flat(a: Trace, mesh: Trace, object: u32) -> Trace {
    var r = a;
    if mesh.hit.prim != NO_HIT {
        r.hit = mesh.hit;
        r.hit.object = object;
    }
    r.transmittance = a.transmittance * mesh.transmittance;
    return r;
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
