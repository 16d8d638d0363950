//! Writing images: PNG (8-bit sRGB), EXR (32-bit float linear) and HDR (Radiance RGBE),
//! chosen by extension. PNG and EXR stream: finished tiles are written band by band, so
//! host memory stays bounded at any image size. Every file is written to a temporary
//! sibling and renamed into place at the end, so that a failed or interrupted render
//! never leaves a partial file or clobbers an old one.
//!
//! EXR files carry the AOVs as channels `depth.Z`, `normal.X/Y/Z` and `albedo.R/G/B`.
//! A *film* EXR (farm tiles and sample shards) holds the filter's weighted sums instead
//! of normalised values, a weight channel `W` (and `depth.W` for the depth AOV's weight),
//! and the attribute `strahl=film`; `strahl merge` adds such files up.

use crate::error::{Error, Result};
use crate::film::linear_to_srgb8;
use crate::render::{TileFilm, Window};
use crate::types::{AovPixel, FilmPixel};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc;

/// An image file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// 8-bit sRGB PNG.
    Png,
    /// 32-bit float linear OpenEXR.
    Exr,
    /// Radiance RGBE.
    Hdr,
}

impl Format {
    /// The format a path's extension names.
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "png" => Ok(Self::Png),
            "exr" => Ok(Self::Exr),
            "hdr" => Ok(Self::Hdr),
            _ => Err(Error::Write {
                path: path.to_path_buf(),
                message: format!("unknown image format `.{ext}` (use .png, .exr or .hdr)"),
            }),
        }
    }
}

/// Longest output name kept whole in a temporary name: a legal 255-byte name plus the
/// temporary's dot, process id and `.tmp` would not be legal.
const TEMP_NAME_KEEP: usize = 200;

/// The temporary name beside an output `name`: `.NAME.PID.tmp`, or for long names the
/// first bytes of the name and a hash of all of it (`.NAM~HASH.PID.tmp`), within 255 bytes.
fn temp_name(name: &str) -> String {
    let pid = std::process::id();
    if name.len() <= TEMP_NAME_KEEP {
        return format!(".{name}.{pid}.tmp");
    }
    let mut cut = TEMP_NAME_KEEP;
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    let hash = {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        name.hash(&mut h);
        h.finish()
    };
    format!(".{}~{hash:016x}.{pid}.tmp", &name[..cut])
}

/// A file being written: a temporary sibling that becomes `path` on [`commit`](Self::commit)
/// and is removed if dropped before.
pub struct AtomicFile {
    path: PathBuf,
    temp: PathBuf,
    file: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Create the temporary file now, so that an unwritable destination fails before
    /// any work is done.
    pub fn create(path: &Path) -> Result<Self> {
        let name = path.file_name().ok_or_else(|| Error::Write {
            path: path.to_path_buf(),
            message: "not a file name".into(),
        })?;
        if path.is_dir() {
            return Err(Error::Write {
                path: path.to_path_buf(),
                message: "is a directory".into(),
            });
        }
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let temp = dir.join(temp_name(&name.to_string_lossy()));
        // Tracked before it exists, so that an interruption never leaves it behind.
        crate::interrupt::track(&temp);
        let file = File::create(&temp).map_err(|e| {
            crate::interrupt::untrack(&temp);
            Error::Write {
                path: path.to_path_buf(),
                message: e.to_string(),
            }
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            temp,
            file: Some(BufWriter::new(file)),
        })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The writer of the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.file.as_mut().expect("not yet committed")
    }

    /// Take the temporary file's writer out (the file is still removed unless
    /// `commit_taken` runs).
    fn take(&mut self) -> BufWriter<File> {
        self.file.take().expect("taken once")
    }

    /// Flush, sync and rename into place.
    pub fn commit(mut self) -> Result<()> {
        let file = self.take();
        self.commit_taken(file)
    }

