//! The trace stage. Twin of `shaders/trace.wgsl`.

use super::SceneView;
use super::camera::{Ray, camera_ray};
use super::intersect::{NO_HIT, T_INF};
use super::sampling::sample_offset;
use super::shade::{
    RayCounts, Shaded, Surface, offset_origin, shade_local, shade_quad, surface_albedo,
    surface_at, surface_cone,
};
use crate::types::{AovSample, Material, PARAMS_AOVS, Sample, Tile};
use glam::{Vec2, Vec3};

/// Deep enough for the ray tree of the largest max_depth.
pub const TASK_STACK_SIZE: usize = crate::frame::TASK_STACK_MAX as usize;

/// A ray of the ray tree still to be traced, with the weight of its contribution.
#[derive(Clone, Copy, Debug, Default)]
struct RayTask {
    origin: Vec3,
    depth: u32,
    dir: Vec3,
    weight: Vec3,
    /// The ray cone: width at the origin and spread angle.
    cone: Vec2,
}

/// The cone of a secondary ray leaving a surface that a cone hit at distance t: as wide
/// as the footprint, its spread grown by a curved mirror (twice the normal's change
/// across the footprint; a concave side narrows it). Refraction keeps the spread.
fn secondary_cone(cone: Vec2, t: f32, s: &Surface, reflected: bool) -> Vec2 {
    let width = (cone.x + cone.y * t).abs();
    let mut spread = cone.y;
    if reflected {
        spread += if s.front { 2.0 } else { -2.0 } * s.curvature * width;
    }
    Vec2::new(width, spread)
}

/// Snell refraction of unit `dir` at unit normal `n` with eta = n_from / n_to; zero on
/// total internal reflection.
pub fn refract_dir(dir: Vec3, n: Vec3, eta: f32) -> Vec3 {
    let cos_i = -dir.dot(n);
    let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    if k < 0.0 {
        return Vec3::ZERO;
    }
    eta * dir + (eta * cos_i - k.sqrt()) * n
}

/// Mirror reflection of `dir` at unit normal `n`.
pub fn reflect_dir(dir: Vec3, n: Vec3) -> Vec3 {
    dir - 2.0 * dir.dot(n) * n
}

/// A ray tree's stack of rays still to be traced.
struct Children<'a> {
    tasks: &'a mut [RayTask; TASK_STACK_SIZE],
    count: &'a mut usize,
}

/// The children of ray `task` (direction `dir`) that hit surface `s` of material `mat` at
/// distance `t`: the refracted ray, then the reflected one, pushed on the stack; none at
/// max_depth. Twin of `push_children` in `shaders/trace.wgsl`.
fn push_children(
    scene: &SceneView,
    task: &RayTask,
    (dir, t): (Vec3, f32),
    (s, mat): (&Surface, &Material),
    stack: Children,
    counts: &mut RayCounts,
) {
    if task.depth >= scene.params.max_depth {
        return;
    }
    let mut reflect_weight = mat.reflectivity;
    if mat.transparency > 0.0 {
        let eta = if s.front { 1.0 / mat.ior } else { mat.ior };
        let refracted = refract_dir(dir, s.normal, eta);
        if refracted == Vec3::ZERO {
            reflect_weight += mat.transparency;
        } else {
            stack.tasks[*stack.count] = RayTask {
                origin: offset_origin(s.position, -s.geo_normal, s.magnitude),
                depth: task.depth + 1,
                dir: refracted.normalize(),
                weight: task.weight * mat.transparency,
                cone: secondary_cone(task.cone, t, s, false),
            };
            *stack.count += 1;
            counts.secondary += 1;
        }
    }
    if reflect_weight > 0.0 {
        stack.tasks[*stack.count] = RayTask {
            origin: offset_origin(s.position, s.geo_normal, s.magnitude),
            depth: task.depth + 1,
            dir: reflect_dir(dir, s.normal),
            weight: task.weight * reflect_weight,
            cone: secondary_cone(task.cone, t, s, true),
        };
        *stack.count += 1;
        counts.secondary += 1;
    }
}

