//! `strahl bench`: whole-render numbers for a scene on each backend, timed stage by
//! stage (parse, BVH build, pipeline creation, first frame with the driver's shader
//! compile, median frame), with ray counts, throughput and BVH statistics.

use crate::buffers::{AccelOptions, SceneBuffers};
use crate::cpu::Traversal;
use crate::error::Result;
use crate::gpu::{GpuContext, GpuRenderer};
use crate::cpu::CpuRenderer;
use crate::render::{self, Job};
use crate::tile::{RenderOptions, RenderStats, TileRenderer};
use crate::scene::Scene;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Which backend a bench row measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BenchBackend {
    /// The GPU path.
    Gpu,
    /// The CPU twin.
    Cpu,
}

impl BenchBackend {
    /// `gpu` or `cpu`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Gpu => "gpu",
            Self::Cpu => "cpu",
        }
    }
}

/// One scene on one backend. Its JSON form ([`BenchResult::json`]) has one key per
/// field in this order, but `width` and `height` for `resolution` and `rays_primary`,
/// `rays_shadow`, `rays_secondary` for `rays`; seconds are rounded to 6 decimals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchResult {
    /// The scene file.
    pub scene: String,
    /// The backend.
    pub backend: BenchBackend,
    /// The device.
    pub adapter: String,
    /// Image size.
    #[serde(flatten, serialize_with = "json::resolution")]
    pub resolution: (u32, u32),
    /// Samples per pixel.
    pub spp: u32,
    /// Reading the scene and its meshes and textures, in seconds.
    #[serde(serialize_with = "json::fixed::<6, _, _>")]
    pub parse_s: f64,
    /// Building the BVHs and buffers, in seconds.
    #[serde(serialize_with = "json::fixed::<6, _, _>")]
    pub build_s: f64,
    /// Creating the compute pipelines (GPU), in seconds.
    #[serde(serialize_with = "json::fixed::<6, _, _>")]
    pub pipeline_s: f64,
    /// Uploading the scene and creating the working buffers (GPU), in seconds.
    #[serde(serialize_with = "json::fixed::<6, _, _>")]
    pub upload_s: f64,
    /// The first frame (on lavapipe, with the driver's shader compile), in seconds.
    #[serde(serialize_with = "json::fixed::<6, _, _>")]
    pub first_frame_s: f64,
    /// The median of the frames after the first, in seconds.
    #[serde(serialize_with = "json::fixed::<6, _, _>")]
    pub frame_s: f64,
    /// Rays of one frame.
    #[serde(flatten, serialize_with = "json::rays")]
    pub rays: crate::cpu::DispatchCounts,
    /// Millions of rays per second at the median frame time.
    #[serde(serialize_with = "json::fixed::<3, _, _>")]
    pub mrays_per_s: f64,
    /// SAH cost of the largest bottom-level BVH.
    #[serde(serialize_with = "json::fixed::<3, _, _>")]
    pub sah_cost: f32,
    /// BVH nodes.
    pub nodes: usize,
    /// Leaf-size histogram.
    pub leaf_histogram: Vec<usize>,
    /// Triangles stored.
    pub triangles: usize,
    /// Geometry bytes per triangle (nodes, triangles, shading data).
    #[serde(serialize_with = "json::fixed::<1, _, _>")]
    pub bytes_per_triangle: f64,
    /// Peak resident host memory of the process so far, in MiB (Linux).
    #[serde(serialize_with = "json::fixed::<1, _, _>")]
    pub peak_host_mib: f64,
    /// The directory the GPU shaders were read from (`None`: the built-in ones).
    pub shaders: Option<String>,
    /// Whether the GPU traced with row packets (shared/rows.wgsl); false on the CPU.
    pub packets: bool,
    /// With `--against-shaders`, on the second row: the median over frame pairs of the
    /// first row's frame time over this row's (above 1: this row is faster).
    #[serde(serialize_with = "json::fixed_or_null::<4, _>")]
    pub paired_speedup: Option<f64>,
}

