//! Buffers larger than one storage binding: the trace stage's geometry arrays (nodes,
//! triangles, shading data, vertices, packed nodes) are cut into chunks of a power of
//! two elements that each fit the device's binding limit, bound side by side, and read
//! through generated `*_at(i)` loaders that pick the chunk. With one chunk each (every
//! scene below ~2.8M triangles on a 128 MiB binding) the loaders index the one binding.

use std::fmt::Write as _;

/// One splittable array of the trace stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SplitArray {
    /// The array's name in WGSL (`nodes`, ...).
    pub name: &'static str,
    /// Its element type in WGSL.
    pub ty: &'static str,
    /// Its loader's name in WGSL.
    pub loader: &'static str,
    /// The binding of its first chunk.
    pub binding: u32,
    /// Bytes per element.
    pub stride: u64,
    /// For the arrays that the row packets (shared/rows.wgsl) load a word at a time: the
    /// word loader `fn NAME(i: u32, k: u32) -> u32` (word `k` of element `i`, as laid
    /// out in memory) and the `array<u32>` view of the same buffer it reads. Empty for
    /// the others.
    pub word: (&'static str, &'static str),
    /// The element built from its 16-byte texels `t0`, `t1`, ... (`vec4<u32>`), for the
    /// arrays read from textures ([`SplitLayout::textures`]).
    pub from_texels: &'static str,
}

/// The trace stage's splittable arrays, in this order everywhere.
pub const ARRAYS: [SplitArray; ARRAY_COUNT] = [
    SplitArray {
        name: "nodes",
        ty: "BvhNode",
        loader: "node_at",
        binding: 2,
        stride: 32,
        word: ("", ""),
        from_texels: "BvhNode(bitcast<vec3<f32>>(t0.xyz), t0.w, bitcast<vec3<f32>>(t1.xyz), t1.w)",
    },
    SplitArray {
        name: "triangles",
        ty: "Triangle",
        loader: "triangle_at",
        binding: 3,
        stride: 48,
        word: ("triangle_word", "triangle_words"),
        from_texels: "Triangle(bitcast<vec3<f32>>(t0.xyz), t0.w, bitcast<vec3<f32>>(t1.xyz), t1.w, bitcast<vec3<f32>>(t2.xyz), t2.w)",
    },
    SplitArray {
        name: "shading",
        ty: "TriangleShading",
        loader: "shading_at",
        binding: 4,
        stride: 16,
        word: ("", ""),
        from_texels: "TriangleShading(t0.x, t0.y, t0.z, t0.w)",
    },
    SplitArray {
        name: "vertices",
        ty: "Vertex",
        loader: "vertex_at",
        binding: 5,
        stride: 32,
        word: ("", ""),
        from_texels: "Vertex(bitcast<vec3<f32>>(t0.xyz), bitcast<f32>(t0.w), bitcast<f32>(t1.x), bitcast<f32>(t1.y), bitcast<f32>(t1.z), bitcast<f32>(t1.w))",
    },
    SplitArray {
        name: "packed_nodes",
        ty: "PackedNode",
        loader: "packed_node_at",
        binding: 15,
        stride: 32,
        word: ("packed_node_word", "packed_node_words"),
        from_texels: "PackedNode(t0, t1)",
    },
    SplitArray {
        name: "objects",
        ty: "Object",
        loader: "object_at",
        binding: 6,
        stride: 64,
        word: ("", ""),
        from_texels: "Object(array<vec4<f32>, 3>(bitcast<vec4<f32>>(t0), bitcast<vec4<f32>>(t1), bitcast<vec4<f32>>(t2)), t3.x, t3.y, t3.z, t3.w)",
    },
    SplitArray {
        name: "materials",
        ty: "Material",
        loader: "material_at",
        binding: 7,
        stride: 112,
        word: ("", ""),
        from_texels: "Material(bitcast<vec3<f32>>(t0.xyz), bitcast<f32>(t0.w), bitcast<vec3<f32>>(t1.xyz), bitcast<f32>(t1.w), bitcast<vec3<f32>>(t2.xyz), bitcast<f32>(t2.w), bitcast<vec2<f32>>(t3.xy), bitcast<f32>(t3.z), bitcast<f32>(t3.w), t4.x, t4.y, t4.z, t4.w, bitcast<vec3<f32>>(t5.xyz), bitcast<f32>(t5.w), bitcast<vec2<f32>>(t6.xy), bitcast<vec2<f32>>(t6.zw))",
    },
    SplitArray {
        name: "texels",
        ty: "u32",
        loader: "texel_at",
        binding: 10,
        stride: 4,
        word: ("", ""),
        from_texels: "t0.x",
    },
    SplitArray {
        name: "textures",
        ty: "TextureInfo",
        loader: "texture_at",
        binding: 9,
        stride: 32,
        word: ("", ""),
        from_texels: "TextureInfo(t0.x, t0.y, t0.z, t0.w, t1.x, t1.y, t1.z, t1.w)",
    },
];

