// The pinhole camera. Twin: src/cpu/camera.rs.

struct Ray {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

// The ray through image position (x, y) in pixels (y down, (0, 0) the top-left corner).
fn camera_ray(x: f32, y: f32) -> Ray {
    let sx = 2.0 * x / f32(params.width) - 1.0;
    let sy = 1.0 - 2.0 * y / f32(params.height);
    let dir = normalize(params.camera_forward + sx * params.camera_right + sy * params.camera_up);
    return Ray(params.camera_origin, dir);
}
