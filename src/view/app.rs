//! The viewer's event loop: the window's events and the script's steps become camera
//! and settings changes; each turn of the loop reloads a changed scene, restarts the
//! refinement after a change, adds one sample pass and presents it.

use super::camera::ViewCamera;
use super::display::Display;
use super::input::{self, Action, Drag, Input, Step};
use super::refine::{Refiner, Settings, Tracer};
use super::watch::{self, Watcher};
use super::{ViewArgs, ViewBackend};
use crate::gpu::GpuContext;
use crate::scene::Scene;
use std::collections::VecDeque;
use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::{Window, WindowId};

/// How long after the last camera input the film stays at reduced resolution.
const SETTLE: Duration = Duration::from_millis(200);
/// How long the watcher waits for a burst of file events to end before reloading.
const RELOAD_DELAY: Duration = Duration::from_millis(150);
/// How often an idle viewer looks at the watcher.
const IDLE_POLL: Duration = Duration::from_millis(100);
/// Pixels of wheel movement that count as one line (touchpads report pixels).
const PIXELS_PER_LINE: f64 = 40.0;

/// The window and what draws into it, once the event loop has started.
struct Live {
    window: Arc<Window>,
    ctx: &'static GpuContext,
    display: Display,
    refiner: Refiner,
}

/// The viewer's state.
pub struct App {
    args: ViewArgs,
    scene: Option<Scene>,
    live: Option<Live>,
    scene_camera: ViewCamera,
    camera: ViewCamera,
    settings: Settings,
    script: VecDeque<Step>,
    sleep_until: Option<Instant>,
    mouse: input::Mouse,
    /// The refinement must start again (camera, settings, size or scene changed).
    dirty: bool,
    /// The scale of the run in progress (1: full resolution).
    scale: u32,
    moving_until: Option<Instant>,
    watcher: Option<Watcher>,
    reload_at: Option<Instant>,
    /// The last reload's error, shown in the title until a reload works.
    error: Option<String>,
    title: String,
    /// Reloads tried so far, and the count a `wait-reload` step started at.
    reloads: u32,
    wait_reload_from: Option<u32>,
    outcome: anyhow::Result<()>,
}

/// Samples per pixel the viewer refines to.
fn spp_target(args: &ViewArgs, scene: &Scene) -> u32 {
    args.exit_after_spp
        .or(args.spp_max)
        .unwrap_or(scene.sampling.spp.max(64))
}

/// The viewer's camera for a scene: orbiting the file's look-at point about its up.
fn view_camera(path: &std::path::Path, scene: &Scene) -> ViewCamera {
    let (distance, up) = watch::file_camera(path).unwrap_or((1.0, None));
    ViewCamera::from_scene(&scene.camera, distance, up)
}

impl App {
    /// A viewer of a loaded scene that replays `script`.
    pub fn new(args: ViewArgs, scene: Scene, script: Vec<Step>) -> Self {
        let camera = view_camera(&args.scene, &scene);
        let settings = Settings::of(&scene, spp_target(&args, &scene));
        Self {
            args,
            scene: Some(scene),
            live: None,
            scene_camera: camera.clone(),
            camera,
            settings,
            script: script.into(),
            sleep_until: None,
            mouse: input::Mouse::default(),
            dirty: true,
            scale: 1,
            moving_until: None,
            watcher: None,
            reload_at: None,
            error: None,
            title: String::new(),
            reloads: 0,
            wait_reload_from: None,
            outcome: Ok(()),
        }
    }

    /// What the event loop ended with.
    pub fn finish(self) -> anyhow::Result<()> {
        self.outcome
    }

    fn fail(&mut self, el: &ActiveEventLoop, e: anyhow::Error) {
        self.outcome = Err(e);
        el.exit();
    }

    /// Open the window, its surface, the adapter that can show it and the scene on it.
    fn start(&mut self, el: &ActiveEventLoop) -> anyhow::Result<()> {
        let scene = self.scene.take().expect("started once");
        let width = self.args.width.unwrap_or(scene.image.width);
        let height = self.args.height.unwrap_or(scene.image.height);
        let (window, ctx, surface) = super::window::open(el, width, height)?;
        let size = window.inner_size();
        let display = Display::new(ctx, surface, size.width, size.height)?;
        let tracer = match self.args.backend {
            ViewBackend::Cpu => Tracer::Cpu,
            _ => Tracer::Gpu(ctx),
        };
        self.watch(Some(&scene));
        let refiner = Refiner::new(tracer, scene)?;
        self.live = Some(Live {
            window,
            ctx,
            display,
            refiner,
        });
        Ok(())
    }

    /// (Re)start watching the scene's files.
    fn watch(&mut self, scene: Option<&Scene>) {
        let files = watch::scene_files(&self.args.scene, scene);
        match Watcher::new(&files) {
            Ok(w) => self.watcher = Some(w),
            Err(e) => eprintln!("warning: cannot watch the scene's files: {e}"),
        }
    }

