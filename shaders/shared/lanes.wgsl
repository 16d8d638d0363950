// Each lane walks the BVH alone: the form of this module wherever the row packets of
// shared/rows.wgsl are not used (no subgroups of exactly 8 lanes, a GL adapter, scenes
// with several objects or a ray tree). Twin: src/cpu/bvh.rs.

const PACKETS: bool = false;

// Add this lane's shadow rays to the count.
fn add_shadow_rays(n: u32) {
    atomicAdd(&counters[0], n);
}

// Trace this lane's four rays, one after the other. (Only the row packets' trace path,
// compiled out here, traces four pixels per lane.)
fn traverse_row4(r: Rays4, shadow: bool) -> Trace4 {
    return traverse_each4(r, shadow);
}
