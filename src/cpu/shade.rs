//! Shading: surfaces, bump and normal maps, and the Phong model with emission and hard
//! shadows; texture lookups are in [`super::texture`]. Twin of
//! `shaders/shared/shade.wgsl`.

use super::SceneView;
use super::camera::Ray;
use super::intersect::*;
use super::texture::{
    NO_LOD, bilinear_gradient, footprint_lod, sample_filtered, uv_tangents, uv_transform,
};
pub use super::texture::texel;
use crate::types::*;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// Secondary and shadow rays start off the surface as in Wächter and Binder, "A Fast and
/// Robust Method for Avoiding Self-Intersection" (Ray Tracing Gems, 2019): each coordinate
/// moves this many units in the last place along the normal ([`offset_origin`]).
pub const OFFSET_ULPS: f32 = 256.0;
/// Below this share of its magnitude a coordinate moves by [`OFFSET_FLOAT`] instead.
pub const OFFSET_NEAR: f32 = 1.0 / 32.0;
/// Near zero, the offset as a share of the coordinate's magnitude.
pub const OFFSET_FLOAT: f32 = 1.0 / 65536.0;

/// Rays traced besides the primary ones.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    /// Shadow rays.
    pub shadow: u64,
    /// Reflected and refracted rays.
    pub secondary: u64,
}

/// What shading needs to know about a hit, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Hit point.
    pub position: Vec3,
    /// Shading normal (interpolated, bump-mapped), facing the incoming ray.
    pub normal: Vec3,
    /// Geometric normal, facing the incoming ray.
    pub geo_normal: Vec3,
    /// Texture coordinate, after the material's transform.
    pub uv: Vec2,
    /// Whether the ray arrived on the outward side.
    pub front: bool,
    /// Material index.
    pub material: u32,
    /// Per axis, the size of the values the position was computed from (|origin| +
    /// |t dir|), which its rounding error scales with.
    pub magnitude: Vec3,
    /// log2 of the ray cone's footprint in texture-coordinate units ([`NO_LOD`]: unknown).
    pub lod: f32,
    /// Curvature (1 / radius) of spheres, zero elsewhere.
    pub curvature: f32,
}

/// An analytic primitive's canonical surface at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalyticFrame {
    /// Outward normal (object space).
    pub normal: Vec3,
    /// Texture coordinate.
    pub uv: Vec2,
    /// Derivative of the point by u.
    pub dpdu: Vec3,
    /// Derivative of the point by v.
    pub dpdv: Vec3,
}

/// Normal, texture coordinate and tangents of an analytic primitive at object point p.
pub fn analytic_frame(kind: u32, part: u32, p: Vec3) -> AnalyticFrame {
    let mut f = AnalyticFrame {
        normal: Vec3::Z,
        uv: p.truncate(),
        dpdu: Vec3::X,
        dpdv: Vec3::Y,
    };
    match kind {
        OBJECT_SPHERE => {
            let q = p.normalize();
            let lat = q.y.clamp(-1.0, 1.0).asin();
            let lon = q.x.atan2(q.z);
            f.normal = q;
            f.uv = Vec2::new(0.5 + lon / (2.0 * PI), 0.5 + lat / PI);
            f.dpdu = 2.0 * PI * Vec3::new(q.z, 0.0, -q.x);
            f.dpdv = PI * Vec3::new(-q.y * lon.sin(), lat.cos(), -q.y * lon.cos());
        }
        OBJECT_CYLINDER => {
            if part == PART_SURFACE {
                f.normal = Vec3::new(p.x, p.y, 0.0);
                f.uv = Vec2::new(0.5 + p.y.atan2(p.x) / (2.0 * PI), p.z);
                f.dpdu = 2.0 * PI * Vec3::new(-p.y, p.x, 0.0);
                f.dpdv = Vec3::Z;
            } else {
                let sign = if part == PART_CAP_TOP { 1.0 } else { -1.0 };
                f.normal = Vec3::new(0.0, 0.0, sign);
                f.uv = 0.5 * p.truncate() + 0.5;
                f.dpdu = Vec3::new(2.0, 0.0, 0.0);
                f.dpdv = Vec3::new(0.0, 2.0, 0.0);
            }
        }
        _ => {}
    }
    f
}

