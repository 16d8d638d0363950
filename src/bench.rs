//! `strahl bench`: whole-render numbers for a scene on each backend, timed stage by
//! stage (parse, BVH build, pipeline creation, first frame with the driver's shader
//! compile, median frame), with ray counts, throughput and BVH statistics.

use crate::buffers::{AccelOptions, SceneBuffers};
use crate::cpu::Traversal;
use crate::error::Result;
use crate::gpu::{GpuContext, GpuRenderer};
use crate::render::{self, CpuRenderer, Job, RenderOptions, RenderStats, TileRenderer};
use crate::scene::Scene;
use std::path::Path;
use std::time::Instant;

/// Which backend a bench row measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

/// One scene on one backend.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchResult {
    /// The scene file.
    pub scene: String,
    /// The backend.
    pub backend: BenchBackend,
    /// The device.
    pub adapter: String,
    /// Image size.
    pub resolution: (u32, u32),
    /// Samples per pixel.
    pub spp: u32,
    /// Reading the scene and its meshes and textures, in seconds.
    pub parse_s: f64,
    /// Building the BVHs and buffers, in seconds.
    pub build_s: f64,
    /// Creating the compute pipelines (GPU), in seconds.
    pub pipeline_s: f64,
    /// Uploading the scene and creating the working buffers (GPU), in seconds.
    pub upload_s: f64,
    /// The first frame (on lavapipe, with the driver's shader compile), in seconds.
    pub first_frame_s: f64,
    /// The median of the frames after the first, in seconds.
    pub frame_s: f64,
    /// Rays of one frame.
    pub rays: crate::cpu::DispatchCounts,
    /// Millions of rays per second at the median frame time.
    pub mrays_per_s: f64,
    /// SAH cost of the largest bottom-level BVH.
    pub sah_cost: f32,
    /// BVH nodes.
    pub nodes: usize,
    /// Leaf-size histogram.
    pub leaf_histogram: Vec<usize>,
    /// Triangles stored.
    pub triangles: usize,
    /// Geometry bytes per triangle (nodes, triangles, shading data).
    pub bytes_per_triangle: f64,
    /// Peak resident host memory of the process so far, in MiB (Linux).
    pub peak_host_mib: f64,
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

/// Bench one scene on one backend: `frames` frames after the first.
pub fn bench(
    path: &Path,
    backend: BenchBackend,
    gpu: Option<&GpuContext>,
    frames: u32,
    options: &RenderOptions,
    accel: &AccelOptions,
) -> Result<BenchResult> {
    let t = Instant::now();
    let scene = Scene::load(path)?;
    let parse_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let buffers = SceneBuffers::build(&scene, accel)?;
    let build_s = t.elapsed().as_secs_f64();
    let (w, h) = (scene.image.width, scene.image.height);
    let frame_data = render::frame(
        &scene,
        &buffers,
        w,
        h,
        scene.image.max_depth,
        &scene.sampling,
    );
    let mut job = Job::whole(w, h, &scene.sampling, options);
    let (mut pipeline_s, mut upload_s) = (0.0, 0.0);
    let mut times = Vec::new();
    let (first, adapter, last) = match (backend, gpu) {
        (BenchBackend::Gpu, Some(ctx)) => {
            let t = Instant::now();
            ctx.pipelines(
                &frame_data.features,
                &crate::gpu::split::SplitLayout::for_buffers(&buffers, ctx.max_binding()),
            );
            pipeline_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let (mut r, o) = GpuRenderer::new(ctx, &buffers, &frame_data, options)?;
            upload_s = t.elapsed().as_secs_f64();
            job.options = o;
            let first = frame(&mut r, &job)?;
            let mut last = first;
            for _ in 0..frames {
                last = frame(&mut r, &job)?;
                times.push(last.seconds);
            }
            (first, r.device_name(), last)
        }
        (BenchBackend::Gpu, None) => {
            return Err(crate::Error::Gpu("no GPU adapter to bench".into()));
        }
        (BenchBackend::Cpu, _) => {
            let mut r = CpuRenderer::new(&buffers, &frame_data, Traversal::Bvh);
            let first = frame(&mut r, &job)?;
            let mut last = first;
            for _ in 0..frames {
                last = frame(&mut r, &job)?;
                times.push(last.seconds);
            }
            (first, r.device_name(), last)
        }
    };
    let frame_s = if times.is_empty() {
        first.seconds
    } else {
        median(times)
    };
    let stats = &buffers.stats;
    Ok(BenchResult {
        scene: path.display().to_string(),
        backend,
        adapter,
        resolution: (w, h),
        spp: scene.sampling.spp,
        parse_s,
        build_s,
        pipeline_s,
        upload_s,
        first_frame_s: first.seconds,
        frame_s,
        rays: last.rays,
        mrays_per_s: last.rays.total() as f64 / frame_s.max(1e-9) / 1e6,
        sah_cost: stats.sah_cost,
        nodes: stats.nodes,
        leaf_histogram: stats.leaf_histogram.clone(),
        triangles: stats.triangles,
        bytes_per_triangle: buffers.bytes_per_triangle(),
        peak_host_mib: peak_host_mib(),
    })
}

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out + "\""
}

impl BenchResult {
    /// One JSON object (one line) with the keys `scene, backend, adapter, build_s,
    /// first_frame_s, frame_s, rays_primary, rays_shadow, rays_secondary, mrays_per_s`
    /// and the other numbers.
    pub fn json(&self) -> String {
        format!(
            "{{\"scene\":{},\"backend\":\"{}\",\"adapter\":{},\"width\":{},\"height\":{},\"spp\":{},\"parse_s\":{:.6},\"build_s\":{:.6},\"pipeline_s\":{:.6},\"upload_s\":{:.6},\"first_frame_s\":{:.6},\"frame_s\":{:.6},\"rays_primary\":{},\"rays_shadow\":{},\"rays_secondary\":{},\"mrays_per_s\":{:.3},\"sah_cost\":{:.3},\"nodes\":{},\"leaf_histogram\":{:?},\"triangles\":{},\"bytes_per_triangle\":{:.1},\"peak_host_mib\":{:.1}}}",
            json_string(&self.scene),
            self.backend.name(),
            json_string(&self.adapter),
            self.resolution.0,
            self.resolution.1,
            self.spp,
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
            self.leaf_histogram,
            self.triangles,
            self.bytes_per_triangle,
            self.peak_host_mib
        )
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
        )
    }
}