/// How many splittable arrays there are.
pub const ARRAY_COUNT: usize = 9;

/// The format of the textures of words (a word a texel), as WGSL and wgpu name it.
pub const WORD_TEXEL: (&str, wgpu::TextureFormat) = ("r32uint", wgpu::TextureFormat::R32Uint);

/// The format of the textures of elements of 16 bytes or more, as WGSL and wgpu name it.
pub const ELEMENT_TEXEL: (&str, wgpu::TextureFormat) =
    ("rgba32uint", wgpu::TextureFormat::Rgba32Uint);

/// Every format the geometry textures take (the samples texture's too).
pub const TEXTURE_FORMATS: [wgpu::TextureFormat; 2] = [WORD_TEXEL.1, ELEMENT_TEXEL.1];

/// The binding of array `k`'s word texture is this plus `k`.
pub const TEXTURE_BINDINGS: u32 = 200;

/// The binding of array `k`'s element texture is this plus `k`.
pub const ELEMENT_TEXTURE_BINDINGS: u32 = 210;

/// Width in texels of the textures an array is read from: `R32Uint` texels for its words
/// (the row packets), `Rgba32Uint` texels (16 bytes) for its elements.
pub const WORD_TEXTURE_WIDTH: u32 = 4096;

/// The first binding number used for second and later chunks.
pub const EXTRA_BINDINGS: u32 = 16;

/// How each splittable array is cut: log2 of the elements per chunk, and the chunks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SplitLayout {
    /// Per array of [`ARRAYS`]: (log2 elements per chunk, number of chunks).
    pub arrays: [(u32, u32); ARRAY_COUNT],
    /// Per array: whether it is read from textures (by `textureLoad`) instead of storage
    /// buffers: its elements from an `Rgba32Uint` texture [`WORD_TEXTURE_WIDTH`] wide at
    /// [`ELEMENT_TEXTURE_BINDINGS`] + k, and for the row packets its words from an
    /// `R32Uint` texture as wide at [`TEXTURE_BINDINGS`] + k. Such an array has no
    /// storage binding.
    pub textures: [bool; ARRAY_COUNT],
}

impl SplitLayout {
    /// The layout for arrays of `lengths` elements under a binding limit of `max_binding`
    /// bytes.
    pub fn new(lengths: [usize; ARRAY_COUNT], max_binding: u64) -> Self {
        let arrays = std::array::from_fn(|k| {
            let fit = (max_binding / ARRAYS[k].stride).max(1);
            let shift = 63 - fit.leading_zeros(); // largest power of two that fits
            let per_chunk = 1u64 << shift;
            let chunks = (lengths[k].max(1) as u64).div_ceil(per_chunk).max(1);
            (shift.min(31), chunks as u32)
        });
        Self {
            arrays,
            textures: [false; ARRAY_COUNT],
        }
    }

    /// This layout with the arrays of `lengths` elements read from textures where they
    /// are in one chunk and their words fit a texture of at most `max_rows` rows.
    pub fn with_textures(mut self, lengths: [usize; ARRAY_COUNT], max_rows: u32) -> Self {
        self.textures = std::array::from_fn(|k| {
            let words = lengths[k].max(1) as u64 * ARRAYS[k].stride / 4;
            self.arrays[k].1 == 1 && words <= WORD_TEXTURE_WIDTH as u64 * max_rows as u64
        });
        self
    }

    /// The element counts of a scene's splittable arrays, in the order of [`ARRAYS`].
    pub fn lengths(buffers: &crate::buffers::SceneBuffers) -> [usize; ARRAY_COUNT] {
        [
            buffers.nodes.len(),
            buffers.triangles.len(),
            buffers.shading.len(),
            buffers.vertices.len(),
            buffers.packed_nodes.len(),
            buffers.objects.len(),
            buffers.materials.len(),
            buffers.texels.len(),
            buffers.textures.len(),
        ]
    }

