// Shading: the surface at a hit, bump and normal maps, and the Phong model with
// emission and hard shadows (the report's chapters 4 and 9.2); texture lookups are in
// shared/texture.wgsl. Twin: src/cpu/shade.rs.

const PI: f32 = 3.14159265358979;
// Secondary and shadow rays start off the surface as in Waechter and Binder, "A Fast and
// Robust Method for Avoiding Self-Intersection" (Ray Tracing Gems, 2019): each coordinate
// moves OFFSET_ULPS units in the last place along the normal, or, within OFFSET_NEAR of
// zero, OFFSET_FLOAT absolutely; both thresholds are relative to the size of the values
// the coordinate was computed from (`Surface::magnitude`), so the offset scales with the
// scene (the paper's constants for a magnitude of 1).
const OFFSET_ULPS: f32 = 256.0;
const OFFSET_NEAR: f32 = 0.03125;
const OFFSET_FLOAT: f32 = 1.52587890625e-5;

// Rays traced by this invocation, for the counters.
var<private> shadow_rays: u32;
var<private> secondary_rays: u32;

// What shading needs to know about a hit, in world space.
struct Surface {
    position: vec3<f32>,
    // Shading normal (interpolated, bump-mapped), facing the incoming ray.
    normal: vec3<f32>,
    // Geometric normal, facing the incoming ray.
    geo_normal: vec3<f32>,
    // Texture coordinate, after the material's transform.
    uv: vec2<f32>,
    // Whether the ray arrived on the outward side (the side the geometric normal of the
    // primitive's winding or its outside points to).
    front: bool,
    material: u32,
    // Per axis, the size of the values the position was computed from (|origin| +
    // |t dir|), which its rounding error scales with.
    magnitude: vec3<f32>,
    // log2 of the ray cone's footprint in texture-coordinate units (NO_LOD: unknown).
    lod: f32,
    // Curvature (1 / radius) of spheres, zero elsewhere: how much a reflection spreads
    // the ray cone.
    curvature: f32,
}

// The canonical object-space surface of an analytic primitive at a point: its outward
// normal (xyz) and texture coordinate, and the derivatives of the point by u and v.
struct AnalyticFrame {
    normal: vec3<f32>,
    uv: vec2<f32>,
    dpdu: vec3<f32>,
    dpdv: vec3<f32>,
}

fn analytic_frame(kind: u32, part: u32, p: vec3<f32>) -> AnalyticFrame {
    var f = AnalyticFrame(vec3<f32>(0.0, 0.0, 1.0), p.xy, vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0));
    switch kind {
        case OBJECT_SPHERE: {
            if SPHERES {
                // Latitude and longitude: v = 1 at the north pole (+y), u = 0.5 facing +z.
                let q = normalize(p);
                let lat = asin(clamp(q.y, -1.0, 1.0));
                let lon = atan2(q.x, q.z);
                f.normal = q;
                f.uv = vec2<f32>(0.5 + lon / (2.0 * PI), 0.5 + lat / PI);
                f.dpdu = 2.0 * PI * vec3<f32>(q.z, 0.0, -q.x);
                f.dpdv = PI * vec3<f32>(-q.y * sin(lon), cos(lat), -q.y * cos(lon));
            }
        }
        case OBJECT_CYLINDER: {
            if CYLINDERS {
                if part == PART_SURFACE {
                    f.normal = vec3<f32>(p.x, p.y, 0.0);
                    f.uv = vec2<f32>(0.5 + atan2(p.y, p.x) / (2.0 * PI), p.z);
                    f.dpdu = 2.0 * PI * vec3<f32>(-p.y, p.x, 0.0);
                    f.dpdv = vec3<f32>(0.0, 0.0, 1.0);
                } else {
                    let sign = select(-1.0, 1.0, part == PART_CAP_TOP);
                    f.normal = vec3<f32>(0.0, 0.0, sign);
                    f.uv = 0.5 * p.xy + 0.5;
                    f.dpdu = vec3<f32>(2.0, 0.0, 0.0);
                    f.dpdv = vec3<f32>(0.0, 2.0, 0.0);
                }
            }
        }
        default: {}
    }
    return f;
}

