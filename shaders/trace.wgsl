// The trace stage: for every pixel of a tile's trace window and every sample of the
// batch, generate the camera ray, walk the ray tree (reflection and refraction, bounded
// by max_depth) iteratively with a stack of weighted rays, and write the sample.
// Twin: src/cpu/trace.rs. Shared modules are prepended by src/gpu/shaders.rs.

// Bindings 0 (params) and 1 (tile) are declared by shared/uniforms.wgsl.
// Bindings 2 (nodes), 3 (triangles), 4 (shading), 5 (vertices), 15 (packed nodes), 6
// (objects), 7 (materials), 10 (texels) and 9 (texture table) are declared by src/gpu/split.rs with their
// `*_at` loaders: a buffer larger than one binding is split over several, and where
// lavapipe loads storage buffers lane by lane they are textures.
@group(0) @binding(8) var<storage, read> lights: array<Light>;
// The same lights as a uniform buffer, where there are at most LIGHT_TABLE_SIZE of them
// (LIGHT_TABLE). The loops over the lights read light i in every lane at once: a storage
// buffer costs Mesa 22.3's llvmpipe a loop over the lanes per word, a uniform buffer at a
// loop's index one load per lane and word (see shared/flat.wgsl, `flat_objects`).
const LIGHT_TABLE_SIZE: u32 = 256u;
// Four words per light: with PACKETS the row loads a light two words a lane
// (`row_light` in shared/rows.wgsl).
@group(0) @binding(96) var<uniform> light_table: array<vec4<u32>, 4u * LIGHT_TABLE_SIZE>;

// Light `i` (the same in every lane). With PACKETS, called by all lanes of the row
// together (`row_light`).
fn light_at(i: u32) -> Light {
    if LIGHT_TABLE {
        if PACKETS {
            return row_light(i);
        }
        return table_light(i);
    }
    return lights[i];
}

// Light `i` of `light_table`, read by this lane alone.
fn table_light(i: u32) -> Light {
    return light_of_words(array<vec4<u32>, 4>(light_table[4u * i], light_table[4u * i + 1u], light_table[4u * i + 2u], light_table[4u * i + 3u]));
}

// A light from its 16 words.
fn light_of_words(w: array<vec4<u32>, 4>) -> Light {
    let f = array<vec4<f32>, 4>(bitcast<vec4<f32>>(w[0]), bitcast<vec4<f32>>(w[1]), bitcast<vec4<f32>>(w[2]), bitcast<vec4<f32>>(w[3]));
    return Light(f[0].xyz, w[0].w, f[1].xyz, w[1].w, f[2].xyz, f[2].w, f[3].x, w[3].y, w[3].z, w[3].w);
}
@group(0) @binding(11) var<storage, read_write> samples: array<Sample>;
// Rays traced: shadow, secondary (the host knows the camera rays: one per sample).
@group(0) @binding(12) var<storage, read_write> counters: array<atomic<u32>, 2>;
// Poisson disk patterns: `table_patterns` sets of `table_points` points in [0, 1)^2.
@group(0) @binding(13) var<storage, read> sample_table: array<vec2<f32>>;
// What each sample's camera ray hit first (only with AOVS).
@group(0) @binding(14) var<storage, read_write> aov_samples: array<AovSample>;

// With FILM_IN_TRACE: the film of the tile's output window, which is its trace window (the
// filter reaches no neighbouring pixel), and its AOV sums. The stage adds each pixel's
// samples to it as the reconstruction stage would, and writes no `samples`.
@group(0) @binding(97) var<storage, read_write> film: array<FilmPixel>;
@group(0) @binding(98) var<storage, read_write> aov_film: array<AovPixel>;

// With FILM_IN_TRACE, the sums of the samples of an invocation's pixels (`slot` 0, or 0
// to 3 for `main_quads`).
var<private> film_sums: array<FilmSum, 4>;

// The camera ray's first hit, for the AOVs.
var<private> primary_aov: AovSample;

// Deep enough for the ray tree of the largest max_depth (src/scene: MAX_DEPTH = 16).
// The host declares `tasks` only as long as the scene's ray tree needs instead
// (`Features::task_stack`, `size_task_stack` in src/gpu/trace.rs): lavapipe turns each
// access into a chain of branches over the whole array.
const TASK_STACK_SIZE: u32 = 18u;

// A ray of the ray tree still to be traced, with the weight of its contribution and its
// ray cone (width at the origin, spread angle) for texture filtering.
struct RayTask {
    origin: vec3<f32>,
    depth: u32,
    dir: vec3<f32>,
    weight: vec3<f32>,
    cone: vec2<f32>,
}

