//! What strahl reads, bounded: only regular files (a FIFO, a device such as `/dev/zero`
//! or a directory is refused before it is opened for reading, so nothing blocks or grows
//! without end), and no more bytes than the documented limit of each kind of input.
//! `STRAHL_MAX_INPUT_MIB=N` lowers every limit to N MiB (to try the limits on small
//! files).

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// Largest scene file (TOML): 1 GiB, some 15 million objects.
pub const MAX_SCENE_BYTES: u64 = 1 << 30;
/// Largest OBJ file: 16 GiB (it is read as a stream, line by line).
pub const MAX_MESH_BYTES: u64 = 16 << 30;
/// Longest line of an OBJ or MTL file: 1 MiB.
pub const MAX_LINE_BYTES: u64 = 1 << 20;
/// Largest MTL file: 64 MiB.
pub const MAX_MTL_BYTES: u64 = 64 << 20;
/// Largest image file (texture, height map): 1 GiB of encoded bytes.
pub const MAX_IMAGE_FILE_BYTES: u64 = 1 << 30;
/// The environment variable that lowers every input limit to a number of MiB.
pub const INPUT_LIMIT_VAR: &str = "STRAHL_MAX_INPUT_MIB";

/// A kind of input file, each with its own limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// A scene file.
    Scene,
    /// An OBJ mesh.
    Mesh,
    /// An MTL material library.
    Mtl,
    /// A texture or height map.
    Image,
}

impl Input {
    /// The byte limit for this kind, after [`INPUT_LIMIT_VAR`].
    pub fn limit(self) -> io::Result<u64> {
        let own = match self {
            Input::Scene => MAX_SCENE_BYTES,
            Input::Mesh => MAX_MESH_BYTES,
            Input::Mtl => MAX_MTL_BYTES,
            Input::Image => MAX_IMAGE_FILE_BYTES,
        };
        Ok(own.min(env_limit()?.unwrap_or(u64::MAX)))
    }

    /// What the kind is called in messages.
    pub fn name(self) -> &'static str {
        match self {
            Input::Scene => "scene files",
            Input::Mesh => "OBJ files",
            Input::Mtl => "MTL files",
            Input::Image => "image files",
        }
    }
}

/// The lowered limit of [`INPUT_LIMIT_VAR`] in bytes, if set.
fn env_limit() -> io::Result<Option<u64>> {
    let Ok(value) = std::env::var(INPUT_LIMIT_VAR) else {
        return Ok(None);
    };
    match value.trim().parse::<u64>() {
        Ok(mib) if mib <= 1 << 20 => Ok(Some(mib << 20)),
        _ => Err(invalid(format!(
            "{INPUT_LIMIT_VAR}={value:?} is not a whole number of MiB from 0 to 1048576"
        ))),
    }
}

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

/// A size in bytes for messages: `12 bytes`, `3.0 MiB`, `2.0 GiB`.
pub fn size_text(bytes: u64) -> String {
    const MIB: f64 = (1u64 << 20) as f64;
    match bytes {
        b if b < 1 << 20 && b % 1024 != 0 || b < 1024 => format!("{b} bytes"),
        b if b < 1 << 20 => format!("{} KiB", b >> 10),
        b if b < 1 << 30 => format!("{:.1} MiB", b as f64 / MIB),
        b => format!("{:.1} GiB", b as f64 / MIB / 1024.0),
    }
}

/// Why a path that is not a regular file cannot be read, in words.
fn not_regular(kind: std::fs::FileType) -> String {
    use std::os::unix::fs::FileTypeExt;
    let what = if kind.is_dir() {
        "a directory"
    } else if kind.is_fifo() {
        "a FIFO (named pipe)"
    } else if kind.is_socket() {
        "a socket"
    } else if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else {
        "not a file"
    };
    format!("{what}, not a regular file")
}

/// Open a regular file of `kind` for reading, refusing other kinds of files (before
/// opening them, so a FIFO does not block) and files over the kind's limit. Returns
/// the file, limited to the limit plus one byte (so a file that grows is caught), and
/// the limit.
pub fn open(path: &Path, kind: Input) -> io::Result<(io::Take<File>, u64)> {
    let limit = kind.limit()?;
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(invalid(not_regular(meta.file_type())));
    }
    if meta.len() > limit {
        return Err(over_limit(kind, limit, Some(meta.len())));
    }
    let file = File::open(path)?;
    // The path may have been swapped since: check what was opened.
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(invalid(not_regular(meta.file_type())));
    }
    Ok((file.take(limit.saturating_add(1)), limit))
}

/// The error for an input over its limit (of the given size, if known).
pub fn over_limit(kind: Input, limit: u64, size: Option<u64>) -> io::Error {
    let size = size.map_or_else(|| "more".into(), size_text);
    invalid(format!(
        "{size}, over the {} limit for {} ({INPUT_LIMIT_VAR} lowers it)",
        size_text(limit),
        kind.name()
    ))
}

/// Read a whole regular file of `kind`, within its limit.
pub fn read(path: &Path, kind: Input) -> io::Result<Vec<u8>> {
    let (mut file, limit) = open(path, kind)?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(over_limit(kind, limit, None));
    }
    Ok(bytes)
}

/// Read a whole regular file of `kind` as UTF-8 text, within its limit.
pub fn read_text(path: &Path, kind: Input) -> io::Result<String> {
    String::from_utf8(read(path, kind)?).map_err(|_| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_words() {
        assert_eq!(size_text(12), "12 bytes");
        assert_eq!(size_text(2048), "2 KiB");
        assert_eq!(size_text(3 << 20), "3.0 MiB");
        assert_eq!(size_text(1 << 30), "1.0 GiB");
    }

    #[test]
    fn only_regular_files_are_opened() {
        let e = open(Path::new("/"), Input::Scene).unwrap_err().to_string();
        assert!(e.contains("a directory, not a regular file"), "{e}");
        let e = open(Path::new("/dev/zero"), Input::Image)
            .unwrap_err()
            .to_string();
        assert!(e.contains("a character device, not a regular file"), "{e}");
    }
}
