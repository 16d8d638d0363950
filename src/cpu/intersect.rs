//! Ray-primitive intersection. Twin of `shaders/shared/intersect.wgsl`.

use crate::types::{
    OBJECT_CYLINDER, OBJECT_FLAG_CAPS, OBJECT_PLANE, OBJECT_QUAD, OBJECT_SPHERE, Object, Triangle,
};
use glam::{Vec2, Vec3, Vec4};

/// Larger than any distance in a scene.
pub const T_INF: f32 = 3.0e38;
/// No object or primitive.
pub const NO_HIT: u32 = u32::MAX;
/// `Hit::part`: the primitive's main surface.
pub const PART_SURFACE: u32 = 0;
/// `Hit::part`: a cylinder's base cap.
pub const PART_CAP_BASE: u32 = 1;
/// `Hit::part`: a cylinder's top cap.
pub const PART_CAP_TOP: u32 = 2;

/// The nearest intersection found so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter.
    pub t: f32,
    /// Triangles: barycentric b1.
    pub u: f32,
    /// Triangles: barycentric b2.
    pub v: f32,
    /// Object index, or [`NO_HIT`].
    pub object: u32,
    /// Triangle index, or [`NO_HIT`] for analytic primitives.
    pub prim: u32,
    /// Which surface of an analytic primitive.
    pub part: u32,
}

/// A miss with the interval's end.
pub fn no_hit(t_max: f32) -> Hit {
    Hit {
        t: t_max,
        u: 0.0,
        v: 0.0,
        object: NO_HIT,
        prim: NO_HIT,
        part: 0,
    }
}

/// 1 / d with zero components replaced by a tiny positive number.
pub fn safe_inverse(d: Vec3) -> Vec3 {
    let f = |x: f32| 1.0 / if x.abs() > 1e-30 { x } else { 1e-30 };
    Vec3::new(f(d.x), f(d.y), f(d.z))
}

/// Scale of a slab test's exit distance that makes it conservative: 1 + 2 γ(3) rounded up
/// (Ize, "Robust BVH Ray Traversal", JCGT 2013), so that rounding never lets a ray slip
/// past a box that holds its hit, flat boxes (a planar mesh) included.
pub const BOX_EXIT_SCALE: f32 = 1.000_000_5;

/// Where the ray enters the box within [0, t_max], or [`T_INF`] when it misses.
pub fn box_entry(aabb_min: Vec3, aabb_max: Vec3, o: Vec3, inv_d: Vec3, t_max: f32) -> f32 {
    let t0 = (aabb_min - o) * inv_d;
    let t1 = (aabb_max - o) * inv_d;
    let near = t0.min(t1);
    let far = t0.max(t1);
    let t_enter = near.x.max(near.y).max(near.z.max(0.0));
    let t_exit = (far.x.min(far.y).min(far.z) * BOX_EXIT_SCALE).min(t_max);
    if t_enter <= t_exit { t_enter } else { T_INF }
}

/// The axis along which `d` is largest in magnitude (ties go to the later axis).
pub fn dominant_axis(d: Vec3) -> u32 {
    let a = d.abs();
    if a.x > a.y && a.x > a.z {
        0
    } else if a.y > a.z {
        1
    } else {
        2
    }
}

/// The components of `v` in the ray frame of the watertight test: the ray's dominant
/// axis `kz` last, the other two before it in cyclic order, swapped when the ray points
/// down that axis (`flip`) so that the winding is kept.
pub fn ray_axes(v: Vec3, kz: u32, flip: bool) -> Vec3 {
    let p = match kz {
        0 => Vec3::new(v.y, v.z, v.x),
        1 => Vec3::new(v.z, v.x, v.y),
        _ => v,
    };
    if flip { Vec3::new(p.y, p.x, p.z) } else { p }
}

/// Watertight ray/triangle test (Woop, Benthin and Wald, "Watertight Ray/Triangle
/// Intersection", JCGT 2013): (t, b1, b2), t = [`T_INF`] on a miss; hits need
/// 0 < t < t_max. The vertices are moved to the ray's origin and sheared so that the ray
/// runs along +z; three 2D edge functions then decide the hit. A shared edge gives its two
/// triangles the same two products in the other order, so exactly negated values: no ray
/// passes between neighbours, and one at a shared vertex hits at least one of them. The
/// distance is interpolated from the vertices' sheared z, accurate even for slivers.
pub fn intersect_triangle(tri: &Triangle, o: Vec3, d: Vec3, t_max: f32) -> Vec3 {
    TriangleRay::new(o, d).intersect(tri, t_max)
}

