//! Production rendering from the command line: progress and summary, time budgets,
//! outputs and AOVs, crops, farm tiles and sample shards merged back, determinism,
//! `strahl diff`, GPU failures and the CPU fallback.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{s, strahl};

fn ok(args: &[&str]) -> Output {
    common::strahl_ok(args)
}

fn dir(name: &str) -> PathBuf {
    common::fresh_dir("production", name)
}

/// An EXR's channels by name, its data window (x, y, w, h) and display size.
type ExrData = (
    std::collections::BTreeMap<String, Vec<f32>>,
    [i64; 4],
    (usize, usize),
);

/// Every channel of an EXR: name -> values, and the data window (x, y, w, h).
fn exr_channels(path: &Path) -> ExrData {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .unwrap();
    let layer = &image.layer_data[0];
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
        .collect();
    let p = layer.attributes.layer_position;
    let d = image.attributes.display_window.size;
    (
        channels,
        [
            p.x() as i64,
            p.y() as i64,
            layer.size.x() as i64,
            layer.size.y() as i64,
        ],
        (d.x(), d.y()),
    )
}

const SCENE: &str = "scenes/example.toml";
const SMALL: [&str; 4] = ["--width", "96", "--height", "72"];

fn backends() -> Vec<&'static str> {
    let mut b = vec!["cpu"];
    if common::gpu().is_some() {
        b.push("gpu");
    }
    b
}

#[test]
fn plain_progress_lines_and_the_summary() {
    let d = dir("progress");
    let out = d.join("p.png");
    let o = ok(&[
        "render",
        SCENE,
        "--backend",
        "cpu",
        "--progress",
        "plain",
        "--spp",
        "8",
        "--batch-spp",
        "2",
        "--tile-size",
        "32",
        "-o",
        s(&out),
        SMALL[0],
        SMALL[1],
        SMALL[2],
        SMALL[3],
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("progress "))
        .collect();
    assert!(lines.len() >= 5, "{stderr}");
    for l in &lines {
        let parts: Vec<&str> = l.split(' ').collect();
        assert_eq!(parts.len(), 4, "{l}");
        assert!(
            parts[1].ends_with('%')
                && parts[1].trim_end_matches('%').parse::<u32>().unwrap() <= 100,
            "{l}"
        );
        assert_eq!(parts[2], "eta");
        assert!(parts[3].trim_end_matches('s').parse::<u64>().is_ok(), "{l}");
    }
    assert_eq!(*lines.last().unwrap(), "progress 100% eta 0s");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("96x72, 8 spp, CPU")
            && stdout.contains("Mrays/s")
            && stdout.contains(" s, "),
        "{stdout}"
    );
    let q = ok(&[
        "render",
        SCENE,
        "--backend",
        "cpu",
        "-q",
        "-o",
        s(&out),
        SMALL[0],
        SMALL[1],
        SMALL[2],
        SMALL[3],
    ]);
    assert!(
        q.stdout.is_empty() && q.stderr.is_empty(),
        "--quiet printed something"
    );
}

#[test]
fn a_time_limit_writes_the_samples_done_so_far() {
    let d = dir("time-limit");
    let out = d.join("t.png");
    let start = std::time::Instant::now();
    let o = ok(&[
        "render",
        SCENE,
        "--backend",
        "cpu",
        "--time-limit",
        "1s",
        "--spp",
        "65536",
        "--sampler",
        "random",
        "--batch-spp",
        "1",
        "-o",
        s(&out),
        SMALL[0],
        SMALL[1],
        SMALL[2],
        SMALL[3],
    ]);
    let took = start.elapsed().as_secs_f64();
    assert!(took < 20.0, "took {took} s");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let spp: u32 = stdout
        .split(", ")
        .nth(1)
        .unwrap()
        .trim_end_matches(" spp")
        .parse()
        .unwrap();
    assert!((1..65536).contains(&spp), "{stdout}");
    assert_eq!(image::open(&out).unwrap().width(), 96);
}

