// The wavefront form of the row packets' trace (`main_rows` in two kernels): `main_hits`
// finds every camera ray's nearest hit and queues the rows of 8 lanes where one hit
// something; `main_shade`, dispatched indirectly over that queue only, shades those rows
// and walks their ray trees. Mesa 22.3's llvmpipe runs every line of a kernel for every
// row, whatever its lanes need (docs/performance.md, thirteenth stop): a row whose
// camera rays all miss cost the whole shading block in `main_rows`, and here costs only
// its walk. The host takes this form where it suits the device (src/gpu/wavefront.rs,
// `wavefront_suits`). Twin: `trace_radiance` in src/cpu/trace.rs (the same rays, ray by
// ray). Part of the trace stage: uses its bindings and helpers (shaders/trace.wgsl).

// Each camera ray's nearest hit (`no_hit` where it missed), indexed as `samples`
// (`sample_index`): `t`, `u`, `v` and `object` with `part` (`wave_hit`) in one word
// each, `prim` in `wave_prims`. Two stores and two loads a lane: Mesa 22.3 stores and
// loads a storage buffer lane by lane, one loop per access, so six words of a `Hit`
// cost six loops and a vector of four one.
@group(0) @binding(90) var<storage, read_write> wave_hits: array<vec4<u32>>;
// Each camera ray's `Hit.prim`, indexed as `wave_hits`.
@group(0) @binding(93) var<storage, read_write> wave_prims: array<u32>;
// The rows queued for `main_shade`, each as its workgroup in `main_hits`' dispatch and
// its row in it (`wave_row`).
@group(0) @binding(91) var<storage, read_write> wave_rows: array<u32>;
// `main_shade`'s indirect dispatch (workgroups in x, y, z; the host sets them to 0, 1, 1),
// then the number of rows queued.
@group(0) @binding(92) var<storage, read_write> wave_count: array<atomic<u32>, 4>;

// The rows of 8 lanes that `main_shade`'s workgroups each take from the queue.
const WAVE_ROWS: u32 = 8u;

// Row `lid.y` of workgroup `wg` of `main_hits`' dispatch, as one word: 12 bits of
// `wg.x`, 12 of `wg.y` (trace windows of up to 32768 pixels a side), 3 of `lid.y`; so
// that `main_shade` finds it with shifts, not divisions (llvmpipe divides lane by lane).
fn wave_row(wg: vec3<u32>, lid: vec3<u32>) -> u32 {
    return wg.x | (wg.y << 12u) | (lid.y << 24u);
}

// The workgroup of `main_hits` that ran `row` (`wave_row`), and the row's local y in it.
fn wave_group(row: u32) -> vec4<u32> {
    return vec4<u32>(row & 0xfffu, (row >> 12u) & 0xfffu, 0u, row >> 24u);
}

// `hit` as a `wave_hits` entry: `part` (at most 2) in the top two bits of `object`
// (object indices stay far below 2^30: a storage binding holds fewer objects).
fn wave_hit(hit: Hit) -> vec4<u32> {
    let word = select(hit.object | (hit.part << 30u), NO_HIT, hit.object == NO_HIT);
    return vec4<u32>(bitcast<u32>(hit.t), bitcast<u32>(hit.u), bitcast<u32>(hit.v), word);
}

// The `Hit` of a `wave_hits` entry `w` and its `prim`.
fn wave_hit_of(w: vec4<u32>, prim: u32) -> Hit {
    let found = w.w != NO_HIT;
    let object = select(NO_HIT, w.w & 0x3fffffffu, found);
    let part = select(0u, w.w >> 30u, found);
    return Hit(bitcast<f32>(w.x), bitcast<f32>(w.y), bitcast<f32>(w.z), object, prim, part);
}

// The first kernel: each camera ray's nearest hit, walked by the row together as in
// `main_rows`. A row where some camera ray hit is queued (one atomic per row) and left
// to `main_shade` whole; the samples of a row whose rays all missed are the background.
@compute @workgroup_size(64)
fn main_hits(inv: RowInvocation) {
    let wg = inv.wg;
    let lid = row_enter(inv);
    load_uniforms();
    let id = block_pixel(wg, lid);
    let live = window_pixel(id);
    var any_hit = false;
    for (var s = 0u; s < tile.sample_count; s++) {
        let at = sample_at(id, s);
        let ray = camera_ray(at.x, at.y);
        let hit = traverse_row1(ray.origin, ray.dir, T_INF, false, live).hit;
        any_hit = any_hit | (live & (hit.object != NO_HIT));
        if live {
            let k = sample_index(id, s);
            wave_hits[k] = wave_hit(hit);
            wave_prims[k] = hit.prim;
        }
    }
    if row_any(any_hit) {
        if row_first() {
            let q = atomicAdd(&wave_count[3], 1u);
            wave_rows[q] = wave_row(wg, lid);
            if q % WAVE_ROWS == 0u {
                atomicAdd(&wave_count[0], 1u);
            }
        }
        return;
    }
    for (var s = 0u; s < tile.sample_count; s++) {
        write_sample(id, s, sample_at(id, s), params.background, miss_aov(), 0u);
    }
    add_to_film(id, 0u);
}

// The second kernel: the queued rows, `WAVE_ROWS` per workgroup, each shaded and its ray
// trees walked as in `main_rows` from the hits `main_hits` found, its samples written
// in the same order (so the film is the same to the bit). Rows past the queue's end (in
// the last workgroup) ride along dead.
@compute @workgroup_size(64)
fn main_shade(inv: RowInvocation) {
    let wg = inv.wg;
    let lid = row_enter(inv);
    load_uniforms();
    let q = wg.x * WAVE_ROWS + lid.y;
    let queued = q < atomicLoad(&wave_count[3]);
    let at_row = wave_group(wave_rows[select(0u, q, queued)]);
    let id = block_pixel(at_row.xyz, vec3<u32>(lid.x, at_row.w, 0u));
    let live = queued && window_pixel(id);
    for (var s = 0u; s < tile.sample_count; s++) {
        let at = sample_at(id, s);
        var hit = no_hit(T_INF);
        if live {
            let k = sample_index(id, s);
            hit = wave_hit_of(wave_hits[k], wave_prims[k]);
        }
        let found = live & (hit.object != NO_HIT);
        var radiance = params.background;
        primary_aov = miss_aov();
        if row_any(found) {
            let traced = trace_radiance_row_from(camera_ray(at.x, at.y), found, hit);
            if found {
                radiance = traced;
            }
        }
        if live {
            write_sample(id, s, at, radiance, primary_aov, 0u);
        }
    }
    if live {
        add_to_film(id, 0u);
    }
    add_shadow_rays(shadow_rays);
    add_secondary_rays(secondary_rays);
}
