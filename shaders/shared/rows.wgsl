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
// without a ray tree). Its contract: every call of `traverse_row` is made by all 8 lanes
// of the subgroup together; a lane without a ray rides along with `live` false. While
// PACKETS is on, trace.wgsl and shade.wgsl keep the lanes together for that.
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

// `traverse_packed` for the whole row: descend together until a leaf (a child is
// entered when any lane's ray enters its box before that lane's nearest hit; where both
// are, in the order most lanes prefer), then test the leaf's triangles in every lane.
// Shadow rays leave the walk once blocked, the row once all of its rays are.
fn traverse_packet(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool, live: bool) -> Trace {
    var result = Trace(no_hit(t_max), 1.0);
    let inv_d = safe_inverse(dir);
    // Every lane of the row is here: its rank is its index.
    let lane = subgroupExclusiveAdd(1u) & 7u;
    var alive = live;
    var sp = 0u;
    var current = params.packed_root;
    loop {
        loop {
            if (current & PACKED_LEAF) != 0u {
                break;
            }
            let n = row_node(current, lane);
            let children = n.bounds_b_children.zw;
            let entry = enter_children(n, origin, inv_d, result.hit.t);
            let near = entry.near;
            let hit = entry.hit & vec2<bool>(alive);
            // Bit 0: some lane enters the left child, bit 1: the right one.
            let entered = row_or(select(0u, 1u, hit.x) | select(0u, 2u, hit.y));
            if entered == 3u {
                let vote = select(0i, select(-1i, 1i, enter_left_first(near.x, near.y, shadow)), hit.x && hit.y);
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
            let r = intersect_triangle(tri, origin, dir, result.hit.t);
            if alive && r.x != T_INF && cross_surface(&result, shadow, tri.material, Hit(r.x, r.y, r.z, 0u, k, PART_SURFACE)) {
                alive = false;
            }
        }
        if shadow && row_or(u32(alive)) == 0u {
            break;
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        current = stack[sp];
    }
    return result;
}

// Trace this lane's ray (`live`), or only take part in the row's walk. Called by all
// lanes of the row together (see the top of this module).
fn traverse_row(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool, live: bool) -> Trace {
    if !TWO_LEVEL && PACKED_NODES && !RAY_TREE {
        return traverse_packet(origin, dir, t_max, shadow, live);
    }
    // Not a scene the host chooses packets for (the condition is constant, so only one
    // of the two walks is compiled).
    if !live {
        return Trace(no_hit(t_max), 1.0);
    }
    return traverse(origin, dir, t_max, shadow);
}
