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
        fields!(Triangle: v0, material, e1, pad1, e2, pad2),
        fields!(TriangleShading: vertex0, vertex1, vertex2, pad0),
        fields!(Vertex: normal, u, v, pad0, pad1, pad2),
        fields!(Object: world_to_object, kind, material, root, flags),
        fields!(Material: ambient, shininess, diffuse, reflectivity, specular, transparency, uv_scale, ior, bump_strength, texture, bump, normal_map, flags, emission, normal_scale, uv_offset, uv_rotation),
        fields!(Light: position, kind, color, falloff, direction, cos_inner, cos_outer, pad0, pad1, pad2),
        fields!(TextureInfo: offset, width, height, flags, levels, pad0, pad1, pad2),
        fields!(Params: camera_origin, width, camera_forward, height, camera_right, max_depth, camera_up, light_count, background, unbounded_first, ambient, unbounded_count, tlas_size, spp, sampler_kind, seed, halton_bases, filter_kind, flags, filter_radius, filter_sigma, table_points, table_patterns, strata, packed_root, pixel_spread),
        fields!(Tile: trace_origin, trace_size, out_origin, out_size, sample_first, sample_count, pad0, pad1),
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

#[test]
fn wgsl_constants_match_rust() {
    let source = STAGES[0].source();
    let constants: [(&str, u32); 19] = [
        ("NO_VERTEX", NO_VERTEX),
        ("NO_MATERIAL", NO_MATERIAL),
        ("NO_TEXTURE", NO_TEXTURE),
        ("OBJECT_MESH", OBJECT_MESH),
        ("OBJECT_SPHERE", OBJECT_SPHERE),
        ("OBJECT_CYLINDER", OBJECT_CYLINDER),
        ("OBJECT_QUAD", OBJECT_QUAD),
        ("OBJECT_PLANE", OBJECT_PLANE),
        ("OBJECT_FLAG_CAPS", OBJECT_FLAG_CAPS),
        ("LIGHT_POINT", LIGHT_POINT),
        ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
        ("LIGHT_SPOT", LIGHT_SPOT),
        ("MATERIAL_BILINEAR", MATERIAL_BILINEAR),
        ("FALLOFF_INVERSE_SQUARE", FALLOFF_INVERSE_SQUARE),
        ("TEXTURE_SRGB", TEXTURE_SRGB),
        ("PARAMS_TRANSPARENT_SHADOWS", PARAMS_TRANSPARENT_SHADOWS),
        ("PARAMS_AOVS", PARAMS_AOVS),
        ("PACKED_LEAF", PACKED_LEAF),
        ("PACKED_NONE", PACKED_NONE),
    ];
    for (name, value) in constants {
        let line = source
            .lines()
            .find(|l| l.starts_with(&format!("const {name}:")))
            .unwrap_or_else(|| panic!("no WGSL constant {name}"));
        let text = line
            .split('=')
            .nth(1)
            .unwrap()
            .trim()
            .trim_end_matches(';')
            .trim_end_matches('u');
        let parsed = if let Some(hex) = text.strip_prefix("0x") {
            u32::from_str_radix(hex, 16).unwrap()
        } else {
            text.parse().unwrap()
        };
        assert_eq!(parsed, value, "{name}");
    }
}
