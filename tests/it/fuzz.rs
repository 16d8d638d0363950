//! Hostile input, in a bounded fuzz run that is part of `cargo test`: thousands of
//! seeded mutations of real scene files and OBJ/MTL files must load with a clear error
//! or succeed (and then build and render) — never panic, never hang. Inputs that once
//! broke strahl (found by `cargo fuzz`, see fuzz/) are kept in tests/data/fuzz/ and
//! replayed here.

use crate::common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};
use strahl::buffers::{AccelOptions, SceneBuffers};
use strahl::render::Backend;
use strahl::scene::Scene;
use strahl::tile::RenderOptions;

/// Abort the whole test binary if a case hangs.
fn watchdog(limit: Duration) -> std::sync::mpsc::Sender<()> {
    let (tx, rx) = std::sync::mpsc::channel::<()>();
    std::thread::spawn(move || {
        // A dropped sender (a failed test) is not a hang; only a timeout is.
        if let Err(std::sync::mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(limit) {
            eprintln!("fuzz: a case ran longer than {limit:?}: hang");
            std::process::exit(3);
        }
    });
    tx
}

struct Rng(u32);
impl Rng {
    fn next(&mut self) -> u32 {
        self.0 = strahl::rng::pcg_hash(self.0 ^ 0x9e37_79b9);
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() as usize) % n.max(1)
    }
}

const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e39",
    "-1e39",
    "4294967296",
    "99999999999999999999",
    "\"",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\n",
    "[[objects]]\n",
    "type = \"mesh\"\n",
    "type = \"instance\"\n",
    "[image]\n",
    "width = 0\n",
    "f 0 0 0\n",
    "f -1 -2 -3\n",
    "f 1 2\n",
    "f 1/1/1 2//2 3/3/\n",
    "v nan 1 2\n",
    "vt 1e39 0\n",
    "vn 0 0 0\n",
    "usemtl nothing\n",
    "mtllib missing.mtl\n",
    "f 999999999 1 2\n",
    "map_Kd \n",
    "d -5\n",
    "Ni 0\n",
    "\u{0}",
    "é",
];

/// One random mutation of `text`.
fn mutate(rng: &mut Rng, text: &[u8]) -> Vec<u8> {
    let mut t = text.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(t.len() + 1);
        match rng.below(6) {
            0 if !t.is_empty() => {
                let i = rng.below(t.len());
                t[i] ^= 1 << rng.below(8);
            }
            1 if !t.is_empty() => {
                let end = (at + 1 + rng.below(40)).min(t.len());
                t.drain(at.min(end)..end);
            }
            2 => {
                let tok = TOKENS[rng.below(TOKENS.len())].as_bytes();
                t.splice(at..at, tok.iter().copied());
            }
            3 if !t.is_empty() => {
                let start = rng.below(t.len());
                let end = (start + 1 + rng.below(200)).min(t.len());
                let piece = t[start..end].to_vec();
                t.splice(at..at, piece);
            }
            4 => {
                // Replace a number with an extreme one.
                if let Some(i) = t.iter().skip(at).position(|c| c.is_ascii_digit()) {
                    let i = at + i;
                    let tok = ["-0.0", "1e30", "-7", "65536", "1e-45", "3.4e38"][rng.below(6)];
                    t.splice(i..i + 1, tok.bytes());
                }
            }
            _ => t.truncate(at),
        }
    }
    t
}

/// Load, build and render (tiny, on the CPU) whatever parses.
fn exercise_scene(text: &str, path: &Path) {
    if let Ok(mut scene) = Scene::from_toml(text, path) {
        if let Ok(buffers) = SceneBuffers::build(&scene, &AccelOptions::default()) {
            drop(buffers);
            scene.image.width = scene.image.width.min(8);
            scene.image.height = scene.image.height.min(6);
            scene.sampling.spp = scene.sampling.spp.min(2);
            let _ = strahl::render::render_scene(
                &scene,
                &AccelOptions::default(),
                Backend::Cpu(strahl::cpu::Traversal::Bvh),
                &RenderOptions::default(),
            );
        }
    }
}

fn seeds(dir: &str, ext: &str) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(common::root().join(dir)).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == ext) {
            out.push((p.display().to_string(), std::fs::read(&p).unwrap()));
        }
    }
    out.sort();
    out
}