/// The normal replaced by a tangent-space normal map's at uv: x along dpdu, y along dpdv
/// (made orthogonal to n and to each other), z along n.
pub fn normal_mapped(
    scene: &SceneView,
    n: Vec3,
    uv: Vec2,
    dpdu: Vec3,
    dpdv: Vec3,
    mat: &Material,
    lod: f32,
) -> Vec3 {
    let t = dpdu - n * n.dot(dpdu);
    if t.dot(t) == 0.0 {
        return n;
    }
    let tn = t.normalize();
    let b = dpdv - n * n.dot(dpdv) - tn * tn.dot(dpdv);
    if b.dot(b) == 0.0 {
        return n;
    }
    let m = 2.0 * sample_filtered(scene, mat.normal_map, uv, lod, mat.flags).truncate() - 1.0;
    let p = mat.normal_scale * (m.x * tn + m.y * b.normalize()) + m.z * n;
    if p.dot(p) == 0.0 {
        return n;
    }
    p.normalize()
}

/// Tilt the normal by the height map's gradient along the tangent frame.
pub fn bump_normal(
    scene: &SceneView,
    n: Vec3,
    uv: Vec2,
    dpdu: Vec3,
    dpdv: Vec3,
    mat: &Material,
) -> Vec3 {
    // Height differences per texel (central differences, heights from 0 to 1): the
    // gradient is in byte units.
    let info = &scene.textures[mat.bump as usize];
    let g = bilinear_gradient(scene, info, uv) * (0.5 / 255.0);
    let (hu, hv) = (g.x, g.y);
    let t = dpdu - n * n.dot(dpdu);
    let b = dpdv - n * n.dot(dpdv);
    if t.dot(t) == 0.0 || b.dot(b) == 0.0 {
        return n;
    }
    (n - mat.bump_strength * (hu * t.normalize() + hv * b.normalize())).normalize()
}

/// The surface at a camera ray's hit (its cone starts at the eye with the pixel's spread).
pub fn surface_at(scene: &SceneView, ray: &Ray, hit: &Hit) -> Surface {
    surface_cone(scene, ray, hit, Vec2::new(0.0, scene.params.pixel_spread))
}

