// The trace stage: for every pixel of a tile's trace window and every sample of the
// batch, generate the camera ray, walk the ray tree (reflection and refraction, bounded
// by max_depth) iteratively with a stack of weighted rays, and write the sample.
// Twin: src/cpu/trace.rs. Shared modules are prepended by src/gpu/shaders.rs.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<uniform> tile: Tile;
// Bindings 2 (nodes), 3 (triangles), 4 (shading), 5 (vertices) and 15 (packed nodes) are
// declared by src/gpu/split.rs with their `*_at` loaders: a buffer larger than one
// binding is split over several.
@group(0) @binding(6) var<storage, read> objects: array<Object>;
@group(0) @binding(7) var<storage, read> materials: array<Material>;
@group(0) @binding(8) var<storage, read> lights: array<Light>;
@group(0) @binding(9) var<storage, read> textures: array<TextureInfo>;
@group(0) @binding(10) var<storage, read> texels: array<u32>;
@group(0) @binding(11) var<storage, read_write> samples: array<Sample>;
// Rays traced: shadow, secondary (the host knows the camera rays: one per sample).
@group(0) @binding(12) var<storage, read_write> counters: array<atomic<u32>, 2>;
// Poisson disk patterns: `table_patterns` sets of `table_points` points in [0, 1)^2.
@group(0) @binding(13) var<storage, read> sample_table: array<vec2<f32>>;
// What each sample's camera ray hit first (only with AOVS).
@group(0) @binding(14) var<storage, read_write> aov_samples: array<AovSample>;

// The camera ray's first hit, for the AOVs.
var<private> primary_aov: AovSample;

// Deep enough for the ray tree of the largest max_depth (src/scene: MAX_DEPTH = 16).
const TASK_STACK_SIZE: u32 = 18u;