    /// Bytes per texel of the texture array `k`'s elements are read from: `Rgba32Uint`
    /// texels, or `R32Uint` for an array of words.
    pub fn element_texel(k: usize) -> u64 {
        ARRAYS[k].stride.min(16)
    }

    /// The format of the texture array `k`'s elements are read from, as WGSL and wgpu
    /// name it ([`Self::element_texel`] bytes a texel).
    pub fn element_format(k: usize) -> (&'static str, wgpu::TextureFormat) {
        match Self::element_texel(k) {
            4 => WORD_TEXEL,
            _ => ELEMENT_TEXEL,
        }
    }

    /// Rows of a texture [`WORD_TEXTURE_WIDTH`] wide of `texel` bytes per texel for
    /// `bytes` of data (at least one).
    pub fn texture_rows(bytes: usize, texel: usize) -> u32 {
        ((bytes as u64 / texel as u64).div_ceil(WORD_TEXTURE_WIDTH as u64) as u32).max(1)
    }

    /// Every array in one binding (what naga validates and the reconstruction stage uses).
    pub fn unsplit() -> Self {
        Self::new([1; ARRAY_COUNT], u64::MAX)
    }

    /// The layout for a scene's buffers under a binding limit of `max_binding` bytes.
    pub fn for_buffers(buffers: &crate::buffers::SceneBuffers, max_binding: u64) -> Self {
        Self::new(Self::lengths(buffers), max_binding)
    }

    /// Whether anything is split.
    pub fn is_split(&self) -> bool {
        self.arrays.iter().any(|a| a.1 > 1)
    }

    /// The binding numbers of array `k`'s chunks.
    pub fn bindings(&self, k: usize) -> Vec<u32> {
        if self.textures[k] {
            return Vec::new();
        }
        let before: u32 = self.arrays[..k].iter().map(|a| a.1 - 1).sum();
        let mut out = vec![ARRAYS[k].binding];
        out.extend((1..self.arrays[k].1).map(|c| EXTRA_BINDINGS + before + c - 1));
        out
    }

    /// The binding numbers of array `k`'s word views (one per chunk, after every chunk's
    /// binding), for the arrays the row packets load a word at a time.
    pub fn view_bindings(&self, k: usize) -> Vec<u32> {
        if ARRAYS[k].word.0.is_empty() || self.textures[k] {
            return Vec::new();
        }
        let first = EXTRA_BINDINGS + self.arrays.iter().map(|a| a.1 - 1).sum::<u32>();
        let before: u32 = (0..k)
            .filter(|&j| !ARRAYS[j].word.0.is_empty())
            .map(|j| self.arrays[j].1)
            .sum();
        (0..self.arrays[k].1).map(|c| first + before + c).collect()
    }

    /// Every binding number, for the layout; with `words`, the word views too.
    pub fn all_bindings(&self, words: bool) -> Vec<u32> {
        let mut out: Vec<u32> = (0..ARRAYS.len()).flat_map(|k| self.bindings(k)).collect();
        if words {
            out.extend((0..ARRAYS.len()).flat_map(|k| self.view_bindings(k)));
        }
        out
    }