// The cone of a secondary ray leaving a surface that a cone hit at distance t: as wide
// as the footprint, its spread grown by a curved mirror (twice the normal's change
// across the footprint; a concave side narrows it). Refraction keeps the spread.
fn secondary_cone(cone: vec2<f32>, t: f32, s: Surface, reflected: bool) -> vec2<f32> {
    let width = abs(cone.x + cone.y * t);
    var spread = cone.y;
    if reflected {
        spread += select(-2.0, 2.0, s.front) * s.curvature * width;
    }
    return vec2<f32>(width, spread);
}

// The rays of the ray tree still to be traced; a private global rather than a local of
// `trace_radiance` so that it is zeroed once per invocation, not once per sample (see
// the traversal stack in shared/bvh.wgsl).
var<private> tasks: array<RayTask, TASK_STACK_SIZE>;

// Snell refraction of unit `dir` at unit normal `n` (facing `dir`'s origin) with
// eta = n_from / n_to; zero on total internal reflection.
fn refract_dir(dir: vec3<f32>, n: vec3<f32>, eta: f32) -> vec3<f32> {
    let cos_i = -dot(dir, n);
    let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    if k < 0.0 {
        return vec3<f32>(0.0);
    }
    return eta * dir + (eta * cos_i - sqrt(k)) * n;
}

fn reflect_dir(dir: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return dir - 2.0 * dot(dir, n) * n;
}

// The children of ray `task` (direction `dir`) that hit surface `s` of material `mat` at
// distance `t`: the refracted ray, then the reflected one, pushed on `tasks` above
// `*count`; none at max_depth.
fn push_children(task: RayTask, dir: vec3<f32>, t: f32, s: Surface, mat: Material, count: ptr<function, u32>) {
    if task.depth >= params.max_depth {
        return;
    }
    var reflect_weight = mat.reflectivity;
    if mat.transparency > 0.0 {
        let eta = select(mat.ior, 1.0 / mat.ior, s.front);
        let refracted = refract_dir(dir, s.normal, eta);
        if all(refracted == vec3<f32>(0.0)) {
            // Total internal reflection: the refracted share is reflected.
            reflect_weight += mat.transparency;
        } else {
            tasks[*count] = RayTask(offset_origin(s.position, -s.geo_normal, s.magnitude), task.depth + 1u, normalize(refracted), task.weight * mat.transparency, secondary_cone(task.cone, t, s, false));
            *count += 1u;
            secondary_rays += 1u;
        }
    }
    if reflect_weight > 0.0 {
        tasks[*count] = RayTask(offset_origin(s.position, s.geo_normal, s.magnitude), task.depth + 1u, reflect_dir(dir, s.normal), task.weight * reflect_weight, secondary_cone(task.cone, t, s, true));
        *count += 1u;
        secondary_rays += 1u;
    }
}

// The radiance along a camera ray:
// colour = (1 - reflect - transparency) * local + reflect * trace(reflected)
//          + transparency * trace(refracted), to depth max_depth.
fn trace_radiance(primary: Ray) -> vec3<f32> {
    if !RAY_TREE {
        return trace_primary(primary);
    }
    tasks[0] = RayTask(primary.origin, 0u, primary.dir, vec3<f32>(1.0), vec2<f32>(0.0, params.pixel_spread));
    var count = 1u;
    var color = vec3<f32>(0.0);
    primary_aov = miss_aov();
    loop {
        if count == 0u {
            break;
        }
        count -= 1u;
        let task = tasks[count];
        let ray = Ray(task.origin, task.dir);
        let hit = traverse(ray.origin, ray.dir, T_INF, false).hit;
        if hit.object == NO_HIT {
            color += task.weight * params.background;
            continue;
        }
        let s = surface_cone(ray, hit, task.cone);
        let mat = material_at(s.material);
        if AOVS && task.depth == 0u {
            let albedo = surface_albedo(s, mat);
            primary_aov = AovSample(hit.t, s.normal.x, s.normal.y, s.normal.z, albedo.r, albedo.g, albedo.b);
        }
        let local_weight = 1.0 - mat.reflectivity - mat.transparency;
        if local_weight > 0.0 {
            color += task.weight * local_weight * shade_local(s, ray.dir, mat);
        }
        push_children(task, ray.dir, hit.t, s, mat, &count);
    }
    return color;
}