// A ray of the ray tree still to be traced, with the weight of its contribution.
struct RayTask {
    origin: vec3<f32>,
    depth: u32,
    dir: vec3<f32>,
    weight: vec3<f32>,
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

// The radiance along a camera ray:
// colour = (1 - reflect - transparency) * local + reflect * trace(reflected)
//          + transparency * trace(refracted), to depth max_depth.
fn trace_radiance(primary: Ray) -> vec3<f32> {
    if !RAY_TREE {
        return trace_primary(primary);
    }
    tasks[0] = RayTask(primary.origin, 0u, primary.dir, vec3<f32>(1.0));
    var count = 1u;
    var color = vec3<f32>(0.0);
    primary_aov = AovSample(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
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
        let s = surface_at(ray, hit);
        let mat = materials[s.material];
        if AOVS && task.depth == 0u {
            let albedo = surface_albedo(s, mat);
            primary_aov = AovSample(hit.t, s.normal.x, s.normal.y, s.normal.z, albedo.r, albedo.g, albedo.b);
        }
        let local_weight = 1.0 - mat.reflectivity - mat.transparency;
        if local_weight > 0.0 {
            color += task.weight * local_weight * shade_local(s, ray.dir, mat);
        }
        if task.depth >= params.max_depth {
            continue;
        }
        var reflect_weight = mat.reflectivity;
        if mat.transparency > 0.0 {
            let eta = select(mat.ior, 1.0 / mat.ior, s.front);
            let refracted = refract_dir(ray.dir, s.normal, eta);
            if all(refracted == vec3<f32>(0.0)) {
                // Total internal reflection: the refracted share is reflected.
                reflect_weight += mat.transparency;
            } else {
                tasks[count] = RayTask(offset_origin(s.position, -s.geo_normal), task.depth + 1u, normalize(refracted), task.weight * mat.transparency);
                count += 1u;
                secondary_rays += 1u;
            }
        }
        if reflect_weight > 0.0 {
            tasks[count] = RayTask(offset_origin(s.position, s.geo_normal), task.depth + 1u, reflect_dir(ray.dir, s.normal), task.weight * reflect_weight);
            count += 1u;
            secondary_rays += 1u;
        }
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

fn primary_at(ray: Ray, first_hit: Hit) -> Primary {
    var hit = first_hit;
    let found = hit.object != NO_HIT;
    if !found {
        hit = Hit(1.0, 0.0, 0.0, 0u, 0u, PART_SURFACE);
    }
    let s = surface_at(ray, hit);
    let mat = materials[s.material];
    return Primary(s, mat, found, 1.0 - mat.reflectivity - mat.transparency);
}

// The AOV sample of a camera ray's first hit at distance `t`.
fn primary_aov_of(p: Primary, t: f32) -> AovSample {
    if !p.found {
        return AovSample(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    }
    let albedo = surface_albedo(p.s, p.mat);
    return AovSample(t, p.s.normal.x, p.s.normal.y, p.s.normal.z, albedo.r, albedo.g, albedo.b);
}

// The radiance along a camera ray when no secondary ray is traced (RAY_TREE off): the
// same as `trace_radiance`'s first step.
fn trace_primary(ray: Ray) -> vec3<f32> {
    primary_aov = AovSample(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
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

// The second pixel's AOV sample (with PACKETS).
var<private> primary_aov_b: AovSample;

// `trace_primary` for a lane's two pixels (with PACKETS, RAY_TREE off), each camera ray
// traced where `live`: both rays in one walk of the row, then each light's two shadow
// rays in one more. Every lane of the row takes part in every walk.
fn trace_pair(ray0: Ray, ray1: Ray, live0: bool, live1: bool) -> Pair {
    let t = traverse_row2(ray0.origin, ray0.dir, T_INF, live0, ray1.origin, ray1.dir, T_INF, live1, false);
    let p0 = primary_at(ray0, t.a.hit);
    let p1 = primary_at(ray1, t.b.hit);
    if AOVS {
        primary_aov = primary_aov_of(p0, t.a.hit.t);
        primary_aov_b = primary_aov_of(p1, t.b.hit.t);
    }
    let lit0 = p0.found && p0.local_weight > 0.0;
    let lit1 = p1.found && p1.local_weight > 0.0;
    let c = shade_pair(p0.s, p1.s, ray0.dir, ray1.dir, p0.mat, p1.mat, lit0, lit1);
    return Pair(
        select(params.background, select(vec3<f32>(0.0), p0.local_weight * c.a, lit0), p0.found),
        select(params.background, select(vec3<f32>(0.0), p1.local_weight * c.b, lit1), p1.found),
    );
}

// The trace stage with PACKETS: each invocation traces two pixels 4 apart, so that a
// row of 8 lanes covers an 8x2 block (two 4x2 halves) and a workgroup 16x8 pixels (the
// host dispatches half the width). Lanes whose pixels lie beyond the trace window trace
// nothing but stay in the row's walks.
fn main_pairs(wg: vec3<u32>, lid: vec3<u32>) {
    let id0 = vec2<u32>(
        wg.x * 16u + (lid.x & 3u) + 8u * (lid.y & 1u),
        wg.y * 8u + (lid.y >> 1u) * 2u + (lid.x >> 2u),
    );
    let id1 = id0 + vec2<u32>(4u, 0u);
    let in0 = id0.x < tile.trace_size.x && id0.y < tile.trace_size.y;
    let in1 = id1.x < tile.trace_size.x && id1.y < tile.trace_size.y;
    let base0 = (id0.y * tile.trace_size.x + id0.x) * tile.sample_count;
    let base1 = (id1.y * tile.trace_size.x + id1.x) * tile.sample_count;
    let p0 = tile.trace_origin + id0;
    let p1 = tile.trace_origin + id1;
    for (var s = 0u; s < tile.sample_count; s++) {
        let o0 = vec2<f32>(p0) + sample_offset(p0.x, p0.y, tile.sample_first + s);
        let o1 = vec2<f32>(p1) + sample_offset(p1.x, p1.y, tile.sample_first + s);
        let c = trace_pair(camera_ray(o0.x, o0.y), camera_ray(o1.x, o1.y), in0, in1);
        if in0 {
            samples[base0 + s] = Sample(o0.x, o0.y, c.a.r, c.a.g, c.a.b);
            if AOVS {
                aov_samples[base0 + s] = primary_aov;
            }
        }
        if in1 {
            samples[base1 + s] = Sample(o1.x, o1.y, c.b.r, c.b.g, c.b.b);
            if AOVS {
                aov_samples[base1 + s] = primary_aov_b;
            }
        }
    }
    add_shadow_rays(shadow_rays);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    if PACKETS {
        main_pairs(wg, lid);
        return;
    }
    // The workgroup's 8x8 pixels, laid out so that each row of 8 invocations (one local
    // y, which llvmpipe runs as one SIMD vector) traces a 4x2 block instead of a line of
    // 8: closer rays diverge less (+3% bunny, +2% dragon on lavapipe, paired). A
    // 32-wide GPU subgroup (4 rows) still covers an 8x4 block, as before.
    let id = vec2<u32>(
        wg.x * 8u + (lid.x & 3u) + 4u * (lid.y & 1u),
        wg.y * 8u + (lid.y >> 1u) * 2u + (lid.x >> 2u),
    );
    if id.x >= tile.trace_size.x || id.y >= tile.trace_size.y {
        return;
    }
    let px = tile.trace_origin.x + id.x;
    let py = tile.trace_origin.y + id.y;
    let base = (id.y * tile.trace_size.x + id.x) * tile.sample_count;
    for (var s = 0u; s < tile.sample_count; s++) {
        let offset = sample_offset(px, py, tile.sample_first + s);
        let x = f32(px) + offset.x;
        let y = f32(py) + offset.y;
        let radiance = trace_radiance(camera_ray(x, y));
        samples[base + s] = Sample(x, y, radiance.r, radiance.g, radiance.b);
        if AOVS {
            aov_samples[base + s] = primary_aov;
        }
    }
    // Each atomic is a lane-by-lane loop on llvmpipe, so only the counts the host cannot
    // know are added: every sample traces one camera ray, and without the ray tree there
    // are no secondary rays.
    add_shadow_rays(shadow_rays);
    if RAY_TREE {
        atomicAdd(&counters[1], secondary_rays);
    }
}
