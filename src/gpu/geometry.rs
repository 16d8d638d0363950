//! The trace stage's geometry arrays on the device, laid out as `split.rs` says: each
//! array's storage chunks and the row packets' `array<u32>` views of them, or on lavapipe
//! the read-only storage textures that take their place; and
//! its uniform tables (lights, the flat scene's objects and boxes).

use super::GpuContext;
use super::split::{self, SplitLayout};
use crate::buffers::SceneBuffers;
use crate::error::Result;
use bytemuck::Pod;

/// The uploaded arrays, by the binding numbers their generated declarations use.
pub struct Geometry {
    /// Storage chunks.
    buffers: Vec<(u32, wgpu::Buffer)>,
    /// Word views: the view's binding and the index in `buffers` of the chunk it views.
    views: Vec<(u32, usize)>,
    /// Textures: elements, and for the row packets words.
    textures: Vec<(u32, wgpu::TextureView)>,
}

impl Geometry {
    /// Upload a scene's arrays as `split` lays them out, the word views or textures too
    /// where the trace stage takes the row `packets`; `storage` makes one storage buffer
    /// (checking it against the binding limit).
    pub fn upload(
        ctx: &GpuContext,
        buffers: &SceneBuffers,
        split: &SplitLayout,
        packets: bool,
        storage: &dyn Fn(&str, &[u8]) -> Result<wgpu::Buffer>,
    ) -> Result<Self> {
        let bytes = [
            non_empty(&buffers.nodes),
            non_empty(&buffers.triangles),
            non_empty(&buffers.shading),
            non_empty(&buffers.vertices),
            non_empty(&buffers.packed_nodes),
            non_empty(&buffers.objects),
            non_empty(&buffers.materials),
            non_empty(&buffers.texels),
            non_empty(&buffers.textures),
        ];
        let mut out = Self {
            buffers: Vec::new(),
            views: Vec::new(),
            textures: Vec::new(),
        };
        for (k, bytes) in bytes.iter().enumerate() {
            let array = &split::ARRAYS[k];
            for (chunk, binding) in split.chunks(k, bytes).into_iter().zip(split.bindings(k)) {
                let data = if chunk.is_empty() {
                    &bytes[..array.stride as usize]
                } else {
                    chunk
                };
                out.buffers.push((binding, storage(array.name, data)?));
            }
            if split.textures[k] {
                let texel = SplitLayout::element_texel(k) as usize;
                let format = SplitLayout::element_format(k).1;
                let elements = texture(ctx, array.name, bytes, texel, format);
                out.textures.push((
                    split::ELEMENT_TEXTURE_BINDINGS + k as u32,
                    elements.create_view(&Default::default()),
                ));
                if packets && !array.word.0.is_empty() {
                    let words = texture(ctx, array.word.1, bytes, 4, split::WORD_TEXEL.1);
                    out.textures.push((
                        split::TEXTURE_BINDINGS + k as u32,
                        words.create_view(&Default::default()),
                    ));
                }
            } else if packets {
                // The row packets read some arrays a word at a time, through views of the
                // same chunks.
                let first = out.buffers.len() - split.bindings(k).len();
                let views = split.view_bindings(k).into_iter().enumerate();
                out.views.extend(views.map(|(c, b)| (b, first + c)));
            }
        }
        Ok(out)
    }

    /// The storage bindings: chunks and views.
    pub fn numbered(&self) -> Vec<(u32, &wgpu::Buffer)> {
        let chunks = self.buffers.iter().map(|(b, buf)| (*b, buf));
        let views = self.views.iter().map(|&(b, at)| (b, &self.buffers[at].1));
        chunks.chain(views).collect()
    }

    /// The texture bindings.
    pub fn texture_views(&self) -> Vec<(u32, &wgpu::TextureView)> {
        self.textures.iter().map(|(b, v)| (*b, v)).collect()
    }
}

