//! Writing images: PNG (8-bit sRGB), EXR (32-bit float linear) and HDR (Radiance RGBE),
//! chosen by extension, always through a temporary file renamed into place so that a
//! failed or interrupted render never leaves a partial file or clobbers an old one.

use crate::error::{Error, Result};
use crate::film::linear_to_srgb8;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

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
        let temp = dir.join(format!(
            ".{}.{}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        let file = File::create(&temp).map_err(|e| Error::Write {
            path: path.to_path_buf(),
            message: e.to_string(),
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

    /// Flush, sync and rename into place.
    pub fn commit(mut self) -> Result<()> {
        let write_err = |e: std::io::Error| Error::Write {
            path: self.path.clone(),
            message: e.to_string(),
        };
        let file = self.file.take().expect("committed once");
        let file = file.into_inner().map_err(|e| write_err(e.into_error()))?;
        file.sync_all().map_err(write_err)?;
        drop(file);
        std::fs::rename(&self.temp, &self.path).map_err(write_err)?;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Encode linear RGB as 8-bit sRGB bytes.
pub fn to_srgb8(pixels: &[[f32; 3]]) -> Vec<u8> {
    pixels.iter().flat_map(|p| p.map(linear_to_srgb8)).collect()
}

/// Write a linear RGB image to an already created [`AtomicFile`] in `format`, then commit.
pub fn write_rgb(
    mut file: AtomicFile,
    format: Format,
    width: u32,
    height: u32,
    pixels: &[[f32; 3]],
) -> Result<()> {
    let path = file.path().to_path_buf();
    let err = |e: image::ImageError| Error::Write {
        path: path.clone(),
        message: e.to_string(),
    };
    match format {
        Format::Png => {
            let bytes = to_srgb8(pixels);
            let encoder = image::codecs::png::PngEncoder::new(file.writer());
            image::ImageEncoder::write_image(
                encoder,
                &bytes,
                width,
                height,
                image::ExtendedColorType::Rgb8,
            )
            .map_err(err)?;
        }
        Format::Exr => {
            let data: Vec<f32> = pixels.iter().flatten().copied().collect();
            let encoder = image::codecs::openexr::OpenExrEncoder::new(file.writer());
            image::ImageEncoder::write_image(
                encoder,
                bytemuck::cast_slice(&data),
                width,
                height,
                image::ExtendedColorType::Rgb32F,
            )
            .map_err(err)?;
        }
        Format::Hdr => {
            let data: Vec<image::Rgb<f32>> = pixels.iter().map(|p| image::Rgb(*p)).collect();
            let encoder = image::codecs::hdr::HdrEncoder::new(file.writer());
            encoder
                .encode(&data, width as usize, height as usize)
                .map_err(err)?;
        }
    }
    file.writer().flush().map_err(|e| Error::Write {
        path: path.clone(),
        message: e.to_string(),
    })?;
    file.commit()
}
