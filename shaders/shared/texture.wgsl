// Texture lookups: texels with repeat wrapping, bilinear and mip-mapped (trilinear)
// filtering at a ray cone's footprint, and the texture coordinate transform.
// Twin: src/cpu/texture.rs.

// `Surface::lod` where the footprint is unknown (no cone or no texture coordinates):
// the full-size image is used.
const NO_LOD: f32 = -128.0;
// Grazing hits count as this cosine, so that the footprint stays finite.
const MIN_COS: f32 = 1e-4;

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let low = c / 12.92;
    let high = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(high, low, c <= vec3<f32>(0.04045));
}

// Index i of a bilinear lookup (from -1 to n) wrapped into 0..n-1. Written without `%`
// of negative numbers, which GLSL leaves undefined (the GL backend read other rows).
fn wrap_index(i: i32, n: i32) -> i32 {
    var k = i;
    if k < 0 {
        k += n;
    }
    if k >= n {
        k -= n;
    }
    return clamp(k, 0, n - 1);
}

// One texel, with repeat wrapping (x from -1 to width, y from -1 to height), decoded to
// linear.
fn texel(info: TextureInfo, x: i32, y: i32) -> vec4<f32> {
    let w = i32(info.width);
    let h = i32(info.height);
    let xi = wrap_index(x, w);
    let yi = wrap_index(y, h);
    let c = unpack4x8unorm(texel_at(info.offset + u32(yi * w + xi)));
    if (info.flags & TEXTURE_SRGB) != 0u {
        return vec4<f32>(srgb_to_linear(c.rgb), c.a);
    }
    return c;
}

// The four texels of a bilinear lookup at uv (v up: v = 1 is the top row): the top left
// one (`x`, `y`, from -1) and the weights of the right and lower ones (`f`).
struct Taps {
    x: i32,
    y: i32,
    f: vec2<f32>,
}

fn bilinear_taps(info: TextureInfo, uv: vec2<f32>) -> Taps {
    let x = fract(uv.x) * f32(info.width) - 0.5;
    let y = fract(1.0 - uv.y) * f32(info.height) - 0.5;
    let x0 = floor(x);
    let y0 = floor(y);
    return Taps(i32(x0), i32(y0), vec2<f32>(x - x0, y - y0));
}

// Bilinear lookup in one image at texture coordinate uv.
fn bilinear(info: TextureInfo, uv: vec2<f32>) -> vec4<f32> {
    let t = bilinear_taps(info, uv);
    let top = mix(texel(info, t.x, t.y), texel(info, t.x + 1, t.y), t.f.x);
    let bottom = mix(texel(info, t.x, t.y + 1), texel(info, t.x + 1, t.y + 1), t.f.x);
    return mix(top, bottom, t.f.y);
}

// One texel of a height gradient (TEXTURE_GRADIENT), with repeat wrapping: the
// differences along u and v in byte units (two i16 in one word, u in the low half).
fn gradient_texel(info: TextureInfo, x: i32, y: i32) -> vec2<f32> {
    let w = i32(info.width);
    let xi = wrap_index(x, w);
    let yi = wrap_index(y, i32(info.height));
    let word = bitcast<i32>(texel_at(info.offset + u32(yi * w + xi)));
    return vec2<f32>(f32((word << 16u) >> 16u), f32(word >> 16u));
}

// Bilinear lookup in a height gradient at texture coordinate uv.
fn bilinear_gradient(info: TextureInfo, uv: vec2<f32>) -> vec2<f32> {
    let t = bilinear_taps(info, uv);
    let top = mix(gradient_texel(info, t.x, t.y), gradient_texel(info, t.x + 1, t.y), t.f.x);
    let bottom = mix(gradient_texel(info, t.x, t.y + 1), gradient_texel(info, t.x + 1, t.y + 1), t.f.x);
    return mix(top, bottom, t.f.y);
}

// Mip level `level` of a texture (levels follow each other in `texels`).
fn mip_level(info: TextureInfo, level: u32) -> TextureInfo {
    var l = info;
    for (var k = 0u; k < level; k++) {
        l.offset += l.width * l.height;
        l.width = max(1u, l.width >> 1u);
        l.height = max(1u, l.height >> 1u);
    }
    return l;
}