    /// [`commit`](Self::commit) for a writer taken out with `take`.
    fn commit_taken(mut self, file: BufWriter<File>) -> Result<()> {
        let path = self.path.clone();
        let write_err = |e: std::io::Error| Error::Write {
            path: path.clone(),
            message: e.to_string(),
        };
        let file = file.into_inner().map_err(|e| write_err(e.into_error()))?;
        file.sync_all().map_err(write_err)?;
        drop(file);
        crate::interrupt::settle(&self.temp, || std::fs::rename(&self.temp, &self.path))
            .map_err(write_err)?;
        // Renamed: nothing left to remove.
        self.temp = PathBuf::new();
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.temp.as_os_str().is_empty() {
            self.file.take();
            let _ = std::fs::remove_file(&self.temp);
            crate::interrupt::untrack(&self.temp);
        }
    }
}

/// Encode linear RGB as 8-bit sRGB bytes.
pub fn to_srgb8(pixels: &[[f32; 3]]) -> Vec<u8> {
    pixels.iter().flat_map(|p| p.map(linear_to_srgb8)).collect()
}

/// Which AOVs to write.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Aovs {
    /// Distance along the camera ray to the first hit.
    pub depth: bool,
    /// Shading normal of the first hit.
    pub normal: bool,
    /// Diffuse colour (times texture) of the first hit.
    pub albedo: bool,
}

impl Aovs {
    /// Parse `depth,normal,albedo` (any subset, any order).
    pub fn parse(list: &str) -> std::result::Result<Self, String> {
        let mut a = Aovs::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "depth" => a.depth = true,
                "normal" => a.normal = true,
                "albedo" => a.albedo = true,
                other => return Err(format!("unknown AOV `{other}` (depth, normal, albedo)")),
            }
        }
        Ok(a)
    }

    /// Whether any is on.
    pub fn any(&self) -> bool {
        self.depth || self.normal || self.albedo
    }
}

/// What to write and where.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputSpec {
    /// The file (its extension gives the format).
    pub path: PathBuf,
    /// Full image size (the EXR display window).
    pub image: (u32, u32),
    /// The pixels written (the EXR data window; PNG and HDR hold just these).
    pub window: Window,
    /// Write the film (weighted sums and weights) rather than normalised values (EXR only).
    pub film: bool,
    /// The AOVs.
    pub aovs: Aovs,
    /// What a film holds, recorded in its attributes ([`crate::film_exr`]).
    pub identity: Option<crate::film_exr::FilmIdentity>,
}

/// One value of a pixel for an output channel.
type Channel = (&'static str, fn(&FilmPixel, &AovPixel, bool) -> f32);

/// The EXR channels of an output, sorted by name as EXR requires.
fn exr_channels(film: bool, aovs: Aovs) -> Vec<Channel> {
    fn norm(p: &FilmPixel, v: f32) -> f32 {
        if p.weight != 0.0 { v / p.weight } else { 0.0 }
    }
    let mut list: Vec<Channel> = vec![
        ("R", |p, _, raw| if raw { p.r } else { norm(p, p.r) }),
        ("G", |p, _, raw| if raw { p.g } else { norm(p, p.g) }),
        ("B", |p, _, raw| if raw { p.b } else { norm(p, p.b) }),
    ];
    if film {
        list.push(("W", |p, _, _| p.weight));
    }
    if aovs.depth {
        list.push((
            "depth.Z",
            |p, a, raw| if raw { a.depth } else { a.resolve(p.weight).0 },
        ));
        if film {
            list.push(("depth.W", |_, a, _| a.hit_weight));
        }
    }
    if aovs.normal {
        list.push(("normal.X", |p, a, raw| {
            if raw {
                a.normal_x
            } else {
                a.resolve(p.weight).1[0]
            }
        }));
        list.push(("normal.Y", |p, a, raw| {
            if raw {
                a.normal_y
            } else {
                a.resolve(p.weight).1[1]
            }
        }));
        list.push(("normal.Z", |p, a, raw| {
            if raw {
                a.normal_z
            } else {
                a.resolve(p.weight).1[2]
            }
        }));
    }
    if aovs.albedo {
        list.push(("albedo.R", |p, a, raw| {
            if raw {
                a.albedo_r
            } else {
                a.resolve(p.weight).2[0]
            }
        }));
        list.push(("albedo.G", |p, a, raw| {
            if raw {
                a.albedo_g
            } else {
                a.resolve(p.weight).2[1]
            }
        }));
        list.push(("albedo.B", |p, a, raw| {
            if raw {
                a.albedo_b
            } else {
                a.resolve(p.weight).2[2]
            }
        }));
    }
    list.sort_by_key(|c| c.0);
    list
}

/// Rows of the window, full width, ready to be written.
struct Band {
    /// First row (image coordinates).
    y: u32,
    /// Row-major film pixels, `window.width` per row.
    pixels: Vec<FilmPixel>,
    /// Row-major AOV sums (empty without AOVs).
    aovs: Vec<AovPixel>,
}

/// A writer that can be handed to an encoder that keeps it, and taken back afterwards.
#[derive(Clone)]
struct Shared(std::sync::Arc<std::sync::Mutex<BufWriter<File>>>);

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().expect("not poisoned").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.0.lock().expect("not poisoned").flush()
    }
}

