//! Files written to a temporary sibling and renamed into place when complete, so that a
//! failed or interrupted write never leaves a partial file or clobbers an old one.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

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
    pub(super) fn take(&mut self) -> BufWriter<File> {
        self.file.take().expect("taken once")
    }

    /// Flush, sync and rename into place.
    pub fn commit(mut self) -> Result<()> {
        let file = self.take();
        self.commit_taken(file)
    }

    /// [`commit`](Self::commit) for a writer taken out with `take`.
    pub(super) fn commit_taken(mut self, file: BufWriter<File>) -> Result<()> {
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