#[test]
fn outputs_follow_the_extension_and_carry_aovs() {
    let d = dir("formats");
    for backend in backends() {
        let png = d.join(format!("{backend}.png"));
        let exr = d.join(format!("{backend}.exr"));
        let hdr = d.join(format!("{backend}.hdr"));
        for out in [&png, &exr, &hdr] {
            ok(&[
                "render",
                SCENE,
                "--backend",
                backend,
                "-q",
                "--aov",
                "depth,normal,albedo",
                "-o",
                s(out),
                SMALL[0],
                SMALL[1],
                SMALL[2],
                SMALL[3],
            ]);
        }
        assert_eq!(image::open(&png).unwrap().color(), image::ColorType::Rgb8);
        assert_eq!(image::open(&hdr).unwrap().width(), 96);
        for aov in ["depth", "normal", "albedo"] {
            let sibling = strahl::output::sibling_path(&png, aov);
            assert_eq!(
                image::open(&sibling).unwrap().width(),
                96,
                "{}",
                sibling.display()
            );
        }
        let (channels, window, display) = exr_channels(&exr);
        let names: Vec<&str> = channels.keys().map(String::as_str).collect();
        assert_eq!(
            names,
            [
                "B", "G", "R", "albedo.B", "albedo.G", "albedo.R", "depth.Z", "normal.X",
                "normal.Y", "normal.Z"
            ]
        );
        assert_eq!((window, display), ([0, 0, 96, 72], (96, 72)));
        // The camera sits at distance ~6 from the scene: depths are finite there and
        // infinite for the sky; normals are unit length where something was hit.
        let depth = &channels["depth.Z"];
        assert!(
            depth.iter().any(|d| d.is_infinite())
                && depth
                    .iter()
                    .filter(|d| d.is_finite())
                    .all(|d| *d > 1.0 && *d < 1000.0)
        );
        let k = depth
            .iter()
            .position(|d| d.is_finite() && *d < 10.0)
            .unwrap();
        let n = [
            channels["normal.X"][k],
            channels["normal.Y"][k],
            channels["normal.Z"][k],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((len - 1.0).abs() < 0.05, "{n:?}");
        // The PNG and the EXR agree.
        let diff = strahl(&["diff", s(&png), s(&exr), "--max-rmse", "0.003"]);
        assert!(
            diff.status.success(),
            "{}",
            String::from_utf8_lossy(&diff.stdout)
        );
    }
}

#[test]
fn crops_are_the_same_pixels_as_the_whole_image() {
    let d = dir("crop");
    for backend in backends() {
        let whole = d.join(format!("{backend}-whole.png"));
        let crop = d.join(format!("{backend}-crop.png"));
        let common = [
            "--backend",
            backend,
            "-q",
            "--sampler",
            "halton",
            "--spp",
            "4",
            "--filter",
            "mitchell",
            "--radius",
            "1.5",
        ];
        ok(&[&["render", SCENE, "-o", s(&whole)], &common[..], &SMALL[..]].concat());
        ok(&[
            &["render", SCENE, "-o", s(&crop), "--crop", "10,20,60,50"],
            &common[..],
            &SMALL[..],
        ]
        .concat());
        let (w, c) = (
            image::open(&whole).unwrap().to_rgb8(),
            image::open(&crop).unwrap().to_rgb8(),
        );
        assert_eq!(c.dimensions(), (50, 30));
        for y in 0..30 {
            for x in 0..50 {
                assert_eq!(
                    c.get_pixel(x, y),
                    w.get_pixel(x + 10, y + 20),
                    "{backend} ({x}, {y})"
                );
            }
        }
    }
}

#[test]
fn merged_tiles_equal_the_whole_render_bit_for_bit() {
    let d = dir("merge");
    for backend in backends() {
        let common = [
            "--backend",
            backend,
            "-q",
            "--sampler",
            "sobol",
            "--spp",
            "4",
            "--filter",
            "gaussian",
            "--radius",
            "1.5",
            "--aov",
            "depth,albedo",
        ];
        let whole = d.join(format!("{backend}-whole.exr"));
        ok(&[&["render", SCENE, "-o", s(&whole)], &common[..], &SMALL[..]].concat());
        let mut tiles = Vec::new();
        for i in 0..5 {
            let t = d.join(format!("{backend}-tile{i}.exr"));
            ok(&[
                &["render", SCENE, "-o", s(&t), "--tile", &format!("{i}/5")],
                &common[..],
                &SMALL[..],
            ]
            .concat());
            let (channels, window, display) = exr_channels(&t);
            assert!(channels.contains_key("W") && channels.contains_key("depth.W"));
            assert_eq!(display, (96, 72));
            assert_eq!(window[0], 0);
            tiles.push(t);
        }
        let merged = d.join(format!("{backend}-merged.exr"));
        let mut args = vec!["merge", "-o", s(&merged)];
        args.extend(tiles.iter().map(|t| s(t)));
        ok(&args);
        let (a, _, _) = exr_channels(&whole);
        let (b, _, _) = exr_channels(&merged);
        assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
        for (name, values) in &a {
            let other = &b[name];
            for (k, (x, y)) in values.iter().zip(other).enumerate() {
                assert!(
                    x.to_bits() == y.to_bits(),
                    "{backend} {name}[{k}]: {x} vs {y}"
                );
            }
        }
        // Leaving a tile out is an error naming what is missing.
        let partial = strahl(&[
            "merge",
            "-o",
            s(&d.join("partial.exr")),
            s(&tiles[0]),
            s(&tiles[2]),
        ]);
        assert_eq!(partial.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&partial.stderr).contains("uncovered"));
    }
}