    /// Load the scene again; on an error keep the last good image and report it.
    fn reload(&mut self) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        self.reloads += 1;
        let loaded = Scene::load(&self.args.scene);
        let result = loaded.and_then(|scene| {
            let camera_changed = scene.camera != live.refiner.scene().camera;
            live.refiner.replace_scene(scene)?;
            Ok(camera_changed)
        });
        match result {
            Ok(camera_changed) => {
                let scene = live.refiner.scene().clone();
                if camera_changed {
                    self.scene_camera = view_camera(&self.args.scene, &scene);
                    self.camera = self.scene_camera.clone();
                }
                let shown = self.settings.shown;
                self.settings = Settings::of(&scene, spp_target(&self.args, &scene));
                self.settings.shown = shown;
                self.error = None;
                self.dirty = true;
                eprintln!("reloaded {}", self.args.scene.display());
                self.watch(Some(&scene));
            }
            Err(e) => {
                eprintln!("error: {e}");
                self.error = Some(e.to_string());
            }
        }
    }

    /// Apply one input event (`scripted`: from a script, so no reduced-resolution
    /// frames while "moving").
    fn apply(&mut self, el: &ActiveEventLoop, input: Input, scripted: bool) {
        let (w, h) = self.live.as_ref().map_or((1, 1), |l| l.display.size());
        let mut moved = true;
        match input {
            Input::Drag(Drag::Orbit, dx, dy) => self.camera.orbit(dx, dy, w, h),
            Input::Drag(Drag::Pan, dx, dy) => self.camera.pan(dx, dy, h),
            Input::Wheel(lines) => self.camera.dolly(lines),
            Input::Key(action) => {
                moved = false;
                self.key(el, action);
            }
        }
        if moved {
            self.dirty = true;
            if !scripted {
                self.moving_until = Some(Instant::now() + SETTLE);
            }
        }
    }

    fn key(&mut self, el: &ActiveEventLoop, action: Action) {
        let s = &mut self.settings;
        match action {
            Action::Fly(r, u, f) => self.camera.fly(r as f32, u as f32, f as f32),
            Action::Reset => self.camera = self.scene_camera.clone(),
            Action::Fov(steps) => self.camera.zoom_fov(steps as f32),
            Action::PrintCamera => {
                print!("{}", self.camera.toml_block());
                let _ = std::io::stdout().flush();
                return;
            }
            Action::Help => {
                print!("{}", input::key_list());
                let _ = std::io::stdout().flush();
                return;
            }
            Action::Sampler => s.next_sampler(),
            Action::Filter => s.next_filter(),
            Action::Radius => s.next_radius(),
            Action::MaxDepth => s.next_max_depth(),
            Action::Aov => s.shown = s.shown.next(),
            Action::Save => {
                let path = self.save_path();
                self.save(&path);
                return;
            }
            Action::Quit => {
                el.exit();
                return;
            }
        }
        self.dirty = true;
    }

    fn save_path(&self) -> PathBuf {
        self.args
            .save
            .clone()
            .unwrap_or_else(|| self.args.scene.with_extension("view.png"))
    }

    fn save(&mut self, path: &std::path::Path) {
        let Some(live) = &self.live else { return };
        match live.refiner.save(path) {
            Ok(()) => eprintln!("saved {}", path.display()),
            Err(e) => eprintln!("error: {e}"),
        }
    }

    /// Run the script's steps until one has to wait.
    fn run_script(&mut self, el: &ActiveEventLoop) -> anyhow::Result<()> {
        loop {
            if let Some(t) = self.sleep_until {
                if Instant::now() < t {
                    return Ok(());
                }
                self.sleep_until = None;
            }
            let Some(step) = self.script.front().cloned() else {
                return Ok(());
            };
            match step {
                Step::Input(i) => self.apply(el, i, true),
                Step::WaitSpp(n) => {
                    if !self.settled(n) {
                        return Ok(());
                    }
                }
                Step::WaitReload => {
                    let from = *self.wait_reload_from.get_or_insert(self.reloads);
                    if self.reloads == from {
                        return Ok(());
                    }
                    self.wait_reload_from = None;
                }
                Step::Sleep(s) => {
                    self.sleep_until = Some(Instant::now() + Duration::from_secs_f32(s))
                }
                Step::Screenshot(path) => {
                    let live = self.live.as_ref().expect("running");
                    live.display.screenshot(live.ctx, &path)?;
                }
                Step::Save(path) => self.save(&path),
            }
            self.script.pop_front();
        }
    }

    /// Whether the full-resolution image has `n` samples per pixel (or all it gets).
    fn settled(&self, n: u32) -> bool {
        let Some(live) = &self.live else { return false };
        !self.dirty
            && self.scale == 1
            && live
                .refiner
                .progress()
                .is_some_and(|(done, target, _, _)| done >= n.min(target))
    }

    /// One turn of the loop: reload, script, restart, one pass, present, title.
    fn turn(&mut self, el: &ActiveEventLoop) -> anyhow::Result<()> {
        if self.watcher.as_ref().is_some_and(Watcher::changed) {
            self.reload_at = Some(Instant::now() + RELOAD_DELAY);
        }
        if self.reload_at.is_some_and(|t| Instant::now() >= t) {
            self.reload_at = None;
            self.reload();
        }
        self.run_script(el)?;
        let moving = self.moving_until.is_some_and(|t| Instant::now() < t);
        if !moving && self.scale != 1 {
            self.dirty = true;
        }
        let live = self.live.as_mut().expect("running");
        let (w, h) = live.display.size();
        if self.dirty {
            self.scale = if moving {
                live.refiner.moving_scale(w, h)
            } else {
                1
            };
            let camera = self.camera.to_camera();
            let spp = if moving {
                1
            } else {
                self.settings.sampling.spp
            };
            if let Err(e) = live
                .refiner
                .restart(&camera, &self.settings, w, h, self.scale, spp)
            {
                fallback(live, &self.args, e)?;
                live.refiner
                    .restart(&camera, &self.settings, w, h, self.scale, spp)?;
            }
            self.dirty = false;
        }
        if !live.refiner.done() {
            if let Err(e) = live.refiner.pass() {
                fallback(live, &self.args, e)?;
                self.dirty = true;
                return Ok(());
            }
            if let Some((iw, ih, rgba)) = live.refiner.rgba(self.settings.shown) {
                live.display.upload(live.ctx, iw, ih, &rgba);
            }
            live.display.present(live.ctx);
        }
        self.update_title();
        if let Some(n) = self.args.exit_after_spp {
            if self.script.is_empty() && self.settled(n) {
                let live = self.live.as_ref().expect("running");
                if let Some(path) = &self.args.screenshot {
                    live.display.screenshot(live.ctx, path)?;
                    eprintln!("screenshot {} ({n} spp)", path.display());
                }
                el.exit();
            }
        }
        Ok(())
    }

    fn update_title(&mut self) {
        let Some(live) = &self.live else { return };
        let name = self
            .args
            .scene
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let (done, target, w, h) = live.refiner.progress().unwrap_or_default();
        let backend = match self.args.backend {
            ViewBackend::Cpu => "cpu",
            _ if live.refiner.device_name().starts_with("CPU") => "cpu (fallback)",
            _ => "gpu",
        };
        let mut title = format!(
            "strahl view: {name} | {done}/{target} spp {w}x{h} | {:.1} Mrays/s | {} | {backend} | {}",
            live.refiner.mrays_per_second(),
            live.refiner.device_name(),
            self.settings.line()
        );
        if let Some(e) = &self.error {
            title += &format!(" | error: {}", e.lines().next().unwrap_or(""));
        }
        if title != self.title {
            live.window.set_title(&title);
            self.title = title;
        }
    }

    fn busy(&self) -> bool {
        !self.script.is_empty()
            || self.dirty
            || self.moving_until.is_some_and(|t| Instant::now() < t)
            || self.live.as_ref().is_some_and(|l| !l.refiner.done())
    }
}

