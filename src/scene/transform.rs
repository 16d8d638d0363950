//! Placement by 4x4 homogeneous matrices (the report's chapter 2).

use super::file::{ScaleValue, TransformStep};
use glam::{Mat3, Mat4, Vec3};

/// Compose a `transform` list into one object-to-world matrix: the first step applies
/// first, so `[scale, rotate, translate]` gives `T * R * S`.
///
/// `rotate = [x, y, z]` turns by x degrees about the x axis, then y about y, then z about z.
/// `matrix` is 16 numbers, row-major, applied as given (the last row may be projective,
/// but placement only uses affine matrices; see [`is_affine`]).
pub fn compose(steps: &[TransformStep]) -> Mat4 {
    steps
        .iter()
        .fold(Mat4::IDENTITY, |acc, step| step_matrix(step) * acc)
}

/// The matrix of one transform step.
pub fn step_matrix(step: &TransformStep) -> Mat4 {
    match step {
        TransformStep::Scale(ScaleValue::Uniform(s)) => Mat4::from_scale(Vec3::splat(*s)),
        TransformStep::Scale(ScaleValue::PerAxis(s)) => Mat4::from_scale(Vec3::from(*s)),
        TransformStep::Rotate([x, y, z]) => {
            Mat4::from_rotation_z(z.to_radians())
                * Mat4::from_rotation_y(y.to_radians())
                * Mat4::from_rotation_x(x.to_radians())
        }
        TransformStep::Translate(t) => Mat4::from_translation(Vec3::from(*t)),
        TransformStep::Matrix(m) => Mat4::from_cols_array(m).transpose(),
    }
}

/// Whether the matrix's last row is (0, 0, 0, 1).
pub fn is_affine(m: &Mat4) -> bool {
    m.row(3) == glam::Vec4::new(0.0, 0.0, 0.0, 1.0)
}

/// Whether the matrix can be inverted with a usable result.
///
/// Scale-independent: the determinant is measured against the lengths of the columns
/// (in f64), so a uniform scale of 1e-5 is fine and only (nearly) flat maps are refused;
/// the f32 inverse must be finite.
pub fn is_invertible(m: &Mat4) -> bool {
    let a = Mat3::from_mat4(*m).as_dmat3();
    let det = a.determinant();
    let size = a.x_axis.length() * a.y_axis.length() * a.z_axis.length();
    let conditioned = det.is_finite() && size > 0.0 && det.abs() > 1e-9 * size;
    conditioned && m.inverse().is_finite()
}

/// Map a point by an affine matrix.
pub fn point(m: &Mat4, p: Vec3) -> Vec3 {
    m.transform_point3(p)
}

/// Map a direction by an affine matrix.
pub fn vector(m: &Mat4, v: Vec3) -> Vec3 {
    m.transform_vector3(v)
}

/// Map a normal by the inverse transpose of an affine matrix's linear part (not normalised).
pub fn normal(m: &Mat4, n: Vec3) -> Vec3 {
    Mat3::from_mat4(*m).inverse().transpose() * n
}

/// The three rows of an affine matrix as `[f32; 4]`s, for the GPU's `Object`.
pub fn affine_rows(m: &Mat4) -> [[f32; 4]; 3] {
    [
        m.row(0).to_array(),
        m.row(1).to_array(),
        m.row(2).to_array(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_apply_in_order() {
        let steps = [
            TransformStep::Scale(ScaleValue::PerAxis([2.0, 2.0, 2.0])),
            TransformStep::Rotate([0.0, 90.0, 0.0]),
            TransformStep::Translate([0.0, 0.0, 1.0]),
        ];
        let m = compose(&steps);
        // (1,0,0) -> scale (2,0,0) -> rotate 90° about y: (0,0,-2) -> translate (0,0,-1).
        let p = point(&m, Vec3::X);
        assert!((p - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-5, "{p}");
    }

    #[test]
    fn rotation_order_is_x_then_y_then_z() {
        let m = compose(&[TransformStep::Rotate([90.0, 90.0, 0.0])]);
        // y axis: about x by 90° -> z; about y by 90° -> x.
        let p = vector(&m, Vec3::Y);
        assert!((p - Vec3::X).length() < 1e-5, "{p}");
    }

    #[test]
    fn matrix_is_row_major() {
        #[rustfmt::skip]
        let rows = [
            1.0, 0.0, 0.0, 5.0,
            0.0, 1.0, 0.0, 6.0,
            0.0, 0.0, 1.0, 7.0,
            0.0, 0.0, 0.0, 1.0,
        ];
        let m = compose(&[TransformStep::Matrix(rows)]);
        assert_eq!(point(&m, Vec3::ZERO), Vec3::new(5.0, 6.0, 7.0));
        assert!(is_affine(&m));
    }

    #[test]
    fn normals_use_the_inverse_transpose() {
        let m = Mat4::from_scale(Vec3::new(1.0, 4.0, 1.0));
        // A plane tilted 45° in x/y: normal (1, 1, 0) before, (1, 1/4, 0) after scaling y.
        let n = normal(&m, Vec3::new(1.0, 1.0, 0.0)).normalize();
        let tangent = vector(&m, Vec3::new(1.0, -1.0, 0.0));
        assert!(n.dot(tangent).abs() < 1e-6);
    }
}
