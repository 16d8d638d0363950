// Sample positions inside a pixel (the report's chapter 5). Twin: src/cpu/sampling.rs.

const SAMPLER_CENTER: u32 = 0u;
const SAMPLER_RANDOM: u32 = 1u;

// The offset in [0, 1)^2 of sample `index` of pixel (px, py).
fn sample_offset(px: u32, py: u32, index: u32) -> vec2<f32> {
    switch params.sampler_kind {
        case SAMPLER_RANDOM: {
            let h = hash3(px, py, index ^ (params.seed * 0x9e3779b9u));
            return vec2<f32>(unit_float(h), unit_float(pcg_hash(h)));
        }
        default: {
            return vec2<f32>(0.5, 0.5);
        }
    }
}
