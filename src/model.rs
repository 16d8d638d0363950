//! Bare models: a scene made around one mesh file (OBJ, PLY, glTF, GLB) so that
//! `strahl render model.glb` needs no scene file: a camera framing the model's bounds
//! (or the model's own glTF camera), three directional lights with shadows, a ground
//! plane under the model and a neutral grey where the model has no materials. The
//! setup is written as scene-file text, so `strahl scene` writes exactly what
//! `strahl render` renders.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::scene::models::{ModelFile, load_model_file};
use glam::Vec3;
use std::fmt::Write as _;
use std::path::Path;

/// Vertical field of view of the framing camera, in degrees.
pub const FRAMING_FOV: f32 = 40.0;

/// Where the framing camera looks from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// A three-quarter view from the front right, a little above.
    ThreeQuarter,
    /// From +z.
    Front,
    /// From +x.
    Side,
    /// From +y, looking down (-z at the top of the image).
    Top,
    /// From (1, 1, 1), the isometric direction.
    Iso,
}

impl View {
    /// The names `--view` accepts.
    pub const NAMES: &'static [&'static str] = &["three-quarter", "front", "side", "top", "iso"];

    /// The view of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "three-quarter" | "threequarter" | "default" => Self::ThreeQuarter,
            "front" => Self::Front,
            "side" => Self::Side,
            "top" => Self::Top,
            "iso" => Self::Iso,
            _ => return None,
        })
    }

    /// Unit direction from the model to the camera, and the camera's up.
    pub fn direction(self) -> (Vec3, Vec3) {
        match self {
            Self::ThreeQuarter => {
                let (az, el) = (35f32.to_radians(), 22f32.to_radians());
                (
                    Vec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos()),
                    Vec3::Y,
                )
            }
            Self::Front => (Vec3::Z, Vec3::Y),
            Self::Side => (Vec3::X, Vec3::Y),
            Self::Top => (Vec3::Y, -Vec3::Z),
            Self::Iso => (Vec3::ONE.normalize(), Vec3::Y),
        }
    }
}

/// How a bare model is set up.
#[derive(Clone, Debug, PartialEq)]
pub struct BareOptions {
    /// The framing view; `None`: the model's own camera if it has one, else three-quarter.
    pub view: Option<View>,
    /// Put a ground plane under the model.
    pub ground: bool,
    /// Smooth normals where the model has none.
    pub smooth: bool,
    /// Image width (default 640, or the glTF camera's aspect times the height).
    pub width: Option<u32>,
    /// Image height (default 480).
    pub height: Option<u32>,
}

impl Default for BareOptions {
    fn default() -> Self {
        Self {
            view: None,
            ground: true,
            smooth: false,
            width: None,
            height: None,
        }
    }
}

/// The camera position and look-at point that keep a sphere around every point inside
/// the view of a camera with vertical field of view `fov` and aspect `width / height`.
pub fn frame(points: &[Vec3], view: View, aspect: f32, fov: f32) -> (Vec3, Vec3, Vec3) {
    let (lo, hi) = points.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let center = if points.is_empty() {
        Vec3::ZERO
    } else {
        (lo + hi) * 0.5
    };
    let radius = points
        .iter()
        .map(|p| p.distance(center))
        .fold(0.0f32, f32::max);
    let radius = if radius > 0.0 && radius.is_finite() {
        radius
    } else {
        1.0
    };
    let half_v = (fov * 0.5).to_radians();
    let half_h = (half_v.tan() * aspect).atan();
    // A sphere of radius r lies inside a cone of half-angle a seen from distance
    // r / sin(a); the frustum holds the cone of its narrower half-angle.
    let distance = 1.08 * radius / half_v.min(half_h).sin();
    let (dir, up) = view.direction();
    (center + dir * distance, center, up)
}

/// Format a vector for TOML.
fn v3(v: Vec3) -> String {
    format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z)
}

/// The scene text around the model at `model`, which the scene file names as `file`.
pub fn scene_text(model: &Path, file: &str, options: &BareOptions) -> Result<String> {
    let loaded = load_model_file(model)?;
    Ok(scene_text_of(&loaded, file, options))
}