fn run_cases(name: &str, cases: usize, seeds: &[(String, Vec<u8>)], mut case: impl FnMut(&[u8])) {
    let done = watchdog(Duration::from_secs(240));
    let mut rng = Rng(0x5eed_0000 ^ name.len() as u32);
    let start = Instant::now();
    for k in 0..cases {
        let (seed_name, seed) = &seeds[k % seeds.len()];
        let input = mutate(&mut rng, seed);
        let t = Instant::now();
        if catch_unwind(AssertUnwindSafe(|| case(&input))).is_err() {
            let dump = common::output_dir().join(format!("fuzz-{name}-{k}.bin"));
            std::fs::write(&dump, &input).unwrap();
            panic!(
                "{name} case {k} (from {seed_name}) panicked; input saved to {}",
                dump.display()
            );
        }
        if t.elapsed() > Duration::from_secs(1) {
            eprintln!("{name} case {k} (from {seed_name}) took {:?}", t.elapsed());
        }
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "{name} case {k} took {:?}",
            t.elapsed()
        );
    }
    let _ = done.send(());
    eprintln!(
        "{name}: {cases} cases in {:.1} s",
        start.elapsed().as_secs_f64()
    );
}

#[test]
fn mutated_scene_files_never_panic() {
    let mut corpus = seeds("scenes", "toml");
    corpus.extend(seeds("tests/data", "toml"));
    let path = common::root().join("tests/data/fuzz-scene.toml");
    run_cases("scene", 3000, &corpus, |input| {
        exercise_scene(&String::from_utf8_lossy(input), &path);
    });
}

#[test]
fn mutated_obj_and_mtl_files_never_panic() {
    let mut corpus = seeds("assets", "obj");
    corpus.extend(seeds("tests/data", "obj"));
    corpus.extend(seeds("tests/data", "mtl"));
    let dir = common::output_dir().join("fuzz-obj");
    std::fs::create_dir_all(&dir).unwrap();
    // Keep the big meshes' cases small: take their first 4 KiB.
    for (_, bytes) in corpus.iter_mut() {
        bytes.truncate(4096);
    }
    let obj = dir.join("mesh.obj");
    let mtl = dir.join("cube.mtl");
    std::fs::write(
        dir.join("tr.mtl"),
        std::fs::read(common::root().join("tests/data/tr.mtl")).unwrap(),
    )
    .unwrap();
    let scene = format!(
        "[camera]\nposition = [0.0, 0.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[[lights]]\ntype = \"point\"\nposition = [1.0, 2.0, 3.0]\n[[objects]]\ntype = \"mesh\"\nfile = \"{}\"\n",
        obj.display()
    );
    let scene_path = dir.join("scene.toml");
    let mut k = 0u32;
    run_cases("obj", 3000, &corpus, |input| {
        k += 1;
        // Alternate: the input as the OBJ (its mtllib is cube.mtl), or as cube.mtl of the cube.
        if k % 3 == 0 {
            std::fs::write(&mtl, input).unwrap();
            std::fs::write(
                &obj,
                std::fs::read(common::root().join("tests/data/cube.obj")).unwrap(),
            )
            .unwrap();
        } else {
            std::fs::write(&obj, input).unwrap();
            std::fs::write(
                &mtl,
                std::fs::read(common::root().join("tests/data/cube.mtl")).unwrap(),
            )
            .unwrap();
        }
        let _ = strahl::scene::obj::load(&obj);
        exercise_scene(&scene, &scene_path);
    });
}

/// Inputs that once broke strahl, kept as regression tests (tests/data/fuzz/).
#[test]
fn past_fuzz_findings_load_cleanly() {
    let dir = common::root().join("tests/data/fuzz");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        checked += 1;
        let result = catch_unwind(AssertUnwindSafe(|| {
            if name.ends_with(".toml") {
                exercise_scene(&String::from_utf8_lossy(&bytes), &path);
            } else if name.ends_with(".obj") {
                // Their .mtl files come along through `mtllib`.
                let _ = strahl::scene::obj::load(&path);
            }
        }));
        assert!(result.is_ok(), "{name} panics again");
    }
    assert!(checked > 0, "no regression inputs in {}", dir.display());
}