/// A ray set up for [`intersect_triangle`]'s test once, for all the triangles it meets:
/// the origin, the permutation of the axes (`ray_axes`) and the shear. The same
/// operations in the same order as the shader's `intersect_triangle`, so the same bits.
#[derive(Clone, Copy, Debug)]
pub struct TriangleRay {
    /// The ray's origin.
    pub o: Vec3,
    /// The axes in the ray's frame: the dominant axis last.
    pub axes: [usize; 3],
    /// The shear: x and y per unit z, and 1 / z of the permuted direction.
    pub sx: f32,
    /// See `sx`.
    pub sy: f32,
    /// See `sx`.
    pub sz: f32,
}

impl TriangleRay {
    /// Set up ray (`o`, `d`).
    #[inline]
    pub fn new(o: Vec3, d: Vec3) -> Self {
        let kz = dominant_axis(d);
        let flip = ray_axes(d, kz, false).z < 0.0;
        let (kx, ky) = match kz {
            0 => (1, 2),
            1 => (2, 0),
            _ => (0, 1),
        };
        let axes = if flip {
            [ky, kx, kz as usize]
        } else {
            [kx, ky, kz as usize]
        };
        let dp = Vec3::new(d[axes[0]], d[axes[1]], d[axes[2]]);
        let sz = 1.0 / dp.z;
        Self {
            o,
            axes,
            sx: dp.x * sz,
            sy: dp.y * sz,
            sz,
        }
    }

    /// Vertex `v` relative to the origin, in the ray's frame.
    #[inline(always)]
    fn frame(&self, v: [f32; 3]) -> Vec3 {
        let [i, j, k] = self.axes;
        Vec3::new(v[i] - self.o[i], v[j] - self.o[j], v[k] - self.o[k])
    }

    /// [`intersect_triangle`] of this ray.
    #[inline(always)]
    pub fn intersect(&self, tri: &Triangle, t_max: f32) -> Vec3 {
        let (sx, sy, sz) = (self.sx, self.sy, self.sz);
        let a = self.frame(tri.v0);
        let b = self.frame(tri.v1);
        let c = self.frame(tri.v2);
        let ax = a.x - sx * a.z;
        let ay = a.y - sy * a.z;
        let bx = b.x - sx * b.z;
        let by = b.y - sy * b.z;
        let cx = c.x - sx * c.z;
        let cy = c.y - sy * c.z;
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let mixed = (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0);
        let det = u + v + w;
        let t_scaled = u * (sz * a.z) + v * (sz * b.z) + w * (sz * c.z);
        let inv_det = 1.0 / det;
        let t = t_scaled * inv_det;
        let hit = !mixed && det != 0.0 && t > 0.0 && t < t_max;
        Vec3::new(if hit { t } else { T_INF }, v * inv_det, w * inv_det)
    }
}

/// The roots of a t² + 2 b t + c = 0 (t0 <= t1), or [`T_INF`] twice, for a ray against
/// the unit sphere (or circle) about the origin: `l2` is the squared distance of the
/// ray's closest point from the centre, |o - (b / a) d|², from which the discriminant is
/// taken (a (1 - l2), exact where b² - a c cancels for a far ray), and the root that
/// b's sign makes a sum is taken as is, the other as c / q (Haines et al., "Precision
/// Improvements for Ray/Sphere Intersection", Ray Tracing Gems, 2019). The textbook form
/// put a far sphere's hits up to 3e-4 of its radius inside it, and its shadow rays hit it
/// again (speckled shadows). Twin of `unit_roots` in shaders/shared/intersect.wgsl.
pub fn unit_roots(a: f32, b: f32, c: f32, l2: f32) -> Vec2 {
    let disc = a * (1.0 - l2);
    if disc < 0.0 || a == 0.0 {
        return Vec2::splat(T_INF);
    }
    let s = disc.sqrt();
    let q = -b - if b < 0.0 { -s } else { s };
    let t0 = q / a;
    let t1 = if q == 0.0 { t0 } else { c / q };
    Vec2::new(t0.min(t1), t0.max(t1))
}

