// Ray-primitive intersection: slabs, triangles, and the analytic primitives in their
// canonical object space (the report's chapter 3). Twin: src/cpu/intersect.rs.

// Larger than any distance in a scene.
const T_INF: f32 = 3.0e38;
const NO_HIT: u32 = 0xffffffffu;
// Parts of an analytic primitive (`Hit::part`).
const PART_SURFACE: u32 = 0u;
const PART_CAP_BASE: u32 = 1u;
const PART_CAP_TOP: u32 = 2u;

// The nearest intersection found so far. Triangles: `prim` is the triangle and (u, v)
// its barycentrics b1, b2. Analytic primitives: `prim` is NO_HIT and `part` says which
// surface of the primitive was hit.
struct Hit {
    t: f32,
    u: f32,
    v: f32,
    object: u32,
    prim: u32,
    part: u32,
}

fn no_hit(t_max: f32) -> Hit {
    return Hit(t_max, 0.0, 0.0, NO_HIT, NO_HIT, 0u);
}

// 1 / d with zero components replaced by a tiny positive number, so that slabs never
// produce NaN.
fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    return 1.0 / select(vec3<f32>(1e-30), d, abs(d) > vec3<f32>(1e-30));
}

// Scale of a slab test's exit distance that makes it conservative: 1 + 2 gamma(3) rounded
// up (Ize, "Robust BVH Ray Traversal", JCGT 2013), so that rounding never lets a ray slip
// past a box that holds its hit, flat boxes (a planar mesh) included.
const BOX_EXIT_SCALE: f32 = 1.0000005;

// `min` and `max` as a compare and a select, for the slab tests: with no NaN in reach
// (the slab distances of finite boxes and a safe inverse) the same values, and one x86
// `minps` or `maxps` each where WGSL's `min` and `max` add a NaN test and a blend
// (docs/performance.md, nineteenth stop). Twins: glam's `min` and `max`, the same
// without NaNs.
fn min2_of(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return select(b, a, a < b);
}

fn max2_of(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return select(b, a, a > b);
}

fn min3_of(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return select(b, a, a < b);
}

fn max3_of(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return select(b, a, a > b);
}

fn min1_of(a: f32, b: f32) -> f32 {
    return select(b, a, a < b);
}

fn max1_of(a: f32, b: f32) -> f32 {
    return select(b, a, a > b);
}

// Where the ray enters the box within [0, t_max], or T_INF when it misses.
fn box_entry(aabb_min: vec3<f32>, aabb_max: vec3<f32>, o: vec3<f32>, inv_d: vec3<f32>, t_max: f32) -> f32 {
    let t0 = (aabb_min - o) * inv_d;
    let t1 = (aabb_max - o) * inv_d;
    let near = min3_of(t0, t1);
    let far = max3_of(t0, t1);
    let t_enter = max1_of(max1_of(near.x, near.y), max1_of(near.z, 0.0));
    let t_exit = min1_of(min1_of(min1_of(far.x, far.y), far.z) * BOX_EXIT_SCALE, t_max);
    return select(T_INF, t_enter, t_enter <= t_exit);
}

// The axis along which d is largest in magnitude (ties go to the later axis).
fn dominant_axis(d: vec3<f32>) -> u32 {
    let a = abs(d);
    return select(select(2u, 1u, a.y > a.z), 0u, (a.x > a.y) & (a.x > a.z));
}

// The components of v in the ray frame of the watertight test: the ray's dominant axis
// kz last, the other two before it in cyclic order, swapped when the ray points down that
// axis (`flip`) so that the winding is kept.
fn ray_axes(v: vec3<f32>, kz: u32, flip: bool) -> vec3<f32> {
    var p = v;
    if kz == 0u {
        p = v.yzx;
    } else if kz == 1u {
        p = v.zxy;
    }
    return select(p, p.yxz, flip);
}

