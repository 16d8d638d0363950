//! Texture lookups: texels with repeat wrapping, bilinear and mip-mapped (trilinear)
//! filtering at a ray cone's footprint, and the texture coordinate transform.
//! Twin of `shaders/shared/texture.wgsl`.

use super::SceneView;
use crate::types::*;
use glam::{Vec2, Vec3, Vec4};

/// `Surface::lod` where the footprint is unknown: the full-size image is used.
pub const NO_LOD: f32 = -128.0;
/// Grazing hits count as this cosine, so that the footprint stays finite.
pub const MIN_COS: f32 = 1e-4;

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn unpack4x8unorm(w: u32) -> Vec4 {
    let b = w.to_le_bytes();
    Vec4::new(b[0] as f32, b[1] as f32, b[2] as f32, b[3] as f32) / 255.0
}

fn fract(x: f32) -> f32 {
    x - x.floor()
}

/// Index i of a bilinear lookup (from -1 to n) wrapped into 0..n-1, as the shader does
/// it (without `%` of negative numbers, which GLSL leaves undefined).
pub fn wrap_index(i: i32, n: i32) -> i32 {
    let mut k = i;
    if k < 0 {
        k += n;
    }
    if k >= n {
        k -= n;
    }
    k.clamp(0, n - 1)
}

/// One texel, with repeat wrapping (x from -1 to width, y from -1 to height), decoded
/// to linear.
pub fn texel(scene: &SceneView, info: &TextureInfo, x: i32, y: i32) -> Vec4 {
    let w = info.width as i32;
    let h = info.height as i32;
    let xi = wrap_index(x, w);
    let yi = wrap_index(y, h);
    let c = unpack4x8unorm(scene.texels[(info.offset + (yi * w + xi) as u32) as usize]);
    if info.flags & TEXTURE_SRGB != 0 {
        Vec4::new(
            srgb_to_linear(c.x),
            srgb_to_linear(c.y),
            srgb_to_linear(c.z),
            c.w,
        )
    } else {
        c
    }
}

/// Bilinear lookup in one image at texture coordinate uv (v up: v = 1 is the top row).
pub fn bilinear(scene: &SceneView, info: &TextureInfo, uv: Vec2) -> Vec4 {
    let x = fract(uv.x) * info.width as f32 - 0.5;
    let y = fract(1.0 - uv.y) * info.height as f32 - 0.5;
    let x0 = x.floor();
    let y0 = y.floor();
    let fx = x - x0;
    let fy = y - y0;
    let xi = x0 as i32;
    let yi = y0 as i32;
    let top = texel(scene, info, xi, yi).lerp(texel(scene, info, xi + 1, yi), fx);
    let bottom = texel(scene, info, xi, yi + 1).lerp(texel(scene, info, xi + 1, yi + 1), fx);
    top.lerp(bottom, fy)
}

/// Bilinear lookup in a texture's full-size image.
pub fn sample_texture(scene: &SceneView, index: u32, uv: Vec2) -> Vec4 {
    bilinear(scene, &scene.textures[index as usize], uv)
}

/// Mip level `level` of a texture (levels follow each other in the texel buffer).
pub fn mip_level(info: &TextureInfo, level: u32) -> TextureInfo {
    let mut l = *info;
    for _ in 0..level {
        l.offset += l.width * l.height;
        l.width = (l.width >> 1).max(1);
        l.height = (l.height >> 1).max(1);
    }
    l
}

/// A texture lookup whose footprint is 2^lod texture-coordinate units wide: trilinear
/// between the two mip levels nearest it (the full-size image when magnified), or
/// bilinear in the full-size image for [`MATERIAL_BILINEAR`] materials and textures
/// without mip levels.
pub fn sample_filtered(
    scene: &SceneView,
    index: u32,
    uv: Vec2,
    lod: f32,
    material_flags: u32,
) -> Vec4 {
    let info = &scene.textures[index as usize];
    if material_flags & MATERIAL_BILINEAR != 0 || info.levels <= 1 {
        return bilinear(scene, info, uv);
    }
    // Level 0 has one texel per 1/sqrt(width * height) units.
    let lambda = lod + 0.5 * (info.width as f32 * info.height as f32).log2();
    if lambda.is_nan() || lambda <= 0.0 {
        return bilinear(scene, info, uv);
    }
    let last = info.levels - 1;
    if lambda >= last as f32 {
        return bilinear(scene, &mip_level(info, last), uv);
    }
    let k = lambda as u32;
    let lo = mip_level(info, k);
    let hi = mip_level(&lo, 1);
    bilinear(scene, &lo, uv).lerp(bilinear(scene, &hi, uv), lambda - k as f32)
}

/// A material's transform of texture coordinates: offset + R (scale ⊗ uv), R the
/// counter-clockwise rotation [[cos, -sin], [sin, cos]].
pub fn uv_transform(mat: &Material, uv: Vec2) -> Vec2 {
    let s = uv * Vec2::from(mat.uv_scale);
    let [c, r] = mat.uv_rotation;
    Vec2::new(c * s.x - r * s.y, c * s.y + r * s.x) + Vec2::from(mat.uv_offset)
}

/// The derivatives of the surface point by the transformed texture coordinates, from
/// those by the untransformed ones.
pub fn uv_tangents(mat: &Material, dpdu: Vec3, dpdv: Vec3) -> (Vec3, Vec3) {
    let [c, r] = mat.uv_rotation;
    let [sx, sy] = mat.uv_scale;
    let a = c * dpdu / sx;
    let b = c * dpdv / sy;
    (a - r * dpdv / sy, b + r * dpdu / sx)
}

/// log2 of the width, in texture-coordinate units, of the footprint of a ray cone
/// (`cone`: width at the ray's origin and spread angle) that hit a surface with
/// geometric normal `ng` at distance `t` along `dir`, where the point moves by `tu` and
/// `tv` per unit of the texture coordinates.
pub fn footprint_lod(cone: Vec2, t: f32, dir: Vec3, ng: Vec3, tu: Vec3, tv: Vec3) -> f32 {
    let width = (cone.x + cone.y * t).abs();
    let area = tu.cross(tv).length();
    if width.is_nan() || width <= 0.0 || area.is_nan() || area <= 0.0 {
        return NO_LOD;
    }
    let cos_theta = ng.dot(dir).abs().max(MIN_COS);
    (width / cos_theta).log2() - 0.5 * area.log2()
}
