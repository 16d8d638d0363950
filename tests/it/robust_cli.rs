//! Long and farmed renders that go wrong: interrupted renders leave no partial file and
//! keep the old output; `strahl merge` refuses sets of films that are not one image;
//! progress moves on both backends; a time budget is kept.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{s, strahl};

fn ok(args: &[&str]) -> Output {
    common::strahl_ok(args)
}

fn dir(name: &str) -> PathBuf {
    common::fresh_dir("robust", name)
}

fn temporaries(d: &Path) -> Vec<String> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

const SCENE: &str = "scenes/example.toml";

/// SIGINT, SIGTERM and SIGHUP during a long render (with AOV siblings, so several
/// temporaries) remove every temporary, keep the old outputs and exit 130, 143, 129.
#[test]
fn interrupted_renders_leave_nothing_and_keep_the_old_output() {
    for (signal, code) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let d = dir(&format!("signal-{signal}"));
        let out = d.join("out.png");
        let depth = d.join("out.depth.png");
        std::fs::write(&out, b"the old image").unwrap();
        std::fs::write(&depth, b"the old depth").unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_strahl"))
            .args([
                "render",
                SCENE,
                "--backend",
                "cpu",
                "--width",
                "2000",
                "--height",
                "2000",
                "--spp",
                "64",
                "--aov",
                "depth,normal",
                "--progress",
                "none",
                "-o",
            ])
            .arg(&out)
            .current_dir(common::root())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the render is under way: its temporaries exist.
        let start = Instant::now();
        while temporaries(&d).len() < 3 {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "no temporaries appeared"
            );
            assert!(
                child.try_wait().unwrap().is_none(),
                "the render ended early"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        std::thread::sleep(Duration::from_millis(1000));
        // The shell's own `kill`, present wherever `sh` is (no procps needed).
        let sent = Command::new("sh")
            .args(["-c", &format!("kill -s {signal} {}", child.id())])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}: {status:?}");
        assert_eq!(
            temporaries(&d),
            Vec::<String>::new(),
            "SIG{signal} left temporaries"
        );
        assert_eq!(std::fs::read(&out).unwrap(), b"the old image");
        assert_eq!(std::fs::read(&depth).unwrap(), b"the old depth");
        assert!(!d.join("out.normal.png").exists());
    }
}

const SMALL: [&str; 4] = ["--width", "64", "--height", "48"];

fn film(d: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let p = d.join(name);
    let mut args = vec!["render", SCENE, "--backend", "cpu", "--progress", "none"];
    args.extend_from_slice(&SMALL);
    if !extra.contains(&"--spp") {
        args.extend_from_slice(&["--spp", "2"]);
    }
    args.extend_from_slice(extra);
    args.extend_from_slice(&["-o", s(&p)]);
    ok(&args);
    p
}

/// A merge that must fail: exit code 1, and the message names `culprit` (a file, or
/// what is wrong) and `also`.
fn refused(files: &[&Path], out: &Path, culprit: &str, also: &str) {
    let mut args = vec!["merge"];
    args.extend(files.iter().map(|p| s(p)));
    args.extend_from_slice(&["-o", s(out)]);
    let o = strahl(&args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(
        stderr.contains(culprit) && stderr.contains(also),
        "{args:?}: {stderr}"
    );
    assert!(!out.exists(), "a refused merge wrote {}", out.display());
}

#[test]
fn merge_refuses_sets_that_are_not_one_image() {
    let d = dir("merge");
    let tiles: Vec<PathBuf> = (0..4)
        .map(|i| film(&d, &format!("tile{i}.exr"), &["--tile", &format!("{i}/4")]))
        .collect();
    let t: Vec<&Path> = tiles.iter().map(PathBuf::as_path).collect();
    let out = d.join("merged.exr");
    ok(&["merge", s(t[0]), s(t[1]), s(t[2]), s(t[3]), "-o", s(&out)]);
    std::fs::remove_file(&out).unwrap();
    // Missing the first or the last tile.
    refused(&[t[1], t[2], t[3]], &out, "pixel (0, 0)", "missing");
    refused(&[t[0], t[1], t[2]], &out, "pixel (0, 36)", "missing");
    // A duplicate (the same tile under another name).
    let copy = d.join("copy-of-tile1.exr");
    std::fs::copy(t[1], &copy).unwrap();
    refused(
        &[t[0], t[1], &copy, t[2], t[3]],
        &out,
        "copy-of-tile1.exr",
        "again as",
    );
    // Overlapping crops.
    let top = film(&d, "top.exr", &["--crop", "0,0,64,30"]);
    let bottom = film(&d, "bottom.exr", &["--crop", "0,20,64,48"]);
    refused(&[&top, &bottom], &out, "bottom.exr", "pixel (0, 20)");
    // Sample shards: disjoint ones merge; the same samples twice, or overlapping
    // ranges, are refused.
    let a = film(&d, "shard-a.exr", &["--spp-offset", "0"]);
    let b = film(&d, "shard-b.exr", &["--spp-offset", "2"]);
    let a2 = film(&d, "shard-a-again.exr", &["--spp-offset", "0"]);
    let c = film(&d, "shard-c.exr", &["--spp-offset", "1"]);
    ok(&["merge", s(&a), s(&b), "-o", s(&out)]);
    std::fs::remove_file(&out).unwrap();
    refused(
        &[&a, &b, &a2],
        &out,
        "shard-a-again.exr",
        "samples 0..2 again",
    );
    refused(&[&a, &c], &out, "shard-c.exr", "overlap");
    // A gap between shards.
    let far = film(&d, "shard-far.exr", &["--spp-offset", "4"]);
    refused(&[&a, &far], &out, "lacks samples 2..4", "shard-far.exr");
    // A tile of another scene (other settings) or another spp.
    let deep = film(
        &d,
        "tile3-depth1.exr",
        &["--tile", "3/4", "--max-depth", "1"],
    );
    refused(
        &[t[0], t[1], t[2], &deep],
        &out,
        "tile3-depth1.exr",
        "another scene",
    );
    let more = film(&d, "tile3-spp4.exr", &["--tile", "3/4", "--spp", "4"]);
    refused(&[t[0], t[1], t[2], &more], &out, "", "tile3-spp4.exr");
    let seeded = film(&d, "tile3-seed.exr", &["--tile", "3/4", "--seed", "9"]);
    refused(&[t[0], t[1], t[2], &seeded], &out, "tile3-seed.exr", "seed");
}

fn backends() -> Vec<&'static str> {
    let mut b = vec!["cpu"];
    match common::gpu() {
        Some(_) => b.push("gpu"),
        None => common::skip("the GPU half of the progress and time-limit tests"),
    }
    b
}