/// How [`BenchResult`]'s fields are written in JSON where serde's default is not it.
mod json {
    use serde::ser::{SerializeStruct as _, Serializer};

    /// `x` rounded to `D` decimals as `format!("{x:.D}")` rounds (ties to even);
    /// non-finite numbers are written as `null`.
    fn rounded<const D: usize>(x: f64) -> f64 {
        format!("{x:.D$}").parse().unwrap_or(x)
    }

    /// A number rounded to `D` decimals.
    pub fn fixed<const D: usize, T: Copy + Into<f64>, S: Serializer>(
        x: &T,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.serialize_f64(rounded::<D>((*x).into()))
    }

    /// A number rounded to `D` decimals, or `null`.
    pub fn fixed_or_null<const D: usize, S: Serializer>(
        x: &Option<f64>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match x {
            Some(x) => s.serialize_f64(rounded::<D>(*x)),
            None => s.serialize_none(),
        }
    }

    /// `width` and `height`.
    pub fn resolution<S: Serializer>(r: &(u32, u32), s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_struct("Resolution", 2)?;
        m.serialize_field("width", &r.0)?;
        m.serialize_field("height", &r.1)?;
        m.end()
    }

    /// `rays_primary`, `rays_shadow` and `rays_secondary`.
    pub fn rays<S: Serializer>(r: &crate::cpu::DispatchCounts, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_struct("Rays", 3)?;
        m.serialize_field("rays_primary", &r.primary)?;
        m.serialize_field("rays_shadow", &r.shadow)?;
        m.serialize_field("rays_secondary", &r.secondary)?;
        m.end()
    }
}

/// Peak resident memory of this process in MiB, from /proc/self/status (0 elsewhere).
pub fn peak_host_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmHWM:"))?.to_string();
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map_or(0.0, |kib| kib / 1024.0)
}

/// Render every frame of a job into nothing but the stats.
fn frame(renderer: &mut dyn TileRenderer, job: &Job) -> Result<RenderStats> {
    render::render(renderer, job, &mut |_| {}, &mut |_, _| Ok(()))
}

/// Median of some durations.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// A scene loaded and built for benching.
struct Prepared {
    scene: Scene,
    buffers: SceneBuffers,
    frame: crate::frame::Frame,
    parse_s: f64,
    build_s: f64,
}

fn prepare(path: &Path, accel: &AccelOptions) -> Result<Prepared> {
    let t = Instant::now();
    let scene = Scene::load(path)?;
    let parse_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let buffers = SceneBuffers::build(&scene, accel)?;
    let build_s = t.elapsed().as_secs_f64();
    let (w, h) = (scene.image.width, scene.image.height);
    let frame = crate::frame::frame(
        &scene,
        &buffers,
        w,
        h,
        scene.image.max_depth,
        &scene.sampling,
    );
    Ok(Prepared {
        scene,
        buffers,
        frame,
        parse_s,
        build_s,
    })
}

/// What opening a renderer cost (GPU: pipelines and upload), and where its shaders
/// came from (`None`: the built-in ones, or the CPU).
#[derive(Default)]
struct Setup {
    pipeline_s: f64,
    upload_s: f64,
    shaders: Option<String>,
    packets: bool,
}

/// A GPU renderer for a prepared scene, with the job it renders.
fn gpu_renderer<'a>(
    ctx: &'a GpuContext,
    p: &Prepared,
    options: &RenderOptions,
) -> Result<(GpuRenderer<'a>, Job, Setup)> {
    let (w, h) = (p.scene.image.width, p.scene.image.height);
    let mut job = Job::whole(w, h, &p.scene.sampling, options);
    let t = Instant::now();
    // The renderer's own layout: any other compiles pipelines it never uses.
    ctx.pipelines(&p.frame.features, &ctx.split_for(&p.buffers))?;
    let pipeline_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let (r, o) = GpuRenderer::new(ctx, &p.buffers, &p.frame, options)?;
    let upload_s = t.elapsed().as_secs_f64();
    job.options = o;
    let shaders = ctx.shader_dir().map(|d| d.path.display().to_string());
    Ok((
        r,
        job,
        Setup {
            pipeline_s,
            upload_s,
            shaders,
            packets: ctx.packets_for(&p.frame.features),
        },
    ))
}

