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
            color += task.weight * local_weight * shade_local(s, ray.dir, mat, true);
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

// The radiance along a camera ray when no secondary ray is traced (RAY_TREE off): the
// same as `trace_radiance`'s first step. With PACKETS every lane shades, so that the
// row's lanes stay together for the shadow rays: one whose ray missed (or whose
// material has no local colour) shades a stand-in hit without tracing its shadow rays.
fn trace_primary(ray: Ray) -> vec3<f32> {
    primary_aov = AovSample(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    var hit = traverse_row(ray.origin, ray.dir, T_INF, false, true).hit;
    let found = hit.object != NO_HIT;
    if !found {
        if !PACKETS {
            return params.background;
        }
        hit = Hit(1.0, 0.0, 0.0, 0u, 0u, PART_SURFACE);
    }
    let s = surface_at(ray, hit);
    let mat = materials[s.material];
    if AOVS && found {
        let albedo = surface_albedo(s, mat);
        primary_aov = AovSample(hit.t, s.normal.x, s.normal.y, s.normal.z, albedo.r, albedo.g, albedo.b);
    }
    let local_weight = 1.0 - mat.reflectivity - mat.transparency;
    var color = vec3<f32>(0.0);
    if local_weight > 0.0 || PACKETS {
        let local = shade_local(s, ray.dir, mat, found && local_weight > 0.0);
        color = select(vec3<f32>(0.0), local_weight * local, local_weight > 0.0);
    }
    return select(params.background, color, found);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    // The workgroup's 8x8 pixels, laid out so that each row of 8 invocations (one local
    // y, which llvmpipe runs as one SIMD vector) traces a 4x2 block instead of a line of
    // 8: closer rays diverge less (+3% bunny, +2% dragon on lavapipe, paired). A
    // 32-wide GPU subgroup (4 rows) still covers an 8x4 block, as before.
    let id = vec2<u32>(
        wg.x * 8u + (lid.x & 3u) + 4u * (lid.y & 1u),
        wg.y * 8u + (lid.y >> 1u) * 2u + (lid.x >> 2u),
    );
    // With PACKETS lanes beyond the window trace too (the row's lanes walk together,
    // see shared/rows.wgsl) but write and count nothing.
    let inside = id.x < tile.trace_size.x && id.y < tile.trace_size.y;
    if !inside && !PACKETS {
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
        if inside {
            samples[base + s] = Sample(x, y, radiance.r, radiance.g, radiance.b);
            if AOVS {
                aov_samples[base + s] = primary_aov;
            }
        }
    }
    // Each atomic is a lane-by-lane loop on llvmpipe, so only the counts the host cannot
    // know are added: every sample traces one camera ray, and without the ray tree there
    // are no secondary rays.
    add_shadow_rays(select(0u, shadow_rays, inside));
    if RAY_TREE {
        atomicAdd(&counters[1], secondary_rays);
    }
}
