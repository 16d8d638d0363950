//! The command line's own tools and checks: shell completions and manual pages list
//! every subcommand, clap refuses out-of-range numbers and unknown names with the flag
//! named (and `--help` states the ranges the parser enforces), the exit status of usage
//! errors, and `strahl bench --json`'s keys and values as they were before serde.

use crate::common;

use clap::CommandFactory as _;
use common::{fresh_dir, s, strahl};

/// Every subcommand, as users' scripts name them.
const SUBCOMMANDS: [&str; 12] = [
    "render",
    "merge",
    "diff",
    "bench",
    "info",
    "study",
    "scene",
    "thumbnails",
    "view",
    "assets",
    "completions",
    "man",
];

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn the_definition_has_every_subcommand() {
    let cmd = strahl::cli::Cli::command();
    let names: Vec<&str> = cmd.get_subcommands().map(|c| c.get_name()).collect();
    assert_eq!(names, SUBCOMMANDS);
}

#[test]
fn bash_completions_name_every_subcommand_and_flag() {
    let out = common::strahl_ok(&["completions", "bash"]);
    let script = stdout(&out);
    for name in SUBCOMMANDS {
        assert!(script.contains(name), "{name} missing from the bash script");
    }
    for flag in ["--backend", "--sampler", "--max-rmse", "--against-shaders"] {
        assert!(script.contains(flag), "{flag} missing from the bash script");
    }
    // The names clap checks are offered as completions.
    for name in strahl::film::SamplerKind::NAMES {
        assert!(script.contains(name), "sampler {name}");
    }
    let Ok(bash) = std::process::Command::new("bash").arg("--version").output() else {
        common::skip("bash -n on the completion script: no bash");
        return;
    };
    assert!(bash.status.success());
    let dir = fresh_dir("cli-tools", "bash");
    let path = dir.join("strahl.bash");
    std::fs::write(&path, &script).unwrap();
    let check = std::process::Command::new("bash")
        .arg("-n")
        .arg(&path)
        .output()
        .unwrap();
    assert!(check.status.success(), "bash -n: {}", stderr(&check));
}

#[test]
fn every_shell_gets_a_script_and_a_bad_shell_is_refused() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let out = common::strahl_ok(&["completions", shell]);
        let script = stdout(&out);
        assert!(
            script.contains("strahl") && script.contains("thumbnails"),
            "{shell}: {script}"
        );
    }
    let out = strahl(&["completions", "tcsh"]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(e.starts_with("error: ") && e.contains("'tcsh'"), "{e}");
    assert!(e.contains("bash") && e.contains("powershell"), "{e}");
    assert!(stdout(&out).is_empty());
}

/// The lines of a page after roff's apostrophe preamble (`.ie`/`.el`), which every
/// clap_mangen page starts with.
fn page_lines(roff: &str) -> Vec<&str> {
    roff.lines()
        .skip_while(|l| l.starts_with(".ie ") || l.starts_with(".el "))
        .collect()
}

#[test]
fn the_man_page_names_every_subcommand() {
    let out = common::strahl_ok(&["man"]);
    let roff = stdout(&out);
    let lines = page_lines(&roff);
    assert!(lines[0].starts_with(".TH strahl 1 "), "{roff}");
    assert!(lines.iter().any(|l| l.starts_with(".SH SUBCOMMANDS")));
    for name in SUBCOMMANDS {
        assert!(
            roff.contains(&format!("strahl\\-{name}(1)")),
            "{name} missing from the page"
        );
    }
    // No page for clap's `help` subcommand, which has none.
    assert!(!roff.contains("strahl\\-help"), "{roff}");
}

