//! A render as the command line runs it: a scene, a window of the image (a crop or a farm
//! tile), sample range, AOVs, time budget and output, on the GPU or the CPU.

use crate::buffers::{AccelOptions, SceneBuffers};
use crate::cpu::CpuRenderer;
use crate::cpu::Traversal;
use crate::error::{Error, Result};
use crate::film_exr::FilmIdentity;
use crate::gpu::shaders::ShaderDir;
use crate::gpu::{GpuContext, GpuRenderer};
use crate::output::{Aovs, ImageWriter, OutputSpec};
use crate::progress::{Progress, ProgressMode};
use crate::render::{self, Job};
use crate::scene::Scene;
use crate::tile::{RenderOptions, RenderStats, TileRenderer, Window};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Where to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// The GPU; the CPU (with a warning) when there is no adapter or the GPU fails.
    Auto,
    /// The GPU only.
    Gpu,
    /// The CPU twin.
    Cpu,
}

impl BackendChoice {
    /// The GPU this choice renders on: `None` for the CPU, or for `Auto` without an
    /// adapter (with a warning on standard error).
    pub fn open_gpu(self) -> Result<Option<GpuContext>> {
        if self != BackendChoice::Cpu {
            crate::gpu::binding_cap()
                .and_then(|_| crate::gpu::check_backend_env())
                .map_err(|message| Error::Argument {
                    flag: "environment".into(),
                    message,
                })?;
        }
        Ok(match self {
            BackendChoice::Cpu => None,
            BackendChoice::Gpu => Some(GpuContext::new()?),
            // A bad STRAHL_SHADER_DIR is the user's mistake, not a missing GPU: it is an
            // error before any fallback.
            BackendChoice::Auto => match GpuContext::open(ShaderDir::from_env()?) {
                Ok(ctx) if auto_prefers_cpu(&ctx) => None,
                Ok(ctx) => Some(ctx),
                Err(e) => {
                    eprintln!("warning: {e}; rendering on the CPU");
                    None
                }
            },
        })
    }
}

/// Whether `--backend auto` renders on the CPU twin although an adapter opened: on a CPU
/// adapter (lavapipe), where the twin measured faster on every scene on Debian 12's Mesa
/// 22.3 and on most on Mesa 25 (docs/performance.md, eighth to thirteenth stops; at the
/// thirteenth the GPU path level or ahead on 8 of 13 scenes there, by 1.17x at most), and
/// pays no shader compile (which alone outlasts the twin's whole render of planet.toml).
/// `STRAHL_AUTO_GPU=1` keeps the adapter (for measuring it, and for testing the fallback).
pub fn auto_prefers_cpu(ctx: &GpuContext) -> bool {
    ctx.info.device_type == wgpu::DeviceType::Cpu
        && std::env::var("STRAHL_AUTO_GPU").map_or(true, |v| v.trim() != "1")
}

/// Everything a render needs, with every command-line override applied.
#[derive(Clone, Debug)]
pub struct RenderRequest {
    /// The scene (size, sampling and depth overrides already applied).
    pub scene: Scene,
    /// The output file.
    pub output: PathBuf,
    /// The pixels to render.
    pub window: Window,
    /// Index of the first sample.
    pub sample_first: u32,
    /// Which AOVs to write.
    pub aovs: Aovs,
    /// Write a film EXR (sums and weights, for `strahl merge`).
    pub film: bool,
    /// Stop after the sample pass that would run past this.
    pub time_limit: Option<Duration>,
    /// Tiles and batches.
    pub options: RenderOptions,
    /// BVH build settings.
    pub accel: AccelOptions,
    /// CPU traversal (brute force for tests and comparisons).
    pub traversal: Traversal,
    /// Where to render.
    pub backend: BackendChoice,
    /// How to show progress.
    pub progress: ProgressMode,
}

/// What a finished render reports.
#[derive(Clone, Debug)]
pub struct Summary {
    /// The device: adapter name and backend, or the CPU.
    pub device: String,
    /// Rays and time.
    pub stats: RenderStats,
    /// Samples per pixel done.
    pub spp: u32,
    /// Wall time from the start of the request, including setup and writing (and the
    /// scene's loading, where the caller adds `load_seconds`).
    pub wall_seconds: f64,
    /// Seconds spent reading and checking the scene (set by the caller that loaded it).
    pub load_seconds: f64,
    /// Seconds spent building the BVHs and flat buffers.
    pub build_seconds: f64,
}

impl Summary {
    /// The one summary line: resolution, spp, device, wall time (and its load, build and
    /// render parts), Mrays/s.
    pub fn line(&self, request: &RenderRequest) -> String {
        let w = request.window;
        format!(
            "{}x{}, {} spp, {}, {:.2} s (load {:.2} s, build {:.2} s, render {:.2} s), {:.1} Mrays/s -> {}",
            w.width,
            w.height,
            self.spp,
            self.device,
            self.wall_seconds,
            self.load_seconds,
            self.build_seconds,
            self.stats.seconds,
            self.stats.mrays_per_second(),
            request.output.display()
        )
    }
}