/// The timings of one renderer's frames.
struct Timed {
    adapter: String,
    first: RenderStats,
    last: RenderStats,
    times: Vec<f64>,
}

/// Render the first frame and then `frames` timed ones.
fn time_frames(renderer: &mut dyn TileRenderer, job: &Job, frames: u32) -> Result<Timed> {
    let first = frame(renderer, job)?;
    let mut timed = Timed {
        adapter: renderer.device_name(),
        first,
        last: first,
        times: Vec::new(),
    };
    for _ in 0..frames {
        timed.push(frame(renderer, job)?);
    }
    Ok(timed)
}

impl Timed {
    /// Add one timed frame.
    fn push(&mut self, stats: RenderStats) {
        self.times.push(stats.seconds);
        self.last = stats;
    }
}

/// The row of a prepared scene's timed frames.
fn result(path: &Path, p: &Prepared, backend: BenchBackend, setup: Setup, t: Timed) -> BenchResult {
    let frame_s = if t.times.is_empty() {
        t.first.seconds
    } else {
        median(t.times)
    };
    let stats = &p.buffers.stats;
    BenchResult {
        scene: path.display().to_string(),
        backend,
        adapter: t.adapter,
        resolution: (p.scene.image.width, p.scene.image.height),
        spp: p.scene.sampling.spp,
        parse_s: p.parse_s,
        build_s: p.build_s,
        pipeline_s: setup.pipeline_s,
        upload_s: setup.upload_s,
        first_frame_s: t.first.seconds,
        frame_s,
        rays: t.last.rays,
        mrays_per_s: t.last.rays.total() as f64 / frame_s.max(1e-9) / 1e6,
        sah_cost: stats.sah_cost,
        nodes: stats.nodes,
        leaf_histogram: stats.leaf_histogram.clone(),
        triangles: stats.triangles,
        bytes_per_triangle: p.buffers.bytes_per_triangle(),
        peak_host_mib: peak_host_mib(),
        shaders: setup.shaders,
        packets: setup.packets,
        paired_speedup: None,
    }
}

/// Bench one scene on one backend: `frames` frames after the first.
pub fn bench(
    path: &Path,
    backend: BenchBackend,
    gpu: Option<&GpuContext>,
    frames: u32,
    options: &RenderOptions,
    accel: &AccelOptions,
) -> Result<BenchResult> {
    let p = prepare(path, accel)?;
    let (setup, timed) = match (backend, gpu) {
        (BenchBackend::Gpu, Some(ctx)) => {
            let (mut r, job, setup) = gpu_renderer(ctx, &p, options)?;
            (setup, time_frames(&mut r, &job, frames)?)
        }
        (BenchBackend::Gpu, None) => {
            return Err(crate::Error::Gpu("no GPU adapter to bench".into()));
        }
        (BenchBackend::Cpu, _) => {
            let (w, h) = (p.scene.image.width, p.scene.image.height);
            let job = Job::whole(w, h, &p.scene.sampling, options);
            let mut r = CpuRenderer::new(&p.buffers, &p.frame, Traversal::Bvh);
            (Setup::default(), time_frames(&mut r, &job, frames)?)
        }
    };
    Ok(result(path, &p, backend, setup, timed))
}

