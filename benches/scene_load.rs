//! Scene loading at scale: scene files of 100k and 1M spheres, triangles and mesh
//! instances, each loaded (parsed, checked, resolved) three times, with the median wall
//! and CPU time and the peak memory:
//! `cargo bench --bench scene_load -- [COUNT...]` (default 100000 1000000).
//! The targets (issue 14): 100k objects in under 1 s, 1M in under 10 s.

use std::path::{Path, PathBuf};
use std::time::Instant;
use strahl::scene::Scene;

/// CPU time (user + system) of this process in seconds, from /proc/self/stat (Linux).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the command name (which is in parentheses): utime is 14th, stime 15th.
    let after = stat.rsplit(')').next().unwrap_or_default();
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    match (ticks(11), ticks(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

/// Peak resident memory of this process in MiB (Linux), from /proc/self/status.
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmHWM:"))?.to_string();
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

/// Write a scene of `count` objects of one kind; returns its path.
fn write_scene(dir: &Path, kind: &str, count: usize) -> PathBuf {
    let mut s = String::from("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n\n");
    if kind == "instance" {
        std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        s += "[meshes.tri]\nfile = \"tri.obj\"\n\n";
    }
    for i in 0..count {
        let x = (i % 1000) as f32 * 0.01;
        let y = (i / 1000) as f32 * 0.01;
        s += &match kind {
            "sphere" => format!(
                "[[objects]]\ntype = \"sphere\"\ncenter = [{x}, {y}, 0]\nradius = 0.004\n\n"
            ),
            "triangle" => format!(
                "[[objects]]\ntype = \"triangle\"\nvertices = [[{x}, {y}, 0], [{x}, {y}, 0.01], [{x}, 0.005, 0]]\n\n"
            ),
            _ => format!(
                "[[objects]]\ntype = \"instance\"\nmesh = \"tri\"\ntransform = [{{ scale = 0.01 }}, {{ translate = [{x}, {y}, 0] }}]\n\n"
            ),
        };
    }
    let path = dir.join(format!("{kind}-{count}.toml"));
    std::fs::write(&path, s).unwrap();
    path
}

fn main() {
    let counts: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let counts = if counts.is_empty() {
        vec![100_000, 1_000_000]
    } else {
        counts
    };
    let dir = std::env::temp_dir().join(format!("strahl-scene-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for &count in &counts {
        for kind in ["sphere", "triangle", "instance"] {
            let path = write_scene(&dir, kind, count);
            let mb = std::fs::metadata(&path).map_or(0, |m| m.len()) as f64 / 1e6;
            let mut walls = Vec::new();
            let mut cpus = Vec::new();
            for _ in 0..3 {
                let (cpu, start) = (cpu_seconds(), Instant::now());
                let scene = Scene::load(&path).expect("the generated scene loads");
                walls.push(start.elapsed().as_secs_f64());
                cpus.push(cpu_seconds() - cpu);
                assert_eq!(
                    scene.objects.len() + scene.world_mesh.triangles.len(),
                    count
                );
                drop(scene);
            }
            walls.sort_by(f64::total_cmp);
            cpus.sort_by(f64::total_cmp);
            println!(
                "scene_load kind={kind} objects={count} file_mb={mb:.1} wall_s={:.3} cpu_s={:.2} (min {:.3}, max {:.3}) peak_rss_mib={:.0}",
                walls[1],
                cpus[1],
                walls[0],
                walls[2],
                peak_rss_mib()
            );
            std::fs::remove_file(&path).ok();
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