#[test]
fn man_dir_writes_one_page_per_command_and_nothing_else() {
    let dir = fresh_dir("cli-tools", "man");
    let out = common::strahl_ok(&["man", "--dir", s(&dir)]);
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    let mut want: Vec<String> = SUBCOMMANDS
        .iter()
        .map(|n| format!("strahl-{n}.1"))
        .chain(["strahl.1".to_string()])
        .collect();
    want.sort();
    assert_eq!(files, want, "no temporary files are left behind");
    assert_eq!(stdout(&out).lines().count(), want.len());
    let version = env!("CARGO_PKG_VERSION");
    for name in SUBCOMMANDS {
        let roff = std::fs::read_to_string(dir.join(format!("strahl-{name}.1"))).unwrap();
        let th = page_lines(&roff)[0].to_string();
        assert!(
            th.starts_with(&format!(".TH strahl-{name} 1 ")) && th.contains(version),
            "{th}"
        );
    }
    let render = std::fs::read_to_string(dir.join("strahl-render.1")).unwrap();
    assert!(render.contains("\\-\\-backend") && render.contains("halton"));
    // A folder that cannot be made is an error naming it.
    let blocker = dir.join("strahl.1");
    let out = strahl(&["man", "--dir", s(&blocker.join("sub"))]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("strahl.1"), "{}", stderr(&out));
}

/// A subcommand's command line that fails after clap has accepted the flags (on an
/// output of unknown format, or a scene or model that does not exist), with the exit
/// status of that failure.
struct Ranged {
    args: &'static [&'static str],
    flag: &'static str,
    lo: u64,
    hi: u64,
    status: i32,
}

#[test]
fn ranges_are_enforced_by_clap_and_stated_in_help() {
    use strahl::scene::{MAX_DEPTH, MAX_IMAGE_SIDE, MAX_SPP};
    let render: &[&str] = &["render", "scenes/example.toml", "-o", "never.bogus"];
    let bench: &[&str] = &["bench", "no/such/scene.toml", "--backend", "cpu"];
    let thumbs: &[&str] = &[
        "thumbnails",
        "no/such/model.obj",
        "--backend",
        "cpu",
        "-o",
        "target/test-output/cli-tools/thumbnails",
    ];
    let cases = [
        (render, "--width", 1, MAX_IMAGE_SIDE as u64, 1),
        (render, "--height", 1, MAX_IMAGE_SIDE as u64, 1),
        (render, "--max-depth", 0, MAX_DEPTH as u64, 1),
        (render, "--spp", 1, MAX_SPP as u64, 1),
        (render, "--tile-size", 0, 4096, 1),
        (bench, "--frames", 1, 1000, 1),
        (
            bench,
            "--max-leaf",
            1,
            strahl::types::PACKED_MAX_LEAF as u64,
            1,
        ),
        (bench, "--bins", 2, 64, 1),
        (
            &["study", "no/such/scene.toml", "-o", "never"],
            "--seeds",
            1,
            64,
            1,
        ),
        // One model failed: status 1.
        (thumbs, "--size", 1, 4096, 1),
    ]
    .map(|(args, flag, lo, hi, status)| Ranged {
        args,
        flag,
        lo,
        hi,
        status,
    });
    let cmd = strahl::cli::Cli::command();
    for c in cases {
        let sub = cmd.find_subcommand(c.args[0]).unwrap();
        let arg = sub
            .get_arguments()
            .find(|a| a.get_long() == Some(&c.flag[2..]))
            .unwrap();
        let help = arg.get_help().unwrap().to_string();
        assert!(
            help.contains(&format!("{} to {}", c.lo, c.hi)),
            "{} {}: {help}",
            c.args[0],
            c.flag
        );
        let run = |value: i64| {
            let flag = format!("{}={value}", c.flag);
            let args: Vec<&str> = c.args.iter().copied().chain([flag.as_str()]).collect();
            strahl(&args)
        };
        for good in [c.lo, c.hi] {
            let out = run(good as i64);
            // Accepted: the later failure, which is not about the flag.
            assert_eq!(out.status.code(), Some(c.status), "{} {good}", c.flag);
            assert!(!stderr(&out).contains(c.flag), "{}", stderr(&out));
        }
        for bad in [c.lo as i64 - 1, c.hi as i64 + 1] {
            let out = run(bad);
            let e = stderr(&out);
            let status = if c.args[0] == "thumbnails" { 101 } else { 1 };
            assert_eq!(out.status.code(), Some(status), "{} {bad}: {e}", c.flag);
            assert!(e.starts_with("error: ") && e.contains(c.flag), "{e}");
            assert!(e.contains(&format!("{}..={}", c.lo, c.hi)), "{e}");
        }
    }
}

