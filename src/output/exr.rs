//! The streaming EXR writer: headers first, then each block of scan lines as the bands
//! that cover it arrive, so memory stays bounded at any image size.

use super::{Band, OutputSpec, write_err};
use crate::error::Result;
use crate::film_exr::channels;
use crate::types::{AovPixel, FilmPixel};
use std::fs::File;
use std::io::BufWriter;
use std::sync::mpsc;

/// The EXR writer thread: headers first, then blocks as the bands that cover them arrive.
pub(super) fn write_exr(
    out: BufWriter<File>,
    spec: &OutputSpec,
    bands: mpsc::Receiver<Band>,
) -> Result<BufWriter<File>> {
    use exr::block::writer::ChunksWriter;
    use exr::block::{UncompressedBlock, enumerate_ordered_header_block_indices};
    use exr::math::Vec2;
    use exr::meta::attribute::{ChannelDescription, IntegerBounds, SampleType, Text};
    use exr::meta::header::Header;
    use exr::meta::{BlockDescription, attribute::LineOrder};

    let path = spec.path.clone();
    let exr_err = |e: exr::error::Error| write_err(&path, e);
    let w = spec.window;
    let channels = channels(spec.film, spec.aovs);
    let descriptions = channels
        .iter()
        .map(|(name, _)| ChannelDescription::new(*name, SampleType::F32, true))
        .collect();
    let mut header = Header::new(
        Text::from("strahl"),
        (w.width as usize, w.height as usize),
        descriptions,
    )
    .with_display_window(IntegerBounds::new(
        (0, 0),
        (spec.image.0 as usize, spec.image.1 as usize),
    ))
    .with_position(Vec2(w.x as i32, w.y as i32))
    .with_encoding(
        exr::compression::Compression::ZIP16,
        BlockDescription::ScanLines,
        LineOrder::Increasing,
    );
    if spec.film {
        let (mark, value) = crate::film_exr::FILM_MARK;
        let attributes = match &spec.identity {
            Some(id) => id.attributes(),
            None => vec![(
                Text::from(mark),
                exr::meta::attribute::AttributeValue::Text(Text::from(value)),
            )],
        };
        header.own_attributes.other.extend(attributes);
    }
    let headers = smallvec::smallvec![header];
    let raw = spec.film;
    let mut out = out;
    exr::block::write(&mut out, headers, true, |meta, chunk_writer| {
        let blocks: Vec<(usize, exr::block::BlockIndex)> =
            enumerate_ordered_header_block_indices(&meta.headers).collect();
        // Rows received but not yet written: (first row relative to the window, pixels, aovs).
        let mut rows_start = 0usize;
        let mut pixels: Vec<FilmPixel> = Vec::new();
        let mut aovs: Vec<AovPixel> = Vec::new();
        let width = w.width as usize;
        let mut next_block = 0;
        let empty = AovPixel::default();
        while next_block < blocks.len() {
            let (index, block) = blocks[next_block];
            let needed_end = block.pixel_position.y() + block.pixel_size.y();
            if rows_start + pixels.len() / width.max(1) < needed_end {
                let Ok(band) = bands.recv() else {
                    return Err(exr::error::Error::Aborted);
                };
                pixels.extend_from_slice(&band.pixels);
                aovs.extend_from_slice(&band.aovs);
                continue;
            }
            let block_data =
                UncompressedBlock::from_lines(&meta.headers[0].channels, block, |line| {
                    let channel = channels[line.location.channel].1;
                    let y = line.location.position.y() - rows_start;
                    let x0 = line.location.position.x();
                    let _ = line.write_samples(|i| {
                        let k = y * width + x0 + i;
                        channel.get(&pixels[k], aovs.get(k).unwrap_or(&empty), raw)
                    });
                });
            let chunk = block_data.compress_to_chunk(&meta.headers)?;
            chunk_writer.write_chunk(index, chunk)?;
            next_block += 1;
            // Drop the rows no later block needs.
            if let Some((_, next)) = blocks.get(next_block) {
                let keep_from = next.pixel_position.y();
                if keep_from > rows_start {
                    let drop_rows = keep_from - rows_start;
                    pixels.drain(..drop_rows * width);
                    if !aovs.is_empty() {
                        aovs.drain(..drop_rows * width);
                    }
                    rows_start = keep_from;
                }
            }
        }
        Ok(())
    })
    .map_err(exr_err)?;
    Ok(out)
}