/// `--progress plain` on a render of a few seconds prints several increasing lines on
/// both backends (before, the GPU printed only `progress 100%`, at the end).
#[test]
fn plain_progress_moves_on_both_backends() {
    let d = dir("progress");
    for backend in backends() {
        let out = d.join(format!("{backend}.png"));
        let o = ok(&[
            "render",
            SCENE,
            "--backend",
            backend,
            "--spp",
            "16",
            "--progress",
            "plain",
            "-o",
            s(&out),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        let percents: Vec<u32> = stderr
            .lines()
            .filter_map(|l| l.strip_prefix("progress "))
            .map(|l| l.split('%').next().unwrap().parse().unwrap())
            .collect();
        assert!(percents.len() >= 5, "{backend}: {stderr}");
        assert!(
            percents.windows(2).all(|w| w[0] < w[1]),
            "{backend}: {percents:?}"
        );
        assert_eq!(percents.last(), Some(&100), "{backend}");
    }
}

/// `--time-limit 2s` on a render that would take far longer ends within the budget plus
/// one small pass (and startup), as measured from what the render reports.
#[test]
fn a_time_limit_is_kept() {
    use strahl::job::{BackendChoice, RenderRequest, run};
    let d = dir("time-limit");
    for backend in backends() {
        let mut scene = common::scene(SCENE);
        scene.sampling.spp = 256;
        let request = RenderRequest {
            window: strahl::tile::Window::full(scene.image.width, scene.image.height),
            scene,
            output: d.join(format!("{backend}.png")),
            sample_first: 0,
            aovs: Default::default(),
            film: false,
            time_limit: Some(Duration::from_secs(2)),
            options: Default::default(),
            accel: Default::default(),
            traversal: strahl::cpu::Traversal::Bvh,
            backend: if backend == "gpu" {
                BackendChoice::Gpu
            } else {
                BackendChoice::Cpu
            },
            progress: strahl::progress::ProgressMode::None,
        };
        let summary = run(&request).unwrap_or_else(|e| panic!("{e}"));
        let (seconds, spp) = (summary.stats.seconds, summary.spp);
        assert!((1..256).contains(&spp), "{backend}: {spp} spp");
        // The first pass is one sample per pixel: about seconds / spp.
        let small_pass = seconds / spp as f64;
        let bound = 2.0 + 3.0 * small_pass + 0.5;
        println!("{backend}: {seconds:.2} s, {spp} spp for a 2 s budget (bound {bound:.2} s)");
        assert!(
            seconds <= bound,
            "{backend}: rendered {seconds:.2} s for a 2 s budget ({spp} spp), over {bound:.2} s"
        );
        assert!(
            seconds + 4.0 * small_pass + 0.5 >= 2.0,
            "{backend}: stopped early, at {seconds:.2} s ({spp} spp)"
        );
    }
}

/// `strahl study --progress plain` reports its renders' progress as it goes.
#[test]
fn the_study_reports_progress() {
    let d = dir("study");
    let o = ok(&[
        "study",
        "--backend",
        "cpu",
        "--seeds",
        "1",
        "--progress",
        "plain",
        "-o",
        s(&d),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let percents: Vec<u32> = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("progress "))
        .map(|l| l.split('%').next().unwrap().parse().unwrap())
        .collect();
    assert!(percents.len() >= 5, "{stderr}");
    assert!(percents.windows(2).all(|w| w[0] < w[1]), "{percents:?}");
    assert!(*percents.last().unwrap() >= 99, "{percents:?}");
}