// A texture lookup whose footprint is 2^lod texture-coordinate units wide: trilinear
// between the two mip levels nearest it (the full-size image when magnified), or
// bilinear in the full-size image for MATERIAL_BILINEAR materials and textures without
// mip levels.
fn sample_filtered(index: u32, uv: vec2<f32>, lod: f32, material_flags: u32) -> vec4<f32> {
    let info = texture_at(index);
    // The level to read and the weight of the one after it (0: that level alone).
    var level = info;
    var f = 0.0;
    if (material_flags & MATERIAL_BILINEAR) == 0u && info.levels > 1u {
        // Level 0 has one texel per 1/sqrt(width * height) units.
        let lambda = lod + 0.5 * log2(f32(info.width) * f32(info.height));
        let last = info.levels - 1u;
        if lambda >= f32(last) {
            level = mip_level(info, last);
        } else if lambda > 0.0 {
            let k = u32(lambda);
            level = mip_level(info, k);
            f = lambda - f32(k);
        }
    }
    // One bilinear lookup per level read, in a loop whose trip count the compiler cannot
    // see (`opaque`), so that the stage holds one copy of the lookup (addresses, four
    // loads, sRGB decodes) per call instead of four: on Mesa 25 the copies took seconds
    // of llvmpipe's compile, and on Mesa 22.3, whose `if` runs both sides under masks,
    // every lookup ran all four (docs/performance.md).
    var c = vec4<f32>(0.0);
    var w = 1.0 - f;
    for (var j = 0u; j < opaque(select(1u, 2u, f > 0.0)); j++) {
        c += w * bilinear(level, uv);
        level = mip_level(level, 1u);
        w = f;
    }
    return c;
}

// A material's transform of texture coordinates: offset + R * (scale * uv), R the
// counter-clockwise rotation [[cos, -sin], [sin, cos]] (KHR_texture_transform's order
// translation * rotation * scale).
fn uv_transform(mat: Material, uv: vec2<f32>) -> vec2<f32> {
    let s = uv * mat.uv_scale;
    let c = mat.uv_rotation.x;
    let r = mat.uv_rotation.y;
    return vec2<f32>(c * s.x - r * s.y, c * s.y + r * s.x) + mat.uv_offset;
}

// The derivatives of the surface point by the transformed texture coordinates, from
// those by the untransformed ones (dpdu, dpdv): the columns of [dpdu dpdv] L^-1 for the
// transform's linear part L = R * S.
struct UvTangents {
    u: vec3<f32>,
    v: vec3<f32>,
}

fn uv_tangents(mat: Material, dpdu: vec3<f32>, dpdv: vec3<f32>) -> UvTangents {
    let c = mat.uv_rotation.x;
    let r = mat.uv_rotation.y;
    let a = c * dpdu / mat.uv_scale.x;
    let b = c * dpdv / mat.uv_scale.y;
    return UvTangents(a - r * dpdv / mat.uv_scale.y, b + r * dpdu / mat.uv_scale.x);
}

// log2 of the width, in texture-coordinate units, of the footprint of a ray cone
// (`cone`: width at the ray's origin and spread angle) that hit a surface with
// geometric normal `ng` at distance `t` along `dir`, where the point moves by `tu` and
// `tv` per unit of the texture coordinates (Akenine-Möller et al. 2019, eq. 20.24 with
// the texel density taken from the tangents).
fn footprint_lod(cone: vec2<f32>, t: f32, dir: vec3<f32>, ng: vec3<f32>, tu: vec3<f32>, tv: vec3<f32>) -> f32 {
    let width = abs(cone.x + cone.y * t);
    let area = length(cross(tu, tv));
    if !(width > 0.0) || !(area > 0.0) {
        return NO_LOD;
    }
    let cos_theta = max(abs(dot(ng, dir)), MIN_COS);
    return log2(width / cos_theta) - 0.5 * log2(area);
}
