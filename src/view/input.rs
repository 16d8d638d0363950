//! The viewer's input: what keys and drags mean, the key list, and `--script` files of
//! input events that the viewer replays (for CI and screenshots).

use std::path::{Path, PathBuf};

/// What a key press asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Fly by (right, up, forward) steps.
    Fly(i8, i8, i8),
    /// Back to the scene's camera.
    Reset,
    /// Field of view wider (+1) or narrower (-1).
    Fov(i8),
    /// Print the camera as a `[camera]` block on standard output.
    PrintCamera,
    /// Print the key list on standard output.
    Help,
    /// Next sampler.
    Sampler,
    /// Next reconstruction filter.
    Filter,
    /// Next filter radius.
    Radius,
    /// Next `max_depth`.
    MaxDepth,
    /// Show the next of image, depth, normal, albedo.
    Aov,
    /// Save the film (PNG beside the scene, or `--save FILE`).
    Save,
    /// Quit.
    Quit,
}

/// The keys, their names in scripts and what they do: (name, action, description).
pub const KEYS: &[(&str, Action, &str)] = &[
    ("w", Action::Fly(0, 0, 1), "fly forward"),
    ("s", Action::Fly(0, 0, -1), "fly back"),
    ("a", Action::Fly(-1, 0, 0), "fly left"),
    ("d", Action::Fly(1, 0, 0), "fly right"),
    ("e", Action::Fly(0, 1, 0), "fly up"),
    ("q", Action::Fly(0, -1, 0), "fly down"),
    ("home", Action::Reset, "back to the scene's camera"),
    (
        "plus",
        Action::Fov(1),
        "widen the field of view by 5 degrees (also `=`)",
    ),
    (
        "minus",
        Action::Fov(-1),
        "narrow the field of view by 5 degrees",
    ),
    (
        "c",
        Action::PrintCamera,
        "print the camera as a [camera] block",
    ),
    ("p", Action::Sampler, "next sampler"),
    ("f", Action::Filter, "next filter"),
    (
        "r",
        Action::Radius,
        "next filter radius (0.5, 1, 1.5, 2, 3)",
    ),
    ("m", Action::MaxDepth, "next max_depth (0 to 8)"),
    (
        "v",
        Action::Aov,
        "show image, depth, normal, albedo in turn",
    ),
    (
        "ctrl+s",
        Action::Save,
        "save the film (PNG or EXR, see --save)",
    ),
    ("h", Action::Help, "print this key list"),
    ("escape", Action::Quit, "quit (also ctrl+q)"),
];

/// The mouse controls, for the key list.
pub const MOUSE: &[(&str, &str)] = &[
    (
        "left drag",
        "orbit around the look-at point (the width: 180 degrees)",
    ),
    (
        "right/middle drag, shift+left",
        "pan (the look-at point follows the mouse)",
    ),
    ("wheel", "dolly (10% of the distance a line)"),
];

/// The action of a key by its script name (`ctrl+q` also quits, `=` widens).
pub fn action(name: &str) -> Option<Action> {
    let name = name.to_ascii_lowercase();
    match name.as_str() {
        "ctrl+q" => return Some(Action::Quit),
        "=" | "+" => return Some(Action::Fov(1)),
        "-" => return Some(Action::Fov(-1)),
        _ => {}
    }
    KEYS.iter().find(|k| k.0 == name).map(|k| k.1)
}

/// A window's key press by its script name (`ctrl+` in front while Ctrl is held), or
/// `None` for keys without an action.
pub fn key_name(key: &winit::keyboard::Key, ctrl: bool) -> Option<String> {
    use winit::keyboard::{Key, NamedKey};
    let base = match key {
        Key::Named(NamedKey::Escape) => "escape".to_string(),
        Key::Named(NamedKey::Home) => "home".to_string(),
        Key::Character(c) => c.to_lowercase(),
        _ => return None,
    };
    Some(if ctrl { format!("ctrl+{base}") } else { base })
}

/// The key list as `--help` and `H` print it.
pub fn key_list() -> String {
    let mut s = String::from("Controls:\n");
    for (name, what) in MOUSE {
        s += &format!("  {name:<30} {what}\n");
    }
    for (name, _, what) in KEYS {
        s += &format!("  {name:<30} {what}\n");
    }
    s
}

/// A mouse drag's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drag {
    /// Left button: orbit.
    Orbit,
    /// Right or middle button, or shift+left: pan.
    Pan,
}

/// One input event, from the window or a script.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// A key press.
    Key(Action),
    /// A drag by (dx, dy) physical pixels.
    Drag(Drag, f32, f32),
    /// Wheel lines (positive: towards the scene).
    Wheel(f32),
}

/// Mouse buttons held, the cursor's last position and the modifiers.
#[derive(Debug, Default)]
pub struct Mouse {
    left: bool,
    pan_button: bool,
    last: Option<(f64, f64)>,
    /// Shift is held (shift+left pans).
    pub shift: bool,
    /// Ctrl is held (ctrl+s saves, ctrl+q quits).
    pub ctrl: bool,
}

impl Mouse {
    /// A button went down or up.
    pub fn button(&mut self, button: winit::event::MouseButton, down: bool) {
        use winit::event::MouseButton;
        match button {
            MouseButton::Left => self.left = down,
            MouseButton::Right | MouseButton::Middle => self.pan_button = down,
            _ => {}
        }
    }

    /// The cursor moved to (x, y): the drag it makes, if a button is held.
    pub fn moved(&mut self, x: f64, y: f64) -> Option<Input> {
        let last = self.last.replace((x, y))?;
        let (dx, dy) = ((x - last.0) as f32, (y - last.1) as f32);
        let kind = if self.pan_button || (self.left && self.shift) {
            Drag::Pan
        } else if self.left {
            Drag::Orbit
        } else {
            return None;
        };
        (dx != 0.0 || dy != 0.0).then_some(Input::Drag(kind, dx, dy))
    }
}

