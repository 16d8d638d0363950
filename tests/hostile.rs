//! Hostile input at scale (issue 14): huge scene files, files that are not regular
//! files, reads past the documented limits, huge images, and the smaller cases.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use strahl::scene::Scene;

/// A fresh folder for one case.
fn case_dir(name: &str) -> PathBuf {
    let dir = common::output_dir().join("hostile").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run strahl with `args` in `dir`.
fn strahl(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// The one `error:` line of a failed run with exit code 1, no panic.
fn one_error(name: &str, output: &Output) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{name}: stderr:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{name}: want one error line:\n{stderr}");
    errors[0].to_string()
}

/// A scene of `n` spheres, object `i` (0-based) starting on line `5 + 5 i`.
fn spheres(n: usize) -> String {
    let mut s = String::from("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n\n");
    for i in 0..n {
        s += &format!("[[objects]]\ntype = \"sphere\"\ncenter = [{i}, 0, 0]\nradius = 0.5\n\n");
    }
    s
}

#[test]
fn errors_in_huge_scenes_name_the_line_and_field() {
    let path = Path::new("big.toml");
    let n = 20_000;
    let good = spheres(n);
    let scene = Scene::from_toml(&good, path).unwrap();
    assert_eq!(scene.objects.len(), n);
    assert_eq!(scene.objects[12_345].line, 5 + 5 * 12_345);
    // A value error in object 15000: its radius line.
    let bad = good.replacen(
        "center = [15000, 0, 0]\nradius = 0.5",
        "center = [15000, 0, 0]\nradius = -1",
        1,
    );
    let e = Scene::from_toml(&bad, path).unwrap_err().to_string();
    let line = 5 + 5 * 15_000 + 3;
    assert!(
        e.contains(&format!("big.toml:{line}")) && e.contains("objects[15000].radius"),
        "{e}"
    );
    // A syntax error there: the same message as the whole file parsed as one.
    let bad = good.replacen(
        "radius = 0.5\n\n[[objects]]\ntype = \"sphere\"\ncenter = [15000",
        "radius = 0.5\n\n[[objects]]\ntype = \"sphere\"\ncenter = [15000,",
        1,
    );
    let e = Scene::from_toml(&bad, path).unwrap_err().to_string();
    assert!(
        e.contains(&format!("big.toml:{}", 5 + 5 * 15_000 + 2)),
        "{e}"
    );
    // An unknown key in object 19999.
    let bad = format!(
        "{good}[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\ncolour = 1\n"
    );
    let e = Scene::from_toml(&bad, path).unwrap_err().to_string();
    assert!(
        e.contains(&format!("big.toml:{}", 5 + 5 * n + 4)) && e.contains("colour"),
        "{e}"
    );
}

#[test]
fn errors_in_later_objects_name_their_own_line() {
    // Before, an error inside the n-th `[[objects]]` table was put at the first one's.
    let path = Path::new("few.toml");
    let last = 5 + 5 * 3;
    let cases = [
        (
            "radius = 0.5\ncolour = 1\n",
            "few.toml:24:",
            "unknown field `colour`",
        ),
        (
            "\n",
            &*format!("few.toml:{last}:1"),
            "missing field `radius`",
        ),
    ];
    for (tail, at, message) in cases {
        let text = format!(
            "{}[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\n{tail}",
            spheres(3)
        );
        let e = Scene::from_toml(&text, path).unwrap_err().to_string();
        assert!(e.contains(at) && e.contains(message), "{e}");
    }
}
