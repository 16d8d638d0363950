// Each lane walks the BVH alone: the form of this module wherever the row packets of
// shared/rows.wgsl are not used (no subgroups of exactly 8 lanes, a GL adapter, scenes
// with several objects or a ray tree). Twin: src/cpu/bvh.rs.

const PACKETS: bool = false;

// Add this lane's shadow rays to the count.
fn add_shadow_rays(n: u32) {
    atomicAdd(&counters[0], n);
}

// Trace this lane's ray (`live`); a lane without one (`live` false, which only the row
// packets ask for) traces nothing.
fn traverse_row(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool, live: bool) -> Trace {
    if !live {
        return Trace(no_hit(t_max), 1.0);
    }
    return traverse(origin, dir, t_max, shadow);
}
