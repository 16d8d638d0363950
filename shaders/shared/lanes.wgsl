// Each lane walks the BVH alone: the form of this module wherever the row packets of
// shared/rows.wgsl are not used (no subgroups of exactly 8 lanes, a GL adapter, scenes
// over the flat table's limits: more than 128 analytic objects or 96 meshes). Twin:
// src/cpu/bvh.rs.

const PACKETS: bool = false;

// What the row packets' entry points take (shared/rows.wgsl's, without the lane: the
// packets' entry points are compiled out here, and a device without subgroups has no
// lane index).
struct RowInvocation {
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
}

// The invocation's place in an 8x8 workgroup (as shared/rows.wgsl's).
fn row_enter(inv: RowInvocation) -> vec3<u32> {
    return vec3<u32>(inv.index & 7u, inv.index >> 3u, 0u);
}

// Add this lane's shadow rays to the count.
fn add_shadow_rays(n: u32) {
    atomicAdd(&counters[0], n);
}

// Add this lane's secondary rays to the count.
fn add_secondary_rays(n: u32) {
    atomicAdd(&counters[1], n);
}

// Trace this lane's four rays, one after the other. (Only the row packets' trace path,
// compiled out here, traces four pixels per lane.)
fn traverse_row4(r: Rays4, shadow: bool) -> Trace4 {
    return traverse_each4(r, shadow);
}

// One ray per lane: `traverse` where `live`. (Only the row packets' ray tree, compiled
// out here, calls it.)
fn traverse_row1(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool, live: bool) -> Trace {
    return traverse_live(origin, dir, t_max, shadow, live);
}

// Light `i` of the light table (trace.wgsl), read by this lane alone (a row of one).
fn row_light(i: u32) -> Light {
    return table_light(i);
}

// `x` itself (a row of one).
fn row_or(x: u32) -> u32 {
    return x;
}

// Whether `b` holds in this lane (a row of one).
fn row_any(b: bool) -> bool {
    return b;
}

// Always (a row of one).
fn row_first() -> bool {
    return true;
}

// `n` itself (a row of one).
fn row_total(n: u32) -> u32 {
    return n;
}
