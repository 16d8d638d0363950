//! The frames that place things in world space, checked: the camera's basis from a
//! position, look-at point and up vector, and the matrices that carry the canonical
//! analytic shapes (the unit sphere, the unit cylinder along z, the unit square and the
//! plane z = 0) to where a scene puts them. Scene files and the builder both use them;
//! an error names the field at fault (`top`, `edge_v`, ...) and what is wrong.

use super::Camera;
use glam::{Mat4, Vec3};

/// A field name and what is wrong with its value.
pub type FrameError = (&'static str, String);

/// The camera at `position` looking along `forward` (towards its look-at point) with
/// `up` roughly up and a vertical field of view of `fov` degrees; the fields at fault are
/// `look_at`, `up` and `fov`.
pub fn camera(position: Vec3, forward: Vec3, up: Vec3, fov: f32) -> Result<Camera, FrameError> {
    check_fov(fov)?;
    if forward.length_squared() == 0.0 {
        return Err((
            "look_at",
            "equals `position`: the camera has no view direction".into(),
        ));
    }
    let forward = forward.normalize();
    let right = forward.cross(up);
    if right.length_squared() < 1e-12 * up.length_squared().max(1e-30) || up.length_squared() == 0.0
    {
        return Err((
            "up",
            "is parallel to the view direction (or zero)".into(),
        ));
    }
    Ok(Camera {
        position,
        forward,
        up: right.normalize().cross(forward),
        fov,
    })
}

/// A vertical field of view in degrees, strictly between 0 and 180.
pub fn check_fov(fov: f32) -> Result<(), FrameError> {
    match fov.is_finite() && fov > 0.0 && fov < 180.0 {
        true => Ok(()),
        false => Err((
            "fov",
            format!("must be between 0 and 180 degrees (got {fov})"),
        )),
    }
}

/// The unit sphere scaled by `radius` around `center`.
pub fn sphere(center: Vec3, radius: f32) -> Mat4 {
    Mat4::from_translation(center) * Mat4::from_scale(Vec3::splat(radius))
}

/// The unit cylinder (radius 1, z from 0 to 1) from `base` to `top` with `radius`.
pub fn cylinder(base: Vec3, top: Vec3, radius: f32) -> Result<Mat4, FrameError> {
    let axis = top - base;
    if axis.length_squared() == 0.0 {
        return Err(("top", "equals `base`: the cylinder has no height".into()));
    }
    let (u, w) = axis.normalize().any_orthonormal_pair();
    Ok(Mat4::from_cols(
        (u * radius).extend(0.0),
        (w * radius).extend(0.0),
        axis.extend(0.0),
        base.extend(1.0),
    ))
}

/// The unit square spanned by `edge_u` and `edge_v` from `corner`.
pub fn quad(corner: Vec3, edge_u: Vec3, edge_v: Vec3) -> Result<Mat4, FrameError> {
    let n = edge_u.cross(edge_v);
    if n.length_squared() <= f32::MIN_POSITIVE {
        return Err((
            "edge_v",
            "is parallel to `edge_u` (or one is zero): the quad has no area".into(),
        ));
    }
    Ok(Mat4::from_cols(
        edge_u.extend(0.0),
        edge_v.extend(0.0),
        n.normalize().extend(0.0),
        corner.extend(1.0),
    ))
}

/// The plane z = 0 through `point` with `normal`: u along the world axis least aligned
/// with the normal (x for a floor), v = u x n.
pub fn plane(point: Vec3, normal: Vec3) -> Result<Mat4, FrameError> {
    if normal.length_squared() == 0.0 {
        return Err(("normal", "must not be zero".into()));
    }
    let n = normal.normalize();
    let reference = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Z };
    let u = (reference - n * n.dot(reference)).normalize();
    let v = u.cross(n);
    Ok(Mat4::from_cols(
        u.extend(0.0),
        v.extend(0.0),
        n.extend(0.0),
        point.extend(1.0),
    ))
}
