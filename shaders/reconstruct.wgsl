// The reconstruction stage: each pixel of a tile's output window becomes the weighted
// sum of every sample within the filter's radius of its centre (the report's chapter 6),
// added to the film so that sample batches accumulate. Twin: src/cpu/reconstruct.rs.
// Where the filter reaches no neighbouring pixel (FILM_IN_TRACE), the trace stage adds its
// samples to the film itself, in the same order, and this stage does not run.

@group(0) @binding(2) var<storage, read> samples: array<Sample>;
@group(0) @binding(3) var<storage, read_write> film: array<FilmPixel>;
// Only with AOVS: the samples' first hits and the pixels' AOV sums.
@group(0) @binding(4) var<storage, read> aov_samples: array<AovSample>;
@group(0) @binding(5) var<storage, read_write> aov_film: array<AovPixel>;
// With SAMPLES_FROM_TEXTURE: `samples` copied into a texture SAMPLE_WORDS_WIDTH texels
// wide, four words a texel in the buffer's order (src/gpu/sample_words.rs): where
// lavapipe loads a storage buffer lane by lane, a storage texture's load is a gather per
// word, and a sample's five words lie in two texels. A one-texel stand-in elsewhere.
@group(0) @binding(6) var sample_words: texture_storage_2d<rgba32uint, read>;

// Read the samples from `sample_words` instead of `samples` (set by the host).
override SAMPLES_FROM_TEXTURE: bool = false;

// Must be kept in sync with `sample_words::WIDTH` in src/gpu/sample_words.rs (checked by
// a test).
const SAMPLE_WORDS_WIDTH: u32 = 4096u;

// Texel `t` of `sample_words`.
fn sample_texel(t: u32) -> vec4<u32> {
    return textureLoad(sample_words, vec2<u32>(t % SAMPLE_WORDS_WIDTH, t / SAMPLE_WORDS_WIDTH));
}

// Word `o + j` (`o` below 4) of the eight words `a`, `b`, as a float.
fn word_at(a: vec4<u32>, b: vec4<u32>, o: u32, j: u32) -> f32 {
    let i = o + j;
    let lo = select(select(select(a.w, a.z, i == 2u), a.y, i == 1u), a.x, i == 0u);
    let hi = select(select(select(b.w, b.z, i == 6u), b.y, i == 5u), b.x, i == 4u);
    return bitcast<f32>(select(hi, lo, i < 4u));
}

// Sample `k` of the batch.
fn sample_of(k: u32) -> Sample {
    if SAMPLES_FROM_TEXTURE {
        let w = k * 5u;
        let o = w % 4u;
        let a = sample_texel(w / 4u);
        let b = sample_texel(w / 4u + 1u);
        return Sample(word_at(a, b, o, 0u), word_at(a, b, o, 1u), word_at(a, b, o, 2u), word_at(a, b, o, 3u), word_at(a, b, o, 4u));
    }
    return samples[k];
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    load_uniforms();
    if (id.x >= tile.out_size.x) | (id.y >= tile.out_size.y) {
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
    var sum: FilmSum;
    for (var qy = y0; qy <= y1; qy++) {
        for (var qx = x0; qx <= x1; qx++) {
            let base = (u32(qy) - tile.trace_origin.y) * tile.trace_size.x + (u32(qx) - tile.trace_origin.x);
            for (var s = 0u; s < tile.sample_count; s++) {
                let k = base * tile.sample_count + s;
                let smp = sample_of(k);
                var aov: AovSample;
                if AOVS {
                    aov = aov_samples[k];
                }
                let w = filter_weight(vec2<f32>(smp.x, smp.y), vec2<f32>(cx, cy));
                sum = sample_added(sum, w, vec3<f32>(smp.r, smp.g, smp.b), aov);
            }
        }
    }
    let i = id.y * tile.out_size.x + id.x;
    film[i] = film_added(film_before(i), sum);
    if AOVS {
        aov_film[i] = aov_film_added(aov_film_before(i), sum);
    }
}
