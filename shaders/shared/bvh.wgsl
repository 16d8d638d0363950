// Traversal of the two-level BVH: one loop with a fixed private stack walks the
// top-level BVH over objects and, on reaching a mesh instance, that mesh's BVH in object
// space (the report's chapter 8). Twin: src/cpu/bvh.rs.

// Deep enough for a top-level BVH of depth 24 above a bottom-level BVH of depth 40.
const STACK_SIZE: u32 = 64u;

struct Trace {
    // Closest-hit rays: the nearest hit.
    hit: Hit,
    // Shadow rays: the product of the transparencies of every surface crossed.
    transmittance: f32,
}

// Test an analytic object; returns true when a shadow ray is fully blocked.
fn visit_analytic(index: u32, origin: vec3<f32>, dir: vec3<f32>, shadow: bool, result: ptr<function, Trace>) -> bool {
    let obj = objects[index];
    let c = analytic_crossings(obj.kind, obj.flags, to_object_point(obj, origin), to_object_vector(obj, dir));
    for (var i = 0u; i < 4u; i++) {
        let t = c.t[i];
        if t > 0.0 && t < (*result).hit.t {
            if shadow {
                if !TRANSPARENT_SHADOWS {
                    (*result).transmittance = 0.0;
                    return true;
                }
                (*result).transmittance *= materials[obj.material].transparency;
                if (*result).transmittance == 0.0 {
                    return true;
                }
            } else {
                (*result).hit = Hit(t, 0.0, 0.0, index, NO_HIT, c.part[i]);
            }
        }
    }
    return false;
}

// Trace a ray through the scene for t in (0, t_max). Closest-hit rays return the
// nearest hit; shadow rays (`shadow`) return the transmittance and stop at the first
// opaque surface. `dir` need not be unit length: t is measured in units of it.
fn traverse(origin: vec3<f32>, dir: vec3<f32>, t_max: f32, shadow: bool) -> Trace {
    var result = Trace(no_hit(t_max), 1.0);
    if ANALYTIC {
        for (var i = params.unbounded_first; i < params.unbounded_first + params.unbounded_count; i++) {
            if visit_analytic(i, origin, dir, shadow, &result) {
                return result;
            }
        }
    }
    if params.tlas_size == 0u {
        return result;
    }
    var o = origin;
    var d = dir;
    var inv_d = safe_inverse(dir);
    if box_entry(nodes[0].aabb_min, nodes[0].aabb_max, o, inv_d, result.hit.t) == T_INF {
        return result;
    }
    var stack: array<u32, STACK_SIZE>;
    var sp = 0u;
    // The stack depth at which the current mesh instance was entered (NO_HIT: in the
    // top level), and that instance.
    var blas_sp = NO_HIT;
    var instance = 0u;
    var instance_material = NO_MATERIAL;
    var index = 0u;
    if !TWO_LEVEL {
        // One mesh in world space: straight into its BVH, never back out.
        blas_sp = 0u;
        index = objects[0].root;
    }
    loop {
        let node = nodes[index];
        if node.prim_count == 0u {
            let l = node.left_first;
            let left = nodes[l];
            let right = nodes[l + 1u];
            let tl = box_entry(left.aabb_min, left.aabb_max, o, inv_d, result.hit.t);
            let tr = box_entry(right.aabb_min, right.aabb_max, o, inv_d, result.hit.t);
            if tl != T_INF || tr != T_INF {
                // Visit the nearer child first; keep the other for later.
                if tl <= tr {
                    index = l;
                    if tr != T_INF {
                        stack[sp] = l + 1u;
                        sp += 1u;
                    }
                } else {
                    index = l + 1u;
                    if tl != T_INF {
                        stack[sp] = l;
                        sp += 1u;
                    }
                }
                continue;
            }
        } else if !TWO_LEVEL || blas_sp != NO_HIT {
            for (var k = node.left_first; k < node.left_first + node.prim_count; k++) {
                let r = intersect_triangle(triangles[k], o, d, result.hit.t);
                if r.x != T_INF {
                    if shadow {
                        if !TRANSPARENT_SHADOWS {
                            result.transmittance = 0.0;
                            return result;
                        }
                        let m = select(triangles[k].material, instance_material, instance_material != NO_MATERIAL);
                        result.transmittance *= materials[m].transparency;
                        if result.transmittance == 0.0 {
                            return result;
                        }
                    } else {
                        result.hit = Hit(r.x, r.y, r.z, instance, k, PART_SURFACE);
                    }
                }
            }
        } else {
            // A top-level leaf holds one object.
            let k = node.left_first;
            let obj = objects[k];
            if obj.kind == OBJECT_MESH {
                o = to_object_point(obj, origin);
                d = to_object_vector(obj, dir);
                inv_d = safe_inverse(d);
                instance = k;
                instance_material = obj.material;
                blas_sp = sp;
                index = obj.root;
                continue;
            }
            if ANALYTIC && visit_analytic(k, origin, dir, shadow, &result) {
                return result;
            }
        }
        if TWO_LEVEL && sp == blas_sp {
            // The instance's BVH is done: back to the world ray.
            o = origin;
            d = dir;
            inv_d = safe_inverse(dir);
            blas_sp = NO_HIT;
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        index = stack[sp];
    }
    return result;
}
