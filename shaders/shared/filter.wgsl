// The reconstruction filters (the report's chapter 6), shared by the reconstruction stage
// and the trace stage, which adds its samples to the film itself where the filter reaches
// no neighbouring pixel (FILM_IN_TRACE). Twin: `filter_1d` in src/cpu/reconstruct.rs.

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
    if (x < -r) | (x >= r) {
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

// The weight of a sample at image position `at` for the pixel centred at `center`.
fn filter_weight(at: vec2<f32>, center: vec2<f32>) -> f32 {
    return filter_1d(at.x - center.x) * filter_1d(at.y - center.y);
}

// A pixel's sums over its samples, in the order they are added: colour and weight; depth
// and the weight of the hits; normal; albedo (the last three only with AOVS).
struct FilmSum {
    color: vec4<f32>,
    depth: vec2<f32>,
    normal: vec3<f32>,
    albedo: vec3<f32>,
}

// `sum` with a sample of colour `c` at weight `w` added, and with AOVS its first hit `aov`.
fn sample_added(sum: FilmSum, w: f32, c: vec3<f32>, aov: AovSample) -> FilmSum {
    var out = sum;
    out.color += w * vec4<f32>(c, 1.0);
    if AOVS {
        if aov.depth >= 0.0 {
            out.depth += w * vec2<f32>(aov.depth, 1.0);
        }
        out.normal += w * vec3<f32>(aov.normal_x, aov.normal_y, aov.normal_z);
        out.albedo += w * vec3<f32>(aov.albedo_r, aov.albedo_g, aov.albedo_b);
    }
    return out;
}

// Film pixel `i` as it was before this batch: zero in a tile's first batch, which does
// not read it (`Tile::film_fresh`; llvmpipe loads a storage word lane by lane, and the
// lanes that the condition masks off skip the load).
fn film_before(i: u32) -> FilmPixel {
    var old = FilmPixel(0.0, 0.0, 0.0, 0.0);
    if tile.film_fresh == 0u {
        old = film[i];
    }
    return old;
}

// `film_before` for the AOV film.
fn aov_film_before(i: u32) -> AovPixel {
    var old = AovPixel(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    if tile.film_fresh == 0u {
        old = aov_film[i];
    }
    return old;
}

// The film pixel `old` with the colour sums of `sum` added.
fn film_added(old: FilmPixel, sum: FilmSum) -> FilmPixel {
    return FilmPixel(old.r + sum.color.x, old.g + sum.color.y, old.b + sum.color.z, old.weight + sum.color.w);
}

// The AOV pixel `old` with the AOV sums of `sum` added.
fn aov_film_added(old: AovPixel, sum: FilmSum) -> AovPixel {
    return AovPixel(old.depth + sum.depth.x, old.hit_weight + sum.depth.y, old.normal_x + sum.normal.x, old.normal_y + sum.normal.y, old.normal_z + sum.normal.z, old.albedo_r + sum.albedo.x, old.albedo_g + sum.albedo.y, old.albedo_b + sum.albedo.z);
}
