// The uniform buffers of every stage (bindings 0 and 1) and their private copies
// `params` and `tile`, which each entry point fills first (`load_uniforms`).
//
// Why the copies: lavapipe (Mesa 22.3) "inlines" every uniform-buffer word read at a
// constant offset that an `if` or a loop bound depends on. It clones the shader with
// those words' current values as constants and compiles it again whenever the pipeline
// is bound anew, with no cache of its own: every frame of `strahl bench` or `strahl
// view` paid a whole LLVM compile (2.6 s against 0.23 s per frame with Mesa's shader
// cache off, 10% with it on; Mesa 25 keeps one compile per distinct set of values). Read
// at an offset that comes from another uniform word (`zero`, always 0), no word counts
// as inlinable; the offset is still the same in every lane, so llvmpipe reads each word
// with one scalar load, as before.
@group(0) @binding(0) var<uniform> params_uniform: array<Params, 1>;
@group(0) @binding(1) var<uniform> tile_uniform: array<Tile, 1>;

var<private> params: Params;
var<private> tile: Tile;

// Copy both uniform buffers into `params` and `tile`; called first by every entry point.
fn load_uniforms() {
    let k = tile_uniform[0].zero;
    params = params_uniform[k];
    tile = tile_uniform[k];
}

// `n`, in a form the compiler cannot see through (`tile.zero` is 0 at run time): a loop
// up to it is not unrolled, so that its body is compiled once (see `bilinear`).
fn opaque(n: u32) -> u32 {
    return n + tile.zero;
}
