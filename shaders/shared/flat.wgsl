// The row packets' walks of a flat scene (FLAT; src/buffers/flat.rs builds its table):
// the row finds the analytic objects and meshes some ray of it enters from uniform
// tables of their boxes, a word of 32 bits at a time, tests the analytic ones and walks
// each mesh's packed BVH (shared/rows.wgsl's `traverse_packet4`, `traverse_packet1`).
// Part of the row packets: with shared/rows.wgsl in place of shared/lanes.wgsl. Twin:
// `traverse_flat` in src/cpu/bvh.rs.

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
// FLAT_ANALYTIC_GROUPED; `entered_groups`).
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
// `&&` and `||` here, not `&` and `|` as in the triangle test: Mesa 25 branches over the
// box test where no ray of the row is live (0.92x with `&` on spheres.toml, twentieth
// stop); Mesa 22.3 is level either way.
fn enters_flat(i: u32, lane: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> bool {
    let b = row_flat_box(i, lane);
    return live && (b.lo.w != 0.0 || box_entry(b.lo.xyz, b.hi.xyz, o, inv_d, t_max) != T_INF);
}

// The entries [first, first + n) (n at most 32) whose box this lane's ray enters: bit k
// for entry first + k. Called by all lanes of the row together (`row_flat_box`).
fn entered_flat(first: u32, n: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let lane = row_lane;
    var bits = 0u;
    for (var k = 0u; k < n; k++) {
        bits |= select(0u, 1u << k, enters_flat(first + k, lane, o, inv_d, t_max, live));
    }
    return bits;
}

// The groups [span.x, span.x + span.y) (at most 32: `mesh_group_span`,
// `analytic_group_span`) whose box some ray of the row enters, bit g for group
// `span.x + g`, the same in every lane. A group's box holds the boxes of its FLAT_GROUP entries, so only the entries of
// these can be entered (on Mesa 22.3, the box tests of 64 instances that a camera ray
// missed cost more than its walk of the floor; docs/performance.md). Called by all lanes
// of the row together.
fn entered_groups(span: vec2<u32>, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let lane = row_lane;
    var groups = 0u;
    for (var g = 0u; g < span.y; g++) {
        groups |= select(0u, 1u << g, enters_flat(FLAT_OBJECTS + span.x + g, lane, o, inv_d, t_max, live));
    }
    return row_or(groups);
}

// `entered_groups` for a lane's four rays.
fn entered_groups4(span: vec2<u32>, r: Rays4, inv0: vec3<f32>, inv1: vec3<f32>, inv2: vec3<f32>, inv3: vec3<f32>, t_max: vec4<f32>, live: vec4<bool>) -> u32 {
    return entered_groups(span, r.o0, inv0, t_max.x, live.x) | entered_groups(span, r.o1, inv1, t_max.y, live.y)
        | entered_groups(span, r.o2, inv2, t_max.z, live.z) | entered_groups(span, r.o3, inv3, t_max.w, live.w);
}

// `entered_flat` for entries [first, first + n) (n at most 32) of the groups in `groups`
// alone (bit g: entries first + 8g to first + 8g + 7; the same in every lane): the bits
// are `entered_flat`'s. Called by all lanes of the row together.
fn entered_in_groups(first: u32, n: u32, groups_in: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let lane = row_lane;
    var groups = groups_in;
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

// The groups of word `word` among `groups` (bits from 0; 32 / FLAT_GROUP groups a
// word, so the 32 bits of `groups` cover FLAT_GROUP words).
fn groups_in_word(groups: u32, word: u32) -> u32 {
    let per_word = 32u / FLAT_GROUP;
    return select(0u, (groups >> (per_word * word)) & ((1u << per_word) - 1u), word < FLAT_GROUP);
}

// The words a walk takes, bit w for word w: with `grouped`, those that hold a group in
// `groups` (a word none of whose groups the row enters is skipped whole: spheres.toml
// 1.23x on Mesa 22.3, 1.16x on Mesa 25, twenty-first stop); else word 0 alone.
fn words_to_walk(grouped: bool, groups: u32) -> u32 {
    if !grouped {
        return 1u;
    }
    var words = 0u;
    for (var w = 0u; w < FLAT_GROUP; w++) {
        words |= select(0u, 1u << w, groups_in_word(groups, w) != 0u);
    }
    return words;
}

// The lowest entry of `bits` (31 when there is none, so that a pass over none reads
// inside the table).
fn first_entered(bits: u32) -> u32 {
    return min(firstTrailingBit(bits), 31u);
}

// The lowest word of `words` (`words_to_walk`; 0 when there is none, so that the pass
// over none reads inside the table).
fn first_word(words: u32) -> u32 {
    return select(0u, firstTrailingBit(words), words != 0u);
}

// The group boxes of the flat table's meshes (FLAT_GROUPED): the first and how many.
fn mesh_group_span() -> vec2<u32> {
    return vec2<u32>(0u, (params.flat_meshes + FLAT_GROUP - 1u) / FLAT_GROUP);
}

// The flat table's meshes this lane's ray enters, 32 to a `word`, of the groups in
// `groups` (`entered_groups` of `mesh_group_span`) where FLAT_GROUPED.
fn entered_meshes(word: u32, groups: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let first = 32u * word;
    let n = min(params.flat_meshes - min(first, params.flat_meshes), 32u);
    if FLAT_GROUPED {
        return entered_in_groups(params.flat_analytic + first, n, groups_in_word(groups, word), o, inv_d, t_max, live);
    }
    return entered_flat(params.flat_analytic + first, n, o, inv_d, t_max, live);
}

// The group boxes of the flat table's analytic objects (FLAT_ANALYTIC_GROUPED): the
// first and how many.
fn analytic_group_span() -> vec2<u32> {
    return vec2<u32>(FLAT_MESH_GROUPS, (params.flat_analytic + FLAT_GROUP - 1u) / FLAT_GROUP);
}

// The flat table's analytic objects this lane's ray enters, 32 to a `word`, of the
// groups in `groups` (`entered_groups` of `analytic_group_span`) where FLAT_ANALYTIC_GROUPED.
fn entered_analytic(word: u32, groups: u32, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32, live: bool) -> u32 {
    let first = 32u * word;
    let n = analytic_in_word(word);
    if FLAT_ANALYTIC_GROUPED {
        return entered_in_groups(first, n, groups_in_word(groups, word), o, inv_d, t_max, live);
    }
    return entered_flat(first, n, o, inv_d, t_max, live);
}

// The flat table's analytic objects in `word` (32 at most).
fn analytic_in_word(word: u32) -> u32 {
    return min(params.flat_analytic - min(32u * word, params.flat_analytic), 32u);
}

// `entered_analytic` for a lane's four rays: the analytic objects any of them enters.
fn entered_analytic4(word: u32, groups: u32, r: Rays4, inv0: vec3<f32>, inv1: vec3<f32>, inv2: vec3<f32>, inv3: vec3<f32>, t_max: vec4<f32>, live: vec4<bool>) -> u32 {
    return entered_analytic(word, groups, r.o0, inv0, t_max.x, live.x) | entered_analytic(word, groups, r.o1, inv1, t_max.y, live.y)
        | entered_analytic(word, groups, r.o2, inv2, t_max.z, live.z) | entered_analytic(word, groups, r.o3, inv3, t_max.w, live.w);
}

// `entered_meshes` for a lane's four rays: the meshes any of them enters.
fn entered_meshes4(word: u32, groups: u32, r: Rays4, inv0: vec3<f32>, inv1: vec3<f32>, inv2: vec3<f32>, inv3: vec3<f32>, t_max: vec4<f32>, live: vec4<bool>) -> u32 {
    return entered_meshes(word, groups, r.o0, inv0, t_max.x, live.x) | entered_meshes(word, groups, r.o1, inv1, t_max.y, live.y)
        | entered_meshes(word, groups, r.o2, inv2, t_max.z, live.z) | entered_meshes(word, groups, r.o3, inv3, t_max.w, live.w);
}

// A flat scene (FLAT) for the whole row, four rays per lane: each lane tests its rays
// against every analytic object (the same object in every lane at a time), then the row
// walks each mesh's packed BVH (in the mesh's space) up to each ray's nearest hit so far.
// Shadow rays that are blocked ride along dead. Twin: `traverse_flat` in src/cpu/bvh.rs.
fn traverse_flat4(r: Rays4, shadow: bool) -> Trace4 {
    let lane = row_lane;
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
    // An outer loop over the words, an inner one over a word's objects: more than one
    // word only with more than 32 analytic objects (FLAT_ANALYTIC_GROUPED; without, the
    // outer loop is one pass), and then only the words with a group some ray enters, all
    // groups tested first (`words_to_walk`). A word's next entries found inside the
    // objects' loop instead cost every object's pass a masked pass of the word's box
    // tests on Mesa 22.3 (and on Mesa 25, whose lanes do not know the row's bits are the
    // same in all): spheres.toml 1.06x to 1.10x on both; skipping the words without an
    // entered group another 1.16x to 1.23x (twenty-first stop).
    var groups = 0u;
    if FLAT_ANALYTIC_GROUPED {
        groups = entered_groups4(analytic_group_span(), r, inv0, inv1, inv2, inv3, r.t_max, live);
    }
    var words = words_to_walk(FLAT_ANALYTIC_GROUPED, groups);
    loop {
        let aword = first_word(words);
        var bits = row_or(entered_analytic4(aword, groups, r, inv0, inv1, inv2, inv3, vec4<f32>(a0.hit.t, a1.hit.t, a2.hit.t, a3.hit.t), live));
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
            continuing {
                break if bits == 0u || (shadow && !row_any(any(live)));
            }
        }
        words &= words - 1u;
        continuing {
            break if !FLAT_ANALYTIC_GROUPED || words == 0u || (shadow && !row_any(any(live)));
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
    var mgroups = 0u;
    if FLAT_GROUPED {
        mgroups = entered_groups4(mesh_group_span(), r, inv0, inv1, inv2, inv3, vec4<f32>(a0.hit.t, a1.hit.t, a2.hit.t, a3.hit.t), live);
    }
    var mwords = words_to_walk(FLAT_GROUPED, mgroups);
    loop {
        let word = first_word(mwords);
        var meshes = row_or(entered_meshes4(word, mgroups, r, inv0, inv1, inv2, inv3, vec4<f32>(a0.hit.t, a1.hit.t, a2.hit.t, a3.hit.t), live));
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
            continuing {
                break if meshes == 0u || (shadow && !row_any(any(live)));
            }
        }
        // More than one word only with more than 32 meshes (FLAT_GROUPED).
        mwords &= mwords - 1u;
        continuing {
            break if !FLAT_GROUPED || mwords == 0u || (shadow && !row_any(any(live)));
        }
    }
    return Trace4(a0, a1, a2, a3);
}

// `traverse_flat4` with one ray per lane.
fn traverse_flat1(o: vec3<f32>, d: vec3<f32>, t_max: f32, live: bool, shadow: bool) -> Trace {
    let lane = row_lane;
    var a = Trace(no_hit(t_max), 1.0);
    var alive = live;
    let inv_d = safe_inverse(d);
    // The analytic objects some ray of the row enters, one pass each (at least one: the
    // loop's exit test is at its end, see `trace_radiance_row`).
    // A word of 32 at a time, as in `traverse_flat4`.
    var groups = 0u;
    if FLAT_ANALYTIC_GROUPED {
        groups = entered_groups(analytic_group_span(), o, inv_d, t_max, alive);
    }
    var words = words_to_walk(FLAT_ANALYTIC_GROUPED, groups);
    loop {
        let aword = first_word(words);
        var bits = row_or(entered_analytic(aword, groups, o, inv_d, a.hit.t, alive));
        loop {
            if bits != 0u {
                let obj = row_flat_object(32u * aword + first_entered(bits), lane);
                alive = alive && !cross_analytic(obj, obj.root, o, d, shadow, &a);
            }
            bits &= bits - 1u;
            // Shadow rays leave once the row's are all blocked (1.03x to 1.08x, paired).
            continuing {
                break if bits == 0u || (shadow && !row_any(alive));
            }
        }
        words &= words - 1u;
        continuing {
            break if !FLAT_ANALYTIC_GROUPED || words == 0u || (shadow && !row_any(alive));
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
    // 32 at a time (as the analytic objects).
    var mgroups = 0u;
    if FLAT_GROUPED {
        mgroups = entered_groups(mesh_group_span(), o, inv_d, a.hit.t, alive);
    }
    var mwords = words_to_walk(FLAT_GROUPED, mgroups);
    loop {
        let word = first_word(mwords);
        var meshes = row_or(entered_meshes(word, mgroups, o, inv_d, a.hit.t, alive));
        loop {
            if meshes != 0u {
                let obj = row_flat_object(params.flat_analytic + 32u * word + first_entered(meshes), lane);
                let m = traverse_packet1(obj.root, obj.material, to_object_point(obj, o), to_object_vector(obj, d), a.hit.t, alive, shadow);
                a = join_flat(a, m, obj.flags);
                alive = alive && !(shadow && a.transmittance == 0.0);
            }
            meshes &= meshes - 1u;
            continuing {
                break if meshes == 0u || (shadow && !row_any(alive));
            }
        }
        mwords &= mwords - 1u;
        continuing {
            break if !FLAT_GROUPED || mwords == 0u || (shadow && !row_any(alive));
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
