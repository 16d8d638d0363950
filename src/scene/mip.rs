//! Texture filtering: the filter a material's textures use, and their mip chains.

/// How a material's textures are looked up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TextureFilter {
    /// Mip-mapped: bilinear in the two levels nearest the ray cone's footprint, blended.
    #[default]
    Trilinear,
    /// Bilinear in the full-size image only (no mip maps), as before filtering existed.
    Bilinear,
}

impl TextureFilter {
    /// The names of the scene format, in order.
    pub const NAMES: [&'static str; 2] = ["trilinear", "bilinear"];

    /// The filter of a scene-file name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "trilinear" => Some(Self::Trilinear),
            "bilinear" => Some(Self::Bilinear),
            _ => None,
        }
    }
}

use super::{Material, Scene, Texture};

/// The spread angle (radians) of a camera ray's cone for a vertical field of view of
/// `fov` degrees over `height` pixels: the angle one pixel subtends at the image centre
/// (Akenine-Möller et al. 2019, "Texture Level of Detail Strategies for Real-Time Ray
/// Tracing", eq. 20.30).
pub fn pixel_spread(fov: f32, height: u32) -> f32 {
    (2.0 * (fov.to_radians() * 0.5).tan() / height.max(1) as f32).atan()
}

/// The size of mip level `k` of a `width` x `height` image.
pub fn level_size(width: u32, height: u32, k: u32) -> (u32, u32) {
    ((width >> k).max(1), (height >> k).max(1))
}

/// How many levels a full mip chain of a `width` x `height` image has (down to 1x1).
pub fn level_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// Texels of a full mip chain of a `width` x `height` image, every level together.
pub fn chain_texels(width: u32, height: u32) -> usize {
    (0..level_count(width, height))
        .map(|k| {
            let (w, h) = level_size(width, height, k);
            w as usize * h as usize
        })
        .sum()
}

/// Level `k + 1` of a mip chain from level `k` (`width` x `height` texels): each texel
/// the mean of the 2x2 block above it (clamped at odd edges), averaged in linear light
/// for sRGB textures and re-encoded.
fn next_level(texels: &[u32], width: u32, height: u32, srgb: bool) -> Vec<u32> {
    let (w, h) = ((width / 2).max(1), (height / 2).max(1));
    let decode = |byte: u8, channel: usize| -> f32 {
        if srgb && channel < 3 {
            crate::film::srgb8_to_linear(byte)
        } else {
            byte as f32 / 255.0
        }
    };
    let encode = |value: f32, channel: usize| -> u8 {
        let v = if srgb && channel < 3 {
            crate::film::linear_to_srgb(value)
        } else {
            value
        };
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    };
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0.0f32; 4];
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let sx = (2 * x + dx).min(width - 1);
                let sy = (2 * y + dy).min(height - 1);
                let t = texels[(sy * width + sx) as usize].to_le_bytes();
                for (c, s) in sum.iter_mut().enumerate() {
                    *s += decode(t[c], c);
                }
            }
            let bytes: [u8; 4] = std::array::from_fn(|c| encode(0.25 * sum[c], c));
            out.push(u32::from_le_bytes(bytes));
        }
    }
    out
}

/// Every level of a texture's mip chain after the full-size image, concatenated
/// (level 1 first, down to 1x1), in the texel buffer's layout.
pub fn mip_levels(texture: &Texture) -> Vec<u32> {
    let mut out = Vec::new();
    let (mut w, mut h) = (texture.width, texture.height);
    let mut level = texture.texels.clone();
    for _ in 1..level_count(texture.width, texture.height) {
        level = next_level(&level, w, h, texture.srgb);
        (w, h) = ((w / 2).max(1), (h / 2).max(1));
        out.extend_from_slice(&level);
    }
    out
}

/// A material's texture filter: its own or the scene's.
pub fn filter_of(scene: &Scene, m: &Material) -> TextureFilter {
    m.desc.texture_filter.unwrap_or(scene.image.texture_filter)
}

/// How a texture is stored in the texel buffer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Storage {
    /// As an image (a colour texture or a normal map).
    pub image: bool,
    /// With the image, its mip chain.
    pub mipped: bool,
    /// As a bump map: its height gradient ([`super::texture::height_gradient`]).
    pub gradient: bool,
}

impl Storage {
    /// An image, with its mip chain when `mipped`.
    pub fn image(mipped: bool) -> Self {
        Self {
            image: true,
            mipped,
            gradient: false,
        }
    }
}

