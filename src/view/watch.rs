//! Hot reload: watch the scene file and every mesh, material library and texture it
//! names (their folders, so that editors that save by renaming are seen too).

use crate::scene::Scene;
use notify::Watcher as _;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc;

/// A watcher over a scene's files.
pub struct Watcher {
    _watcher: notify::RecommendedWatcher,
    events: mpsc::Receiver<notify::Result<notify::Event>>,
    files: HashSet<PathBuf>,
}

/// A path made absolute and its folder resolved, as notify reports paths.
fn normal(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    match (absolute.parent(), absolute.file_name()) {
        (Some(dir), Some(name)) => std::fs::canonicalize(dir)
            .unwrap_or_else(|_| dir.to_path_buf())
            .join(name),
        _ => absolute,
    }
}

/// The files a scene reads: the scene file, its meshes (and the `.mtl` files beside
/// them, by folder) and its textures.
pub fn scene_files(scene_path: &Path, scene: Option<&Scene>) -> Vec<PathBuf> {
    let mut files = vec![scene_path.to_path_buf()];
    let folder = scene_path.parent().unwrap_or(Path::new(""));
    // The mesh files as the scene file names them (meshes placed in world space are
    // baked together, so the resolved scene no longer lists them).
    if let Ok(text) = std::fs::read_to_string(scene_path) {
        if let Ok(file) = toml::from_str::<crate::scene::file::SceneFile>(&text) {
            files.extend(file.meshes.values().map(|m| folder.join(&m.get_ref().file)));
            files.extend(file.objects.iter().filter_map(|o| match o.get_ref() {
                crate::scene::file::ObjectSection::Mesh { file, .. } => Some(folder.join(file)),
                _ => None,
            }));
        }
    }
    if let Some(scene) = scene {
        files.extend(scene.meshes.iter().map(|m| m.source.clone()));
        files.extend(scene.textures.iter().map(|t| t.source.clone()));
    }
    files
}

impl Watcher {
    /// Watch these files (their folders, not recursively).
    pub fn new(files: &[PathBuf]) -> notify::Result<Self> {
        let (tx, events) = mpsc::channel();
        let mut watcher = notify::recommended_watcher(move |e| {
            let _ = tx.send(e);
        })?;
        let files: HashSet<PathBuf> = files.iter().map(|f| normal(f)).collect();
        let folders: HashSet<PathBuf> = files
            .iter()
            .filter_map(|f| f.parent().map(Path::to_path_buf))
            .collect();
        for folder in &folders {
            watcher.watch(folder, notify::RecursiveMode::NonRecursive)?;
        }
        Ok(Self {
            _watcher: watcher,
            events,
            files,
        })
    }

    /// Whether any watched file (or a material library beside one) changed since the
    /// last call.
    pub fn changed(&self) -> bool {
        let mut changed = false;
        while let Ok(event) = self.events.try_recv() {
            let Ok(event) = event else { continue };
            if matches!(event.kind, notify::EventKind::Access(_)) {
                continue;
            }
            changed |= event.paths.iter().any(|p| {
                self.files.contains(&normal(p)) || p.extension().is_some_and(|e| e == "mtl")
            });
        }
        changed
    }
}

/// The distance from the camera to its `look_at` point and its `up` direction as the
/// scene file gives them (the resolved camera keeps only an orthonormal frame); the up
/// direction only where no `transform` moves the camera. `None` when the file does not
/// parse.
pub fn file_camera(scene_path: &Path) -> Option<(f32, Option<glam::Vec3>)> {
    let text = std::fs::read_to_string(scene_path).ok()?;
    let file = toml::from_str::<crate::scene::file::SceneFile>(&text).ok()?;
    let c = file.camera.as_ref()?.get_ref();
    let d = glam::Vec3::from(c.look_at) - glam::Vec3::from(c.position);
    let up = c
        .transform
        .is_empty()
        .then(|| glam::Vec3::from(c.up).normalize_or_zero());
    Some((d.length(), up.filter(|u| *u != glam::Vec3::ZERO)))
}
