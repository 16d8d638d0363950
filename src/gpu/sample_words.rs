//! The samples as a texture for the reconstruction stage. Where the geometry is read from
//! textures (lavapipe, [`super::GpuContext::geometry_textures`]), the reconstruction
//! stage's loads of the samples within the filter's reach (36 samples of five words a
//! pixel for a Gaussian of radius 1 at 4 spp) were most of a frame on Mesa 22.3, which
//! loads a storage buffer lane by lane; a texture's load is one AVX2 gather per word
//! (Mesa 25 too: its storage buffer was 0.88x to 0.96x). So after the trace stage, the
//! samples buffer is copied into an `Rgba32Uint` texture [`WIDTH`] texels wide, four
//! words a texel in the buffer's order, and `shaders/reconstruct.wgsl` reads a sample's
//! five words from the two texels they lie in with `textureLoad`
//! (`SAMPLES_FROM_TEXTURE`), a read-only storage texture as the geometry textures are
//! ([`super::reads_storage_textures`]: a sampled one was 1.03x to 1.17x slower).
//! Elsewhere a one-texel texture stands in for the binding.

use crate::types::Sample;

/// Texels per row.
pub const WIDTH: u32 = 4096;

/// Words per texel.
const TEXEL_WORDS: u64 = 4;

/// Bytes per row of the copy (a multiple of wgpu's 256).
const ROW_BYTES: u64 = WIDTH as u64 * TEXEL_WORDS * 4;

/// The reconstruction stage's override that reads the samples from the texture.
pub const OVERRIDE: &str = "SAMPLES_FROM_TEXTURE";

/// The reconstruction stage's name for the texture.
pub const NAME: &str = "sample_words";

/// Words per sample.
const SAMPLE_WORDS: u64 = (size_of::<Sample>() / 4) as u64;

/// Rows for `slots` samples and the texel after the last (a sample's second texel).
fn rows(slots: u64) -> u32 {
    (slots * SAMPLE_WORDS / TEXEL_WORDS + 1).div_ceil(WIDTH as u64) as u32
}

/// Most samples a texture of at most `max_rows` rows holds.
pub fn max_slots(max_rows: u32) -> u64 {
    (max_rows as u64 * WIDTH as u64 - 1) * TEXEL_WORDS / SAMPLE_WORDS
}

/// Bytes of a samples buffer of `slots` samples that the copy may read whole rows of.
pub fn buffer_bytes(slots: u64, on: bool) -> u64 {
    let bytes = slots * size_of::<Sample>() as u64;
    if on {
        bytes.max(rows(slots) as u64 * ROW_BYTES)
    } else {
        bytes
    }
}

/// The texture (or its one-texel stand-in) and its view.
pub struct SampleWords {
    texture: Option<wgpu::Texture>,
    view: wgpu::TextureView,
}

impl SampleWords {
    /// A texture for `slots` samples where `on`, else the stand-in.
    pub fn new(device: &wgpu::Device, slots: u64, on: bool) -> Self {
        let (width, height) = if on { (WIDTH, rows(slots)) } else { (1, 1) };
        let texture = device.create_texture(&super::geometry::texture_2d(
            NAME,
            [width, height],
            super::split::ELEMENT_TEXEL.1,
            wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::COPY_DST,
        ));
        let view = texture.create_view(&Default::default());
        Self {
            texture: on.then_some(texture),
            view,
        }
    }

    /// The view to bind.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Record the copy of the first `slots` samples of `samples` into the texture (none
    /// for the stand-in).
    pub fn record_copy(&self, encoder: &mut wgpu::CommandEncoder, samples: &wgpu::Buffer, slots: u64) {
        let Some(texture) = &self.texture else {
            return;
        };
        encoder.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: samples,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(ROW_BYTES as u32),
                    rows_per_image: None,
                },
            },
            texture.as_image_copy(),
            wgpu::Extent3d {
                width: WIDTH,
                height: rows(slots),
                depth_or_array_layers: 1,
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_rows_cover_the_samples() {
        assert_eq!(SAMPLE_WORDS, 5);
        assert_eq!(rows(0), 1);
        assert_eq!(rows(1), 1);
        // 4096 texels hold 16,384 words: 3,276 samples and 4 words of the 3,277th; the
        // last sample's second texel must be in the texture too.
        assert_eq!(rows(3276), 1);
        assert_eq!(rows(3277), 2);
        for slots in [1u64, 3276, 3277, 307_200 * 4] {
            let bytes = buffer_bytes(slots, true);
            assert!(bytes >= slots * 20);
            assert!(bytes >= rows(slots) as u64 * ROW_BYTES);
            assert_eq!(buffer_bytes(slots, false), slots * 20);
        }
        assert_eq!(max_slots(1), 3276);
        assert_eq!(rows(max_slots(1)), 1);
        assert!(rows(max_slots(16384)) <= 16384);
    }
}
