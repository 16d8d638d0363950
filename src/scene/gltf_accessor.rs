//! glTF accessors read by strahl: every element checked to lie inside its buffer view
//! and buffer, integer components exact, normalized ones mapped to [0, 1] or [-1, 1].

use gltf::accessor::{DataType, Dimensions};

/// Most elements of an accessor without a buffer view (all zeros).
const MAX_ZERO_ELEMENTS: usize = 1 << 24;

/// Where an accessor's elements lie: the buffer, the first byte, the stride, the element
/// count and components per element, every element checked to lie inside its view.
struct Layout<'b> {
    data: &'b [u8],
    start: usize,
    stride: usize,
    count: usize,
    components: usize,
}

fn layout<'b>(
    buffers: &'b [Vec<u8>],
    acc: &gltf::Accessor,
    components: usize,
) -> Result<Option<Layout<'b>>, String> {
    let n = match acc.dimensions() {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 => 4,
        other => return Err(format!("expected {components} components, got {other:?}")),
    };
    if n != components {
        return Err(format!("expected {components} components, got {n}"));
    }
    if acc.sparse().is_some() {
        return Err("sparse accessors are not supported".into());
    }
    let count = acc.count();
    let Some(view) = acc.view() else {
        return Ok(None);
    };
    let element = acc.data_type().size() * n;
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!(
            "byteStride {stride} is smaller than an element ({element} bytes)"
        ));
    }
    let data = &buffers[view.buffer().index()];
    let view_end = view
        .offset()
        .checked_add(view.length())
        .filter(|&e| e <= data.len())
        .ok_or_else(|| {
            format!(
                "bufferViews[{}] (bytes {}..{}) lies outside buffers[{}] ({} bytes)",
                view.index(),
                view.offset(),
                view.offset().saturating_add(view.length()),
                view.buffer().index(),
                data.len()
            )
        })?;
    let start = view.offset().saturating_add(acc.offset());
    if count > 0 {
        let end = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(start))
            .and_then(|x| x.checked_add(element));
        if end.is_none_or(|e| e > view_end) {
            return Err(format!(
                "{count} elements of {element} bytes (stride {stride}) from byte {} run past the end of bufferViews[{}] ({} bytes)",
                acc.offset(),
                view.index(),
                view.length()
            ));
        }
    }
    Ok(Some(Layout {
        data,
        start,
        stride,
        count,
        components: n,
    }))
}

/// One component as a number (exact for every integer type).
fn component(data_type: DataType, b: &[u8], normalized: bool) -> f64 {
    match data_type {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        DataType::U8 if normalized => b[0] as f64 / 255.0,
        DataType::U8 => b[0] as f64,
        DataType::I8 if normalized => (b[0] as i8 as f64 / 127.0).max(-1.0),
        DataType::I8 => b[0] as i8 as f64,
        DataType::U16 if normalized => u16::from_le_bytes([b[0], b[1]]) as f64 / 65535.0,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
        DataType::I16 if normalized => {
            (i16::from_le_bytes([b[0], b[1]]) as f64 / 32767.0).max(-1.0)
        }
        DataType::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
    }
}

/// Read an accessor's elements, each component through `f` (`normalize`: normalized
/// integers map to [0, 1] or [-1, 1]; other integers keep their value).
pub(crate) fn read_accessor<T: Copy>(
    buffers: &[Vec<u8>],
    acc: &gltf::Accessor,
    components: usize,
    normalize: bool,
    zero: T,
    mut f: impl FnMut(&mut T, usize, f64),
) -> Result<Vec<T>, String> {
    let Some(l) = layout(buffers, acc, components)? else {
        // No buffer view: every element is zero.
        if acc.count() > MAX_ZERO_ELEMENTS {
            return Err(format!(
                "{} elements without a buffer view (at most {MAX_ZERO_ELEMENTS})",
                acc.count()
            ));
        }
        return Ok(vec![zero; acc.count()]);
    };
    let size = acc.data_type().size();
    let norm = normalize && acc.normalized();
    let mut out = Vec::with_capacity(l.count);
    for k in 0..l.count {
        let at = l.start + k * l.stride;
        let mut v = zero;
        for c in 0..l.components {
            let b = &l.data[at + c * size..at + (c + 1) * size];
            f(&mut v, c, component(acc.data_type(), b, norm));
        }
        out.push(v);
    }
    Ok(out)
}
