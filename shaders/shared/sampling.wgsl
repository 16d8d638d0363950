// Sample positions inside a pixel (the report's chapter 5): random, stratified, Poisson
// disk (precomputed patterns), Halton and Owen-scrambled Sobol, each decorrelated between
// pixels by a per-pixel hash of the seed. Twin: src/cpu/sampling.rs.

const SAMPLER_CENTER: u32 = 0u;
const SAMPLER_RANDOM: u32 = 1u;
const SAMPLER_STRATIFIED: u32 = 2u;
const SAMPLER_POISSON: u32 = 3u;
const SAMPLER_HALTON: u32 = 4u;
const SAMPLER_SOBOL: u32 = 5u;

// The radical inverse of i in base b, as an exact fraction converted once.
fn radical_inverse(i: u32, b: u32) -> f32 {
    var n = i;
    var reversed = 0u;
    var scale = 1u;
    loop {
        if n == 0u {
            break;
        }
        reversed = reversed * b + n % b;
        scale *= b;
        n /= b;
    }
    return min(f32(reversed) / f32(scale), 0.99999994);
}

// Laine and Karras' hash-based permutation of a reversed index (Burley 2020, "Practical
// Hash-based Owen Scrambling").
fn laine_karras(x_in: u32, seed: u32) -> u32 {
    var x = x_in + seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

fn owen_scramble(x: u32, seed: u32) -> u32 {
    return reverseBits(laine_karras(reverseBits(x), seed));
}

// The second dimension of the Sobol sequence (generator matrix: Pascal's triangle mod 2).
fn sobol_y(i_in: u32) -> u32 {
    var i = i_in;
    var v = 0x80000000u;
    var r = 0u;
    loop {
        if i == 0u {
            break;
        }
        if (i & 1u) != 0u {
            r ^= v;
        }
        i = i >> 1u;
        v ^= v >> 1u;
    }
    return r;
}

fn fract2(p: vec2<f32>) -> vec2<f32> {
    return p - floor(p);
}

// The offset in [0, 1)^2 of sample `index` of pixel (px, py).
fn sample_offset(px: u32, py: u32, index: u32) -> vec2<f32> {
    let pixel = hash3(px, py, params.seed);
    switch SAMPLER {
        case SAMPLER_RANDOM: {
            let h = hash3(pixel, index, 0x68bc21ebu);
            return vec2<f32>(unit_float(h), unit_float(pcg_hash(h)));
        }
        case SAMPLER_STRATIFIED: {
            let nx = params.strata.x;
            let ny = params.strata.y;
            let h = hash3(pixel, index, 0x2c1b3c6du);
            let cell = vec2<f32>(f32(index % nx), f32((index / nx) % ny));
            let jitter = vec2<f32>(unit_float(h), unit_float(pcg_hash(h)));
            return min((cell + jitter) / vec2<f32>(f32(nx), f32(ny)), vec2<f32>(0.99999994));
        }
        case SAMPLER_POISSON: {
            let pattern = pcg_hash(pixel) % params.table_patterns;
            let round = index / params.table_points;
            let p = sample_table[pattern * params.table_points + index % params.table_points];
            let h = hash3(pixel, round, 0x297a2d39u);
            return min(fract2(p + vec2<f32>(unit_float(h), unit_float(pcg_hash(h)))), vec2<f32>(0.99999994));
        }
        case SAMPLER_HALTON: {
            let p = vec2<f32>(radical_inverse(index, params.halton_bases.x), radical_inverse(index, params.halton_bases.y));
            let h = pcg_hash(pixel ^ 0x1b873593u);
            return min(fract2(p + vec2<f32>(unit_float(h), unit_float(pcg_hash(h)))), vec2<f32>(0.99999994));
        }
        case SAMPLER_SOBOL: {
            let i = owen_scramble(index, pcg_hash(pixel));
            let x = owen_scramble(reverseBits(i), pcg_hash(pixel ^ 0x9e3779b9u));
            let y = owen_scramble(sobol_y(i), pcg_hash(pixel ^ 0x7f4a7c15u));
            return vec2<f32>(unit_float(x), unit_float(y));
        }
        default: {
            return vec2<f32>(0.5, 0.5);
        }
    }
}