/// Bench one scene on the GPU twice in one process, `gpu`'s pipelines against
/// `other`'s (a context on the same adapter with other shaders): their frames
/// alternate (A B, then B A, ...) so that a machine whose speed drifts slows both
/// alike. The second row's `paired_speedup` is the median over frame pairs of A's frame
/// time over B's.
pub fn bench_against(
    path: &Path,
    gpu: &GpuContext,
    other: &GpuContext,
    frames: u32,
    options: &RenderOptions,
    accel: &AccelOptions,
) -> Result<[BenchResult; 2]> {
    let p = prepare(path, accel)?;
    let (mut ra, job_a, setup_a) = gpu_renderer(gpu, &p, options)?;
    let (mut rb, job_b, setup_b) = gpu_renderer(other, &p, options)?;
    let mut a = time_frames(&mut ra, &job_a, 0)?;
    let mut b = time_frames(&mut rb, &job_b, 0)?;
    let mut ratios = Vec::new();
    for k in 0..frames {
        let (sa, sb) = if k % 2 == 0 {
            let sa = frame(&mut ra, &job_a)?;
            (sa, frame(&mut rb, &job_b)?)
        } else {
            let sb = frame(&mut rb, &job_b)?;
            (frame(&mut ra, &job_a)?, sb)
        };
        ratios.push(sa.seconds / sb.seconds.max(1e-9));
        a.push(sa);
        b.push(sb);
    }
    let row_a = result(path, &p, BenchBackend::Gpu, setup_a, a);
    let mut row_b = result(path, &p, BenchBackend::Gpu, setup_b, b);
    row_b.paired_speedup = Some(median(ratios));
    Ok([row_a, row_b])
}

impl BenchResult {
    /// One JSON object (one line) with the keys `scene, backend, adapter, width, height,
    /// spp, parse_s, build_s, pipeline_s, upload_s, first_frame_s, frame_s,
    /// rays_primary, rays_shadow, rays_secondary, mrays_per_s, sah_cost, nodes,
    /// leaf_histogram, triangles, bytes_per_triangle, peak_host_mib, shaders, packets,
    /// paired_speedup`, in that order (see [`BenchResult`]'s fields).
    pub fn json(&self) -> String {
        // Plain numbers, strings and lists: serializing cannot fail, but say so if it did.
        serde_json::to_string(self)
            .unwrap_or_else(|e| serde_json::json!({ "error": e.to_string() }).to_string())
    }

    /// A readable block of lines.
    pub fn text(&self) -> String {
        let hist: Vec<String> = self
            .leaf_histogram
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > 0)
            .map(|(k, c)| format!("{k}:{c}"))
            .collect();
        format!(
            "{} [{}] {}\n  {}x{}, {} spp, {} triangles\n  parse {:.3} s, BVH build {:.3} s, pipelines {:.3} s, upload {:.3} s\n  first frame {:.3} s, median frame {:.4} s\n  rays: {} primary, {} shadow, {} secondary; {:.2} Mrays/s\n  BVH: SAH cost {:.2}, {} nodes, leaves (size:count) {}, {:.1} bytes/triangle\n  peak host memory {:.0} MiB\n",
            self.scene,
            self.backend.name(),
            self.adapter,
            self.resolution.0,
            self.resolution.1,
            self.spp,
            self.triangles,
            self.parse_s,
            self.build_s,
            self.pipeline_s,
            self.upload_s,
            self.first_frame_s,
            self.frame_s,
            self.rays.primary,
            self.rays.shadow,
            self.rays.secondary,
            self.mrays_per_s,
            self.sah_cost,
            self.nodes,
            hist.join(" "),
            self.bytes_per_triangle,
            self.peak_host_mib
        ) + &self.shaders_text()
    }

    /// The text lines about the shaders used, when not the built-in ones or paired.
    fn shaders_text(&self) -> String {
        let mut s = String::new();
        if self.packets {
            s += "  traversal: row packets (8 lanes walk the BVH together)\n";
        }
        if let Some(dir) = &self.shaders {
            s += &format!("  shaders from {dir}\n");
        }
        if let Some(x) = self.paired_speedup {
            s += &format!(
                "  paired speedup over the row above: x{x:.3} (median over frame pairs)\n"
            );
        }
        s
    }
}
