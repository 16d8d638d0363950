// The ray tree with the row packets (shaders/trace.wgsl's `main_rows`): each lane takes
// the next ray of its tree, and the row walks the BVH for them together, then for each
// light's shadow rays. Twin: `trace_radiance` in src/cpu/trace.rs (the same tree, ray by
// ray). Uses the trace stage's task stack (`tasks`, `push_children`) and lights
// (`light_at`).

// One step of the row's ray tree (with PACKETS), taken by all lanes of the row together:
// the ray's nearest hit (`has`: the lane has a ray this step), its surface (cone `cone`)
// and material, and what it adds to the colour with weight `weight`: the background
// where it missed, else its local colour's share, shaded with the whole row's shadow
// walks. With AOVS, the `first` ray's hit is the camera ray's AOV sample.
struct RowStep {
    hit: Hit,
    s: Surface,
    mat: Material,
    found: bool,
    color: vec3<f32>,
}

fn row_step(ray: Ray, has: bool, cone: vec2<f32>, weight: vec3<f32>, first: bool) -> RowStep {
    return row_shade(ray, traverse_row1(ray.origin, ray.dir, T_INF, false, has).hit, has, cone, weight, first);
}

// `row_step` for the ray's nearest hit `hit`, found already.
fn row_shade(ray: Ray, hit: Hit, has: bool, cone: vec2<f32>, weight: vec3<f32>, first: bool) -> RowStep {
    let found = has & (hit.object != NO_HIT);
    var step = RowStep(hit, Surface(), Material(), found, vec3<f32>(0.0));
    if has & !found {
        step.color = weight * params.background;
    }
    // The surface, material and shading only where some lane of the row needs them: the
    // condition is the row's, so Mesa 25's lavapipe branches over the block; Mesa 22.3's
    // runs it with every lane masked off but leaves its loops after one pass
    // (docs/performance.md, eleventh stop).
    if row_any(found) {
        step.s = surface_cone(ray, hit_or_stand_in(hit), cone);
        step.mat = material_at(step.s.material);
        if AOVS && found && first {
            let albedo = surface_albedo(step.s, step.mat);
            primary_aov = AovSample(hit.t, step.s.normal.x, step.s.normal.y, step.s.normal.z, albedo.r, albedo.g, albedo.b);
        }
        let local_weight = 1.0 - step.mat.reflectivity - step.mat.transparency;
        let lit = found & (local_weight > 0.0);
        if row_any(lit) {
            let local = shade_row(Shaded(step.s, ray.dir, step.mat, lit));
            if lit {
                step.color = weight * local_weight * local;
            }
        }
    }
    return step;
}

// `trace_radiance` for the whole row (with PACKETS), one camera ray per lane, traced
// where `live`: at each step every lane takes the next ray of its ray tree and the row
// walks the BVH for them together, then for each light's shadow rays (`shade_row`);
// lanes whose tree is done ride along dead until the row's trees are all done. Every
// lane of the row takes part in every walk. lavapipe on Mesa 22.3 runs every branch,
// and one more pass of a loop whose exit test is at its top, with every lane masked off
// (docs/performance.md): so the loop tests at its end (1.04x to 1.2x on room, water and
// reflection), and without RAY_TREE the camera ray is the one step, with no task stack
// and no loop (1.2x to 1.7x).
// Each entry point holds one copy of the step without RAY_TREE (a branch on whether
// the hit is given would hold two, and the driver would compile both).
fn trace_radiance_row(primary: Ray, live: bool) -> vec3<f32> {
    if !RAY_TREE {
        primary_aov = miss_aov();
        return row_step(primary, live, camera_cone(), vec3<f32>(1.0), true).color;
    }
    return ray_tree_row(primary, live, Hit(), false);
}

// `trace_radiance_row` for a camera ray whose nearest hit `hit` the wavefront's first
// kernel found (shared/wavefront.wgsl, `main_shade`).
fn trace_radiance_row_from(primary: Ray, live: bool, hit: Hit) -> vec3<f32> {
    if !RAY_TREE {
        primary_aov = miss_aov();
        return row_shade(primary, hit, live, camera_cone(), vec3<f32>(1.0), true).color;
    }
    return ray_tree_row(primary, live, hit, true);
}

// A camera ray's cone: it starts at the eye with the pixel's spread.
fn camera_cone() -> vec2<f32> {
    return vec2<f32>(0.0, params.pixel_spread);
}

// `trace_radiance_row` with RAY_TREE, with the camera ray's hit `camera_hit` where
// `given`. The first step's walk is then skipped by a branch of the row (Mesa 22.3 runs
// it anyway, with every lane masked off: one pass of its loop).
fn ray_tree_row(primary: Ray, live: bool, camera_hit: Hit, given: bool) -> vec3<f32> {
    primary_aov = miss_aov();
    let cone = camera_cone();
    tasks[0] = RayTask(primary.origin, 0u, primary.dir, vec3<f32>(1.0), cone);
    var count = u32(live);
    var color = vec3<f32>(0.0);
    var camera_step = given;
    loop {
        let has = count != 0u;
        var task = tasks[0];
        if has {
            count -= 1u;
            task = tasks[count];
        }
        let ray = Ray(task.origin, task.dir);
        var hit = camera_hit;
        if !camera_step {
            hit = traverse_row1(ray.origin, ray.dir, T_INF, false, has).hit;
        }
        camera_step = false;
        let step = row_shade(ray, hit, has, task.cone, task.weight, task.depth == 0u);
        color += step.color;
        if step.found {
            push_children(task, ray.dir, step.hit.t, step.s, step.mat, &count);
        }
        continuing {
            break if !row_any(count != 0u);
        }
    }
    return color;
}