#[test]
fn names_come_from_the_library_tables_and_keep_their_aliases() {
    let render = ["render", "scenes/example.toml", "-o", "never.png"];
    for (flag, names) in [
        ("--sampler", &strahl::film::SamplerKind::NAMES[..]),
        ("--filter", &strahl::film::FilterKind::NAMES[..]),
        ("--progress", &strahl::progress::ProgressMode::NAMES[..]),
        ("--view", strahl::model::View::NAMES),
    ] {
        let out = strahl(&[&render[..], &[&format!("{flag}=nonesuch")]].concat());
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{e}");
        assert!(e.starts_with("error: ") && e.contains(flag), "{e}");
        for name in names {
            assert!(e.contains(name), "{flag}: {name} not listed in {e}");
        }
    }
    // `View::from_name` takes `default` too, though `--help` lists only the names.
    let dir = fresh_dir("cli-tools", "alias");
    let scene = dir.join("torus.toml");
    common::strahl_ok(&[
        "scene",
        "assets/torus.obj",
        "--view",
        "default",
        "-o",
        s(&scene),
    ]);
    assert!(scene.exists());
}

#[test]
fn usage_errors_keep_each_subcommands_error_status() {
    // diff: 1 means "over --max-rmse", so its errors, usage errors too, are 2.
    for args in [
        &["diff", "a.png", "b.png", "--threshold=-1"][..],
        &["diff", "a.png", "b.png", "--max-rmse=nan"],
        &["diff", "--no-such-flag"],
    ] {
        let out = strahl(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    }
    let out = strahl(&["diff", "a.png", "b.png", "--threshold=-1"]);
    assert!(stderr(&out).contains("--threshold"), "{}", stderr(&out));
    // thumbnails: 1 to 100 count failed models, so its errors are 101.
    let out = strahl(&["thumbnails", "m.obj", "-o", "never", "--no-such-flag"]);
    assert_eq!(out.status.code(), Some(101), "{}", stderr(&out));
    // Everything else: 1; help and version 0.
    for args in [
        &["render", "x.toml", "-o", "x.png", "--radius=0"][..],
        &["render", "x.toml", "-o", "x.png", "--sigma=-1"],
        &["bench", "x.toml", "--traversal-cost=0"],
        &["bench", "x.toml", "--bvh", "none"],
    ] {
        let out = strahl(args);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {e}");
        let flag = args.iter().find(|a| a.starts_with("--")).unwrap();
        let flag = flag.split('=').next().unwrap();
        assert!(e.contains(flag), "{e}");
    }
    for args in [
        &["--version"][..],
        &["render", "--help"],
        &["man", "--help"],
    ] {
        assert_eq!(strahl(args).status.code(), Some(0), "{args:?}");
    }
}

/// `BenchResult::json` as it was written by hand before serde, the reference for the
/// keys, their order and their values.
fn json_before_serde(r: &strahl::bench::BenchResult) -> String {
    let q = |s: &str| serde_json::to_string(s).unwrap();
    format!(
        "{{\"scene\":{},\"backend\":\"{}\",\"adapter\":{},\"width\":{},\"height\":{},\"spp\":{},\"parse_s\":{:.6},\"build_s\":{:.6},\"pipeline_s\":{:.6},\"upload_s\":{:.6},\"first_frame_s\":{:.6},\"frame_s\":{:.6},\"rays_primary\":{},\"rays_shadow\":{},\"rays_secondary\":{},\"mrays_per_s\":{:.3},\"sah_cost\":{:.3},\"nodes\":{},\"leaf_histogram\":{:?},\"triangles\":{},\"bytes_per_triangle\":{:.1},\"peak_host_mib\":{:.1},\"shaders\":{},\"packets\":{},\"paired_speedup\":{}}}",
        q(&r.scene),
        r.backend.name(),
        q(&r.adapter),
        r.resolution.0,
        r.resolution.1,
        r.spp,
        r.parse_s,
        r.build_s,
        r.pipeline_s,
        r.upload_s,
        r.first_frame_s,
        r.frame_s,
        r.rays.primary,
        r.rays.shadow,
        r.rays.secondary,
        r.mrays_per_s,
        r.sah_cost,
        r.nodes,
        r.leaf_histogram,
        r.triangles,
        r.bytes_per_triangle,
        r.peak_host_mib,
        r.shaders.as_deref().map_or("null".into(), q),
        r.packets,
        r.paired_speedup
            .map_or("null".into(), |x| format!("{x:.4}"))
    )
}

/// The keys of a one-line JSON object in the order they are written.
fn keys_in_order(line: &str) -> Vec<String> {
    let mut keys = Vec::new();
    let mut de = serde_json::Deserializer::from_str(line);
    struct Keys<'a>(&'a mut Vec<String>);
    impl<'de> serde::de::Visitor<'de> for Keys<'_> {
        type Value = ();
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("an object")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
            while let Some((k, _)) = map.next_entry::<String, serde::de::IgnoredAny>()? {
                self.0.push(k);
            }
            Ok(())
        }
    }
    serde::Deserializer::deserialize_map(&mut de, Keys(&mut keys)).unwrap();
    keys
}

