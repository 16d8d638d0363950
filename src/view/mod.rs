//! `strahl view`: a window (winit) that shows a scene refining progressively, through
//! the same trace and reconstruction stages as `strahl render`, on a wgpu surface of the
//! device that traces. The mouse and keys move the camera and change the settings; the
//! scene's files are watched and reloaded on save. Only this module needs a display.

pub mod app;
pub mod camera;
pub mod display;
pub mod input;
pub mod refine;
pub mod watch;
pub mod window;

use std::path::PathBuf;

/// Where `strahl view` traces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewBackend {
    /// The GPU that shows the window; the CPU (with a warning) when it fails.
    Auto,
    /// The GPU only.
    Gpu,
    /// The CPU twin (the window still needs a GPU adapter, lavapipe will do, to show it).
    Cpu,
}

/// `strahl view`'s flags.
#[derive(clap::Args, Debug, Clone)]
#[command(after_help = help_text())]
pub struct ViewArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Where to trace.
    #[arg(long, value_enum, default_value_t = ViewBackend::Auto)]
    pub backend: ViewBackend,
    /// Window width in physical pixels (default: the scene's image width).
    #[arg(long)]
    pub width: Option<u32>,
    /// Window height in physical pixels (default: the scene's image height).
    #[arg(long)]
    pub height: Option<u32>,
    /// Samples per pixel that refinement stops at (default: the scene's spp, at least 64).
    #[arg(long, value_name = "N")]
    pub spp_max: Option<u32>,
    /// Scripted mode: refine to N samples per pixel (the sample pattern of `strahl
    /// render --spp N`), write --screenshot once the script is done and the image has
    /// them, and exit with status 0.
    #[arg(long, value_name = "N")]
    pub exit_after_spp: Option<u32>,
    /// With --exit-after-spp: the PNG file to write what the window shows to.
    #[arg(long, value_name = "FILE")]
    pub screenshot: Option<PathBuf>,
    /// Replay the input events of this file (format below).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Where `ctrl+s` saves the film (.png, .exr or .hdr; default: SCENE.view.png,
    /// beside the scene file).
    #[arg(long, value_name = "FILE")]
    pub save: Option<PathBuf>,
}

/// The text after `strahl view --help`'s flags: the controls and the script format.
fn help_text() -> String {
    format!(
        "{}\nScripts (--script FILE): {}",
        input::key_list(),
        input::SCRIPT_FORMAT
    )
}

/// Whether a display exists to open a window on (X11 or Wayland).
pub fn has_display() -> bool {
    if cfg!(any(target_os = "windows", target_os = "macos")) {
        return true;
    }
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// Run `strahl view`: check the flags and the scene, open the window and show the scene
/// until the window closes (or, in scripted mode, until the image is done).
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    let arg = |flag: &str, message: String| crate::Error::Argument {
        flag: flag.into(),
        message,
    };
    for (flag, value) in [("--width", args.width), ("--height", args.height)] {
        if let Some(v) = value {
            if v == 0 || v > 16384 {
                return Err(arg(flag, format!("must be from 1 to 16384 (got {v})")).into());
            }
        }
    }
    for (flag, value) in [
        ("--spp-max", args.spp_max),
        ("--exit-after-spp", args.exit_after_spp),
    ] {
        if let Some(v) = value {
            crate::scene::check_spp(v as i64).map_err(|m| arg(flag, m))?;
        }
    }
    if let Some(path) = &args.screenshot {
        if args.exit_after_spp.is_none() {
            return Err(arg("--screenshot", "needs --exit-after-spp N".into()).into());
        }
        if !path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"))
        {
            return Err(arg(
                "--screenshot",
                format!("`{}` must be a .png file", path.display()),
            )
            .into());
        }
    }
    if let Some(path) = &args.save {
        crate::output::Format::from_path(path)?;
    }
    let script = match &args.script {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| anyhow::anyhow!("cannot read the script {}: {e}", path.display()))?;
            input::parse_script(&text, path).map_err(anyhow::Error::msg)?
        }
        None => Vec::new(),
    };
    if !has_display() {
        anyhow::bail!(
            "strahl view needs a display, but neither DISPLAY nor WAYLAND_DISPLAY is set (`strahl render` needs none)"
        );
    }
    let scene = crate::scene::Scene::load(&args.scene)?;
    let event_loop = winit::event_loop::EventLoop::new()
        .map_err(|e| anyhow::anyhow!("cannot open the display: {e}"))?;
    let mut app = app::App::new(args, scene, script);
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow::anyhow!("the window's event loop failed: {e}"))?;
    app.finish()
}