// The normal n replaced by a tangent-space normal map's at uv: x along dpdu, y along
// dpdv (made orthogonal to n and to each other), z along n.
fn normal_mapped(n: vec3<f32>, uv: vec2<f32>, dpdu: vec3<f32>, dpdv: vec3<f32>, mat: Material, lod: f32) -> vec3<f32> {
    let t = dpdu - n * dot(n, dpdu);
    if dot(t, t) == 0.0 {
        return n;
    }
    let tn = normalize(t);
    let b = dpdv - n * dot(n, dpdv) - tn * dot(tn, dpdv);
    if dot(b, b) == 0.0 {
        return n;
    }
    let m = 2.0 * sample_filtered(mat.normal_map, uv, lod, mat.flags).rgb - 1.0;
    let p = mat.normal_scale * (m.x * tn + m.y * normalize(b)) + m.z * n;
    if dot(p, p) == 0.0 {
        return n;
    }
    return normalize(p);
}

// Tilt the normal n by the height map's gradient along the tangent frame (dpdu, dpdv).
fn bump_normal(n: vec3<f32>, uv: vec2<f32>, dpdu: vec3<f32>, dpdv: vec3<f32>, mat: Material) -> vec3<f32> {
    // Height differences per texel (central differences, heights from 0 to 1): the
    // gradient is in byte units.
    let g = bilinear_gradient(texture_at(mat.bump), uv) * (0.5 / 255.0);
    let hu = g.x;
    let hv = g.y;
    let t = dpdu - n * dot(n, dpdu);
    let b = dpdv - n * dot(n, dpdv);
    if (dot(t, t) == 0.0) | (dot(b, b) == 0.0) {
        return n;
    }
    return normalize(n - mat.bump_strength * (hu * normalize(t) + hv * normalize(b)));
}

// The surface at a camera ray's hit (its cone starts at the eye with the pixel's spread).
fn surface_at(ray: Ray, hit: Hit) -> Surface {
    return surface_cone(ray, hit, vec2<f32>(0.0, params.pixel_spread));
}