    /// The WGSL declarations and loaders; with `words`, the word views and their loaders
    /// too (for the row packets).
    pub fn wgsl(&self, words: bool) -> String {
        let mut s = String::from(
            "// Generated by src/gpu/split.rs: the geometry arrays and their loaders.\n",
        );
        for (k, a) in ARRAYS.iter().enumerate() {
            let (shift, chunks) = self.arrays[k];
            let bindings = self.bindings(k);
            for (c, b) in bindings.iter().enumerate() {
                let suffix = if c == 0 {
                    String::new()
                } else {
                    format!("_{c}")
                };
                let _ = writeln!(
                    s,
                    "@group(0) @binding({b}) var<storage, read> {}{suffix}: array<{}>;",
                    a.name, a.ty
                );
            }
            let element = |body: &str| {
                if chunks == 1 {
                    return format!("    let j = i;\n    {}\n", body.replace("{c}", ""));
                }
                let mask = (1u64 << shift) - 1;
                let mut f = format!("    let j = i & {mask}u;\n    switch i >> {shift}u {{\n");
                for c in 1..chunks {
                    let _ = writeln!(
                        f,
                        "        case {c}u: {{\n            {}\n        }}",
                        body.replace("{c}", &format!("_{c}"))
                    );
                }
                let _ = writeln!(
                    f,
                    "        default: {{\n            {}\n        }}\n    }}",
                    body.replace("{c}", "")
                );
                f
            };
            if self.textures[k] {
                let _ = writeln!(s, "{}", self.texture_loader(k));
            } else {
                let _ = writeln!(
                    s,
                    "fn {}(i: u32) -> {} {{\n{}}}",
                    a.loader,
                    a.ty,
                    element(&format!("return {}{{c}}[j];", a.name))
                );
            }
            let (word_loader, view) = a.word;
            if words && self.textures[k] && !word_loader.is_empty() {
                let _ = writeln!(
                    s,
                    "@group(0) @binding({}) var {view}_texture: texture_storage_2d<{}, read>;\n\
                     fn {word_loader}(i: u32, k: u32) -> u32 {{\n    \
                     let w = i * {}u + k;\n    \
                     return textureLoad({view}_texture, vec2<u32>(w & {}u, w >> {}u)).x;\n}}",
                    TEXTURE_BINDINGS + k as u32,
                    WORD_TEXEL.0,
                    a.stride / 4,
                    WORD_TEXTURE_WIDTH - 1,
                    WORD_TEXTURE_WIDTH.trailing_zeros()
                );
            } else if words && !word_loader.is_empty() {
                for (c, b) in self.view_bindings(k).iter().enumerate() {
                    let suffix = if c == 0 {
                        String::new()
                    } else {
                        format!("_{c}")
                    };
                    let _ = writeln!(
                        s,
                        "@group(0) @binding({b}) var<storage, read> {view}{suffix}: array<u32>;"
                    );
                }
                let _ = writeln!(
                    s,
                    "fn {word_loader}(i: u32, k: u32) -> u32 {{\n{}}}",
                    element(&format!("return {view}{{c}}[j * {}u + k];", a.stride / 4))
                );
            }
        }
        s
    }

    /// Array `k`'s element texture and its loader, which builds the element from its
    /// texels.
    fn texture_loader(&self, k: usize) -> String {
        let a = &ARRAYS[k];
        let name = a.name;
        let texels = a.stride / Self::element_texel(k);
        let mut f = format!(
            "@group(0) @binding({}) var {name}_texels: texture_storage_2d<{}, read>;\n\
             fn {}(i: u32) -> {} {{\n    let t = i * {texels}u;\n",
            ELEMENT_TEXTURE_BINDINGS + k as u32,
            Self::element_format(k).0,
            a.loader,
            a.ty,
        );
        for c in 0..texels {
            let _ = writeln!(
                f,
                "    let t{c} = textureLoad({name}_texels, vec2<u32>((t + {c}u) & {}u, (t + {c}u) >> {}u));",
                WORD_TEXTURE_WIDTH - 1,
                WORD_TEXTURE_WIDTH.trailing_zeros()
            );
        }
        let _ = write!(f, "    return {};\n}}", a.from_texels);
        f
    }

