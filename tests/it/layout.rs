//! Every Pod struct in `src/types.rs` has the size and field offsets that naga computes
//! for its WGSL twin of the same name in `shaders/shared/types.wgsl`.

use std::mem::{offset_of, size_of};
use strahl::gpu::shaders::STAGES;
use strahl::types::*;

/// (field name, Rust offset) of each field, in order.
macro_rules! fields {
    ($t:ty: $($f:ident),* $(,)?) => {
        (stringify!($t), size_of::<$t>(), vec![$((stringify!($f), offset_of!($t, $f))),*])
    };
}

fn wgsl_layout(name: &str) -> Option<(usize, Vec<(String, usize)>)> {
    for stage in STAGES {
        let module = stage.validate().unwrap();
        for (_, ty) in module.types.iter() {
            if ty.name.as_deref() != Some(name) {
                continue;
            }
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                let fields = members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
                    .collect();
                return Some((*span as usize, fields));
            }
        }
    }
    None
}

#[test]
fn pod_structs_match_naga_layouts() {
    let structs = [
        fields!(BvhNode: aabb_min, left_first, aabb_max, prim_count),
        fields!(PackedNode: bounds_a, bounds_b_children),
        fields!(Triangle: v0, material, v1, pad1, v2, pad2),
        fields!(TriangleShading: vertex0, vertex1, vertex2, pad0),
        fields!(Vertex: normal, u, v, pad0, pad1, pad2),
        fields!(Object: world_to_object, kind, material, root, flags),
        fields!(FlatBox: lo, hi),
        fields!(Material: ambient, shininess, diffuse, reflectivity, specular, transparency, uv_scale, ior, bump_strength, texture, bump, normal_map, flags, emission, normal_scale, uv_offset, uv_rotation),
        fields!(Light: position, kind, color, falloff, direction, cos_inner, cos_outer, pad0, pad1, pad2),
        fields!(TextureInfo: offset, width, height, flags, levels, pad0, pad1, pad2),
        fields!(Params: camera_origin, width, camera_forward, height, camera_right, max_depth, camera_up, light_count, background, unbounded_first, ambient, unbounded_count, tlas_size, spp, sampler_kind, seed, halton_bases, filter_kind, flags, filter_radius, filter_sigma, table_points, table_patterns, strata, packed_root, pixel_spread, flat_analytic, flat_meshes, pad0, pad1),
        fields!(Tile: trace_origin, trace_size, out_origin, out_size, sample_first, sample_count, zero, film_fresh),
        fields!(Sample: x, y, r, g, b),
        fields!(FilmPixel: r, g, b, weight),
        fields!(AovSample: depth, normal_x, normal_y, normal_z, albedo_r, albedo_g, albedo_b),
        fields!(AovPixel: depth, hit_weight, normal_x, normal_y, normal_z, albedo_r, albedo_g, albedo_b),
    ];
    for (name, size, rust_fields) in structs {
        let (wgsl_size, wgsl_fields) =
            wgsl_layout(name).unwrap_or_else(|| panic!("no WGSL struct {name}"));
        assert_eq!(
            size, wgsl_size,
            "{name}: Rust size {size}, WGSL size {wgsl_size}"
        );
        let rust: Vec<(String, usize)> = rust_fields
            .into_iter()
            .map(|(n, o)| (n.to_string(), o))
            .collect();
        assert_eq!(rust, wgsl_fields, "{name}: fields (name, offset) differ");
    }
}

#[test]
fn bvh_nodes_are_32_bytes() {
    assert_eq!(size_of::<BvhNode>(), 32);
}

/// A WGSL module-scope constant or override default as naga evaluates it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    U32(u32),
    F32(f32),
    Bool(bool),
}

fn literal(module: &naga::Module, init: naga::Handle<naga::Expression>) -> Option<Value> {
    match module.global_expressions[init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => Some(Value::U32(v)),
        naga::Expression::Literal(naga::Literal::F32(v)) => Some(Value::F32(v)),
        naga::Expression::Literal(naga::Literal::Bool(v)) => Some(Value::Bool(v)),
        _ => None,
    }
}

/// Every named module-scope constant of every stage (both forms of the trace stage).
fn wgsl_constants() -> std::collections::BTreeMap<String, Value> {
    let split = strahl::gpu::split::SplitLayout::unsplit();
    let mut out = std::collections::BTreeMap::new();
    for stage in STAGES {
        for packets in [false, true] {
            let module = stage.validate_from(&split, packets, None).unwrap();
            for (_, c) in module.constants.iter() {
                let Some(name) = c.name.clone() else { continue };
                let value = literal(&module, c.init)
                    .unwrap_or_else(|| panic!("{name}: not a literal in {}", stage.name));
                out.insert(name, value);
            }
        }
    }
    out
}