// The surface at a hit of a ray whose cone has width `cone.x` at its origin and spread
// angle `cone.y`: position, facing normals, texture coordinate and its footprint, and
// material.
fn surface_cone(ray: Ray, hit: Hit, cone: vec2<f32>) -> Surface {
    // Without TWO_LEVEL the only object is a mesh in world space (identity transform).
    var obj: Object;
    if TWO_LEVEL {
        obj = object_at(hit.object);
    }
    var s: Surface;
    s.position = ray.origin + hit.t * ray.dir;
    s.magnitude = abs(ray.origin) + abs(hit.t * ray.dir);
    s.uv = vec2<f32>(0.0);
    s.lod = NO_LOD;
    s.curvature = 0.0;
    var n_obj: vec3<f32>;
    var ns_obj: vec3<f32>;
    var dpdu = vec3<f32>(0.0);
    var dpdv = vec3<f32>(0.0);
    // Each of the two kinds of surface only where some lane of the row has one (see
    // `row_step`), and in those lanes.
    let on_mesh = !ANALYTIC || (MESHES && hit.prim != NO_HIT);
    var kinds = 1u;
    if ANALYTIC && MESHES {
        // Bit 0: some lane's surface is on a mesh, bit 1: on an analytic object.
        kinds = row_or(select(2u, 1u, on_mesh));
    } else if ANALYTIC {
        // Only analytic objects: a stand-in hit (object 0) is one of them.
        kinds = 2u;
    }
    if (kinds & 1u) != 0u {
        if on_mesh {
            let tri = triangle_at(hit.prim);
            let e1 = tri.v1 - tri.v0;
            let e2 = tri.v2 - tri.v0;
            n_obj = cross(e1, e2);
            ns_obj = n_obj;
            let w = 1.0 - hit.u - hit.v;
            var uv0 = vec2<f32>(0.0, 0.0);
            var uv1 = vec2<f32>(1.0, 0.0);
            var uv2 = vec2<f32>(0.0, 1.0);
            if VERTEX_ATTRIBUTES {
                let sh = shading_at(hit.prim);
                if sh.vertex0 != NO_VERTEX {
                    let a = vertex_at(sh.vertex0);
                    let b = vertex_at(sh.vertex1);
                    let c = vertex_at(sh.vertex2);
                    let n = w * a.normal + hit.u * b.normal + hit.v * c.normal;
                    if dot(n, n) > 0.0 {
                        ns_obj = n;
                    }
                    uv0 = vec2<f32>(a.u, a.v);
                    uv1 = vec2<f32>(b.u, b.v);
                    uv2 = vec2<f32>(c.u, c.v);
                }
            }
            if TEXTURES || BUMP {
                s.uv = w * uv0 + hit.u * uv1 + hit.v * uv2;
                let duv1 = uv1 - uv0;
                let duv2 = uv2 - uv0;
                let det = duv1.x * duv2.y - duv1.y * duv2.x;
                if det != 0.0 {
                    dpdu = (duv2.y * e1 - duv1.y * e2) / det;
                    dpdv = (duv1.x * e2 - duv2.x * e1) / det;
                }
            }
            s.material = tri.material;
            if TWO_LEVEL && obj.material != NO_MATERIAL {
                s.material = obj.material;
            }
        }
    }
    if ANALYTIC && (kinds & 2u) != 0u {
        if !on_mesh {
            let p = to_object_point(obj, ray.origin) + hit.t * to_object_vector(obj, ray.dir);
            let f = analytic_frame(obj.kind, hit.part, p);
            n_obj = f.normal;
            ns_obj = f.normal;
            s.uv = f.uv;
            dpdu = f.dpdu;
            dpdv = f.dpdv;
            s.material = obj.material;
            if SPHERES && obj.kind == OBJECT_SPHERE {
                s.curvature = 1.0;
                if TWO_LEVEL {
                    s.curvature = 1.0 / length(to_world_vector(obj, f.normal));
                }
            }
        }
    }
    var ng = normalize(n_obj);
    var ns = normalize(ns_obj);
    if TWO_LEVEL {
        ng = normalize(to_world_normal(obj, n_obj));
        ns = normalize(to_world_normal(obj, ns_obj));
    }
    if TEXTURES || BUMP {
        // The texture frame only in rows where some lane's material maps a texture.
        let mat = material_at(s.material);
        let normal_mapped_here = NORMAL_MAPS && mat.normal_map != NO_TEXTURE;
        let bumped = BUMP && mat.bump != NO_TEXTURE;
        if row_any((mat.texture != NO_TEXTURE) | normal_mapped_here | bumped) {
            var tu = dpdu;
            var tv = dpdv;
            if TWO_LEVEL {
                tu = to_world_vector(obj, dpdu);
                tv = to_world_vector(obj, dpdv);
            }
            let tangents = uv_tangents(mat, tu, tv);
            s.uv = uv_transform(mat, s.uv);
            s.lod = footprint_lod(cone, hit.t, ray.dir, ng, tangents.u, tangents.v);
            if row_any(normal_mapped_here) {
                let n = normal_mapped(ns, s.uv, tangents.u, tangents.v, mat, s.lod);
                if normal_mapped_here {
                    ns = n;
                }
            }
            if row_any(bumped) {
                let n = bump_normal(ns, s.uv, tangents.u, tangents.v, mat);
                if bumped {
                    ns = n;
                }
            }
        }
    }
    s.front = dot(ng, ray.dir) < 0.0;
    let facing = select(-1.0, 1.0, s.front);
    s.geo_normal = facing * ng;
    s.normal = facing * ns;
    return s;
}

// A ray origin just off the surface at p, on the side n (unit) points to; m is p's
// magnitude (`Surface::magnitude`).
fn offset_origin(p: vec3<f32>, n: vec3<f32>, m: vec3<f32>) -> vec3<f32> {
    let steps = vec3<i32>(OFFSET_ULPS * n);
    let moved = bitcast<vec3<f32>>(bitcast<vec3<i32>>(p) + select(steps, -steps, p < vec3<f32>(0.0)));
    return select(moved, p + OFFSET_FLOAT * m * n, abs(p) <= OFFSET_NEAR * m);
}

