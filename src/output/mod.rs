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
use crate::tile::{Film, TileFilm, Window};
use crate::types::{AovPixel, FilmPixel};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc;

mod aov;
mod atomic;
mod exr;

pub use crate::film::Aovs;
pub use aov::sibling_path;
pub use atomic::AtomicFile;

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

/// Encode linear RGB as 8-bit sRGB bytes.
pub fn to_srgb8(pixels: &[[f32; 3]]) -> Vec<u8> {
    pixels.iter().flat_map(|p| p.map(linear_to_srgb8)).collect()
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
                // fdeflate's fast mode: a 640x480 render's default (`Balanced`) deflate
                // took about 0.1 s of a cold start on one core.
                encoder.set_compression(png::Compression::Fast);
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
                let thread = std::thread::spawn(move || exr::write_exr(out, &spec2, rx));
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
    pub fn push_film(&mut self, film: &Film) -> Result<()> {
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
            aov::write_aov_siblings(&self.spec, &pixels, &aovs, files)?;
        }
        Ok(())
    }
}