/// The surface at a hit of a ray whose cone has width `cone.x` at its origin and spread
/// angle `cone.y`: position, facing normals, texture coordinate and its footprint, and
/// material.
pub fn surface_cone(scene: &SceneView, ray: &Ray, hit: &Hit, cone: Vec2) -> Surface {
    let f = &scene.features;
    // Without two levels the only object is a mesh in world space (identity transform).
    let obj = if f.two_level {
        scene.objects[hit.object as usize]
    } else {
        Object::default()
    };
    let position = ray.origin + hit.t * ray.dir;
    let mut uv = Vec2::ZERO;
    let n_obj;
    let mut ns_obj;
    let mut dpdu = Vec3::ZERO;
    let mut dpdv = Vec3::ZERO;
    let mut material;
    let mut curvature = 0.0;
    if !f.analytic() || hit.prim != NO_HIT {
        let tri = &scene.triangles[hit.prim as usize];
        let e1 = Vec3::from(tri.v1) - Vec3::from(tri.v0);
        let e2 = Vec3::from(tri.v2) - Vec3::from(tri.v0);
        n_obj = e1.cross(e2);
        ns_obj = n_obj;
        let w = 1.0 - hit.u - hit.v;
        let mut uv0 = Vec2::new(0.0, 0.0);
        let mut uv1 = Vec2::new(1.0, 0.0);
        let mut uv2 = Vec2::new(0.0, 1.0);
        if f.vertex_attributes {
            let sh = &scene.shading[hit.prim as usize];
            if sh.vertex0 != NO_VERTEX {
                let a = &scene.vertices[sh.vertex0 as usize];
                let b = &scene.vertices[sh.vertex1 as usize];
                let c = &scene.vertices[sh.vertex2 as usize];
                let n = w * Vec3::from(a.normal)
                    + hit.u * Vec3::from(b.normal)
                    + hit.v * Vec3::from(c.normal);
                if n.dot(n) > 0.0 {
                    ns_obj = n;
                }
                uv0 = Vec2::new(a.u, a.v);
                uv1 = Vec2::new(b.u, b.v);
                uv2 = Vec2::new(c.u, c.v);
            }
        }
        if f.textures || f.bump {
            uv = w * uv0 + hit.u * uv1 + hit.v * uv2;
            let duv1 = uv1 - uv0;
            let duv2 = uv2 - uv0;
            let det = duv1.x * duv2.y - duv1.y * duv2.x;
            if det != 0.0 {
                dpdu = (duv2.y * e1 - duv1.y * e2) / det;
                dpdv = (duv1.x * e2 - duv2.x * e1) / det;
            }
        }
        material = tri.material;
        if f.two_level && obj.material != NO_MATERIAL {
            material = obj.material;
        }
    } else {
        let p = to_object_point(&obj, ray.origin) + hit.t * to_object_vector(&obj, ray.dir);
        let a = analytic_frame(obj.kind, hit.part, p);
        n_obj = a.normal;
        ns_obj = a.normal;
        uv = a.uv;
        dpdu = a.dpdu;
        dpdv = a.dpdv;
        material = obj.material;
        if obj.kind == OBJECT_SPHERE {
            curvature = 1.0;
            if f.two_level {
                curvature = 1.0 / to_world_vector(&obj, a.normal).length();
            }
        }
    }
    let mut ng = n_obj.normalize();
    let mut ns = ns_obj.normalize();
    if f.two_level {
        ng = to_world_normal(&obj, n_obj).normalize();
        ns = to_world_normal(&obj, ns_obj).normalize();
    }
    let mut lod = NO_LOD;
    if f.textures || f.bump {
        let mat = &scene.materials[material as usize];
        let (mut tu, mut tv) = (dpdu, dpdv);
        if f.two_level {
            tu = to_world_vector(&obj, dpdu);
            tv = to_world_vector(&obj, dpdv);
        }
        let (tu, tv) = uv_tangents(mat, tu, tv);
        uv = uv_transform(mat, uv);
        lod = footprint_lod(cone, hit.t, ray.dir, ng, tu, tv);
        if f.bump && mat.normal_map != NO_TEXTURE {
            ns = normal_mapped(scene, ns, uv, tu, tv, mat, lod);
        }
        if f.bump && mat.bump != NO_TEXTURE {
            ns = bump_normal(scene, ns, uv, tu, tv, mat);
        }
    }
    let front = ng.dot(ray.dir) < 0.0;
    let facing = if front { 1.0 } else { -1.0 };
    Surface {
        position,
        normal: facing * ns,
        geo_normal: facing * ng,
        uv,
        front,
        material,
        magnitude: ray.origin.abs() + (hit.t * ray.dir).abs(),
        lod,
        curvature,
    }
}

/// A ray origin just off the surface at p, on the side n (unit) points to; m is p's
/// magnitude ([`Surface::magnitude`]). Both thresholds scale with m, so the offset scales
/// with the scene (the paper's constants for a magnitude of 1).
pub fn offset_origin(p: Vec3, n: Vec3, m: Vec3) -> Vec3 {
    let axis = |p: f32, n: f32, m: f32| {
        if p.abs() <= OFFSET_NEAR * m {
            return p + OFFSET_FLOAT * m * n;
        }
        let steps = (OFFSET_ULPS * n) as i32;
        let steps = if p < 0.0 { -steps } else { steps };
        f32::from_bits((p.to_bits() as i32).wrapping_add(steps) as u32)
    };
    Vec3::new(
        axis(p.x, n.x, m.x),
        axis(p.y, n.y, m.y),
        axis(p.z, n.z, m.z),
    )
}