// The texture colour at a surface (white without a texture).
fn surface_texture(s: Surface, mat: Material) -> vec3<f32> {
    let textured = TEXTURES && mat.texture != NO_TEXTURE;
    var c = vec3<f32>(1.0);
    // TEXTURES outside the call too, so that naga decides the branch without textures
    // (src/gpu/specialise.rs) and the lookup is not compiled.
    if TEXTURES && row_any(textured) {
        let t = sample_filtered(mat.texture, s.uv, s.lod, mat.flags).rgb;
        if textured {
            c = t;
        }
    }
    return c;
}

// A spot light's share of its colour in direction `from_light` (unit, from the light):
// all inside the inner cone, none outside the outer one, and between them
// KHR_lights_punctual's smooth falloff (the squared linear ramp in the cosine).
fn spot_factor(light: Light, from_light: vec3<f32>) -> f32 {
    let cd = dot(light.direction, from_light);
    let range = light.cos_inner - light.cos_outer;
    if range <= 0.0 {
        return select(0.0, 1.0, cd >= light.cos_outer);
    }
    let f = clamp((cd - light.cos_outer) / range, 0.0, 1.0);
    return f * f;
}

// The diffuse colour at a surface (its albedo, for the AOV).
fn surface_albedo(s: Surface, mat: Material) -> vec3<f32> {
    return mat.diffuse * surface_texture(s, mat);
}

// The shadow ray from a surface to a light, and what the light's term needs.
struct LightRay {
    origin: vec3<f32>,
    // Unit t reaches a point light exactly.
    dir: vec3<f32>,
    t_max: f32,
    // Unit direction to the light, N·L and the light's colour at the surface.
    l: vec3<f32>,
    n_dot_l: f32,
    intensity: vec3<f32>,
    // Whether the ray is traced: `live` and the light in front of the surface.
    lit: bool,
}

// `origin` is the surface's point offset along its geometric normal (the same for every
// light: `offset_origin`).
fn light_ray(s: Surface, origin: vec3<f32>, light: Light, live: bool) -> LightRay {
    var r: LightRay;
    r.origin = origin;
    r.intensity = light.color;
    var spot = 1.0;
    if light.kind != LIGHT_DIRECTIONAL {
        let to_light = light.position - s.position;
        r.l = normalize(to_light);
        r.dir = light.position - origin;
        r.t_max = 1.0;
        if light.falloff == FALLOFF_INVERSE_SQUARE {
            r.intensity /= dot(to_light, to_light);
        }
        if light.kind == LIGHT_SPOT {
            spot = spot_factor(light, -r.l);
            r.intensity *= spot;
        }
    } else {
        r.l = -light.position;
        r.dir = r.l;
        r.t_max = T_INF;
    }
    r.n_dot_l = dot(s.normal, r.l);
    r.lit = live & (r.n_dot_l > 0.0) & (spot > 0.0);
    return r;
}

// A light's diffuse and specular term at a surface seen along `dir`, through
// `transmittance` (`diffuse` is the textured diffuse colour).
fn light_term(s: Surface, dir: vec3<f32>, mat: Material, diffuse: vec3<f32>, r: LightRay, transmittance: f32) -> vec3<f32> {
    let reflected = 2.0 * r.n_dot_l * s.normal - r.l;
    let r_dot_v = -dot(reflected, dir);
    var specular = vec3<f32>(0.0);
    if SPECULAR && r_dot_v > 0.0 {
        specular = mat.specular * pow(r_dot_v, mat.shininess);
    }
    return transmittance * r.intensity * (diffuse * r.n_dot_l + specular);
}

// The local (Phong) colour at a surface seen along `dir`, with a shadow ray per light.
fn shade_local(s: Surface, dir: vec3<f32>, mat: Material) -> vec3<f32> {
    let tex = surface_texture(s, mat);
    let diffuse = mat.diffuse * tex;
    var color = mat.emission + mat.ambient * tex * params.ambient;
    let origin = offset_origin(s.position, s.geo_normal, s.magnitude);
    for (var i = 0u; i < params.light_count; i++) {
        let r = light_ray(s, origin, light_at(i), true);
        if !r.lit {
            continue;
        }
        shadow_rays += 1u;
        let transmittance = traverse(r.origin, r.dir, r.t_max, true).transmittance;
        if transmittance == 0.0 {
            continue;
        }
        color += light_term(s, dir, mat, diffuse, r, transmittance);
    }
    return color;
}

