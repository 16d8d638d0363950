// The reconstruction stage: each pixel of a tile's output window becomes the weighted
// sum of every sample within the filter's radius of its centre (the report's chapter 6),
// added to the film so that sample batches accumulate. Twin: src/cpu/reconstruct.rs.

@group(0) @binding(2) var<storage, read> samples: array<Sample>;
@group(0) @binding(3) var<storage, read_write> film: array<FilmPixel>;
// Only with AOVS: the samples' first hits and the pixels' AOV sums.
@group(0) @binding(4) var<storage, read> aov_samples: array<AovSample>;
@group(0) @binding(5) var<storage, read_write> aov_film: array<AovPixel>;

const FILTER_BOX: u32 = 0u;
const FILTER_TRIANGLE: u32 = 1u;
const FILTER_GAUSSIAN: u32 = 2u;
const FILTER_MITCHELL: u32 = 3u;
const FILTER_LANCZOS: u32 = 4u;

fn sinc(x: f32) -> f32 {
    let px = 3.14159265358979 * x;
    return select(sin(px) / px, 1.0, abs(x) < 1e-5);
}

// The 1D filter at offset x (pixels) from the centre; the support is [-radius, radius).
fn filter_1d(x: f32) -> f32 {
    let r = params.filter_radius;
    if x < -r || x >= r {
        return 0.0;
    }
    switch FILTER {
        case FILTER_TRIANGLE: {
            return max(0.0, 1.0 - abs(x) / r);
        }
        case FILTER_GAUSSIAN: {
            let s = params.filter_sigma;
            return exp(-x * x / (2.0 * s * s));
        }
        case FILTER_MITCHELL: {
            // Mitchell–Netravali, B = C = 1/3, on [-2, 2] scaled to the radius.
            let t = abs(2.0 * x / r);
            if t < 1.0 {
                return (7.0 * t * t * t - 12.0 * t * t + 16.0 / 3.0) / 6.0;
            }
            return (-7.0 / 3.0 * t * t * t + 12.0 * t * t - 20.0 * t + 32.0 / 3.0) / 6.0;
        }
        case FILTER_LANCZOS: {
            let t = 2.0 * x / r;
            return sinc(t) * sinc(t / 2.0);
        }
        default: {
            return 1.0;
        }
    }
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    load_uniforms();
    if id.x >= tile.out_size.x || id.y >= tile.out_size.y {
        return;
    }
    let px = i32(tile.out_origin.x + id.x);
    let py = i32(tile.out_origin.y + id.y);
    let cx = f32(px) + 0.5;
    let cy = f32(py) + 0.5;
    let reach = i32(ceil(params.filter_radius - 0.5));
    let x0 = max(px - reach, i32(tile.trace_origin.x));
    let y0 = max(py - reach, i32(tile.trace_origin.y));
    let x1 = min(px + reach, i32(tile.trace_origin.x + tile.trace_size.x) - 1);
    let y1 = min(py + reach, i32(tile.trace_origin.y + tile.trace_size.y) - 1);
    let aovs = AOVS;
    var sum = vec4<f32>(0.0);
    // depth, hit weight, normal, albedo
    var depth = vec2<f32>(0.0);
    var normal = vec3<f32>(0.0);
    var albedo = vec3<f32>(0.0);
    for (var qy = y0; qy <= y1; qy++) {
        for (var qx = x0; qx <= x1; qx++) {
            let base = (u32(qy) - tile.trace_origin.y) * tile.trace_size.x + (u32(qx) - tile.trace_origin.x);
            for (var s = 0u; s < tile.sample_count; s++) {
                let k = base * tile.sample_count + s;
                let smp = samples[k];
                let w = filter_1d(smp.x - cx) * filter_1d(smp.y - cy);
                sum += w * vec4<f32>(smp.r, smp.g, smp.b, 1.0);
                if aovs {
                    let a = aov_samples[k];
                    if a.depth >= 0.0 {
                        depth += w * vec2<f32>(a.depth, 1.0);
                    }
                    normal += w * vec3<f32>(a.normal_x, a.normal_y, a.normal_z);
                    albedo += w * vec3<f32>(a.albedo_r, a.albedo_g, a.albedo_b);
                }
            }
        }
    }
    let i = id.y * tile.out_size.x + id.x;
    let old = film[i];
    film[i] = FilmPixel(old.r + sum.x, old.g + sum.y, old.b + sum.z, old.weight + sum.w);
    if aovs {
        let o = aov_film[i];
        aov_film[i] = AovPixel(o.depth + depth.x, o.hit_weight + depth.y, o.normal_x + normal.x, o.normal_y + normal.y, o.normal_z + normal.z, o.albedo_r + albedo.x, o.albedo_g + albedo.y, o.albedo_b + albedo.z);
    }
}