impl Shared {
    fn into_inner(self) -> Option<BufWriter<File>> {
        std::sync::Arc::try_unwrap(self.0)
            .ok()
            .map(|m| m.into_inner().expect("not poisoned"))
    }
}

enum Sink {
    Png {
        stream: Box<png::StreamWriter<'static, Shared>>,
        shared: Shared,
        file: AtomicFile,
    },
    Exr {
        bands: mpsc::SyncSender<Band>,
        thread: std::thread::JoinHandle<Result<BufWriter<File>>>,
        file: AtomicFile,
    },
    Hdr {
        pixels: Vec<[f32; 3]>,
        file: AtomicFile,
    },
}

/// Writes an image from finished tiles, arriving in row-major tile order.
pub struct ImageWriter {
    spec: OutputSpec,
    sink: Option<Sink>,
    /// The band being assembled from tiles.
    pending: Option<Band>,
    /// Rows written so far.
    rows_done: u32,
    /// AOV files beside a PNG or HDR image: the AOVs of the whole window.
    sibling_aovs: Option<(Vec<FilmPixel>, Vec<AovPixel>, Vec<AtomicFile>)>,
}

/// The sibling file of `path` for an AOV: `out.png` -> `out.depth.png`.
pub fn sibling_path(path: &Path, aov: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!("{stem}.{aov}.png"))
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

impl ImageWriter {
    /// Create the output file(s) now (so an unwritable path fails before rendering).
    pub fn create(spec: &OutputSpec) -> Result<Self> {
        let format = Format::from_path(&spec.path)?;
        if spec.film && format != Format::Exr {
            return Err(write_err(
                &spec.path,
                "film output (weighted sums for `strahl merge`) needs an .exr file",
            ));
        }
        let w = spec.window;
        let mut file = AtomicFile::create(&spec.path)?;
        let sink = match format {
            Format::Png => {
                let shared = Shared(std::sync::Arc::new(std::sync::Mutex::new(file.take())));
                let mut encoder = png::Encoder::new(shared.clone(), w.width, w.height);
                encoder.set_color(png::ColorType::Rgb);
                encoder.set_depth(png::BitDepth::Eight);
                encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
                let writer = encoder
                    .write_header()
                    .map_err(|e| write_err(&spec.path, e))?;
                let stream = writer
                    .into_stream_writer()
                    .map_err(|e| write_err(&spec.path, e))?;
                Sink::Png {
                    stream: Box::new(stream),
                    shared,
                    file,
                }
            }
            Format::Exr => {
                let (tx, rx) = mpsc::sync_channel::<Band>(1);
                let out = file.take();
                let spec2 = spec.clone();
                let thread = std::thread::spawn(move || write_exr(out, &spec2, rx));
                Sink::Exr {
                    bands: tx,
                    thread,
                    file,
                }
            }
            Format::Hdr => Sink::Hdr {
                pixels: Vec::with_capacity(w.pixels() as usize),
                file,
            },
        };
        let sibling_aovs = if spec.aovs.any() && format != Format::Exr {
            let mut files = Vec::new();
            for (on, name) in [
                (spec.aovs.depth, "depth"),
                (spec.aovs.normal, "normal"),
                (spec.aovs.albedo, "albedo"),
            ] {
                if on {
                    files.push(AtomicFile::create(&sibling_path(&spec.path, name))?);
                }
            }
            Some((Vec::new(), Vec::new(), files))
        } else {
            None
        };
        Ok(Self {
            spec: spec.clone(),
            sink: Some(sink),
            pending: None,
            rows_done: 0,
            sibling_aovs,
        })
    }

