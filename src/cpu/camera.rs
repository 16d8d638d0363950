//! The pinhole camera. Twin of `shaders/shared/camera.wgsl`.

use super::SceneView;
use glam::Vec3;

/// A ray: origin and direction (not necessarily unit length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin.
    pub origin: Vec3,
    /// Direction.
    pub dir: Vec3,
}

/// The ray through image position (x, y) in pixels (y down, (0, 0) the top-left corner).
pub fn camera_ray(scene: &SceneView, x: f32, y: f32) -> Ray {
    let p = scene.params;
    let sx = 2.0 * x / p.width as f32 - 1.0;
    let sy = 1.0 - 2.0 * y / p.height as f32;
    let dir = (Vec3::from(p.camera_forward)
        + sx * Vec3::from(p.camera_right)
        + sy * Vec3::from(p.camera_up))
    .normalize();
    Ray {
        origin: Vec3::from(p.camera_origin),
        dir,
    }
}
