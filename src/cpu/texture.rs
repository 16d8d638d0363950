//! Texture lookups: texels with repeat wrapping, bilinear and mip-mapped (trilinear)
//! filtering at a ray cone's footprint, and the texture coordinate transform.
//! Twin of `shaders/shared/texture.wgsl`.

use super::SceneView;
use crate::film::srgb8_to_linear;
use crate::types::*;
use glam::{Vec2, Vec3, Vec4};

/// `Surface::lod` where the footprint is unknown: the full-size image is used.
pub const NO_LOD: f32 = -128.0;
/// Grazing hits count as this cosine, so that the footprint stays finite.
pub const MIN_COS: f32 = 1e-4;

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
    let word = scene.texels[(info.offset + (yi * w + xi) as u32) as usize];
    if info.flags & TEXTURE_SRGB != 0 {
        // The same values as decoding `unpack4x8unorm`'s, from a table.
        let [r, g, b, a] = word.to_le_bytes();
        Vec4::new(srgb8_to_linear(r), srgb8_to_linear(g), srgb8_to_linear(b), a as f32 / 255.0)
    } else {
        unpack4x8unorm(word)
    }
}

/// The four texels of a bilinear lookup at uv (v up: v = 1 is the top row): the top left
/// one (`x`, `y`, from -1) and the weights of the right and lower ones (`f`).
pub struct Taps {
    /// Column of the left texels.
    pub x: i32,
    /// Row of the upper texels.
    pub y: i32,
    /// Weights of the right column and the lower row.
    pub f: Vec2,
}

/// The taps of a bilinear lookup in one image at texture coordinate uv.
pub fn bilinear_taps(info: &TextureInfo, uv: Vec2) -> Taps {
    let x = fract(uv.x) * info.width as f32 - 0.5;
    let y = fract(1.0 - uv.y) * info.height as f32 - 0.5;
    let x0 = x.floor();
    let y0 = y.floor();
    Taps {
        x: x0 as i32,
        y: y0 as i32,
        f: Vec2::new(x - x0, y - y0),
    }
}

/// Bilinear lookup in one image at texture coordinate uv (v up: v = 1 is the top row).
pub fn bilinear(scene: &SceneView, info: &TextureInfo, uv: Vec2) -> Vec4 {
    let Taps { x, y, f } = bilinear_taps(info, uv);
    let top = texel(scene, info, x, y).lerp(texel(scene, info, x + 1, y), f.x);
    let bottom = texel(scene, info, x, y + 1).lerp(texel(scene, info, x + 1, y + 1), f.x);
    top.lerp(bottom, f.y)
}

/// One texel of a height gradient (`TEXTURE_GRADIENT`), with repeat wrapping: the
/// differences along u and v in byte units.
pub fn gradient_texel(scene: &SceneView, info: &TextureInfo, x: i32, y: i32) -> Vec2 {
    let w = info.width as i32;
    let xi = wrap_index(x, w);
    let yi = wrap_index(y, info.height as i32);
    let word = scene.texels[(info.offset + (yi * w + xi) as u32) as usize] as i32;
    Vec2::new(((word << 16) >> 16) as f32, (word >> 16) as f32)
}

/// Bilinear lookup in a height gradient at texture coordinate uv.
pub fn bilinear_gradient(scene: &SceneView, info: &TextureInfo, uv: Vec2) -> Vec2 {
    let Taps { x, y, f } = bilinear_taps(info, uv);
    let g = |dx, dy| gradient_texel(scene, info, x + dx, y + dy);
    let top = g(0, 0).lerp(g(1, 0), f.x);
    let bottom = g(0, 1).lerp(g(1, 1), f.x);
    top.lerp(bottom, f.y)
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
    // The level to read and the weight of the one after it (0: that level alone).
    let (mut level, mut f) = (*info, 0.0);
    if material_flags & MATERIAL_BILINEAR == 0 && info.levels > 1 {
        // Level 0 has one texel per 1/sqrt(width * height) units.
        let lambda = lod + 0.5 * (info.width as f32 * info.height as f32).log2();
        let last = info.levels - 1;
        if lambda >= last as f32 {
            level = mip_level(info, last);
        } else if lambda > 0.0 {
            let k = lambda as u32;
            level = mip_level(info, k);
            f = lambda - k as f32;
        }
    }
    let mut c = bilinear(scene, &level, uv) * (1.0 - f);
    if f > 0.0 {
        c += f * bilinear(scene, &mip_level(&level, 1), uv);
    }
    c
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::texture::{Texture, height_gradient};

    /// A bilinear lookup of a height map's gradient gives the central differences of four
    /// height lookups one texel to either side, as bump mapping took them before, up to
    /// rounding; anywhere, across the wrap too.
    #[test]
    fn the_gradient_lookup_is_the_four_height_lookups() {
        let (w, h) = (7u32, 5u32);
        let rgba: Vec<u8> = (0..w * h)
            .flat_map(|k| [((k * 89 + 7) % 256) as u8, 0, 0, 255])
            .collect();
        let t = Texture::from_rgba8("h".into(), w, h, &rgba, false);
        let mut texels = t.texels.clone();
        texels.extend(height_gradient(&t));
        let image = TextureInfo {
            width: w,
            height: h,
            levels: 1,
            ..Default::default()
        };
        let gradient = TextureInfo {
            offset: w * h,
            flags: TEXTURE_GRADIENT,
            ..image
        };
        let params = Params::default();
        let frame = crate::frame::Frame {
            params,
            sample_table: vec![[0.0; 2]],
            features: crate::frame::Features::all(0, 0),
        };
        let buffers = crate::buffers::SceneBuffers {
            textures: vec![image, gradient],
            texels,
            ..Default::default()
        };
        let scene = SceneView::new(&buffers, &frame, super::super::Traversal::Bvh);
        let du = Vec2::new(1.0 / w as f32, 0.0);
        let dv = Vec2::new(0.0, 1.0 / h as f32);
        let height = |uv: Vec2| bilinear(&scene, &image, uv).x;
        for k in 0..200 {
            let uv = Vec2::new((k as f32 * 0.6180339).fract(), (k as f32 * 0.7548777).fract());
            let four = Vec2::new(
                height(uv + du) - height(uv - du),
                height(uv + dv) - height(uv - dv),
            );
            let one = bilinear_gradient(&scene, &gradient, uv) / 255.0;
            assert!((four - one).abs().max_element() < 1e-4, "at {uv}: {four} against {one}");
        }
    }
}