#[test]
fn bench_json_keys_and_values_are_unchanged() {
    use strahl::bench::{BenchBackend, BenchResult};
    let row = BenchResult {
        scene: "scenes/a \"quoted\" \\ name.toml".into(),
        backend: BenchBackend::Gpu,
        adapter: "llvmpipe (LLVM 15.0.6, 256 bits)".into(),
        resolution: (640, 480),
        spp: 16,
        parse_s: 0.012_345_678,
        build_s: 1.5,
        pipeline_s: 0.000_000_4,
        upload_s: 12.345_678_9,
        first_frame_s: 3.0,
        frame_s: 0.333_333_333,
        rays: strahl::cpu::DispatchCounts {
            primary: 307_200,
            shadow: 1_234_567,
            secondary: 0,
        },
        mrays_per_s: 4.567_89,
        sah_cost: 23.456_78,
        nodes: 1021,
        leaf_histogram: vec![0, 12, 400, 99],
        triangles: 5000,
        bytes_per_triangle: 71.25,
        peak_host_mib: 1234.56,
        shaders: Some("my shaders".into()),
        packets: true,
        paired_speedup: Some(1.234_56),
    };
    let other = BenchResult {
        backend: BenchBackend::Cpu,
        shaders: None,
        packets: false,
        paired_speedup: None,
        ..row.clone()
    };
    for r in [row, other] {
        let now = r.json();
        let before = json_before_serde(&r);
        assert!(!now.contains('\n'), "one line: {now}");
        assert_eq!(keys_in_order(&now), keys_in_order(&before));
        assert_eq!(keys_in_order(&now).len(), 25);
        let now: serde_json::Value = serde_json::from_str(&now).unwrap();
        let before: serde_json::Value = serde_json::from_str(&before).unwrap();
        for (key, b) in before.as_object().unwrap() {
            let n = &now[key];
            match (b.as_f64(), n.as_f64()) {
                (Some(x), Some(y)) if !b.is_u64() => {
                    assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{key}: {x} {y}")
                }
                _ => assert_eq!(n, b, "{key}"),
            }
        }
    }
}