/// The first ray of a camera ray's tree.
fn camera_task(scene: &SceneView, primary: &Ray) -> RayTask {
    RayTask {
        origin: primary.origin,
        depth: 0,
        dir: primary.dir,
        weight: Vec3::ONE,
        cone: Vec2::new(0.0, scene.params.pixel_spread),
    }
}

/// The radiance along a camera ray, walking the ray tree to depth max_depth, and what
/// the camera ray hit first.
pub fn trace_radiance(
    scene: &SceneView,
    primary: Ray,
    counts: &mut RayCounts,
) -> (Vec3, AovSample) {
    let p = scene.params;
    if !scene.features.ray_tree {
        return trace_primary(scene, primary, counts);
    }
    let mut tasks = [RayTask::default(); TASK_STACK_SIZE];
    tasks[0] = camera_task(scene, &primary);
    let mut count = 1;
    let mut color = Vec3::ZERO;
    let mut primary_aov = NO_AOV;
    while count > 0 {
        count -= 1;
        let task = tasks[count];
        let ray = Ray {
            origin: task.origin,
            dir: task.dir,
        };
        let hit = scene.trace(ray.origin, ray.dir, T_INF, false).hit;
        if hit.object == NO_HIT {
            color += task.weight * Vec3::from(p.background);
            continue;
        }
        let s = surface_cone(scene, &ray, &hit, task.cone);
        let mat = &scene.materials[s.material as usize];
        if scene.features.aovs && task.depth == 0 {
            primary_aov = surface_aov(scene, &s, mat, hit.t);
        }
        let local_weight = 1.0 - mat.reflectivity - mat.transparency;
        if local_weight > 0.0 {
            color += task.weight * local_weight * shade_local(scene, &s, ray.dir, mat, counts);
        }
        let children = Children { tasks: &mut tasks, count: &mut count };
        push_children(scene, &task, (ray.dir, hit.t), (&s, mat), children, counts);
    }
    (color, primary_aov)
}

/// The AOVs of a camera ray that hits nothing (depth -1).
const NO_AOV: AovSample = AovSample {
    depth: -1.0,
    normal_x: 0.0,
    normal_y: 0.0,
    normal_z: 0.0,
    albedo_r: 0.0,
    albedo_g: 0.0,
    albedo_b: 0.0,
};

/// The AOVs of a camera ray's first hit, `t` along it, on surface `s`.
fn surface_aov(scene: &SceneView, s: &Surface, mat: &Material, t: f32) -> AovSample {
    let albedo = surface_albedo(scene, s, mat);
    AovSample {
        depth: t,
        normal_x: s.normal.x,
        normal_y: s.normal.y,
        normal_z: s.normal.z,
        albedo_r: albedo.x,
        albedo_g: albedo.y,
        albedo_b: albedo.z,
    }
}

/// The radiance along a camera ray when no secondary ray is traced (`ray_tree` off): the
/// same as [`trace_radiance`]'s first step. Twin of `trace_primary` in `shaders/trace.wgsl`.
pub fn trace_primary(scene: &SceneView, ray: Ray, counts: &mut RayCounts) -> (Vec3, AovSample) {
    let mut aov = NO_AOV;
    let hit = scene.trace(ray.origin, ray.dir, T_INF, false).hit;
    if hit.object == NO_HIT {
        return (Vec3::from(scene.params.background), aov);
    }
    let s = surface_at(scene, &ray, &hit);
    let mat = &scene.materials[s.material as usize];
    if scene.features.aovs {
        aov = surface_aov(scene, &s, mat, hit.t);
    }
    let local_weight = 1.0 - mat.reflectivity - mat.transparency;
    if local_weight > 0.0 {
        return (
            local_weight * shade_local(scene, &s, ray.dir, mat, counts),
            aov,
        );
    }
    (Vec3::ZERO, aov)
}

