//! A 16384 x 16384 render, streamed to PNG, with its wall time and peak host memory:
//! `cargo bench --bench large_image -- [SIDE] [cpu|gpu]` (default 16384, gpu).

use std::time::Instant;
use strahl::job::{BackendChoice, RenderRequest, run};
use strahl::output::Aovs;
use strahl::progress::ProgressMode;
use strahl::tile::{RenderOptions, Window};

/// Peak resident memory of this process in MiB (Linux), from /proc/self/status.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let side: u32 = args.first().and_then(|a| a.parse().ok()).unwrap_or(16384);
    let backend = match args.get(1).map(String::as_str) {
        Some("cpu") => BackendChoice::Cpu,
        _ => BackendChoice::Gpu,
    };
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut scene =
        strahl::scene::Scene::load(&root.join("scenes/example.toml")).expect("the example scene");
    scene.image.width = side;
    scene.image.height = side;
    let output = std::env::temp_dir().join(format!("strahl-large-{side}.png"));
    let request = RenderRequest {
        scene,
        output: output.clone(),
        window: Window::full(side, side),
        sample_first: 0,
        aovs: Aovs::default(),
        film: false,
        time_limit: None,
        options: RenderOptions::default(),
        accel: Default::default(),
        traversal: strahl::cpu::Traversal::Bvh,
        backend,
        progress: ProgressMode::Plain,
    };
    let before = peak_rss_mib();
    let start = Instant::now();
    let summary = run(&request).expect("the render");
    let wall = start.elapsed().as_secs_f64();
    let size = std::fs::metadata(&output).map(|m| m.len()).unwrap_or(0);
    println!("{}", summary.line(&request));
    println!(
        "large_image side={side} wall_s={wall:.1} peak_rss_mib={:.0} (before render {:.0}) png_mib={:.1} full_film_would_be_mib={:.0}",
        peak_rss_mib().unwrap_or(f64::NAN),
        before.unwrap_or(f64::NAN),
        size as f64 / (1 << 20) as f64,
        (side as f64 * side as f64 * 16.0) / (1 << 20) as f64
    );
    let _ = std::fs::remove_file(&output);
}