/// Render a request and write its outputs. With `BackendChoice::Auto`, a missing
/// adapter or a GPU failure (device lost, out of memory) falls back to the CPU with a
/// warning on standard error.
pub fn run(request: &RenderRequest) -> Result<Summary> {
    let start = Instant::now();
    // Fail on an unwritable output (and bad combinations) before any work; a film's
    // writer waits for its identity, which needs the buffers.
    let early = ImageWriter::create(&spec(request, None))?;
    let build_start = Instant::now();
    let buffers = SceneBuffers::build(&request.scene, &request.accel)?;
    let build_seconds = build_start.elapsed().as_secs_f64();
    let scene = &request.scene;
    let frame = crate::frame::frame_with_aovs(
        scene,
        &buffers,
        scene.image.width,
        scene.image.height,
        scene.image.max_depth,
        &scene.sampling,
        request.aovs.any(),
    );
    let identity = request.film.then(|| FilmIdentity {
        scene_hash: crate::film_exr::scene_hash(&buffers, &frame),
        image: (scene.image.width, scene.image.height),
        window: request.window,
        samples: (request.sample_first, scene.sampling.spp),
        sampler: scene.sampling.sampler.name().into(),
        seed: scene.sampling.seed,
    });
    let writer = if identity.is_some() {
        drop(early);
        ImageWriter::create(&spec(request, identity.clone()))?
    } else {
        early
    };
    let gpu = request.backend.open_gpu()?;
    // Shown progress moves at least once a second on lavapipe and the CPU: smaller tiles
    // (the same image; real GPUs keep theirs, being fast enough).
    let mut options = request.options;
    let slow = gpu
        .as_ref()
        .is_none_or(|ctx| ctx.info.device_type == wgpu::DeviceType::Cpu);
    if options.tile_size == crate::tile::AUTO_TILE && slow && request.progress.shown() {
        options.tile_size =
            crate::tile::progress_tile(options.batch_spp.min(scene.sampling.spp.max(1)));
    }
    let (summary, writer) = match &gpu {
        Some(ctx) => {
            let attempt =
                GpuRenderer::new(ctx, &buffers, &frame, &options).and_then(|(mut r, options)| {
                    render_with(&mut r, request, options, writer, &identity)
                });
            match attempt {
                Ok(done) => done,
                Err(e @ Error::Gpu(_)) if request.backend == BackendChoice::Auto => {
                    eprintln!("warning: {e}; rendering on the CPU");
                    let writer = ImageWriter::create(&spec(request, identity.clone()))?;
                    let mut r = CpuRenderer::new(&buffers, &frame, request.traversal);
                    render_with(&mut r, request, options, writer, &identity)?
                }
                Err(e) => return Err(e),
            }
        }
        None => {
            let mut r = CpuRenderer::new(&buffers, &frame, request.traversal);
            render_with(&mut r, request, options, writer, &identity)?
        }
    };
    writer.finish()?;
    Ok(Summary {
        wall_seconds: start.elapsed().as_secs_f64(),
        build_seconds,
        ..summary
    })
}

fn spec(request: &RenderRequest, identity: Option<FilmIdentity>) -> OutputSpec {
    OutputSpec {
        path: request.output.clone(),
        image: (request.scene.image.width, request.scene.image.height),
        window: request.window,
        film: request.film,
        aovs: request.aovs,
        identity,
    }
}

/// Run the render loop on one backend, feeding `writer`.
fn render_with(
    renderer: &mut dyn TileRenderer,
    request: &RenderRequest,
    options: RenderOptions,
    mut writer: ImageWriter,
    identity: &Option<FilmIdentity>,
) -> Result<(Summary, ImageWriter)> {
    let scene = &request.scene;
    let job = Job {
        width: scene.image.width,
        height: scene.image.height,
        window: request.window,
        sampling: scene.sampling.clone(),
        sample_first: request.sample_first,
        options,
    };
    let mut progress = Progress::new(request.progress, job.total_samples(), request.time_limit);
    let (stats, spp) = match request.time_limit {
        None => {
            let stats = render::render(
                renderer,
                &job,
                &mut |n| progress.advance(n),
                &mut |tile, film| writer.push(tile, film),
            )?;
            (stats, scene.sampling.spp)
        }
        Some(limit) => {
            let deadline = Instant::now() + limit;
            let (film, stats) = render::render_progressive(
                renderer,
                &job,
                Some(deadline),
                request.aovs.any(),
                &mut |n| progress.advance(n),
            )?;
            if let Some(id) = identity {
                // A film records the samples it holds: only known now.
                let id = FilmIdentity {
                    samples: (request.sample_first, stats.spp_done),
                    ..id.clone()
                };
                drop(writer);
                writer = ImageWriter::create(&spec(request, Some(id)))?;
            }
            writer.push_film(&film)?;
            (stats, stats.spp_done)
        }
    };
    progress.finish();
    Ok((
        Summary {
            device: renderer.device_name(),
            stats,
            spp,
            wall_seconds: 0.0,
            load_seconds: 0.0,
            build_seconds: 0.0,
        },
        writer,
    ))
}