// Four colours, of the four pixels a lane traces with PACKETS.
struct Quad {
    a: vec3<f32>,
    b: vec3<f32>,
    c: vec3<f32>,
    d: vec3<f32>,
}

// A surface seen along `dir`, as `shade_quad` takes it: shaded where `live` (else a
// stand-in for a camera ray that missed, which traces no shadow ray).
struct Shaded {
    s: Surface,
    dir: vec3<f32>,
    mat: Material,
    live: bool,
}

// The emission and ambient terms of a surface, and its textured diffuse colour.
fn local_colors(p: Shaded) -> mat2x3<f32> {
    let tex = surface_texture(p.s, p.mat);
    return mat2x3<f32>(p.mat.emission + p.mat.ambient * tex * params.ambient, p.mat.diffuse * tex);
}

// A light's term at a shaded surface for the shadow ray `r` that came back with `t`.
fn shaded_term(p: Shaded, diffuse: vec3<f32>, r: LightRay, t: Trace) -> vec3<f32> {
    if !r.lit | (t.transmittance == 0.0) {
        return vec3<f32>(0.0);
    }
    return light_term(p.s, p.dir, p.mat, diffuse, r, t.transmittance);
}

// `shade_local` for a lane's four surfaces (with PACKETS), whose `local_colors` are
// `k0` to `k3`: each light's four shadow rays in one walk of the row, which every lane
// takes part in.
fn shade_quad(p0: Shaded, p1: Shaded, p2: Shaded, p3: Shaded, k0: mat2x3<f32>, k1: mat2x3<f32>, k2: mat2x3<f32>, k3: mat2x3<f32>) -> Quad {
    var color = Quad(k0[0], k1[0], k2[0], k3[0]);
    let q0 = offset_origin(p0.s.position, p0.s.geo_normal, p0.s.magnitude);
    let q1 = offset_origin(p1.s.position, p1.s.geo_normal, p1.s.magnitude);
    let q2 = offset_origin(p2.s.position, p2.s.geo_normal, p2.s.magnitude);
    let q3 = offset_origin(p3.s.position, p3.s.geo_normal, p3.s.magnitude);
    for (var i = 0u; i < params.light_count; i++) {
        let light = light_at(i);
        let r0 = light_ray(p0.s, q0, light, p0.live);
        let r1 = light_ray(p1.s, q1, light, p1.live);
        let r2 = light_ray(p2.s, q2, light, p2.live);
        let r3 = light_ray(p3.s, q3, light, p3.live);
        shadow_rays += u32(r0.lit) + u32(r1.lit) + u32(r2.lit) + u32(r3.lit);
        let lit = vec4<bool>(r0.lit, r1.lit, r2.lit, r3.lit);
        // The walk only where some lane of the row faces the light (see `shade_row`).
        if row_any(any(lit)) {
            let rays = Rays4(r0.origin, r0.dir, r1.origin, r1.dir, r2.origin, r2.dir, r3.origin, r3.dir, vec4<f32>(r0.t_max, r1.t_max, r2.t_max, r3.t_max), lit);
            let t = traverse_row4(rays, true);
            color.a += shaded_term(p0, k0[1], r0, t.a);
            color.b += shaded_term(p1, k1[1], r1, t.b);
            color.c += shaded_term(p2, k2[1], r2, t.c);
            color.d += shaded_term(p3, k3[1], r3, t.d);
        }
    }
    return color;
}

// `shade_local` for the whole row, one surface per lane (with PACKETS and RAY_TREE):
// each light's shadow rays in one walk of the row, which every lane takes part in; a
// lane whose surface is not `live` traces none.
fn shade_row(p: Shaded) -> vec3<f32> {
    let k = local_colors(p);
    var color = k[0];
    let origin = offset_origin(p.s.position, p.s.geo_normal, p.s.magnitude);
    for (var i = 0u; i < params.light_count; i++) {
        let r = light_ray(p.s, origin, light_at(i), p.live);
        shadow_rays += u32(r.lit);
        // The shadow walk only where some lane of the row faces the light.
        if row_any(r.lit) {
            let t = traverse_row1(r.origin, r.dir, r.t_max, true, r.lit);
            color += shaded_term(p, k[1], r, t);
        }
    }
    return color;
}
