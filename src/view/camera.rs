//! The viewer's camera: a pinhole camera around a look-at point that the mouse orbits,
//! pans and dollies and the keyboard flies, printed back as a `[camera]` block.

use crate::scene::Camera;
use glam::{Quat, Vec3};

/// Degrees of field of view that one `+` or `-` press changes.
pub const FOV_STEP: f32 = 5.0;
/// Narrowest field of view the keys reach, in degrees.
pub const FOV_MIN: f32 = 5.0;
/// Widest field of view the keys reach, in degrees.
pub const FOV_MAX: f32 = 160.0;
/// Share of the distance to the look-at point that one wheel line dollies in.
pub const DOLLY_PER_LINE: f32 = 0.1;
/// Share of the distance to the look-at point that one fly key press moves.
pub const FLY_STEP: f32 = 0.05;
/// Closest the camera dollies to its look-at point, as a share of the starting distance.
const MIN_DISTANCE: f32 = 1e-3;
/// How close (in radians) an orbit may tilt the view to the up direction.
const POLE_MARGIN: f32 = 0.01;

/// The viewer's camera: eye, look-at point, the scene's up direction and field of view.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewCamera {
    /// Eye position.
    pub position: Vec3,
    /// The point orbits turn around and dollies approach.
    pub target: Vec3,
    /// The scene camera's up direction (unit); orbits turn about it.
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov: f32,
    /// The distance the scene's camera started at (bounds dollies).
    start_distance: f32,
}

impl ViewCamera {
    /// The scene's camera, looking at the point `distance` ahead of it and orbiting
    /// about `up` (the scene file's, not parallel to the view; default: the camera's).
    pub fn from_scene(camera: &Camera, distance: f32, up: Option<Vec3>) -> Self {
        let distance = if distance.is_finite() && distance > 0.0 {
            distance
        } else {
            1.0
        };
        Self {
            position: camera.position,
            target: camera.position + camera.forward * distance,
            up: up
                .filter(|u| u.cross(camera.forward).length_squared() > 1e-6)
                .map_or(camera.up, Vec3::normalize),
            fov: camera.fov,
            start_distance: distance,
        }
    }