    /// Cut an array's bytes into its chunks (each at least one element long).
    pub fn chunks<'d>(&self, k: usize, bytes: &'d [u8]) -> Vec<&'d [u8]> {
        let (shift, chunks) = self.arrays[k];
        let chunk_bytes = (ARRAYS[k].stride << shift) as usize;
        (0..chunks as usize)
            .map(|c| {
                let start = (c * chunk_bytes).min(bytes.len());
                let end = ((c + 1) * chunk_bytes).min(bytes.len());
                &bytes[start..end]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_scenes_are_not_split() {
        let l = SplitLayout::new([1000, 1000, 1000, 0, 500, 3, 2, 4096, 1], 128 << 20);
        assert!(!l.is_split());
        assert_eq!(l.all_bindings(false), vec![2, 3, 4, 5, 15, 6, 7, 10, 9]);
        assert_eq!(l.all_bindings(true), vec![2, 3, 4, 5, 15, 6, 7, 10, 9, 16, 17]);
    }

    #[test]
    fn ten_million_triangles_split_over_128_mib_bindings() {
        let l = SplitLayout::new(
            [8_000_000, 10_000_000, 10_000_000, 0, 4_000_000, 1, 1, 1, 1],
            128 << 20,
        );
        assert!(l.is_split());
        // 48-byte triangles: 2^21 per 96 MiB chunk, five chunks for 10M.
        assert_eq!(l.arrays[1], (21, 5));
        assert_eq!(l.arrays[0], (22, 2));
        for (k, a) in ARRAYS.iter().enumerate() {
            assert!((a.stride << l.arrays[k].0) <= 128 << 20);
        }
        let b = l.all_bindings(true);
        let views = (l.arrays[1].1 + l.arrays[4].1) as usize;
        assert_eq!(
            b.len(),
            l.all_bindings(false).len() + views,
            "a view per chunk"
        );
        let mut sorted = b.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), b.len(), "bindings are distinct: {b:?}");
        let bytes = vec![0u8; 10_000_000 * 48];
        let parts = l.chunks(1, &bytes);
        assert_eq!(parts.len(), 5);
        assert_eq!(parts.iter().map(|p| p.len()).sum::<usize>(), bytes.len());
        assert!(l.wgsl(false).contains("triangles_4"));
        assert!(!l.wgsl(false).contains("triangle_words"));
        assert!(l.wgsl(true).contains("triangle_words_4[j * 12u + k]"));
        assert!(l.wgsl(true).contains("packed_node_words[j * 8u + k]"));
    }

    #[test]
    fn strides_are_the_wgsl_types_sizes() {
        let source = crate::gpu::shaders::TRACE_STAGE.source_from(&SplitLayout::unsplit(), false, None);
        let module = naga::front::wgsl::parse_str(&source).unwrap();
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).unwrap();
        for a in ARRAYS {
            let (handle, _) = module
                .types
                .iter()
                .find(|(_, t)| t.name.as_deref() == Some(a.ty))
                .or_else(|| (a.ty == "u32").then(|| module.types.iter().find(|(_, t)| matches!(t.inner, naga::TypeInner::Scalar(naga::Scalar::U32)))).flatten())
                .unwrap_or_else(|| panic!("no type {}", a.ty));
            assert_eq!(layouter[handle].size as u64, a.stride, "{}", a.name);
            let texels = a.stride / SplitLayout::element_texel(k_of(a.name));
            for c in 0..texels {
                assert!(a.from_texels.contains(&format!("t{c}")), "{}: texel {c} unused", a.name);
            }
            assert!(!a.from_texels.contains(&format!("t{texels}")), "{}", a.name);
        }
    }

    /// The index of array `name` in [`ARRAYS`].
    fn k_of(name: &str) -> usize {
        ARRAYS.iter().position(|a| a.name == name).unwrap()
    }

    #[test]
    fn textures_take_the_arrays_in_one_chunk_that_fit() {
        let lengths = [1000, 1000, 1000, 0, 500, 3, 2, 4096, 1];
        let l = SplitLayout::new(lengths, 128 << 20).with_textures(lengths, 16384);
        assert_eq!(l.textures, [true; ARRAY_COUNT]);
        assert!(l.all_bindings(true).is_empty(), "no storage bindings");
        let w = l.wgsl(true);
        assert!(w.contains("@binding(201) var triangle_words_texture: texture_storage_2d<r32uint, read>;"));
        assert!(w.contains("@binding(204) var packed_node_words_texture: texture_storage_2d<r32uint, read>;"));
        assert!(w.contains("let w = i * 12u + k;") && w.contains("w & 4095u, w >> 12u"));
        assert!(w.contains("@binding(211) var triangles_texels: texture_storage_2d<rgba32uint, read>;"));
        assert!(w.contains("let t2 = textureLoad(triangles_texels"));
        assert!(!w.contains("var<storage"));
        assert!(!l.wgsl(false).contains("triangle_words"));
        // 1000 triangles of 12 words: 3 rows of words, 1 of texels.
        assert_eq!(SplitLayout::texture_rows(1000 * 48, 4), 3);
        assert_eq!(SplitLayout::texture_rows(1000 * 48, 16), 1);
        // Too many rows for the texture: storage (12,000 words > 4096 x 2).
        let small = SplitLayout::new(lengths, 128 << 20).with_textures(lengths, 2);
        assert_eq!(small.textures, [true, false, true, true, true, true, true, true, true]);
        assert_eq!(small.view_bindings(1), vec![16]);
        // A split array stays in storage (the triangles in five chunks), one in one
        // chunk (4M packed nodes in 128 MiB) does not.
        let big = [8_000_000, 10_000_000, 10_000_000, 0, 4_000_000, 1, 1, 1, 1];
        let split = SplitLayout::new(big, 128 << 20).with_textures(big, 1 << 20);
        assert_eq!(split.textures, [false, false, false, true, true, true, true, true, true]);
        assert_eq!(split.view_bindings(1).len(), 5);
        assert_eq!(split.bindings(1).len(), 5);
    }
}
