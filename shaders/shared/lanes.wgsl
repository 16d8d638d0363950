// Each lane walks the BVH alone: the form of this module wherever the row packets of
// shared/rows.wgsl are not used (no subgroups of exactly 8 lanes, a GL adapter, scenes
// with several objects or a ray tree). Twin: src/cpu/bvh.rs.

const PACKETS: bool = false;

// Add this lane's shadow rays to the count.
fn add_shadow_rays(n: u32) {
    atomicAdd(&counters[0], n);
}

// Trace this lane's two rays (each where `live`), one after the other. (Only the row
// packets' trace path, compiled out here, traces two pixels per lane.)
fn traverse_row2(o0: vec3<f32>, d0: vec3<f32>, t_max0: f32, live0: bool, o1: vec3<f32>, d1: vec3<f32>, t_max1: f32, live1: bool, shadow: bool) -> Trace2 {
    return Trace2(traverse_live(o0, d0, t_max0, shadow, live0), traverse_live(o1, d1, t_max1, shadow, live1));
}