/// [`unit_roots`] of a ray o + t d against the unit sphere.
fn sphere_roots(o: Vec3, d: Vec3) -> Vec2 {
    let (a, b) = (d.dot(d), o.dot(d));
    let l = o - (b / a) * d;
    unit_roots(a, b, o.dot(o) - 1.0, l.dot(l))
}

/// [`unit_roots`] of a ray's x and y against the unit circle (the infinite cylinder).
fn circle_roots(o: Vec3, d: Vec3) -> Vec2 {
    let (o, d) = (o.truncate(), d.truncate());
    let (a, b) = (d.dot(d), o.dot(d));
    let l = o - (b / a) * d;
    unit_roots(a, b, o.dot(o) - 1.0, l.dot(l))
}

/// Up to four candidate crossings (t, part) of an analytic primitive's surfaces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossings {
    /// Ray parameters; [`T_INF`] where a candidate does not exist.
    pub t: Vec4,
    /// Which surface each candidate lies on.
    pub part: [u32; 4],
}

/// Every crossing of an analytic primitive in its canonical object space.
pub fn analytic_crossings(kind: u32, flags: u32, o: Vec3, d: Vec3) -> Crossings {
    let mut c = Crossings {
        t: Vec4::splat(T_INF),
        part: [PART_SURFACE; 4],
    };
    match kind {
        OBJECT_SPHERE => {
            let r = sphere_roots(o, d);
            c.t = Vec4::new(r.x, r.y, T_INF, T_INF);
        }
        OBJECT_CYLINDER => {
            let r = circle_roots(o, d);
            let z0 = o.z + r.x * d.z;
            let z1 = o.z + r.y * d.z;
            c.t.x = if (0.0..=1.0).contains(&z0) {
                r.x
            } else {
                T_INF
            };
            c.t.y = if (0.0..=1.0).contains(&z1) {
                r.y
            } else {
                T_INF
            };
            if flags & OBJECT_FLAG_CAPS != 0 && d.z != 0.0 {
                let tb = -o.z / d.z;
                let tt = (1.0 - o.z) / d.z;
                let pb = o.truncate() + tb * d.truncate();
                let pt = o.truncate() + tt * d.truncate();
                c.t.z = if pb.dot(pb) <= 1.0 { tb } else { T_INF };
                c.t.w = if pt.dot(pt) <= 1.0 { tt } else { T_INF };
                c.part = [PART_SURFACE, PART_SURFACE, PART_CAP_BASE, PART_CAP_TOP];
            }
        }
        OBJECT_QUAD if d.z != 0.0 => {
            let t = -o.z / d.z;
            let p = o.truncate() + t * d.truncate();
            let inside = p.x >= 0.0 && p.x <= 1.0 && p.y >= 0.0 && p.y <= 1.0;
            c.t.x = if inside { t } else { T_INF };
        }
        OBJECT_PLANE if d.z != 0.0 => {
            c.t.x = -o.z / d.z;
        }
        _ => {}
    }
    c
}

fn row(obj: &Object, i: usize) -> Vec4 {
    Vec4::from(obj.world_to_object[i])
}

/// The object-space image of a world point.
pub fn to_object_point(obj: &Object, p: Vec3) -> Vec3 {
    let h = p.extend(1.0);
    Vec3::new(row(obj, 0).dot(h), row(obj, 1).dot(h), row(obj, 2).dot(h))
}

/// The object-space image of a world vector.
pub fn to_object_vector(obj: &Object, v: Vec3) -> Vec3 {
    let h = v.extend(0.0);
    Vec3::new(row(obj, 0).dot(h), row(obj, 1).dot(h), row(obj, 2).dot(h))
}

/// An object-space normal in world space (not normalised).
pub fn to_world_normal(obj: &Object, n: Vec3) -> Vec3 {
    n.x * row(obj, 0).truncate() + n.y * row(obj, 1).truncate() + n.z * row(obj, 2).truncate()
}

