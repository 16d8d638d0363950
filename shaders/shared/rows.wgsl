// Packet traversal: the 8 lanes of a subgroup (one SIMD row on llvmpipe) walk the packed
// BVH together, one node at a time, each lane testing its own ray against the node's
// boxes, so that a node is loaded once per row instead of once per lane: lane k loads
// word k and broadcasts hand the words to the others. llvmpipe turns every word of a
// load with a per-lane address into a loop over the lanes, so a node costs one such loop
// instead of eight (lavapipe, bunny / dragon: 7.2 / 8.6 -> 10.2 / 11.9 Mrays/s, see
// docs/performance.md).
//
// This module replaces shared/lanes.wgsl (each lane walks alone) where the host chose
// it (src/gpu/mod.rs: subgroups of exactly 8 lanes; the scene one mesh in world space
// without a ray tree). There each lane traces two pixels, so that a row's walk serves 16
// rays. Its contract: every call of `traverse_row2` is made by all 8 lanes of the
// subgroup together; a ray that does not exist rides along with `live` false. While
// PACKETS is on, trace.wgsl (`main_pairs`) and shade.wgsl (`shade_pair`) keep the lanes
// together for that.
// Twin: the per-ray walk in src/cpu/bvh.rs, whose hits it finds (it takes the children
// in the order most of the row's rays prefer).

const PACKETS: bool = true;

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
    let total = subgroupBroadcast(n, 0u) + subgroupBroadcast(n, 1u) + subgroupBroadcast(n, 2u) + subgroupBroadcast(n, 3u)
        + subgroupBroadcast(n, 4u) + subgroupBroadcast(n, 5u) + subgroupBroadcast(n, 6u) + subgroupBroadcast(n, 7u);
    if subgroupExclusiveAdd(1u) == 0u {
        atomicAdd(&counters[0], total);
    }
}

// Packed node `i`, the same in every lane; `lane` is this lane's index in the row.
fn row_node(i: u32, lane: u32) -> PackedNode {
    let w = packed_node_word(i, lane);
    return PackedNode(
        vec4<u32>(subgroupBroadcast(w, 0u), subgroupBroadcast(w, 1u), subgroupBroadcast(w, 2u), subgroupBroadcast(w, 3u)),
        vec4<u32>(subgroupBroadcast(w, 4u), subgroupBroadcast(w, 5u), subgroupBroadcast(w, 6u), subgroupBroadcast(w, 7u)),
    );
}

// Triangle `i`, the same in every lane: lanes 0-7 load v0, e1 and the x and y of e2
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

// `traverse_packed` for the whole row, two rays per lane (a lane traces two pixels):
// descend together until a leaf (a child is entered when any ray of the row enters its
// box before that ray's nearest hit; where both are, in the order most rays prefer),
// then test the leaf's triangles against every ray. Shadow rays leave the walk once
// blocked, the row once all of its rays are. Two rays per lane share each node's load
// and the row's decisions among 16 rays: about +30% over one ray per lane (4
// interleaved runs, bunny and dragon), though the row walks more nodes.
fn traverse_packet2(o0: vec3<f32>, d0: vec3<f32>, t_max0: f32, live0: bool, o1: vec3<f32>, d1: vec3<f32>, t_max1: f32, live1: bool, shadow: bool) -> Trace2 {
    var r0 = Trace(no_hit(t_max0), 1.0);
    var r1 = Trace(no_hit(t_max1), 1.0);
    let inv0 = safe_inverse(d0);
    let inv1 = safe_inverse(d1);
    // Every lane of the row is here: its rank is its index.
    let lane = subgroupExclusiveAdd(1u) & 7u;
    var alive0 = live0;
    var alive1 = live1;
    var sp = 0u;
    var current = params.packed_root;
    loop {
        loop {
            if (current & PACKED_LEAF) != 0u {
                break;
            }
            let n = row_node(current, lane);
            let children = n.bounds_b_children.zw;
            let e0 = enter_children(n, o0, inv0, r0.hit.t);
            let e1 = enter_children(n, o1, inv1, r1.hit.t);
            let hit0 = e0.hit & vec2<bool>(alive0);
            let hit1 = e1.hit & vec2<bool>(alive1);
            // Bit 0: some ray enters the left child, bit 1: the right one.
            let entered = row_or(select(0u, 1u, hit0.x || hit1.x) | select(0u, 2u, hit0.y || hit1.y));
            if entered == 3u {
                let vote = select(0i, select(-1i, 1i, enter_left_first(e0.near.x, e0.near.y, shadow)), hit0.x && hit0.y)
                    + select(0i, select(-1i, 1i, enter_left_first(e1.near.x, e1.near.y, shadow)), hit1.x && hit1.y);
                let left_first = row_sum(vote) >= 0i;
                current = select(children.y, children.x, left_first);
                stack[sp] = select(children.x, children.y, left_first);
                sp += 1u;
            } else if entered != 0u {
                current = select(children.y, children.x, entered == 1u);
            } else if sp == 0u {
                current = PACKED_NONE;
            } else {
                sp -= 1u;
                current = stack[sp];
            }
        }
        if current == PACKED_NONE {
            break;
        }
        let first = current & 0x07ffffffu;
        let count = (current >> 27u) & 15u;
        for (var k = first; k < first + count; k++) {
            let tri = row_triangle(k, lane);
            let h0 = intersect_triangle(tri, o0, d0, r0.hit.t);
            if alive0 && h0.x != T_INF && cross_surface(&r0, shadow, tri.material, Hit(h0.x, h0.y, h0.z, 0u, k, PART_SURFACE)) {
                alive0 = false;
            }
            let h1 = intersect_triangle(tri, o1, d1, r1.hit.t);
            if alive1 && h1.x != T_INF && cross_surface(&r1, shadow, tri.material, Hit(h1.x, h1.y, h1.z, 0u, k, PART_SURFACE)) {
                alive1 = false;
            }
        }
        if shadow && row_or(u32(alive0 || alive1)) == 0u {
            break;
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        current = stack[sp];
    }
    return Trace2(r0, r1);
}

// Trace this lane's two rays (each where `live`). Called by all lanes of the row
// together (see the top of this module).
fn traverse_row2(o0: vec3<f32>, d0: vec3<f32>, t_max0: f32, live0: bool, o1: vec3<f32>, d1: vec3<f32>, t_max1: f32, live1: bool, shadow: bool) -> Trace2 {
    if !TWO_LEVEL && PACKED_NODES && !RAY_TREE {
        return traverse_packet2(o0, d0, t_max0, live0, o1, d1, t_max1, live1, shadow);
    }
    // Not a scene the host chooses packets for (the condition is constant, so only one
    // of the two walks is compiled).
    return Trace2(traverse_live(o0, d0, t_max0, shadow, live0), traverse_live(o1, d1, t_max1, shadow, live1));
}