/// One line of a `--script` file.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Apply an input event.
    Input(Input),
    /// Wait until the film has this many samples per pixel at full resolution (or all
    /// it will get).
    WaitSpp(u32),
    /// Write what the window shows to a PNG file.
    Screenshot(PathBuf),
    /// Save the film to a file (PNG or EXR, the writer of `strahl render`).
    Save(PathBuf),
    /// Wait this many seconds.
    Sleep(f32),
    /// Wait until the watcher has reloaded the scene (or reported its error) once more.
    WaitReload,
}

/// The `--script` format, for the docs and error messages.
pub const SCRIPT_FORMAT: &str = "\
one step a line; `#` starts a comment:
  key NAME            press a key (names as in the key list: w, home, plus, c, ctrl+s, ...)
  drag orbit DX DY    drag with the left button by DX, DY pixels (right, down positive)
  drag pan DX DY      drag with the right button (pan)
  wheel LINES         turn the wheel (positive: towards the scene)
  wait-spp N          wait until the image has N samples per pixel (or all it will get)
  sleep SECONDS       wait
  wait-reload         wait until a change of the scene's files was reloaded (or failed)
  screenshot FILE     write what the window shows (PNG)
  save FILE           save the film (.png or .exr, as `strahl render` writes it)";

/// Parse a script; errors name the file and line.
pub fn parse_script(text: &str, path: &Path) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fail = |m: String| format!("{}:{}: {m}", path.display(), k + 1);
        let words: Vec<&str> = line.split_whitespace().collect();
        let number = |i: usize| -> Result<f32, String> {
            let w = words
                .get(i)
                .ok_or_else(|| fail(format!("`{}` needs more numbers", words[0])))?;
            w.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| fail(format!("`{w}` is not a number")))
        };
        let expect = |n: usize| -> Result<(), String> {
            if words.len() == n {
                Ok(())
            } else {
                Err(fail(format!(
                    "`{}` takes {} argument(s), got {}",
                    words[0],
                    n - 1,
                    words.len() - 1
                )))
            }
        };
        let step = match words[0] {
            "key" => {
                expect(2)?;
                Step::Input(Input::Key(action(words[1]).ok_or_else(|| {
                    fail(format!(
                        "unknown key `{}` (see the key list, `H`)",
                        words[1]
                    ))
                })?))
            }
            "drag" => {
                expect(4)?;
                let kind = match words[1] {
                    "orbit" => Drag::Orbit,
                    "pan" => Drag::Pan,
                    other => return Err(fail(format!("unknown drag `{other}` (orbit or pan)"))),
                };
                Step::Input(Input::Drag(kind, number(2)?, number(3)?))
            }
            "wheel" => {
                expect(2)?;
                Step::Input(Input::Wheel(number(1)?))
            }
            "wait-spp" => {
                expect(2)?;
                let n = words[1]
                    .parse::<u32>()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or_else(|| fail(format!("`{}` is not a positive count", words[1])))?;
                Step::WaitSpp(n)
            }
            "wait-reload" => {
                expect(1)?;
                Step::WaitReload
            }
            "sleep" => {
                expect(2)?;
                let s = number(1)?;
                if !(0.0..=600.0).contains(&s) {
                    return Err(fail(format!("sleep {s}: must be from 0 to 600 seconds")));
                }
                Step::Sleep(s)
            }
            "screenshot" | "save" => {
                if words.len() < 2 {
                    return Err(fail(format!("`{}` needs a file name", words[0])));
                }
                let file = PathBuf::from(line[words[0].len()..].trim());
                if words[0] == "save" {
                    Step::Save(file)
                } else {
                    Step::Screenshot(file)
                }
            }
            other => {
                return Err(fail(format!(
                    "unknown step `{other}`; the format is\n{SCRIPT_FORMAT}"
                )));
            }
        };
        steps.push(step);
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_parse_with_comments() {
        let steps = parse_script(
            "# setup\nkey c\ndrag orbit 10 -5  # turn\nwheel 2\nwait-spp 4\nscreenshot a b.png\n",
            Path::new("s.txt"),
        )
        .unwrap();
        assert_eq!(
            steps,
            vec![
                Step::Input(Input::Key(Action::PrintCamera)),
                Step::Input(Input::Drag(Drag::Orbit, 10.0, -5.0)),
                Step::Input(Input::Wheel(2.0)),
                Step::WaitSpp(4),
                Step::Screenshot("a b.png".into()),
            ]
        );
    }

    #[test]
    fn bad_scripts_name_the_line() {
        for (text, what) in [
            ("key c\nkey nope", "s.txt:2: unknown key `nope`"),
            ("drag spin 1 2", "s.txt:1: unknown drag"),
            ("wheel x", "s.txt:1: `x` is not a number"),
            ("wait-spp 0", "s.txt:1: `0` is not a positive count"),
            ("jump", "s.txt:1: unknown step `jump`"),
            ("drag orbit 1", "s.txt:1: `drag` takes 3 argument(s), got 2"),
        ] {
            let e = parse_script(text, Path::new("s.txt")).unwrap_err();
            assert!(e.starts_with(what), "{e}");
        }
    }

    #[test]
    fn every_key_has_an_action_by_its_name() {
        for (name, a, _) in KEYS {
            assert_eq!(action(name), Some(*a));
        }
        assert_eq!(action("ctrl+q"), Some(Action::Quit));
        assert!(key_list().contains("ctrl+s"));
    }
}