#[test]
fn sample_shards_average_to_the_full_render() {
    let d = dir("shards");
    let common = [
        "--backend",
        "cpu",
        "-q",
        "--sampler",
        "sobol",
        "--filter",
        "box",
    ];
    let full = d.join("full.exr");
    ok(&[
        &["render", SCENE, "-o", s(&full), "--spp", "16"],
        &common[..],
        &SMALL[..],
    ]
    .concat());
    let mut shards = Vec::new();
    for k in 0..4 {
        let shard = d.join(format!("shard{k}.exr"));
        let offset = (4 * k).to_string();
        ok(&[
            &[
                "render",
                SCENE,
                "-o",
                s(&shard),
                "--spp",
                "4",
                "--spp-offset",
                &offset,
            ],
            &common[..],
            &SMALL[..],
        ]
        .concat());
        shards.push(shard);
    }
    let merged = d.join("merged.exr");
    let mut args = vec!["merge", "-o", s(&merged)];
    args.extend(shards.iter().map(|t| s(t)));
    ok(&args);
    let (a, _, _) = exr_channels(&full);
    let (b, _, _) = exr_channels(&merged);
    for c in ["R", "G", "B"] {
        for (x, y) in a[c].iter().zip(&b[c]) {
            assert!((x - y).abs() <= 1e-5 * x.abs().max(1.0), "{c}: {x} vs {y}");
        }
    }
}

#[test]
fn the_same_scene_seed_and_backend_give_identical_files() {
    let d = dir("determinism");
    for backend in backends() {
        let mut bytes = Vec::new();
        for run in 0..2 {
            for ext in ["png", "exr"] {
                let out = d.join(format!("{backend}-{run}.{ext}"));
                ok(&[
                    "render",
                    "scenes/reflection.toml",
                    "--backend",
                    backend,
                    "-q",
                    "--seed",
                    "5",
                    "--width",
                    "80",
                    "--height",
                    "60",
                    "-o",
                    s(&out),
                ]);
                bytes.push((ext, std::fs::read(&out).unwrap()));
            }
        }
        assert!(
            bytes[0].1 == bytes[2].1,
            "{backend}: PNG differs between runs"
        );
        assert!(
            bytes[1].1 == bytes[3].1,
            "{backend}: EXR differs between runs"
        );
    }
}

