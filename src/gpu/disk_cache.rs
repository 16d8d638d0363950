//! Compiled pipelines kept on disk: a `wgpu::PipelineCache` (Vulkan) loaded when a
//! context opens and saved after every compile, so that a later run hands the driver
//! what it compiled before. Where the driver keeps its compiled code in the cache (the
//! GPU drivers), a warm start skips the compile; lavapipe keeps little there and relies
//! on Mesa's own shader cache (docs/performance.md).
//!
//! The file, `<key>.bin` in [`directory`] (the key from `wgpu::util::pipeline_cache_key`:
//! backend, vendor and device), holds a magic, the data's length and its CRC-32, then the
//! data of `PipelineCache::get_data`. It is written to a temporary sibling and renamed
//! into place; a file that does not check out is ignored (and replaced at the next save).

use std::path::{Path, PathBuf};

/// The file's first bytes.
const MAGIC: &[u8; 8] = b"STRAHLPC";

/// Bytes before the data: magic, length (u64) and CRC-32 (u32), little-endian.
const HEADER: usize = 8 + 8 + 4;

/// The directory of the cache files: `STRAHL_PIPELINE_CACHE` (`0` or `off`: no cache),
/// else `$XDG_CACHE_HOME/strahl`, else `$HOME/.cache/strahl`.
pub fn directory() -> Option<PathBuf> {
    match std::env::var_os("STRAHL_PIPELINE_CACHE") {
        Some(v) if v == "0" || v == "off" => None,
        Some(v) if !v.is_empty() => Some(PathBuf::from(v)),
        _ => std::env::var_os("XDG_CACHE_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache")))
            .map(|d| d.join("strahl")),
    }
}

/// `data` with the file's header in front.
pub fn framed(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + data.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(data.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(data).to_le_bytes());
    out.extend_from_slice(data);
    out
}

/// The data of a file's bytes, or `None` unless magic, length and checksum all match.
pub fn unframed(bytes: &[u8]) -> Option<&[u8]> {
    let (head, data) = bytes.split_at_checked(HEADER)?;
    let len = u64::from_le_bytes(head[8..16].try_into().ok()?);
    let crc = u32::from_le_bytes(head[16..20].try_into().ok()?);
    (&head[..8] == MAGIC && len == data.len() as u64 && crc32fast::hash(data) == crc)
        .then_some(data)
}

/// A device's pipeline cache and the file it is kept in.
pub struct DiskCache {
    cache: wgpu::PipelineCache,
    path: PathBuf,
    loaded: usize,
}

impl DiskCache {
    /// The cache of `device` (opened on `adapter`) in `dir`, with what its file holds;
    /// `None` where the device has no pipeline caches (only Vulkan has them in wgpu 30).
    pub fn open(adapter: &wgpu::Adapter, device: &wgpu::Device, dir: &Path) -> Option<Self> {
        if !device.features().contains(wgpu::Features::PIPELINE_CACHE) {
            return None;
        }
        let key = wgpu::util::pipeline_cache_key(&adapter.get_info())?;
        let path = dir.join(format!("{key}.bin"));
        let bytes = std::fs::read(&path).ok();
        let data = bytes.as_deref().and_then(|b| {
            let data = unframed(b);
            if data.is_none() {
                log::warn!("{}: not a pipeline cache of strahl's; ignored", path.display());
            }
            data
        });
        let cache = create(device, data);
        let loaded = data.map_or(0, <[u8]>::len);
        log::debug!("pipeline cache {}: {loaded} bytes loaded", path.display());
        Some(Self {
            cache,
            path,
            loaded,
        })
    }

    /// The cache, for pipeline descriptors.
    pub fn cache(&self) -> &wgpu::PipelineCache {
        &self.cache
    }

    /// Bytes of cache data the file gave when the cache opened (0: none, or not valid).
    pub fn loaded(&self) -> usize {
        self.loaded
    }

    /// The file the cache is kept in.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write what the cache holds now to its file (a temporary sibling renamed into
    /// place, so that a reader sees the old file or the new one).
    pub fn save(&self) -> std::io::Result<()> {
        let Some(data) = self.cache.get_data() else {
            return Ok(());
        };
        if let Some(dir) = self.path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        static SAVES: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let n = SAVES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let temp = self
            .path
            .with_extension(format!("{}.{n}.tmp", std::process::id()));
        std::fs::write(&temp, framed(&data))?;
        std::fs::rename(&temp, &self.path).inspect_err(|_| {
            let _ = std::fs::remove_file(&temp);
        })
    }
}

/// A pipeline cache with `data` (from a file that [`unframed`] accepted), or empty.
#[allow(unsafe_code)]
fn create(device: &wgpu::Device, data: Option<&[u8]>) -> wgpu::PipelineCache {
    let desc = wgpu::PipelineCacheDescriptor {
        label: Some("strahl pipelines"),
        data,
        fallback: true,
    };
    // SAFETY: wgpu requires `data` to come from `PipelineCache::get_data`. It does: the
    // file is written only by `DiskCache::save` from `get_data`, whole (renamed into
    // place), and read back only when its magic, length and CRC-32 match, so a
    // truncated, extended or damaged file never gets here. It is named by
    // `pipeline_cache_key` (backend, vendor, device), and wgpu checks its own header
    // (adapter, driver's cache UUID, size) and, with `fallback`, starts empty where that
    // does not match, as the driver does with its header. A file forged with a matching
    // checksum is trusted as Mesa's shader cache in the same directory tree is.
    unsafe { device.create_pipeline_cache(&desc) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn framed_data_reads_back_and_damage_is_refused() {
        let data: Vec<u8> = (0..1000u32).map(|i| (i * 7 % 251) as u8).collect();
        let file = framed(&data);
        assert_eq!(unframed(&file), Some(&data[..]));
        assert_eq!(unframed(&framed(&[])), Some(&[][..]));
        assert_eq!(unframed(&file[..file.len() - 1]), None, "truncated");
        let mut longer = file.clone();
        longer.push(0);
        assert_eq!(unframed(&longer), None, "extended");
        let mut flipped = file.clone();
        flipped[HEADER + 500] ^= 1;
        assert_eq!(unframed(&flipped), None, "a changed byte");
        let mut magic = file.clone();
        magic[0] = b'X';
        assert_eq!(unframed(&magic), None, "another magic");
        assert_eq!(unframed(&file[..10]), None, "shorter than the header");
    }
}