/// The texture colour at a surface (white without a texture).
pub fn surface_texture(scene: &SceneView, s: &Surface, mat: &Material) -> Vec3 {
    if !scene.features.textures || mat.texture == NO_TEXTURE {
        return Vec3::ONE;
    }
    sample_filtered(scene, mat.texture, s.uv, s.lod, mat.flags).truncate()
}

/// A spot light's share of its colour in direction `from_light` (unit, from the light):
/// all inside the inner cone, none outside the outer one, and between them
/// KHR_lights_punctual's smooth falloff.
pub fn spot_factor(light: &Light, from_light: Vec3) -> f32 {
    let cd = Vec3::from(light.direction).dot(from_light);
    let range = light.cos_inner - light.cos_outer;
    if range <= 0.0 {
        return if cd >= light.cos_outer { 1.0 } else { 0.0 };
    }
    let f = ((cd - light.cos_outer) / range).clamp(0.0, 1.0);
    f * f
}

/// The diffuse colour at a surface (its albedo, for the AOV).
pub fn surface_albedo(scene: &SceneView, s: &Surface, mat: &Material) -> Vec3 {
    Vec3::from(mat.diffuse) * surface_texture(scene, s, mat)
}

/// A light's shadow ray from a surface, and what the light term needs. Twin of
/// `LightRay` in `shaders/shared/shade.wgsl`.
#[derive(Clone, Copy, Debug)]
pub struct LightRay {
    /// The shadow ray's origin, off the surface.
    pub origin: Vec3,
    /// Its direction: unit t reaches a point light exactly.
    pub dir: Vec3,
    /// Its far end.
    pub t_max: f32,
    /// Unit direction to the light.
    pub l: Vec3,
    /// N·L.
    pub n_dot_l: f32,
    /// The light's colour at the surface.
    pub intensity: Vec3,
    /// Whether the ray is traced: `live` and the light in front of the surface.
    pub lit: bool,
}

/// The shadow ray towards `light` from surface `s` (`origin` off it). Twin of
/// `light_ray`.
pub fn light_ray(s: &Surface, origin: Vec3, light: &Light, live: bool) -> LightRay {
    let mut intensity = Vec3::from(light.color);
    let mut spot = 1.0;
    let (l, dir, t_max);
    if light.kind != LIGHT_DIRECTIONAL {
        let to_light = Vec3::from(light.position) - s.position;
        l = to_light.normalize();
        dir = Vec3::from(light.position) - origin;
        t_max = 1.0;
        if light.falloff == FALLOFF_INVERSE_SQUARE {
            intensity /= to_light.dot(to_light);
        }
        if light.kind == LIGHT_SPOT {
            spot = spot_factor(light, -l);
            intensity *= spot;
        }
    } else {
        l = -Vec3::from(light.position);
        dir = l;
        t_max = T_INF;
    }
    let n_dot_l = s.normal.dot(l);
    LightRay {
        origin,
        dir,
        t_max,
        l,
        n_dot_l,
        intensity,
        lit: live && n_dot_l > 0.0 && spot > 0.0,
    }
}

/// A light's diffuse and specular term at a surface seen along `dir`, through
/// `transmittance` (`diffuse` is the textured diffuse colour). Twin of `light_term`.
pub fn light_term(
    scene: &SceneView,
    s: &Surface,
    dir: Vec3,
    mat: &Material,
    diffuse: Vec3,
    r: &LightRay,
    transmittance: f32,
) -> Vec3 {
    let reflected = 2.0 * r.n_dot_l * s.normal - r.l;
    let r_dot_v = -reflected.dot(dir);
    let mut specular = Vec3::ZERO;
    if scene.features.specular && r_dot_v > 0.0 {
        specular = Vec3::from(mat.specular) * r_dot_v.powf(mat.shininess);
    }
    transmittance * r.intensity * (diffuse * r.n_dot_l + specular)
}