    /// Add a finished tile; tiles must arrive in row-major order over the window.
    pub fn push(&mut self, tile: &Window, film: &TileFilm) -> Result<()> {
        let w = self.spec.window;
        let band = self.pending.get_or_insert_with(|| Band {
            y: tile.y,
            pixels: vec![FilmPixel::default(); (w.width * tile.height) as usize],
            aovs: if film.aovs.is_empty() {
                Vec::new()
            } else {
                vec![AovPixel::default(); (w.width * tile.height) as usize]
            },
        });
        assert_eq!(tile.y, band.y, "tiles arrive row by row");
        for row in 0..tile.height {
            let src = (row * tile.width) as usize;
            let dst = (row * w.width + tile.x - w.x) as usize;
            let n = tile.width as usize;
            band.pixels[dst..dst + n].copy_from_slice(&film.pixels[src..src + n]);
            if !band.aovs.is_empty() {
                band.aovs[dst..dst + n].copy_from_slice(&film.aovs[src..src + n]);
            }
        }
        if tile.x + tile.width == w.x + w.width {
            let band = self.pending.take().expect("a band");
            self.write_band(band)?;
        }
        Ok(())
    }

    /// Add a whole film (progressive renders, merges).
    pub fn push_film(&mut self, film: &crate::render::Film) -> Result<()> {
        let w = self.spec.window;
        assert_eq!(film.window, w);
        let rows_per_band = (1 << 20) / w.width.max(1) + 1;
        let mut y = 0;
        while y < w.height {
            let h = rows_per_band.min(w.height - y);
            let range = (y * w.width) as usize..((y + h) * w.width) as usize;
            self.write_band(Band {
                y: w.y + y,
                pixels: film.pixels[range.clone()].to_vec(),
                aovs: if film.aovs.is_empty() {
                    Vec::new()
                } else {
                    film.aovs[range].to_vec()
                },
            })?;
            y += h;
        }
        Ok(())
    }

    fn write_band(&mut self, band: Band) -> Result<()> {
        let path = self.spec.path.clone();
        let rows = band.pixels.len() as u32 / self.spec.window.width.max(1);
        if let Some((pixels, aovs, _)) = &mut self.sibling_aovs {
            pixels.extend_from_slice(&band.pixels);
            aovs.extend_from_slice(&band.aovs);
        }
        match self.sink.as_mut().expect("not finished") {
            Sink::Png { stream, .. } => {
                let bytes: Vec<u8> = band
                    .pixels
                    .iter()
                    .flat_map(|p| p.radiance().map(linear_to_srgb8))
                    .collect();
                stream.write_all(&bytes).map_err(|e| write_err(&path, e))?;
            }
            Sink::Exr { bands, .. } => {
                if bands.send(band).is_err() {
                    // The writer thread stopped; its error comes out of `finish`.
                    return self.finish_exr_error();
                }
            }
            Sink::Hdr { pixels, .. } => pixels.extend(band.pixels.iter().map(FilmPixel::radiance)),
        }
        self.rows_done += rows;
        Ok(())
    }

