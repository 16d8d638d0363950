// The viewer's full-screen pass (src/view/display.rs): shows the film's sRGB bytes,
// encoded once on the host, pixel for pixel when the film has the window's size and
// stretched (nearest pixel) while the camera moves and the film is smaller.

// Must be kept in sync with `DisplayTarget` in src/view/display.rs.
struct DisplayTarget {
    // Size of the window's surface in pixels.
    size: vec2<f32>,
    pad: vec2<f32>,
}

@group(0) @binding(0) var image: texture_2d<f32>;
@group(0) @binding(1) var<uniform> target_size: DisplayTarget;

// One triangle that covers the screen.
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let size = textureDimensions(image);
    let scaled = floor(position.xy * vec2<f32>(size) / target_size.size);
    let pixel = min(vec2<u32>(max(scaled, vec2<f32>(0.0))), size - vec2<u32>(1u));
    return vec4<f32>(textureLoad(image, pixel, 0).rgb, 1.0);
}