/// Parse a duration: `30s`, `2m`, `1.5h`, `250ms`, or a number of seconds.
pub fn parse_duration(text: &str) -> std::result::Result<Duration, String> {
    let t = text.trim();
    let (number, unit) = match t.find(|c: char| c.is_ascii_alphabetic()) {
        Some(i) => (&t[..i], &t[i..]),
        None => (t, "s"),
    };
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a duration (e.g. 30s, 2m, 1h)"))?;
    let seconds = match unit {
        "ms" => value / 1000.0,
        "s" | "sec" => value,
        "m" | "min" => value * 60.0,
        "h" => value * 3600.0,
        _ => return Err(format!("unknown unit `{unit}` in `{text}` (ms, s, m, h)")),
    };
    if !(seconds.is_finite() && seconds > 0.0 && seconds < 1e9) {
        return Err(format!("`{text}` must be a positive duration"));
    }
    Ok(Duration::from_secs_f64(seconds))
}

/// Parse `--crop x0,y0,x1,y1` (x1, y1 exclusive) against an image size.
pub fn parse_crop(text: &str, width: u32, height: u32) -> std::result::Result<Window, String> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    let parsed: std::result::Result<Vec<u32>, _> =
        values.iter().map(|v| v.parse::<u32>()).collect();
    let Ok([x0, y0, x1, y1]) = parsed
        .as_deref()
        .map(|v| <[u32; 4]>::try_from(v).map_err(|_| ()))
        .unwrap_or(Err(()))
    else {
        return Err(format!("`{text}` is not x0,y0,x1,y1 (four whole numbers)"));
    };
    if x0 >= x1 || y0 >= y1 {
        return Err(format!("`{text}` is empty (need x0 < x1 and y0 < y1)"));
    }
    if x1 > width || y1 > height {
        return Err(format!(
            "`{text}` reaches outside the {width}x{height} image"
        ));
    }
    Ok(Window {
        x: x0,
        y: y0,
        width: x1 - x0,
        height: y1 - y0,
    })
}

/// Parse `--tile i/n` (0-based i): the i-th of n horizontal bands of equal height.
pub fn parse_tile(text: &str, width: u32, height: u32) -> std::result::Result<Window, String> {
    let Some((i, n)) = text.split_once('/') else {
        return Err(format!(
            "`{text}` is not i/n (e.g. 0/4 for the first of four tiles)"
        ));
    };
    let (Ok(i), Ok(n)) = (i.trim().parse::<u32>(), n.trim().parse::<u32>()) else {
        return Err(format!("`{text}` is not i/n with whole numbers"));
    };
    if n == 0 || n > height {
        return Err(format!(
            "the number of tiles must be from 1 to the image height {height} (got {n})"
        ));
    }
    if i >= n {
        return Err(format!(
            "tile {i} does not exist: tiles count from 0 to {}",
            n - 1
        ));
    }
    let y0 = (i as u64 * height as u64 / n as u64) as u32;
    let y1 = ((i as u64 + 1) * height as u64 / n as u64) as u32;
    Ok(Window {
        x: 0,
        y: y0,
        width,
        height: y1 - y0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations() {
        assert_eq!(parse_duration("30s"), Ok(Duration::from_secs(30)));
        assert_eq!(parse_duration("2m"), Ok(Duration::from_secs(120)));
        assert_eq!(parse_duration("1.5h"), Ok(Duration::from_secs(5400)));
        assert_eq!(parse_duration("250ms"), Ok(Duration::from_millis(250)));
        assert_eq!(parse_duration("12"), Ok(Duration::from_secs(12)));
        for bad in ["", "s", "-3s", "3y", "nan", "0"] {
            assert!(parse_duration(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn crops() {
        assert_eq!(
            parse_crop("10,20,30,50", 64, 64),
            Ok(Window {
                x: 10,
                y: 20,
                width: 20,
                height: 30
            })
        );
        for bad in ["1,2,3", "5,5,5,9", "0,0,65,10", "a,b,c,d", "-1,0,4,4"] {
            assert!(parse_crop(bad, 64, 64).is_err(), "{bad}");
        }
    }

    #[test]
    fn tiles_partition_the_rows() {
        let mut rows = 0;
        for i in 0..7 {
            let t = parse_tile(&format!("{i}/7"), 50, 100).unwrap();
            assert_eq!(t.y, rows);
            rows += t.height;
        }
        assert_eq!(rows, 100);
        for bad in ["7/7", "1", "0/0", "x/2", "0/101"] {
            assert!(parse_tile(bad, 50, 100).is_err(), "{bad}");
        }
    }
}
