//! Warnings about scenes that load but cannot show what their author meant: no lights,
//! or materials that can never be lit.

use super::{Scene, Shape};
use glam::Vec3;

/// What is suspicious about a scene's lighting, one message per finding (each names
/// the scene file): no `[[lights]]`, and every material in use that renders black
/// wherever it is seen (no emission, no reflection or refraction, no ambient term under
/// the scene's ambient light, and no diffuse or specular colour for the lights, or no
/// lights at all).
pub fn lighting_warnings(scene: &Scene) -> Vec<String> {
    let path = scene.path.display();
    let mut out = Vec::new();
    if scene.lights.is_empty() {
        out.push(format!(
            "{path}: the scene has no [[lights]]: only ambient light and emission will show"
        ));
    }
    let mut used = vec![false; scene.materials.len()];
    let mut mark = |m: u32| {
        if let Some(u) = used.get_mut(m as usize) {
            *u = true;
        }
    };
    scene.world_mesh.materials.iter().for_each(|&m| mark(m));
    for o in &scene.objects {
        match (o.material, o.shape) {
            (Some(m), _) => mark(m),
            (None, Shape::Instance { mesh }) => {
                scene.meshes[mesh].materials.iter().for_each(|&m| mark(m))
            }
            (None, _) => {}
        }
    }
    for (m, _) in scene.materials.iter().zip(&used).filter(|(_, u)| **u) {
        let d = &m.desc;
        let positive = |c: Vec3| c.max_element() > 0.0;
        let ambient = positive(d.ambient * scene.image.ambient);
        let direct = !scene.lights.is_empty() && (positive(d.diffuse) || positive(d.specular));
        if positive(d.emission) || d.reflect > 0.0 || d.transparency > 0.0 || ambient || direct {
            continue;
        }
        let why = if scene.lights.is_empty() {
            "no lights, and no emission or ambient term under the scene's ambient light"
        } else {
            "no diffuse, specular or emission colour, and no ambient term under the scene's ambient light"
        };
        out.push(format!(
            "{path}: material `{}` can never be lit ({why}): it renders black",
            m.name
        ));
    }
    out
}