// What a camera ray found: the surface and its material (with PACKETS a stand-in, the
// first triangle, where it missed), and its local colour's weight.
struct Primary {
    s: Surface,
    mat: Material,
    found: bool,
    local_weight: f32,
}

// `hit`, or where it is no hit a stand-in (the first triangle or object), whose surface
// keeps a lane without one in the row's shadow walks, dead.
fn hit_or_stand_in(hit: Hit) -> Hit {
    if hit.object == NO_HIT {
        return Hit(1.0, 0.0, 0.0, 0u, 0u, PART_SURFACE);
    }
    return hit;
}

fn primary_at(ray: Ray, hit: Hit) -> Primary {
    let found = hit.object != NO_HIT;
    let s = surface_at(ray, hit_or_stand_in(hit));
    let mat = material_at(s.material);
    return Primary(s, mat, found, 1.0 - mat.reflectivity - mat.transparency);
}

// The AOV sample of a camera ray's first hit at distance `t`.
fn primary_aov_of(p: Primary, t: f32) -> AovSample {
    if !p.found {
        return miss_aov();
    }
    let albedo = surface_albedo(p.s, p.mat);
    return AovSample(t, p.s.normal.x, p.s.normal.y, p.s.normal.z, albedo.r, albedo.g, albedo.b);
}

// The radiance along a camera ray when no secondary ray is traced (RAY_TREE off): the
// same as `trace_radiance`'s first step.
fn trace_primary(ray: Ray) -> vec3<f32> {
    primary_aov = miss_aov();
    let hit = traverse(ray.origin, ray.dir, T_INF, false).hit;
    if hit.object == NO_HIT {
        return params.background;
    }
    let p = primary_at(ray, hit);
    if AOVS {
        primary_aov = primary_aov_of(p, hit.t);
    }
    if p.local_weight > 0.0 {
        return p.local_weight * shade_local(p.s, ray.dir, p.mat);
    }
    return vec3<f32>(0.0);
}

// The AOV samples of a lane's four pixels (with PACKETS).
var<private> quad_aovs: array<AovSample, 4>;

// `primary_at` for the `k`-th of a lane's four pixels, its AOV sample in `quad_aovs[k]`.
fn primary_quad(ray: Ray, hit: Hit, k: u32) -> Primary {
    let p = primary_at(ray, hit);
    if AOVS {
        quad_aovs[k] = primary_aov_of(p, hit.t);
    }
    return p;
}

// Whether a camera ray's surface is shaded: it was hit and has a local colour.
fn primary_lit(p: Primary) -> bool {
    return p.found & (p.local_weight > 0.0);
}

// A camera ray's surface as `shade_quad` takes it.
fn primary_shaded(p: Primary, ray: Ray) -> Shaded {
    return Shaded(p.s, ray.dir, p.mat, primary_lit(p));
}

// The pixel colour of a camera ray whose surface's local colour is `local`: background
// where it missed, the local colour's share where it has one.
fn primary_color(p: Primary, local: vec3<f32>) -> vec3<f32> {
    if !p.found {
        return params.background;
    }
    return select(vec3<f32>(0.0), p.local_weight * local, primary_lit(p));
}