/// Trace one pixel's samples of a tile's batch into `out` (`tile.sample_count` of them)
/// and, with AOVs on, their first hits into `aov_out`.
pub fn trace_pixel(
    scene: &SceneView,
    tile: &Tile,
    px: u32,
    py: u32,
    out: &mut [Sample],
    aov_out: &mut [AovSample],
    counts: &mut RayCounts,
) {
    let aovs = scene.params.flags & PARAMS_AOVS != 0;
    for (s, sample) in out.iter_mut().enumerate() {
        let offset = sample_offset(scene, px, py, tile.sample_first + s as u32);
        let x = px as f32 + offset.x;
        let y = py as f32 + offset.y;
        let (radiance, aov) = trace_radiance(scene, camera_ray(scene, x, y), counts);
        *sample = Sample {
            x,
            y,
            r: radiance.x,
            g: radiance.y,
            b: radiance.z,
        };
        if aovs {
            aov_out[s] = aov;
        }
    }
}

/// Whether this scene's camera rays are traced four at a time ([`trace_pixels4`]):
/// through the BVH (brute force, the reference, traces ray by ray).
pub fn quads(scene: &SceneView) -> bool {
    scene.traversal == super::Traversal::Bvh
}

/// [`trace_primary`] for four camera rays (those `live`) in one packet walk, then each
/// light's four shadow rays in one more ([`shade_quad`]). Twin of
/// `trace_quad` in `shaders/trace.wgsl`.
pub fn trace_quad(
    scene: &SceneView,
    rays: &[Ray; 4],
    live: [bool; 4],
    counts: &mut RayCounts,
) -> [(Vec3, AovSample); 4] {
    use super::packet::{Rays4, trace4};
    let packet = Rays4 {
        origin: rays.map(|r| r.origin),
        dir: rays.map(|r| r.dir),
        t_max: [T_INF; 4],
        live,
    };
    let t = trace4(scene, &packet, false);
    let mut found: [Option<(Surface, &Material)>; 4] = [None; 4];
    let mut shaded: [Option<Shaded>; 4] = [None; 4];
    let mut local_weight = [0.0; 4];
    for i in 0..4 {
        if live[i] && t[i].hit.object != NO_HIT {
            let s = surface_at(scene, &rays[i], &t[i].hit);
            let mat = &scene.materials[s.material as usize];
            found[i] = Some((s, mat));
            local_weight[i] = 1.0 - mat.reflectivity - mat.transparency;
            if local_weight[i] > 0.0 {
                let dir = rays[i].dir;
                shaded[i] = Some(Shaded { s, dir, mat });
            }
        }
    }
    let local = shade_quad(scene, &shaded, counts);
    let mut out = [(Vec3::from(scene.params.background), NO_AOV); 4];
    for i in 0..4 {
        if let Some((s, mat)) = &found[i] {
            if scene.features.aovs {
                out[i].1 = surface_aov(scene, s, mat, t[i].hit.t);
            }
            out[i].0 = if local_weight[i] > 0.0 {
                local_weight[i] * local[i]
            } else {
                Vec3::ZERO
            };
        }
    }
    out
}