/// The trace stage's uniform tables: the lights, and for the row packets the flat
/// scene's objects and boxes.
pub struct Tables {
    lights: wgpu::Buffer,
    flat: Option<(wgpu::Buffer, wgpu::Buffer)>,
}

impl Tables {
    /// Upload the tables of a scene with `features`, the flat ones where the trace stage
    /// takes the row `packets`.
    pub fn upload(
        device: &wgpu::Device,
        buffers: &SceneBuffers,
        features: &crate::frame::Features,
        packets: bool,
    ) -> Self {
        // The row packets' flat walks read their object table from a uniform buffer of
        // `FLAT_OBJECTS`, and its boxes from one of `FLAT_OBJECTS` entries' boxes and
        // then `FLAT_GROUPS` group boxes (shared/flat.wgsl).
        let flat = packets.then(|| {
            use crate::frame::{FLAT_GROUPS, FLAT_OBJECTS};
            let mut boxes = vec![crate::types::FlatBox::default(); FLAT_OBJECTS];
            let objects = if features.flat {
                boxes[..buffers.flat_boxes.len()].copy_from_slice(&buffers.flat_boxes);
                boxes.extend_from_slice(&buffers.flat_groups);
                &buffers.flat_objects[..]
            } else {
                &[][..]
            };
            (
                uniform_table(device, "flat objects", objects, FLAT_OBJECTS),
                uniform_table(device, "flat boxes", &boxes, FLAT_OBJECTS + FLAT_GROUPS),
            )
        });
        // The lights as a uniform buffer of `LIGHT_TABLE_SIZE` (trace.wgsl; all zero when
        // there are more lights: the stage then reads its storage buffer `lights`).
        let lights = if features.light_table { &buffers.lights[..] } else { &[] };
        Self {
            lights: uniform_table(device, "light table", lights, crate::frame::LIGHT_TABLE_SIZE),
            flat,
        }
    }

    /// The tables by the names the trace stage gives them.
    pub fn named(&self) -> Vec<(&'static str, &wgpu::Buffer)> {
        let mut out = vec![("light_table", &self.lights)];
        if let Some((objects, boxes)) = &self.flat {
            out.extend([("flat_objects", objects), ("flat_boxes", boxes)]);
        }
        out
    }
}

/// A uniform buffer of `len` entries: `items`, then zeros (a WGSL array of fixed size).
fn uniform_table<T: bytemuck::Pod + Default>(
    device: &wgpu::Device,
    label: &str,
    items: &[T],
    len: usize,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    let mut table = vec![T::default(); len];
    table[..items.len()].copy_from_slice(items);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(&table),
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

/// A texture [`split::WORD_TEXTURE_WIDTH`] texels wide of `format` (`texel` bytes per
/// texel) holding `bytes`, zero-padded to whole rows.
fn texture(
    ctx: &GpuContext,
    label: &str,
    bytes: &[u8],
    texel: usize,
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    use wgpu::util::DeviceExt;
    let width = split::WORD_TEXTURE_WIDTH;
    let height = SplitLayout::texture_rows(bytes.len(), texel);
    let mut data = bytes.to_vec();
    data.resize(width as usize * height as usize * texel, 0);
    ctx.device.create_texture_with_data(
        &ctx.queue,
        &texture_2d(label, [width, height], format, wgpu::TextureUsages::STORAGE_BINDING),
        wgpu::util::TextureDataOrder::LayerMajor,
        &data,
    )
}

/// A plain 2D texture of `size` texels (one level, one sample).
pub fn texture_2d<'a>(
    label: &'a str,
    [width, height]: [u32; 2],
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::TextureDescriptor<'a> {
    wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    }
}

/// The bytes of a slice, or of one zeroed element when it is empty (bindings must not be
/// empty).
pub fn non_empty<T: Pod + Default>(data: &[T]) -> Vec<u8> {
    if data.is_empty() {
        bytemuck::bytes_of(&T::default()).to_vec()
    } else {
        bytemuck::cast_slice(data).to_vec()
    }
}
