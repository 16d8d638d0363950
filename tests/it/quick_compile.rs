//! `strahl render` asks llvmpipe for quick compiles (`GALLIVM_PERF=nopt`) on small jobs
//! only, leaves a user's `GALLIVM_PERF` alone, and the unoptimised shaders render the
//! same image as the optimised ones.

use super::common;
use std::process::Command;

/// Render `scenes/example.toml` on the GPU with `args`; `perf` is the test's
/// `GALLIVM_PERF` (`None`: unset). Returns the summary line and the image.
fn render(name: &str, args: &[&str], perf: Option<&str>) -> (String, strahl::image::Image) {
    let out = common::output_dir().join(format!("quick-compile-{name}.png"));
    let mut command = Command::new(env!("CARGO_BIN_EXE_strahl"));
    command
        .args(["render", "scenes/example.toml", "--backend", "gpu", "-o"])
        .arg(&out)
        .args(args)
        .current_dir(common::root());
    match perf {
        Some(v) => command.env("GALLIVM_PERF", v),
        None => command.env_remove("GALLIVM_PERF"),
    };
    let output = command.output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{name}: {stderr}");
    let line = String::from_utf8_lossy(&output.stdout).into_owned();
    (line, common::load_png(&out))
}

#[test]
fn small_renders_on_llvmpipe_compile_quickly_and_render_the_same_image() {
    let Some(ctx) = common::gpu() else {
        return;
    };
    let llvmpipe = ctx.info.name.starts_with("llvmpipe");
    let small = ["--width", "160", "--height", "120"];
    let (quick_line, quick) = render("small", &small, None);
    assert_eq!(
        quick_line.contains("unoptimised shaders (GALLIVM_PERF=nopt)"),
        llvmpipe,
        "{quick_line}"
    );
    // A user's setting, even an empty one, is left as it is.
    let (full_line, full) = render("small-optimised", &small, Some(""));
    assert!(!full_line.contains("unoptimised"), "{full_line}");
    assert_eq!(quick.pixels, full.pixels, "the images differ");
    // 640x480 at 2 spp under two lights: 1.8 M expected rays, over the quick compile's
    // bound (the image itself is not compared).
    let (large_line, _) = render("large", &["--spp", "2"], None);
    assert!(!large_line.contains("unoptimised"), "{large_line}");
}