/// [`trace_radiance`] for four camera rays (those `live`), in step: at each step every
/// ray tree that is not done gives its next ray, and the four are traced in one packet
/// walk, then each light's shadow rays in one more ([`shade_quad`]); each tree's rays in
/// the order it takes them alone, so the same sums. Twin of `trace_radiance_row` in
/// `shaders/trace.wgsl`.
pub fn trace_radiance4(
    scene: &SceneView,
    rays: &[Ray; 4],
    live: [bool; 4],
    counts: &mut RayCounts,
) -> [(Vec3, AovSample); 4] {
    use super::packet::{Rays4, trace4};
    let background = Vec3::from(scene.params.background);
    let mut tasks = [[RayTask::default(); TASK_STACK_SIZE]; 4];
    let mut count = [0usize; 4];
    for i in 0..4 {
        tasks[i][0] = camera_task(scene, &rays[i]);
        count[i] = live[i] as usize;
    }
    let mut out = [(Vec3::ZERO, NO_AOV); 4];
    let mut task = [RayTask::default(); 4];
    while count.iter().any(|&c| c > 0) {
        let mut packet = Rays4 {
            origin: [Vec3::ZERO; 4],
            dir: [Vec3::Z; 4],
            t_max: [T_INF; 4],
            live: [false; 4],
        };
        for i in 0..4 {
            if count[i] == 0 {
                continue;
            }
            count[i] -= 1;
            task[i] = tasks[i][count[i]];
            (packet.origin[i], packet.dir[i], packet.live[i]) = (task[i].origin, task[i].dir, true);
        }
        let t = trace4(scene, &packet, false);
        let mut found: [Option<(Surface, &Material)>; 4] = [None; 4];
        let mut shaded: [Option<Shaded>; 4] = [None; 4];
        for i in (0..4).filter(|&i| packet.live[i]) {
            let hit = &t[i].hit;
            if hit.object == NO_HIT {
                out[i].0 += task[i].weight * background;
                continue;
            }
            let ray = Ray {
                origin: task[i].origin,
                dir: task[i].dir,
            };
            let s = surface_cone(scene, &ray, hit, task[i].cone);
            let mat = &scene.materials[s.material as usize];
            if scene.features.aovs && task[i].depth == 0 {
                out[i].1 = surface_aov(scene, &s, mat, hit.t);
            }
            found[i] = Some((s, mat));
            if 1.0 - mat.reflectivity - mat.transparency > 0.0 {
                shaded[i] = Some(Shaded { s, dir: ray.dir, mat });
            }
        }
        let local = shade_quad(scene, &shaded, counts);
        for i in 0..4 {
            let Some((s, mat)) = &found[i] else {
                continue;
            };
            if shaded[i].is_some() {
                let local_weight = 1.0 - mat.reflectivity - mat.transparency;
                out[i].0 += task[i].weight * local_weight * local[i];
            }
            let children = Children {
                tasks: &mut tasks[i],
                count: &mut count[i],
            };
            push_children(scene, &task[i], (task[i].dir, t[i].hit.t), (s, mat), children, counts);
        }
    }
    out
}

/// [`trace_pixel`] for four neighbouring pixels of a row, `px..px + 4` (those below
/// `end`), sample by sample through [`trace_quad`]; `out` and `aov_out` hold the
/// pixels' samples one pixel after the other.
pub fn trace_pixels4(
    scene: &SceneView,
    tile: &Tile,
    (px, py, end): (u32, u32, u32),
    out: &mut [Sample],
    aov_out: &mut [AovSample],
    counts: &mut RayCounts,
) {
    let spp = tile.sample_count as usize;
    let aovs = scene.params.flags & PARAMS_AOVS != 0;
    let live = [0, 1, 2, 3].map(|i| px + i < end);
    for s in 0..spp {
        let mut at = [Vec2::ZERO; 4];
        let mut rays = [Ray {
            origin: Vec3::ZERO,
            dir: Vec3::Z,
        }; 4];
        for i in 0..4 {
            let x = (px + i as u32).min(end - 1);
            let offset = sample_offset(scene, x, py, tile.sample_first + s as u32);
            at[i] = Vec2::new(x as f32 + offset.x, py as f32 + offset.y);
            rays[i] = camera_ray(scene, at[i].x, at[i].y);
        }
        let traced = if scene.features.ray_tree {
            trace_radiance4(scene, &rays, live, counts)
        } else {
            trace_quad(scene, &rays, live, counts)
        };
        for i in (0..4).filter(|&i| live[i]) {
            let (c, aov) = traced[i];
            out[i * spp + s] = Sample {
                x: at[i].x,
                y: at[i].y,
                r: c.x,
                g: c.y,
                b: c.z,
            };
            if aovs {
                aov_out[i * spp + s] = aov;
            }
        }
    }
}