// `trace_primary` for a lane's four pixels (with PACKETS, RAY_TREE off), each camera
// ray traced where `live`: the four in one walk of the row, then each light's four
// shadow rays in one more. Every lane of the row takes part in every walk.
fn trace_quad(ray0: Ray, ray1: Ray, ray2: Ray, ray3: Ray, live: vec4<bool>) -> Quad {
    let rays = Rays4(ray0.origin, ray0.dir, ray1.origin, ray1.dir, ray2.origin, ray2.dir, ray3.origin, ray3.dir, vec4<f32>(T_INF), live);
    let t = traverse_row4(rays, false);
    // The four surfaces and their local colours one at a time, in a loop the driver does
    // not unroll (`opaque`), so that it compiles the surface and texture code once, not
    // four times (Mesa 25's lavapipe took 5.5 s instead of 1.1 s for a flat scene with
    // four inlined copies; docs/performance.md). The ray and hit of pass k are picked by
    // `select`, and its results kept by a branch per pixel: an array indexed by k would
    // be lowered to a chain of branches at every access.
    var p0: Primary;
    var p1: Primary;
    var p2: Primary;
    var p3: Primary;
    var k0: mat2x3<f32>;
    var k1: mat2x3<f32>;
    var k2: mat2x3<f32>;
    var k3: mat2x3<f32>;
    var k = 0u;
    loop {
        let ray = Ray(pick3(k, ray0.origin, ray1.origin, ray2.origin, ray3.origin), pick3(k, ray0.dir, ray1.dir, ray2.dir, ray3.dir));
        let hit = pick_hit(k, t.a.hit, t.b.hit, t.c.hit, t.d.hit);
        // The surface only in rows where some lane's k-th ray hit (see `row_step`); a
        // zero `Primary` is a miss.
        var p = Primary();
        var colors = mat2x3<f32>();
        if AOVS {
            quad_aovs[k] = miss_aov();
        }
        if row_any(hit.object != NO_HIT) {
            p = primary_quad(ray, hit, k);
            colors = local_colors(primary_shaded(p, ray));
        }
        if k == 0u {
            p0 = p;
            k0 = colors;
        } else if k == 1u {
            p1 = p;
            k1 = colors;
        } else if k == 2u {
            p2 = p;
            k2 = colors;
        } else {
            p3 = p;
            k3 = colors;
        }
        k += 1u;
        // The exit test at the end (see `trace_radiance_row`).
        continuing {
            break if k >= opaque(4u);
        }
    }
    let c = shade_quad(primary_shaded(p0, ray0), primary_shaded(p1, ray1), primary_shaded(p2, ray2), primary_shaded(p3, ray3), k0, k1, k2, k3);
    return Quad(primary_color(p0, c.a), primary_color(p1, c.b), primary_color(p2, c.c), primary_color(p3, c.d));
}

// `a`, `b`, `c` or `d` as `k` is 0, 1, 2 or 3.
fn pick3(k: u32, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    return select(select(select(d, c, k == 2u), b, k == 1u), a, k == 0u);
}

// `pick3` for hits.
fn pick_hit(k: u32, a: Hit, b: Hit, c: Hit, d: Hit) -> Hit {
    let t = pick3(k, vec3<f32>(a.t, a.u, a.v), vec3<f32>(b.t, b.u, b.v), vec3<f32>(c.t, c.u, c.v), vec3<f32>(d.t, d.u, d.v));
    let ids = select(select(select(vec3<u32>(d.object, d.prim, d.part), vec3<u32>(c.object, c.prim, c.part), k == 2u), vec3<u32>(b.object, b.prim, b.part), k == 1u), vec3<u32>(a.object, a.prim, a.part), k == 0u);
    return Hit(t.x, t.y, t.z, ids.x, ids.y, ids.z);
}

// A pixel of the trace window (`id`) and whether it lies inside it.
fn window_pixel(id: vec2<u32>) -> bool {
    return (id.x < tile.trace_size.x) & (id.y < tile.trace_size.y);
}

// Write sample `s` (at image position `at`, colour `c`) of window pixel `id`, if inside;
// with FILM_IN_TRACE add it to the sums of the pixel's `slot` instead.
fn write_sample(id: vec2<u32>, s: u32, at: vec2<f32>, c: vec3<f32>, aov: AovSample, slot: u32) {
    if !window_pixel(id) {
        return;
    }
    if FILM_IN_TRACE {
        let center = vec2<f32>(tile.trace_origin + id) + 0.5;
        film_sums[slot] = sample_added(film_sums[slot], filter_weight(at, center), c, aov);
        return;
    }
    let k = sample_index(id, s);
    samples[k] = Sample(at.x, at.y, c.r, c.g, c.b);
    if AOVS {
        aov_samples[k] = aov;
    }
}

// The index of sample `s` of window pixel `id` in `samples` (and the wavefront's
// `wave_hits`).
fn sample_index(id: vec2<u32>, s: u32) -> u32 {
    return (id.y * tile.trace_size.x + id.x) * tile.sample_count + s;
}

// With FILM_IN_TRACE: add the sums of `slot` to the film at window pixel `id`, if inside
// (the reconstruction stage's last step).
fn add_to_film(id: vec2<u32>, slot: u32) {
    if !FILM_IN_TRACE || !window_pixel(id) {
        return;
    }
    let i = id.y * tile.trace_size.x + id.x;
    film[i] = film_added(film_before(i), film_sums[slot]);
    if AOVS {
        aov_film[i] = aov_film_added(aov_film_before(i), film_sums[slot]);
    }
}

// The image position of sample `s` of window pixel `id`.
fn sample_at(id: vec2<u32>, s: u32) -> vec2<f32> {
    let p = tile.trace_origin + id;
    return vec2<f32>(p) + sample_offset(p.x, p.y, tile.sample_first + s);
}

