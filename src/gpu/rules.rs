//! Which forms of the trace suit which device: the rules measured on lavapipe
//! (docs/performance.md), each with a `STRAHL_*` switch for measuring.

use super::wavefront;

/// `STRAHL_{name}=0|1` when set, for measuring; else `default`.
fn switch(name: &str, default: bool) -> bool {
    match std::env::var(format!("STRAHL_{name}")).as_deref().map(str::trim) {
        Ok("0") => false,
        Ok("1") => true,
        _ => default,
    }
}

/// Whether the row packets should walk a flat scene's mesh instances as a list (each
/// instance entered in turn, in row packets) on a device of `device_type`: on lavapipe
/// (a CPU adapter), where the list was 1.27x faster than the per-lane top-level walk on
/// Mesa 22.3 at the fourth stop and, since the row loads of the twelfth, 1.2x to 1.6x
/// faster on Mesa 25 as well (it was 1.7x slower there before them; docs/performance.md,
/// thirteenth stop). Not measured on a GPU, whose lanes walk alone as before.
/// `STRAHL_INSTANCE_LISTS=0|1` decides instead, for measuring.
pub fn instance_lists_suit(device_type: wgpu::DeviceType) -> bool {
    switch("INSTANCE_LISTS", device_type == wgpu::DeviceType::Cpu)
}

/// Whether the trace stage should read the geometry arrays (BVH nodes, triangles, their
/// shading data and vertices, packed nodes, objects, materials, the texture table and
/// texels) from read-only storage textures (`textureLoad`) instead of storage buffers on
/// a device of `device_type`: on lavapipe (a CPU adapter), whose image load is one AVX2
/// gather per word where Mesa 22.3 loads a storage buffer lane by lane; Mesa 25's storage
/// buffers gather too, and the storage textures were still faster there: frames 1.0x to
/// 1.66x faster on Mesa 22.3 (sampled textures, sixth stop; storage ones 1.04x to 1.5x
/// more) and 1.02x to 1.29x on Mesa 25 (docs/performance.md, nineteenth stop). Not
/// measured on a GPU. `STRAHL_GEOMETRY_TEXTURES=0|1` decides instead.
pub fn geometry_textures_suit(device_type: wgpu::DeviceType) -> bool {
    switch("GEOMETRY_TEXTURES", device_type == wgpu::DeviceType::Cpu)
}

/// Whether `adapter` reads the geometry textures' formats (`R32Uint`, `Rgba32Uint`) as
/// read-only storage textures, the form the geometry textures take: lavapipe's texel
/// fetch from a sampled texture works out a mip level lane by lane (a call of about 75
/// instructions a word on Mesa 22.3), its storage image load does not (frames 1.04x to
/// 1.5x faster than sampled textures on Mesa 22.3; on Mesa 25 sampled textures were
/// slower than its storage buffers, storage textures faster: docs/performance.md,
/// nineteenth stop). WebGPU guarantees both (wgpu's `guaranteed_format_features`), so
/// this only guards against an adapter that breaks the guarantee.
pub fn reads_storage_textures(adapter: &wgpu::Adapter) -> bool {
    super::split::TEXTURE_FORMATS.iter().all(|&f| {
        let flags = adapter.get_texture_format_features(f).flags;
        flags.contains(wgpu::TextureFormatFeatureFlags::STORAGE_READ_ONLY)
    })
}

/// Which scenes the row packets should trace in the wavefront form (shared/wavefront.wgsl)
/// on a device of `device_type`: on lavapipe (a CPU adapter), whose llvmpipe runs every
/// line of a kernel for every row, those with a heavy shading block, bump maps or a ray
/// tree over textures (frames 1.05x to 1.37x on Mesa 22.3 and 25; untextured ray trees
/// 0.84x to 1.0x, colour textures without a ray tree 0.89x to 0.98x: docs/performance.md,
/// fourteenth stop); elsewhere none (not measured on a GPU). `STRAHL_WAVEFRONT=0|1`
/// (none, all) decides instead, for measuring.
pub fn wavefront_suits(device_type: wgpu::DeviceType) -> wavefront::WaveUse {
    use wavefront::WaveUse;
    match std::env::var("STRAHL_WAVEFRONT").as_deref().map(str::trim) {
        Ok("0") => WaveUse::None,
        Ok("1") => WaveUse::All,
        _ if device_type == wgpu::DeviceType::Cpu => WaveUse::HeavyShading,
        _ => WaveUse::None,
    }
}

/// Whether flat scenes that fit them (`Features::fits_flat_quads`: no texture, bump map,
/// instance or ray tree) take the row packets' quads: never by default. Paired on
/// lavapipe (twenty-first stop, docs/performance.md), example.toml's frames were 1.28x
/// faster at 1 spp on Mesa 22.3 and 25 but only 1.11x at 8 spp, scan.toml 0.94x to 1.05x
/// at 320x240, and the stage compiled 0.3 s (Mesa 22.3) to 1.0 s (Mesa 25) longer: cold
/// renders of example.toml at 20 and 64 spp took longer with them. `STRAHL_FLAT_QUADS=1`
/// turns them on, for measuring (`STRAHL_QUADS=0` keeps every scene off the quads).
pub fn flat_quads_suit() -> bool {
    switch("FLAT_QUADS", false)
}

/// Whether subgroups of `min..=max` lanes suit the row packets: the packet walk loads a
/// node's 8 words in lanes 0-7 and reduces over exactly 8 lanes.
pub fn packets_fit(min: u32, max: u32) -> bool {
    min == 8 && max == 8
}