/// With `--backend auto`, go on on the CPU after a GPU error (with a warning).
fn fallback(live: &mut Live, args: &ViewArgs, e: crate::Error) -> anyhow::Result<()> {
    match (&e, args.backend) {
        (crate::Error::Gpu(_), ViewBackend::Auto) if !live.refiner.on_cpu() => {
            eprintln!("warning: {e}; tracing on the CPU");
            live.refiner.use_cpu();
            Ok(())
        }
        _ => Err(e.into()),
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.live.is_none() && self.scene.is_some() {
            if let Err(e) = self.start(el) {
                self.fail(el, e);
            }
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Resized(size) => {
                if let Some(live) = self.live.as_mut() {
                    if live.display.size() != (size.width.max(1), size.height.max(1)) {
                        live.display.resize(live.ctx, size.width, size.height);
                        self.dirty = true;
                    }
                }
            }
            WindowEvent::RedrawRequested => {
                if let Some(live) = self.live.as_mut() {
                    live.display.present(live.ctx);
                }
            }
            WindowEvent::ModifiersChanged(m) => {
                self.mouse.shift = m.state().shift_key();
                self.mouse.ctrl = m.state().control_key();
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                let Some(name) = input::key_name(&event.logical_key, self.mouse.ctrl) else {
                    return;
                };
                if let Some(action) = input::action(&name) {
                    self.apply(el, Input::Key(action), false);
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                self.mouse.button(button, state == ElementState::Pressed);
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some(drag) = self.mouse.moved(position.x, position.y) {
                    self.apply(el, drag, false);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / PIXELS_PER_LINE,
                };
                self.apply(el, Input::Wheel(lines as f32), false);
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, el: &ActiveEventLoop) {
        if self.live.is_none() || self.outcome.is_err() {
            return;
        }
        if let Err(e) = self.turn(el) {
            self.fail(el, e);
            return;
        }
        if self.busy() {
            el.set_control_flow(ControlFlow::Poll);
        } else {
            el.set_control_flow(ControlFlow::WaitUntil(Instant::now() + IDLE_POLL));
        }
    }
}