// Watertight ray/triangle test (Woop, Benthin and Wald, "Watertight Ray/Triangle
// Intersection", JCGT 2013). Returns (t, b1, b2) with t = T_INF on a miss; hits need
// 0 < t < t_max. The vertices are moved to the ray's origin and sheared so that the ray
// runs along +z; three 2D edge functions then decide the hit. A shared edge gives its two
// triangles the same two products in the other order, so exactly negated values: no ray
// passes between neighbours, and one at a shared vertex hits at least one of them. The
// distance is interpolated from the vertices' sheared z, accurate even for slivers.
fn intersect_triangle(tri: Triangle, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> vec3<f32> {
    let kz = dominant_axis(d);
    let flip = ray_axes(d, kz, false).z < 0.0;
    let dp = ray_axes(d, kz, flip);
    let sz = 1.0 / dp.z;
    let sx = dp.x * sz;
    let sy = dp.y * sz;
    let a = ray_axes(tri.v0 - o, kz, flip);
    let b = ray_axes(tri.v1 - o, kz, flip);
    let c = ray_axes(tri.v2 - o, kz, flip);
    let ax = a.x - sx * a.z;
    let ay = a.y - sy * a.z;
    let bx = b.x - sx * b.z;
    let by = b.y - sy * b.z;
    let cx = c.x - sx * c.z;
    let cy = c.y - sy * c.z;
    let u = cx * by - cy * bx;
    let v = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    // `&` and `|` on bools where both sides are cheap and pure: naga lowers `&&` and `||`
    // to an `if` that stores into a local (short-circuit), which Mesa 22.3's llvmpipe runs
    // with its masks (bench bunny 1.06x to 1.10x with this throughout the walks).
    let mixed = ((u < 0.0) | (v < 0.0) | (w < 0.0)) & ((u > 0.0) | (v > 0.0) | (w > 0.0));
    let det = u + v + w;
    let t_scaled = u * (sz * a.z) + v * (sz * b.z) + w * (sz * c.z);
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    let hit = !mixed & (det != 0.0) & (t > 0.0) & (t < t_max);
    return vec3<f32>(select(T_INF, t, hit), v * inv_det, w * inv_det);
}

// The two roots of a t^2 + 2 b t + c = 0 (t0 <= t1), or T_INF twice when there are none,
// for a ray against the unit sphere (or circle): `l2` is the squared distance of the
// ray's closest point from the centre, |o - (b / a) d|^2, which gives the discriminant
// without b^2 - a c's cancellation, and the second root is c / q (Ray Tracing Gems,
// 2019, ch. 7). Twin: `unit_roots` in src/cpu/intersect.rs.
fn unit_roots(a: f32, b: f32, c: f32, l2: f32) -> vec2<f32> {
    let disc = a * (1.0 - l2);
    if (disc < 0.0) | (a == 0.0) {
        return vec2<f32>(T_INF, T_INF);
    }
    let q = -b - select(sqrt(disc), -sqrt(disc), b < 0.0);
    let t0 = q / a;
    let t1 = select(c / q, t0, q == 0.0);
    return vec2<f32>(min(t0, t1), max(t0, t1));
}

// `unit_roots` of a ray o + t d against the unit sphere.
fn sphere_roots(o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    let a = dot(d, d);
    let b = dot(o, d);
    let l = o - (b / a) * d;
    return unit_roots(a, b, dot(o, o) - 1.0, dot(l, l));
}

// `unit_roots` of a ray's x and y against the unit circle (the infinite cylinder).
fn circle_roots(o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    let a = dot(d.xy, d.xy);
    let b = dot(o.xy, d.xy);
    let l = o.xy - (b / a) * d.xy;
    return unit_roots(a, b, dot(o.xy, o.xy) - 1.0, dot(l, l));
}

// Every crossing of an analytic primitive's surfaces, in object space: up to four
// candidate (t, part) pairs; a candidate is T_INF when it does not exist.
struct Crossings {
    t: vec4<f32>,
    part: vec4<u32>,
}

fn analytic_crossings(kind: u32, flags: u32, o: vec3<f32>, d: vec3<f32>) -> Crossings {
    var c = Crossings(vec4<f32>(T_INF), vec4<u32>(PART_SURFACE));
    switch kind {
        case OBJECT_SPHERE: {
            if SPHERES {
                let r = sphere_roots(o, d);
                c.t = vec4<f32>(r.x, r.y, T_INF, T_INF);
            }
        }
        case OBJECT_CYLINDER: {
            if CYLINDERS {
                let r = circle_roots(o, d);
                let z0 = o.z + r.x * d.z;
                let z1 = o.z + r.y * d.z;
                c.t.x = select(T_INF, r.x, (z0 >= 0.0) & (z0 <= 1.0));
                c.t.y = select(T_INF, r.y, (z1 >= 0.0) & (z1 <= 1.0));
                if (flags & OBJECT_FLAG_CAPS) != 0u && d.z != 0.0 {
                    let tb = -o.z / d.z;
                    let tt = (1.0 - o.z) / d.z;
                    let pb = o.xy + tb * d.xy;
                    let pt = o.xy + tt * d.xy;
                    c.t.z = select(T_INF, tb, dot(pb, pb) <= 1.0);
                    c.t.w = select(T_INF, tt, dot(pt, pt) <= 1.0);
                    c.part = vec4<u32>(PART_SURFACE, PART_SURFACE, PART_CAP_BASE, PART_CAP_TOP);
                }
            }
        }
        case OBJECT_QUAD: {
            if QUAD_SHAPES {
                if d.z != 0.0 {
                    let t = -o.z / d.z;
                    let p = o.xy + t * d.xy;
                    c.t.x = select(T_INF, t, (p.x >= 0.0) & (p.x <= 1.0) & (p.y >= 0.0) & (p.y <= 1.0));
                }
            }
        }
        case OBJECT_PLANE: {
            if PLANES {
                if d.z != 0.0 {
                    c.t.x = -o.z / d.z;
                }
            }
        }
        default: {}
    }
    return c;
}

// The object-space image of a world point and vector under `Object::world_to_object`.
fn to_object_point(obj: Object, p: vec3<f32>) -> vec3<f32> {
    let h = vec4<f32>(p, 1.0);
    return vec3<f32>(dot(obj.world_to_object[0], h), dot(obj.world_to_object[1], h), dot(obj.world_to_object[2], h));
}

fn to_object_vector(obj: Object, v: vec3<f32>) -> vec3<f32> {
    let h = vec4<f32>(v, 0.0);
    return vec3<f32>(dot(obj.world_to_object[0], h), dot(obj.world_to_object[1], h), dot(obj.world_to_object[2], h));
}

// An object-space normal in world space: the transpose of world_to_object's linear part
// (the inverse transpose of object_to_world). Not normalised.
fn to_world_normal(obj: Object, n: vec3<f32>) -> vec3<f32> {
    return n.x * obj.world_to_object[0].xyz + n.y * obj.world_to_object[1].xyz + n.z * obj.world_to_object[2].xyz;
}

// An object-space tangent vector in world space (object_to_world's linear part, the
// inverse of world_to_object's, by cofactors).
fn to_world_vector(obj: Object, v: vec3<f32>) -> vec3<f32> {
    let r0 = obj.world_to_object[0].xyz;
    let r1 = obj.world_to_object[1].xyz;
    let r2 = obj.world_to_object[2].xyz;
    let c0 = cross(r1, r2);
    let c1 = cross(r2, r0);
    let c2 = cross(r0, r1);
    let det = dot(r0, c0);
    return (v.x * c0 + v.y * c1 + v.z * c2) / det;
}