/// How each of the scene's textures is stored: colour textures and normal maps as
/// images, with a mip chain for trilinear materials; bump maps as height gradients
/// (looked up in the full-size image).
pub fn texture_storage(scene: &Scene) -> Vec<Storage> {
    let mut out = vec![Storage::default(); scene.textures.len()];
    for m in &scene.materials {
        for t in [m.texture, m.normal_map].into_iter().flatten() {
            out[t].image = true;
            out[t].mipped |= filter_of(scene, m) == TextureFilter::Trilinear;
        }
        if let Some(t) = m.bump {
            out[t].gradient = true;
        }
    }
    out
}

/// Texels a texture takes in the texel buffer as `storage` says.
pub fn stored_texels(t: &Texture, storage: Storage) -> usize {
    let image = match (storage.image, storage.mipped) {
        (false, _) => 0,
        (true, false) => t.texels.len(),
        (true, true) => chain_texels(t.width, t.height),
    };
    image + if storage.gradient { t.texels.len() } else { 0 }
}

/// The scene's textures, with the largest halved (and a warning logged) until all fit in
/// `budget` texels (stored as `storage` says).
pub fn fit_textures(textures: &[Texture], storage: &[Storage], budget: usize) -> Vec<Texture> {
    let mut out = textures.to_vec();
    let total = |out: &[Texture]| -> usize {
        out.iter()
            .zip(storage)
            .map(|(t, &s)| stored_texels(t, s))
            .sum()
    };
    while total(&out) > budget {
        let Some(largest) = out
            .iter_mut()
            .filter(|t| t.texels.len() > 1)
            .max_by_key(|t| t.texels.len())
        else {
            break;
        };
        let half = largest.half_size();
        log::warn!(
            "{}: {}x{} texture downscaled to {}x{} so that all textures fit in one 128 MiB texel buffer (on every backend: the CPU twin renders from the same buffers)",
            largest.source.display(),
            largest.width,
            largest.height,
            half.width,
            half.height
        );
        *largest = half;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chains_go_down_to_one_texel() {
        assert_eq!(level_count(1, 1), 1);
        assert_eq!(level_count(256, 256), 9);
        assert_eq!(level_count(5, 3), 3);
        assert_eq!(level_size(5, 3, 2), (1, 1));
        assert_eq!(chain_texels(4, 2), 8 + 2 + 1);
        let t = Texture::from_rgba8("t".into(), 5, 3, &[7; 5 * 3 * 4], false);
        assert_eq!(mip_levels(&t).len(), chain_texels(5, 3) - 15);
    }

    #[test]
    fn srgb_levels_average_in_linear_light() {
        // A black and white checker of single texels: its 1x1 level is linear 0.5 grey,
        // sRGB byte 188, not the encoded mean 128.
        let mut rgba = Vec::new();
        for k in 0..4 {
            let v = if k == 0 || k == 3 { 255 } else { 0 };
            rgba.extend([v, v, v, 255]);
        }
        let srgb = Texture::from_rgba8("c".into(), 2, 2, &rgba, true);
        let top = mip_levels(&srgb)[0].to_le_bytes();
        assert_eq!(top, [188, 188, 188, 255]);
        let linear = Texture::from_rgba8("c".into(), 2, 2, &rgba, false);
        assert_eq!(mip_levels(&linear)[0].to_le_bytes(), [128, 128, 128, 255]);
    }

    #[test]
    fn textures_over_the_budget_are_halved_until_they_fit() {
        let big = Texture::from_rgba8("big".into(), 64, 32, &[200; 64 * 32 * 4], true);
        let small = Texture::from_rgba8("small".into(), 8, 8, &[10; 8 * 8 * 4], true);
        // 64x32 + 8x8 = 2112 texels; halving the big one once gives 576.
        let plain = [Storage::image(false); 2];
        let fitted = fit_textures(&[big.clone(), small.clone()], &plain, 600);
        assert_eq!((fitted[0].width, fitted[0].height), (32, 16));
        // Stored as an image and as a gradient, it counts twice: 4096 + 64, then 1024 +
        // 64, then 256 + 64.
        let both = Storage {
            gradient: true,
            ..Storage::image(false)
        };
        let fitted = fit_textures(&[big.clone(), small.clone()], &[both, plain[1]], 600);
        assert_eq!((fitted[0].width, fitted[0].height), (16, 8));
        let fitted = fit_textures(&[big.clone(), small.clone()], &plain, 200);
        assert_eq!((fitted[0].width, fitted[0].height), (16, 8));
        assert_eq!(fitted[1], small);
        assert!(
            fitted[0]
                .texels
                .iter()
                .all(|&t| t == u32::from_le_bytes([200; 4]))
        );
        assert_eq!(
            fit_textures(std::slice::from_ref(&big), &[Storage::image(true)], 1 << 20)[0],
            big
        );
    }
}