/// The emission and ambient terms of a surface, and its textured diffuse colour. Twin of
/// `local_colors`.
pub fn local_colors(scene: &SceneView, s: &Surface, mat: &Material) -> (Vec3, Vec3) {
    let tex = surface_texture(scene, s, mat);
    let ambient = Vec3::from(mat.ambient) * tex * Vec3::from(scene.params.ambient);
    (Vec3::from(mat.emission) + ambient, Vec3::from(mat.diffuse) * tex)
}

/// The local (Phong) colour at a surface seen along `dir`, with a shadow ray per light.
pub fn shade_local(
    scene: &SceneView,
    s: &Surface,
    dir: Vec3,
    mat: &Material,
    counts: &mut RayCounts,
) -> Vec3 {
    let (mut color, diffuse) = local_colors(scene, s, mat);
    let origin = offset_origin(s.position, s.geo_normal, s.magnitude);
    for light in &scene.lights[..scene.params.light_count as usize] {
        let r = light_ray(s, origin, light, true);
        if !r.lit {
            continue;
        }
        counts.shadow += 1;
        let transmittance = scene.trace(r.origin, r.dir, r.t_max, true).transmittance;
        if transmittance == 0.0 {
            continue;
        }
        color += light_term(scene, s, dir, mat, diffuse, &r, transmittance);
    }
    color
}

/// A surface seen along `dir`, as [`shade_quad`] takes it.
#[derive(Clone, Copy, Debug)]
pub struct Shaded<'a> {
    /// The surface.
    pub s: Surface,
    /// The direction it is seen along.
    pub dir: Vec3,
    /// Its material.
    pub mat: &'a Material,
}

/// [`shade_local`] for up to four surfaces: each light's shadow rays in one packet walk
/// ([`super::packet::trace4`]). Twin of
/// `shade_quad`; where the shader's lanes carry a stand-in, a surface here is `None`
/// (and comes back black).
pub fn shade_quad(scene: &SceneView, p: &[Option<Shaded>; 4], counts: &mut RayCounts) -> [Vec3; 4] {
    use super::packet::{Rays4, trace4};
    let mut color = [Vec3::ZERO; 4];
    let mut diffuse = [Vec3::ZERO; 4];
    let mut origin = [Vec3::ZERO; 4];
    for i in 0..4 {
        if let Some(q) = &p[i] {
            (color[i], diffuse[i]) = local_colors(scene, &q.s, q.mat);
            origin[i] = offset_origin(q.s.position, q.s.geo_normal, q.s.magnitude);
        }
    }
    for light in &scene.lights[..scene.params.light_count as usize] {
        let mut rays = Rays4 {
            origin,
            dir: [Vec3::Z; 4],
            t_max: [0.0; 4],
            live: [false; 4],
        };
        let mut r = [None; 4];
        for i in 0..4 {
            if let Some(q) = &p[i] {
                let l = light_ray(&q.s, origin[i], light, true);
                (rays.dir[i], rays.t_max[i], rays.live[i]) = (l.dir, l.t_max, l.lit);
                r[i] = Some(l);
            }
        }
        let lit = rays.live.iter().filter(|&&l| l).count();
        if lit == 0 {
            continue;
        }
        counts.shadow += lit as u64;
        let t = trace4(scene, &rays, true);
        for i in 0..4 {
            if let (Some(q), Some(r)) = (&p[i], &r[i]) {
                if r.lit && t[i].transmittance != 0.0 {
                    let term = light_term(scene, &q.s, q.dir, q.mat, diffuse[i], r, t[i].transmittance);
                    color[i] += term;
                }
            }
        }
    }
    color
}