#[test]
fn wgsl_constants_match_rust() {
    use Value::*;
    use strahl::cpu::{bvh, intersect, shade, texture, trace};
    use strahl::film::{FilterKind, SamplerKind};
    let mut rust: Vec<(&str, Value)> = vec![
        ("NO_VERTEX", U32(NO_VERTEX)),
        ("SAMPLE_WORDS_WIDTH", U32(strahl::gpu::sample_words::WIDTH)),
        ("NO_MATERIAL", U32(NO_MATERIAL)),
        ("NO_TEXTURE", U32(NO_TEXTURE)),
        ("OBJECT_MESH", U32(OBJECT_MESH)),
        ("OBJECT_SPHERE", U32(OBJECT_SPHERE)),
        ("OBJECT_CYLINDER", U32(OBJECT_CYLINDER)),
        ("OBJECT_QUAD", U32(OBJECT_QUAD)),
        ("OBJECT_PLANE", U32(OBJECT_PLANE)),
        ("OBJECT_FLAG_CAPS", U32(OBJECT_FLAG_CAPS)),
        ("LIGHT_POINT", U32(LIGHT_POINT)),
        ("LIGHT_DIRECTIONAL", U32(LIGHT_DIRECTIONAL)),
        ("LIGHT_SPOT", U32(LIGHT_SPOT)),
        ("MATERIAL_BILINEAR", U32(MATERIAL_BILINEAR)),
        ("FALLOFF_NONE", U32(FALLOFF_NONE)),
        ("FALLOFF_INVERSE_SQUARE", U32(FALLOFF_INVERSE_SQUARE)),
        ("TEXTURE_SRGB", U32(TEXTURE_SRGB)),
        ("TEXTURE_GRADIENT", U32(TEXTURE_GRADIENT)),
        (
            "PARAMS_TRANSPARENT_SHADOWS",
            U32(PARAMS_TRANSPARENT_SHADOWS),
        ),
        ("PARAMS_AOVS", U32(PARAMS_AOVS)),
        ("PACKED_LEAF", U32(PACKED_LEAF)),
        ("PACKED_NONE", U32(PACKED_NONE)),
        ("NO_HIT", U32(intersect::NO_HIT)),
        ("PART_SURFACE", U32(intersect::PART_SURFACE)),
        ("PART_CAP_BASE", U32(intersect::PART_CAP_BASE)),
        ("PART_CAP_TOP", U32(intersect::PART_CAP_TOP)),
        ("T_INF", F32(intersect::T_INF)),
        ("BOX_EXIT_SCALE", F32(intersect::BOX_EXIT_SCALE)),
        ("OFFSET_ULPS", F32(shade::OFFSET_ULPS)),
        ("OFFSET_NEAR", F32(shade::OFFSET_NEAR)),
        ("OFFSET_FLOAT", F32(shade::OFFSET_FLOAT)),
        ("PI", F32(std::f32::consts::PI)),
        ("NO_LOD", F32(texture::NO_LOD)),
        ("MIN_COS", F32(texture::MIN_COS)),
        ("STACK_SIZE", U32(bvh::STACK_SIZE as u32)),
        ("TASK_STACK_SIZE", U32(trace::TASK_STACK_SIZE as u32)),
        ("FLAT_OBJECTS", U32(strahl::frame::FLAT_OBJECTS as u32)),
        ("FLAT_GROUP", U32(strahl::frame::FLAT_GROUP as u32)),
        ("FLAT_GROUPS", U32(strahl::frame::FLAT_GROUPS as u32)),
        (
            "FLAT_MESH_GROUPS",
            U32(strahl::frame::FLAT_MESH_GROUPS as u32),
        ),
        (
            "LIGHT_TABLE_SIZE",
            U32(strahl::frame::LIGHT_TABLE_SIZE as u32),
        ),
        ("WAVE_ROWS", U32(strahl::gpu::wavefront::WAVE_ROWS)),
    ];
    for (name, kind) in SamplerKind::NAMES.iter().zip(SamplerKind::ALL) {
        let name: &'static str = format!("SAMPLER_{}", name.to_uppercase()).leak();
        rust.push((name, U32(kind as u32)));
    }
    for (name, kind) in FilterKind::NAMES.iter().zip(FilterKind::ALL) {
        let name: &'static str = format!("FILTER_{}", name.to_uppercase()).leak();
        rust.push((name, U32(kind as u32)));
    }
    // Constants of the WGSL alone: which form of the walk a source holds.
    let wgsl_only = ["PACKETS"];
    let wgsl = wgsl_constants();
    for (name, value) in &rust {
        let got = wgsl
            .get(*name)
            .unwrap_or_else(|| panic!("no WGSL constant {name}"));
        assert_eq!(got, value, "{name}: WGSL {got:?}, Rust {value:?}");
    }
    for name in wgsl.keys() {
        assert!(
            rust.iter().any(|(n, _)| n == name) || wgsl_only.contains(&name.as_str()),
            "the WGSL constant {name} has no Rust twin checked here (tests/it/layout.rs)"
        );
    }
}

#[test]
fn overrides_are_the_features_constants() {
    use strahl::frame::Features;
    let features = Features::all(0, 0);
    let constants = features.constants();
    for stage in STAGES {
        let module = stage.validate().unwrap();
        let mut names: Vec<String> = Vec::new();
        for (_, o) in module.overrides.iter() {
            let name = o.name.clone().expect("named overrides");
            // The one override the device chooses, not the scene (src/gpu/mod.rs sets it).
            let device = (name == strahl::gpu::sample_words::OVERRIDE).then_some(("", 1.0));
            let (_, value) = constants
                .iter()
                .find(|(n, _)| *n == name)
                .copied()
                .or(device)
                .unwrap_or_else(|| panic!("override {name} is not in Features::constants()"));
            let value = &value;
            // Booleans pass as 0 / 1, numbers as themselves: the default's type decides.
            let default = o.init.and_then(|init| literal(&module, init));
            match default {
                Some(Value::Bool(_)) => assert!(*value == 0.0 || *value == 1.0, "{name}"),
                Some(Value::U32(_)) => assert_eq!(value.fract(), 0.0, "{name}"),
                other => panic!("override {name}: unexpected default {other:?}"),
            }
            names.push(name);
        }
        for (name, _) in &constants {
            assert!(
                names.iter().any(|n| n == name),
                "Features::constants() sets {name}, which {} does not declare",
                stage.name
            );
        }
    }
}