    fn finish_exr_error(&mut self) -> Result<()> {
        match self.sink.take() {
            Some(Sink::Exr { thread, .. }) => match thread.join() {
                Ok(Err(e)) => Err(e),
                _ => Err(write_err(&self.spec.path, "the EXR writer stopped")),
            },
            _ => Ok(()),
        }
    }

    /// Write what remains, the AOV siblings, and move every file into place.
    pub fn finish(mut self) -> Result<()> {
        let path = self.spec.path.clone();
        let w = self.spec.window;
        if self.rows_done != w.height {
            return Err(write_err(
                &path,
                format!("only {} of {} rows were rendered", self.rows_done, w.height),
            ));
        }
        match self.sink.take().expect("finished once") {
            Sink::Png {
                stream,
                shared,
                file,
            } => {
                stream.finish().map_err(|e| write_err(&path, e))?;
                let out = shared
                    .into_inner()
                    .ok_or_else(|| write_err(&path, "the PNG encoder kept its file"))?;
                file.commit_taken(out)?;
            }
            Sink::Exr {
                bands,
                thread,
                file,
            } => {
                drop(bands);
                let out = thread
                    .join()
                    .map_err(|_| write_err(&path, "the EXR writer panicked"))??;
                file.commit_taken(out)?;
            }
            Sink::Hdr { pixels, mut file } => {
                let data: Vec<image::Rgb<f32>> = pixels.iter().map(|p| image::Rgb(*p)).collect();
                image::codecs::hdr::HdrEncoder::new(file.writer())
                    .encode(&data, w.width as usize, w.height as usize)
                    .map_err(|e| write_err(&path, e))?;
                file.commit()?;
            }
        }
        if let Some((pixels, aovs, files)) = self.sibling_aovs.take() {
            write_aov_siblings(&self.spec, &pixels, &aovs, files)?;
        }
        Ok(())
    }
}

/// Write the AOV images beside a PNG or HDR image, as 8-bit PNGs: depth as inverse
/// depth (the nearest point white, twice as far half as bright, no hit black), normals as
/// 0.5 + n / 2, albedo in sRGB.
fn write_aov_siblings(
    spec: &OutputSpec,
    pixels: &[FilmPixel],
    aovs: &[AovPixel],
    files: Vec<AtomicFile>,
) -> Result<()> {
    let resolved: Vec<(f32, [f32; 3], [f32; 3])> = pixels
        .iter()
        .zip(aovs)
        .map(|(p, a)| a.resolve(p.weight))
        .collect();
    let near = resolved
        .iter()
        .map(|r| r.0)
        .filter(|d| d.is_finite() && *d > 0.0)
        .fold(f32::INFINITY, f32::min);
    let mut files = files.into_iter();
    let w = spec.window;
    let mut write = |bytes: Vec<u8>| -> Result<()> {
        let mut file = files.next().expect("one file per AOV");
        let path = file.path().to_path_buf();
        let encoder = image::codecs::png::PngEncoder::new(file.writer());
        image::ImageEncoder::write_image(
            encoder,
            &bytes,
            w.width,
            w.height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| write_err(&path, e))?;
        file.commit()
    };
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    if spec.aovs.depth {
        write(
            resolved
                .iter()
                .flat_map(|r| {
                    let g = if r.0.is_finite() && r.0 > 0.0 {
                        byte(near / r.0)
                    } else {
                        0
                    };
                    [g; 3]
                })
                .collect(),
        )?;
    }
    if spec.aovs.normal {
        write(
            resolved
                .iter()
                .flat_map(|r| r.1.map(|n| byte(0.5 + 0.5 * n)))
                .collect(),
        )?;
    }
    if spec.aovs.albedo {
        write(
            resolved
                .iter()
                .flat_map(|r| r.2.map(linear_to_srgb8))
                .collect(),
        )?;
    }
    Ok(())
}

/// The EXR writer thread: headers first, then blocks as the bands that cover them arrive.
fn write_exr(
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
    let channels = exr_channels(spec.film, spec.aovs);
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
                        channel(&pixels[k], aovs.get(k).unwrap_or(&empty), raw)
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