    /// Unit view direction.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.position).normalize()
    }

    /// Distance from the eye to the look-at point.
    pub fn distance(&self) -> f32 {
        (self.target - self.position).length()
    }

    /// Unit right direction.
    pub fn right(&self) -> Vec3 {
        self.forward().cross(self.up).normalize()
    }

    /// The up direction of the image: `up` made orthogonal to the view direction.
    pub fn image_up(&self) -> Vec3 {
        self.right().cross(self.forward())
    }

    /// The camera as the renderer takes it.
    pub fn to_camera(&self) -> Camera {
        Camera {
            position: self.position,
            forward: self.forward(),
            up: self.image_up(),
            fov: self.fov,
        }
    }

    /// Orbit around the look-at point for a drag of (`dx`, `dy`) pixels in an image of
    /// `width` x `height`: a drag across the whole width turns 180 degrees about the up
    /// direction (rightwards drags move the camera to the left, so the scene turns with
    /// the mouse), one down the whole height tilts 90 degrees (downwards drags raise the
    /// camera), stopping short of the up direction.
    pub fn orbit(&mut self, dx: f32, dy: f32, width: u32, height: u32) {
        let yaw = -std::f32::consts::PI * dx / width.max(1) as f32;
        let pitch = std::f32::consts::FRAC_PI_2 * dy / height.max(1) as f32;
        let offset = self.position - self.target;
        let offset = Quat::from_axis_angle(self.up, yaw) * offset;
        // Tilt about the right axis, kept away from the poles.
        let angle = offset.normalize().dot(self.up).clamp(-1.0, 1.0).acos();
        let lo = POLE_MARGIN;
        let hi = std::f32::consts::PI - POLE_MARGIN;
        let new_angle = (angle - pitch).clamp(lo, hi);
        let axis = offset.cross(self.up).normalize_or_zero();
        let offset = if axis == Vec3::ZERO {
            offset
        } else {
            Quat::from_axis_angle(axis, angle - new_angle) * offset
        };
        self.position = self.target + offset;
    }

    /// Pan for a drag of (`dx`, `dy`) pixels in an image `height` pixels high: eye and
    /// look-at point move together so that the look-at point follows the mouse.
    pub fn pan(&mut self, dx: f32, dy: f32, height: u32) {
        let scale =
            2.0 * self.distance() * (self.fov.to_radians() * 0.5).tan() / height.max(1) as f32;
        let shift = self.right() * (-dx * scale) + self.image_up() * (dy * scale);
        self.position += shift;
        self.target += shift;
    }

    /// Dolly towards the look-at point by `lines` wheel lines (negative: away); each
    /// line covers [`DOLLY_PER_LINE`] of the remaining distance.
    pub fn dolly(&mut self, lines: f32) {
        let distance = (self.distance() * (1.0 - DOLLY_PER_LINE).powf(lines))
            .max(self.start_distance * MIN_DISTANCE);
        self.position = self.target - self.forward() * distance;
    }

    /// Fly: move eye and look-at point by `steps` (right, up, forward) fly steps of
    /// [`FLY_STEP`] times the distance to the look-at point.
    pub fn fly(&mut self, right: f32, up: f32, forward: f32) {
        let step = FLY_STEP * self.distance();
        let shift = (self.right() * right + self.image_up() * up + self.forward() * forward) * step;
        self.position += shift;
        self.target += shift;
    }

    /// Widen (positive steps) or narrow the field of view by [`FOV_STEP`] degrees a step.
    pub fn zoom_fov(&mut self, steps: f32) {
        self.fov = (self.fov + FOV_STEP * steps).clamp(FOV_MIN, FOV_MAX);
    }

    /// The camera as a `[camera]` block of a scene file.
    pub fn toml_block(&self) -> String {
        let v = |p: Vec3| format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z);
        format!(
            "[camera]\nposition = {}\nlook_at = {}\nup = {}\nfov = {:?}\n",
            v(self.position),
            v(self.target),
            v(self.image_up()),
            self.fov
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start() -> ViewCamera {
        ViewCamera::from_scene(
            &Camera {
                position: Vec3::new(0.0, 0.0, 5.0),
                forward: Vec3::NEG_Z,
                up: Vec3::Y,
                fov: 40.0,
            },
            5.0,
            None,
        )
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-4
    }

    #[test]
    fn a_drag_across_the_width_orbits_half_a_turn() {
        let mut c = start();
        c.orbit(100.0, 0.0, 100, 50);
        assert!(close(c.position, Vec3::new(0.0, 0.0, -5.0)), "{c:?}");
        let mut c = start();
        c.orbit(50.0, 0.0, 100, 50);
        // A rightwards drag moves the eye to the left (-x).
        assert!(close(c.position, Vec3::new(-5.0, 0.0, 0.0)), "{c:?}");
        assert!(close(c.target, Vec3::ZERO));
    }

    #[test]
    fn a_downwards_drag_raises_the_eye_and_stops_before_the_pole() {
        let mut c = start();
        c.orbit(0.0, 25.0, 100, 50);
        let s = std::f32::consts::FRAC_1_SQRT_2 * 5.0;
        assert!(close(c.position, Vec3::new(0.0, s, s)), "{c:?}");
        c.orbit(0.0, 500.0, 100, 50);
        assert!(c.forward().dot(Vec3::NEG_Y) < 1.0);
        assert!(c.position.y > 4.99 && c.position.y.is_finite());
    }

    #[test]
    fn pans_keep_the_view_direction_and_dollies_the_target() {
        let mut c = start();
        c.pan(10.0, 0.0, 100);
        assert!(close(c.forward(), Vec3::NEG_Z));
        assert!(c.position.x < 0.0 && c.target.x == c.position.x);
        let mut c = start();
        c.dolly(1.0);
        assert!((c.distance() - 4.5).abs() < 1e-4);
        assert!(close(c.target, Vec3::ZERO));
        c.dolly(-1.0);
        assert!((c.distance() - 5.0).abs() < 1e-4);
    }

    #[test]
    fn fly_moves_both_points_and_fov_is_bounded() {
        let mut c = start();
        c.fly(0.0, 0.0, 1.0);
        assert!(close(c.position, Vec3::new(0.0, 0.0, 4.75)));
        assert!(close(c.target, Vec3::new(0.0, 0.0, -0.25)));
        c.zoom_fov(1.0);
        assert_eq!(c.fov, 45.0);
        c.zoom_fov(-100.0);
        assert_eq!(c.fov, FOV_MIN);
    }

    #[test]
    fn the_block_names_every_camera_key() {
        let block = start().toml_block();
        assert_eq!(
            block,
            "[camera]\nposition = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov = 40.0\n"
        );
    }
}
