//! Smooth vertex normals for meshes that have none: each face's normal weighted by its
//! area and by its angle at the corner, summed over the faces that share the corner's
//! position, keeping creases sharper than a given angle.

use super::Mesh;
use glam::{Vec2, Vec3};
use std::collections::HashMap;

/// Give every corner without a normal a smooth one. Faces meeting at a position are
/// averaged (weight: area times the corner's angle); with `crease_degrees`, a face only
/// joins the corners of faces whose normals differ from its own by at most that angle,
/// so creases stay sharp (the corner's vertex is split where needed). Corners that
/// already have a normal keep it.
pub fn smooth_normals(mesh: &mut Mesh, crease_degrees: Option<f32>) {
    let cos_limit = crease_degrees.map(|d| d.clamp(0.0, 180.0).to_radians().cos());
    let tri_count = mesh.triangles.len();
    // Face normals scaled by twice the area, and each corner's angle.
    let mut face = Vec::with_capacity(tri_count);
    let mut angles = Vec::with_capacity(tri_count);
    for t in 0..tri_count {
        let [a, b, c] = mesh.corners(t);
        face.push((b - a).cross(c - a));
        let angle = |p: Vec3, q: Vec3, r: Vec3| (q - p).angle_between(r - p);
        let finite = |x: f32| if x.is_finite() { x } else { 0.0 };
        angles.push([
            finite(angle(a, b, c)),
            finite(angle(b, c, a)),
            finite(angle(c, a, b)),
        ]);
    }
    // Corners grouped by their exact position, so seams of UVs do not split the shading.
    let mut by_position: HashMap<[u32; 3], Vec<(u32, u8)>> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let p = mesh.positions[v as usize];
            by_position
                .entry(p.to_array().map(f32::to_bits))
                .or_default()
                .push((t as u32, k as u8));
        }
    }
    let unit: Vec<Vec3> = face.iter().map(|n| n.normalize_or_zero()).collect();
    let mut corner_normal = vec![[Vec3::ZERO; 3]; tri_count];
    for corners in by_position.values() {
        for &(t, k) in corners {
            let (t, k) = (t as usize, k as usize);
            let mut sum = Vec3::ZERO;
            for &(u, j) in corners {
                let u = u as usize;
                if let Some(limit) = cos_limit {
                    if u != t && unit[u].dot(unit[t]) < limit - 1e-6 {
                        continue;
                    }
                }
                sum += face[u] * angles[u][j as usize];
            }
            corner_normal[t][k] = sum.normalize_or_zero();
        }
    }
    // New vertices where one vertex gets different normals at different corners.
    let mut split: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    let mut assigned: Vec<Option<[u32; 3]>> = vec![None; mesh.positions.len()];
    let had: Vec<bool> = (0..mesh.positions.len())
        .map(|v| mesh.normals.get(v).is_some_and(|n| *n != Vec3::ZERO))
        .collect();
    for (t, normals) in corner_normal.iter().enumerate() {
        for (k, &n) in normals.iter().enumerate() {
            let v = mesh.triangles[t][k] as usize;
            if had[v] {
                continue;
            }
            let key = n.to_array().map(f32::to_bits);
            match assigned[v] {
                None => {
                    assigned[v] = Some(key);
                    mesh.normals[v] = n;
                    split.insert((v as u32, key), v as u32);
                }
                Some(k0) if k0 == key => {}
                Some(_) => {
                    let index = *split.entry((v as u32, key)).or_insert_with(|| {
                        mesh.positions.push(mesh.positions[v]);
                        mesh.normals.push(n);
                        let uv = mesh.uvs.get(v).copied().unwrap_or(Vec2::ZERO);
                        mesh.uvs.push(uv);
                        mesh.positions.len() as u32 - 1
                    });
                    mesh.triangles[t][k] = index;
                }
            }
        }
    }
    mesh.has_normals = true;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube of 12 triangles, with 8 shared vertices.
    fn cube() -> Mesh {
        let positions: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let mut triangles = Vec::new();
        for q in quads {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
        Mesh {
            normals: vec![Vec3::ZERO; 8],
            uvs: vec![Vec2::ZERO; 8],
            positions,
            materials: vec![0; 12],
            triangles,
            ..Default::default()
        }
    }

    #[test]
    fn a_cube_smooths_to_corner_diagonals() {
        let mut m = cube();
        smooth_normals(&mut m, None);
        assert_eq!(m.positions.len(), 8, "no split without a crease angle");
        for (p, n) in m.positions.iter().zip(&m.normals) {
            // Angle weighting makes each corner's normal the diagonal (area alone would
            // tilt it towards the face split into two triangles there).
            let diagonal = (*p - Vec3::splat(0.5)).normalize();
            assert!(n.dot(diagonal).abs() > 0.999, "{p} {n}");
        }
    }

    #[test]
    fn a_crease_angle_keeps_the_cube_faceted() {
        let mut m = cube();
        smooth_normals(&mut m, Some(30.0));
        assert_eq!(
            m.positions.len(),
            24,
            "each corner split into its three faces"
        );
        for t in 0..m.triangles.len() {
            let [a, b, c] = m.corners(t);
            let f = (b - a).cross(c - a).normalize();
            for &v in &m.triangles[t] {
                assert!(m.normals[v as usize].dot(f) > 0.999);
            }
        }
    }

    #[test]
    fn existing_normals_are_kept() {
        let mut m = cube();
        m.normals[0] = Vec3::X;
        smooth_normals(&mut m, None);
        assert_eq!(m.normals[0], Vec3::X);
    }
}