#[test]
fn diff_reports_and_exits_by_its_threshold() {
    let d = dir("diff");
    let (a, b) = (d.join("a.png"), d.join("b.png"));
    for (seed, out) in [("1", &a), ("2", &b)] {
        let flags = [
            "--backend",
            "cpu",
            "-q",
            "--seed",
            seed,
            "--sampler",
            "random",
        ];
        ok(&[
            &["render", SCENE, "--spp", "2", "-o", s(out)],
            &flags[..],
            &SMALL[..],
        ]
        .concat());
    }
    let same = ok(&["diff", s(&a), s(&a), "--max-rmse", "0"]);
    assert!(String::from_utf8_lossy(&same.stdout).starts_with("rmse 0.000000 psnr inf dB"));
    let differ = strahl(&[
        "diff",
        s(&a),
        s(&b),
        "--max-rmse",
        "0.0001",
        "--diff-image",
        s(&d.join("d.png")),
    ]);
    assert_eq!(
        differ.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&differ.stdout)
    );
    let line = String::from_utf8_lossy(&differ.stdout).to_string();
    let rmse: f64 = line.split(' ').nth(1).unwrap().parse().unwrap();
    assert!(rmse > 0.0001 && line.contains("over 2/255"), "{line}");
    assert!(image::open(d.join("d.png")).is_ok());
    assert!(
        strahl(&["diff", s(&a), s(&b), "--max-rmse", "0.5"])
            .status
            .success()
    );
    let missing = strahl(&["diff", s(&a), "nothing.png"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("nothing.png"));
}

#[test]
fn gpu_failures_are_clear_and_auto_falls_back_to_the_cpu() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("gpu-failure");
    let out = d.join("x.png");
    // A 1 MiB binding limit cannot hold the example's sample buffer.
    let run = |backend: &str| {
        Command::new(env!("CARGO_BIN_EXE_strahl"))
            .args([
                "render",
                SCENE,
                "--backend",
                backend,
                "--spp",
                "64",
                "--sampler",
                "random",
                "-o",
                s(&out),
            ])
            .env("STRAHL_MAX_BINDING_MIB", "0")
            // On lavapipe auto would pick the CPU twin before trying the GPU at all.
            .env("STRAHL_AUTO_GPU", "1")
            .current_dir(common::root())
            .output()
            .unwrap()
    };
    let gpu = run("gpu");
    let stderr = String::from_utf8_lossy(&gpu.stderr);
    assert_eq!(gpu.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.starts_with("error: GPU:") && stderr.lines().count() == 1,
        "{stderr}"
    );
    assert!(!out.exists());
    let auto = run("auto");
    let stderr = String::from_utf8_lossy(&auto.stderr);
    assert!(auto.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: GPU:") && stderr.contains("rendering on the CPU"),
        "{stderr}"
    );
    assert!(String::from_utf8_lossy(&auto.stdout).contains("CPU"));
    assert!(out.exists());
}

#[test]
fn bad_production_flags_are_refused() {
    let cases: [(&[&str], &str); 10] = [
        (&["--crop", "0,0,5000,10"], "--crop"),
        (&["--crop", "1,2,3"], "--crop"),
        (&["--tile", "4/4"], "--tile"),
        (&["--tile", "0/4", "--crop", "0,0,4,4"], "--crop"),
        (&["--time-limit", "soon"], "--time-limit"),
        (&["--aov", "depth,motion"], "--aov"),
        (&["--progress", "fancy"], "--progress"),
        (&["--max-depth", "99"], "--max-depth"),
        (&["--tile-size", "5000"], "--tile-size"),
        (&["--spp", "70000"], "--spp"),
    ];
    for (extra, flag) in cases {
        let out = strahl(
            &[
                &[
                    "render",
                    SCENE,
                    "--backend",
                    "cpu",
                    "-o",
                    "/tmp/strahl-never.png",
                ],
                extra,
            ]
            .concat(),
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{extra:?}: {stderr}");
        assert!(
            stderr.starts_with("error: ") && stderr.contains(flag),
            "{extra:?}: {stderr}"
        );
    }
    // Film output needs EXR... but PNG crops are fine.
    let d = dir("flags");
    ok(&[
        "render",
        SCENE,
        "--backend",
        "cpu",
        "-q",
        "--tile",
        "1/3",
        "-o",
        s(&d.join("band.png")),
        SMALL[0],
        SMALL[1],
        SMALL[2],
        SMALL[3],
    ]);
    assert_eq!(image::open(d.join("band.png")).unwrap().height(), 24);
}