/// An object-space tangent vector in world space.
pub fn to_world_vector(obj: &Object, v: Vec3) -> Vec3 {
    let r0 = row(obj, 0).truncate();
    let r1 = row(obj, 1).truncate();
    let r2 = row(obj, 2).truncate();
    let c0 = r1.cross(r2);
    let c1 = r2.cross(r0);
    let c2 = r0.cross(r1);
    let det = r0.dot(c0);
    (v.x * c0 + v.y * c1 + v.z * c2) / det
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Camera rays at a small sphere far from the camera (object space: the unit sphere
    /// seen from 47 radii) land on it: the textbook roots put them up to 3e-4 inside, enough
    /// for the shadow rays leaving them to hit the sphere again.
    #[test]
    fn far_sphere_hits_lie_on_the_sphere() {
        let (centre, radius) = (Vec3::new(-0.5, 0.35, 2.0), 0.3);
        let camera = Vec3::new(0.0, 6.0, 14.0);
        let o = (camera - centre) / radius;
        let mut worst = 0.0f32;
        for i in 0..40 {
            for j in 0..40 {
                let (theta, phi) = (0.1 + 1.4 * i as f32 / 40.0, std::f32::consts::TAU * j as f32 / 40.0);
                let on = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
                if on.dot(o) <= 0.05 {
                    continue; // not seen from the camera
                }
                let d = (centre + radius * on - camera).normalize() / radius;
                let c = analytic_crossings(OBJECT_SPHERE, 0, o, d);
                assert!(c.t.x < T_INF, "a ray aimed at the sphere misses it");
                worst = worst.max(((o + c.t.x * d).length() - 1.0).abs());
                // A ray leaving the surface point outwards does not cross it again.
                let p = o + c.t.x * d;
                let out = analytic_crossings(OBJECT_SPHERE, 0, p * (1.0 + 1e-4), on / radius);
                assert!(out.t.x <= 0.0 && out.t.y <= 0.0, "{:?}", out.t);
            }
        }
        assert!(worst < 2e-5, "hits {worst} of the radius off the sphere");
    }

    #[test]
    fn triangle_hit_and_miss() {
        let tri = Triangle {
            v0: [0.0, 0.0, 0.0],
            v1: [1.0, 0.0, 0.0],
            v2: [0.0, 1.0, 0.0],
            ..Default::default()
        };
        let r = intersect_triangle(&tri, Vec3::new(0.25, 0.25, 1.0), -Vec3::Z, T_INF);
        assert_eq!(r, Vec3::new(1.0, 0.25, 0.25));
        let r = intersect_triangle(&tri, Vec3::new(0.75, 0.75, 1.0), -Vec3::Z, T_INF);
        assert_eq!(r.x, T_INF);
        let r = intersect_triangle(&tri, Vec3::new(0.25, 0.25, 1.0), -Vec3::Z, 0.5);
        assert_eq!(r.x, T_INF, "beyond t_max");
    }

    #[test]
    fn box_entry_handles_axis_parallel_rays() {
        let t = box_entry(
            Vec3::ZERO,
            Vec3::ONE,
            Vec3::new(0.5, 0.5, -1.0),
            safe_inverse(Vec3::Z),
            T_INF,
        );
        assert_eq!(t, 1.0);
        let t = box_entry(
            Vec3::ZERO,
            Vec3::ONE,
            Vec3::new(1.5, 0.5, -1.0),
            safe_inverse(Vec3::Z),
            T_INF,
        );
        assert_eq!(t, T_INF);
        // Inside the box the entry is 0.
        let t = box_entry(
            Vec3::ZERO,
            Vec3::ONE,
            Vec3::splat(0.5),
            safe_inverse(Vec3::X),
            T_INF,
        );
        assert_eq!(t, 0.0);
    }

    #[test]
    fn cylinder_side_and_caps() {
        let c = analytic_crossings(
            OBJECT_CYLINDER,
            OBJECT_FLAG_CAPS,
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::Z,
        );
        assert_eq!(c.t.x, T_INF);
        assert_eq!(c.t.z, 1.0);
        assert_eq!(c.t.w, 2.0);
        let c = analytic_crossings(OBJECT_CYLINDER, 0, Vec3::new(-2.0, 0.0, 0.5), Vec3::X);
        assert_eq!((c.t.x, c.t.y), (1.0, 3.0));
    }
}