// The pixel of the workgroup's 8x8 that invocation `lid` traces, laid out so that each
// row of 8 invocations (one local y, which llvmpipe runs as one SIMD vector) traces a
// 4x2 block instead of a line of 8: closer rays diverge less (+3% bunny, +2% dragon on
// lavapipe, paired). A 32-wide GPU subgroup (4 rows) still covers an 8x4 block.
fn block_pixel(wg: vec3<u32>, lid: vec3<u32>) -> vec2<u32> {
    return vec2<u32>(
        wg.x * 8u + (lid.x & 3u) + 4u * (lid.y & 1u),
        wg.y * 8u + (lid.y >> 1u) * 2u + (lid.x >> 2u),
    );
}

// The trace stage's three entry points: the host picks one per scene and device
// (src/gpu/mod.rs), so that the driver never inlines the other two (lavapipe inlines
// every call before it drops dead branches).

// Each lane walks alone: one pixel per invocation.
@compute @workgroup_size(8, 8)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    load_uniforms();
    let id = block_pixel(wg, lid);
    if !window_pixel(id) {
        return;
    }
    for (var s = 0u; s < tile.sample_count; s++) {
        let at = sample_at(id, s);
        let radiance = trace_radiance(camera_ray(at.x, at.y));
        write_sample(id, s, at, radiance, primary_aov, 0u);
    }
    add_to_film(id, 0u);
    // Each atomic is a lane-by-lane loop on llvmpipe, so only the counts the host cannot
    // know are added: every sample traces one camera ray, and without the ray tree there
    // are no secondary rays.
    add_shadow_rays(shadow_rays);
    if RAY_TREE {
        add_secondary_rays(secondary_rays);
    }
}

// The row packets, one pixel and its ray tree per invocation (`trace_radiance_row`).
// Lanes whose pixel lies beyond the trace window stay in the row's walks, dead.
@compute @workgroup_size(64)
fn main_rows(inv: RowInvocation) {
    let wg = inv.wg;
    let lid = row_enter(inv);
    load_uniforms();
    let id = block_pixel(wg, lid);
    let live = window_pixel(id);
    for (var s = 0u; s < tile.sample_count; s++) {
        let at = sample_at(id, s);
        let radiance = trace_radiance_row(camera_ray(at.x, at.y), live);
        write_sample(id, s, at, radiance, primary_aov, 0u);
    }
    add_to_film(id, 0u);
    add_shadow_rays(shadow_rays);
    add_secondary_rays(secondary_rays);
}

// The row packets without a ray tree, four pixels per invocation, 4 apart in x and 2 in
// y, so that a row of 8 lanes covers an 8x4 block (four 4x2 quarters) and a workgroup
// 16x16 pixels (the host dispatches half the width and half the height). Lanes whose
// pixels lie beyond the trace window trace nothing but stay in the row's walks.
@compute @workgroup_size(64)
fn main_quads(inv: RowInvocation) {
    let wg = inv.wg;
    let lid = row_enter(inv);
    load_uniforms();
    let id0 = vec2<u32>(
        wg.x * 16u + (lid.y & 1u) * 8u + (lid.x & 3u),
        wg.y * 16u + (lid.y >> 1u) * 4u + (lid.x >> 2u),
    );
    let id1 = id0 + vec2<u32>(4u, 0u);
    let id2 = id0 + vec2<u32>(0u, 2u);
    let id3 = id0 + vec2<u32>(4u, 2u);
    let live = vec4<bool>(window_pixel(id0), window_pixel(id1), window_pixel(id2), window_pixel(id3));
    for (var s = 0u; s < tile.sample_count; s++) {
        let at0 = sample_at(id0, s);
        let at1 = sample_at(id1, s);
        let at2 = sample_at(id2, s);
        let at3 = sample_at(id3, s);
        let c = trace_quad(camera_ray(at0.x, at0.y), camera_ray(at1.x, at1.y), camera_ray(at2.x, at2.y), camera_ray(at3.x, at3.y), live);
        write_sample(id0, s, at0, c.a, quad_aovs[0], 0u);
        write_sample(id1, s, at1, c.b, quad_aovs[1], 1u);
        write_sample(id2, s, at2, c.c, quad_aovs[2], 2u);
        write_sample(id3, s, at3, c.d, quad_aovs[3], 3u);
    }
    add_to_film(id0, 0u);
    add_to_film(id1, 1u);
    add_to_film(id2, 2u);
    add_to_film(id3, 3u);
    add_shadow_rays(shadow_rays);
}
