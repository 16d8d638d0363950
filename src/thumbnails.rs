//! Thumbnails: many models rendered as bare scenes ([`crate::model`]) in one process on
//! one device; a model that fails is reported and skipped.

use crate::buffers::AccelOptions;
use crate::error::{Error, Result};
use crate::model::{BareOptions, bare_scene};
use crate::output::{ImageWriter, OutputSpec};
use crate::render::{Backend, render_scene};
use crate::tile::{RenderOptions, Window};
use crate::scene::models::is_model;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a thumbnail run did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Thumbnails written.
    pub written: Vec<PathBuf>,
    /// Models that failed, with the error.
    pub failed: Vec<(PathBuf, String)>,
    /// Wall time in seconds.
    pub seconds: f64,
}

impl Report {
    /// The summary line: counts, time and models per second.
    pub fn line(&self, dir: &Path) -> String {
        let total = self.written.len() + self.failed.len();
        format!(
            "{} of {total} models rendered, {} failed, {:.2} s, {:.2} models/s -> {}",
            self.written.len(),
            self.failed.len(),
            self.seconds,
            total as f64 / self.seconds.max(1e-9),
            dir.display()
        )
    }
}

/// The model files named: files as given, directories by their mesh files (sorted,
/// not recursive).
pub fn expand(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| Error::read(p, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && is_model(f))
                .collect();
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Output names: the file stem, or the whole file name where two models share a stem.
pub fn output_names(models: &[PathBuf]) -> Vec<String> {
    let stem = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "model".into())
    };
    let mut count: HashMap<String, usize> = HashMap::new();
    for m in models {
        *count.entry(stem(m)).or_default() += 1;
    }
    models
        .iter()
        .map(|m| {
            let s = stem(m);
            if count[&s] > 1 {
                m.file_name()
                    .map(|f| f.to_string_lossy().into_owned())
                    .unwrap_or(s)
            } else {
                s
            }
        })
        .map(|s| format!("{s}.png"))
        .collect()
}

/// Render one `size` x `size` PNG per model into `dir` on `backend`; `on_done` hears
/// each model's outcome as it happens.
pub fn render_all(
    models: &[PathBuf],
    dir: &Path,
    size: u32,
    options: &BareOptions,
    backend: Backend,
    on_done: &mut dyn FnMut(&Path, std::result::Result<&Path, &str>),
) -> Result<Report> {
    let start = Instant::now();
    std::fs::create_dir_all(dir).map_err(|e| Error::Write {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut report = Report::default();
    let names = output_names(models);
    for (model, name) in models.iter().zip(names) {
        let out = dir.join(name);
        match thumbnail(model, &out, size, options, backend) {
            Ok(()) => {
                on_done(model, Ok(&out));
                report.written.push(out);
            }
            Err(e) => {
                let message = e.to_string();
                on_done(model, Err(&message));
                report.failed.push((model.clone(), message));
            }
        }
    }
    report.seconds = start.elapsed().as_secs_f64();
    Ok(report)
}

fn thumbnail(
    model: &Path,
    out: &Path,
    size: u32,
    options: &BareOptions,
    backend: Backend,
) -> Result<()> {
    let options = BareOptions {
        width: Some(size),
        height: Some(size),
        ..options.clone()
    };
    let scene = bare_scene(model, &options)?;
    let (film, _, _) = render_scene(
        &scene,
        &AccelOptions::default(),
        backend,
        &RenderOptions::default(),
    )?;
    let mut writer = ImageWriter::create(&OutputSpec {
        path: out.to_path_buf(),
        image: (size, size),
        window: Window::full(size, size),
        film: false,
        aovs: Default::default(),
        identity: None,
    })?;
    writer.push_film(&film)?;
    writer.finish()
}