fn scene_text_of(loaded: &ModelFile, file: &str, options: &BareOptions) -> String {
    let mesh = &loaded.model.mesh;
    let own_camera = loaded.cameras.first().filter(|_| options.view.is_none());
    let height = options.height.unwrap_or(480);
    let width = options
        .width
        .unwrap_or_else(|| match own_camera.and_then(|c| c.aspect) {
            Some(a) => ((height as f32 * a).round() as u32).clamp(1, crate::scene::MAX_IMAGE_SIDE),
            _ => 640,
        });
    let used: Vec<Vec3> = mesh
        .triangles
        .iter()
        .flatten()
        .map(|&i| mesh.positions[i as usize])
        .collect();
    let lowest = used.iter().map(|p| p.y).fold(f32::MAX, f32::min);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# A scene around {file}, as `strahl render {file}` sets it up."
    );
    let _ = writeln!(t, "[image]\nwidth = {width}\nheight = {height}");
    let _ = writeln!(
        t,
        "background = [0.62, 0.66, 0.72]\nambient = [0.12, 0.12, 0.12]\nmax_depth = 3\n"
    );
    if own_camera.is_none() {
        let (eye, at, up) = frame(
            &used,
            options.view.unwrap_or(View::ThreeQuarter),
            width as f32 / height as f32,
            FRAMING_FOV,
        );
        let _ = writeln!(
            t,
            "[camera]\nposition = {}\nlook_at = {}\nup = {}\nfov = {FRAMING_FOV:?}\n",
            v3(eye),
            v3(at),
            v3(up)
        );
    }
    let _ = writeln!(t, "[sampling]\nsampler = \"stratified\"\nspp = 4\n");
    let grey = loaded.model.materials.is_empty();
    if grey {
        let _ = writeln!(
            t,
            "[materials.model]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [0.2, 0.2, 0.2]\nshininess = 40.0\n"
        );
    }
    if options.ground {
        let _ = writeln!(t, "[materials.ground]\ndiffuse = [0.55, 0.55, 0.55]\n");
    }
    if loaded.lights.is_empty() {
        for (dir, color) in [
            (Vec3::new(-1.0, -2.0, -1.5), 0.75),
            (Vec3::new(1.5, -1.0, -0.5), 0.3),
            (Vec3::new(0.0, -1.5, 2.0), 0.3),
        ] {
            let _ = writeln!(
                t,
                "[[lights]]\ntype = \"directional\"\ndirection = {}\ncolor = [{color:?}, {color:?}, {color:?}]\n",
                v3(dir.normalize())
            );
        }
    }
    let kind = if loaded.cameras.is_empty() && loaded.lights.is_empty() {
        "mesh"
    } else {
        "gltf"
    };
    let _ = writeln!(
        t,
        "[[objects]]\ntype = \"{kind}\"\nfile = {}",
        toml_string(file)
    );
    if grey {
        let _ = writeln!(t, "material = \"model\"");
    }
    if options.smooth {
        let _ = writeln!(t, "smooth = true");
    }
    if options.ground && lowest.is_finite() {
        let _ = writeln!(
            t,
            "\n[[objects]]\ntype = \"plane\"\npoint = {}\nnormal = [0.0, 1.0, 0.0]\nmaterial = \"ground\"",
            v3(Vec3::new(0.0, lowest, 0.0))
        );
    }
    t
}

/// A TOML basic string.
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The scene `strahl render MODEL` renders.
pub fn bare_scene(model: &Path, options: &BareOptions) -> Result<Scene> {
    if !model.exists() {
        return Err(Error::Read {
            path: model.to_path_buf(),
            error: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    let file = model
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let loaded = load_model_file(model)?;
    let text = scene_text_of(&loaded, &file, options);
    Scene::from_toml(&text, model)
}

/// The scene text `strahl scene MODEL -o OUT` writes: the model named relative to
/// OUT's folder where it can be, else by its absolute path.
pub fn scene_file_text(model: &Path, out: &Path, options: &BareOptions) -> Result<String> {
    let model_abs = std::path::absolute(model).map_err(|e| Error::read(model, e))?;
    let out_dir = std::path::absolute(out)
        .map_err(|e| Error::read(out, e))?
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let file = relative(&model_abs, &out_dir).unwrap_or(model_abs.clone());
    scene_text(model, &file.to_string_lossy(), options)
}

/// `path` relative to `base` (both absolute), through `..` where needed.
fn relative(path: &Path, base: &Path) -> Option<std::path::PathBuf> {
    use std::path::Component;
    let p: Vec<Component> = path.components().collect();
    let b: Vec<Component> = base.components().collect();
    if p.first() != b.first() {
        return None;
    }
    let common = p.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = std::path::PathBuf::new();
    for c in &b[common..] {
        if matches!(c, Component::ParentDir) {
            return None;
        }
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c.as_os_str());
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn framing_keeps_a_far_sphere_inside() {
        let points = [Vec3::new(1000.0, 5.0, -3.0), Vec3::new(1002.0, 9.0, 1.0)];
        let (eye, at, _) = frame(&points, View::Front, 2.0, 40.0);
        let d = eye.distance(at);
        let r = points.iter().map(|p| p.distance(at)).fold(0.0, f32::max);
        assert!(r / d < (20f32).to_radians().sin());
    }

    #[test]
    fn relative_paths_climb_with_dotdot() {
        let r = relative(Path::new("/a/b/m.obj"), Path::new("/a/c")).unwrap();
        assert_eq!(r, Path::new("../b/m.obj"));
    }
}
