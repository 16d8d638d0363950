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
    /// For the arrays that the packet walk (shared/rows.wgsl) loads a word at a time: the
    /// name of the word loader `fn NAME(i: u32, k: u32) -> u32`, and the WGSL statements
    /// that set `w` to word `k` of the element `(*e)`. Empty for the others.
    pub word: (&'static str, &'static str),
}

/// The trace stage's splittable arrays, in this order everywhere.
pub const ARRAYS: [SplitArray; 5] = [
    SplitArray {
        name: "nodes",
        ty: "BvhNode",
        loader: "node_at",
        binding: 2,
        stride: 32,
        word: ("", ""),
    },
    SplitArray {
        name: "triangles",
        ty: "Triangle",
        loader: "triangle_at",
        binding: 3,
        stride: 48,
        // Words 0-2: v0, 3-5: e1, 6-8: e2, 9: the material.
        word: (
            "triangle_word",
            "if k < 3u {
        w = bitcast<u32>((*e).v0[k]);
    } else if k < 6u {
        w = bitcast<u32>((*e).e1[k - 3u]);
    } else if k < 9u {
        w = bitcast<u32>((*e).e2[k - 6u]);
    } else {
        w = (*e).material;
    }",
        ),
    },
    SplitArray {
        name: "shading",
        ty: "TriangleShading",
        loader: "shading_at",
        binding: 4,
        stride: 16,
        word: ("", ""),
    },
    SplitArray {
        name: "vertices",
        ty: "Vertex",
        loader: "vertex_at",
        binding: 5,
        stride: 32,
        word: ("", ""),
    },
    SplitArray {
        name: "packed_nodes",
        ty: "PackedNode",
        loader: "packed_node_at",
        binding: 15,
        stride: 32,
        // Words 0-3: bounds_a, 4-7: bounds_b_children.
        word: (
            "packed_node_word",
            "if k < 4u {
        w = (*e).bounds_a[k];
    } else {
        w = (*e).bounds_b_children[k - 4u];
    }",
        ),
    },
];

/// The first binding number used for second and later chunks.
pub const EXTRA_BINDINGS: u32 = 16;

/// How each splittable array is cut: log2 of the elements per chunk, and the chunks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SplitLayout {
    /// Per array of [`ARRAYS`]: (log2 elements per chunk, number of chunks).
    pub arrays: [(u32, u32); 5],
}

impl SplitLayout {
    /// The layout for arrays of `lengths` elements under a binding limit of `max_binding`
    /// bytes.
    pub fn new(lengths: [usize; 5], max_binding: u64) -> Self {
        let arrays = std::array::from_fn(|k| {
            let fit = (max_binding / ARRAYS[k].stride).max(1);
            let shift = 63 - fit.leading_zeros(); // largest power of two that fits
            let per_chunk = 1u64 << shift;
            let chunks = (lengths[k].max(1) as u64).div_ceil(per_chunk).max(1);
            (shift.min(31), chunks as u32)
        });
        Self { arrays }
    }

    /// Every array in one binding (what naga validates and the reconstruction stage uses).
    pub fn unsplit() -> Self {
        Self::new([1; 5], u64::MAX)
    }

    /// The layout for a scene's buffers under a binding limit of `max_binding` bytes.
    pub fn for_buffers(buffers: &crate::buffers::SceneBuffers, max_binding: u64) -> Self {
        Self::new(
            [
                buffers.nodes.len(),
                buffers.triangles.len(),
                buffers.shading.len(),
                buffers.vertices.len(),
                buffers.packed_nodes.len(),
            ],
            max_binding,
        )
    }

    /// Whether anything is split.
    pub fn is_split(&self) -> bool {
        self.arrays.iter().any(|a| a.1 > 1)
    }

    /// The binding numbers of array `k`'s chunks.
    pub fn bindings(&self, k: usize) -> Vec<u32> {
        let before: u32 = self.arrays[..k].iter().map(|a| a.1 - 1).sum();
        let mut out = vec![ARRAYS[k].binding];
        out.extend((1..self.arrays[k].1).map(|c| EXTRA_BINDINGS + before + c - 1));
        out
    }

    /// Every binding number, for the layout.
    pub fn all_bindings(&self) -> Vec<u32> {
        (0..ARRAYS.len()).flat_map(|k| self.bindings(k)).collect()
    }

    /// The WGSL declarations and loaders.
    pub fn wgsl(&self) -> String {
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
            let _ = writeln!(
                s,
                "fn {}(i: u32) -> {} {{\n{}}}",
                a.loader,
                a.ty,
                element(&format!("return {}{{c}}[j];", a.name))
            );
            let (word_loader, word_body) = a.word;
            if !word_loader.is_empty() {
                let _ = writeln!(
                    s,
                    "fn {word_loader}(i: u32, k: u32) -> u32 {{\n    var w = 0u;\n{}    return w;\n}}",
                    element(&format!("let e = &{}{{c}}[j];\n    {word_body}", a.name))
                );
            }
        }
        s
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
        let l = SplitLayout::new([1000, 1000, 1000, 0, 500], 128 << 20);
        assert!(!l.is_split());
        assert_eq!(l.all_bindings(), vec![2, 3, 4, 5, 15]);
    }

    #[test]
    fn ten_million_triangles_split_over_128_mib_bindings() {
        let l = SplitLayout::new([8_000_000, 10_000_000, 10_000_000, 0, 4_000_000], 128 << 20);
        assert!(l.is_split());
        // 48-byte triangles: 2^21 per 96 MiB chunk, five chunks for 10M.
        assert_eq!(l.arrays[1], (21, 5));
        assert_eq!(l.arrays[0], (22, 2));
        for (k, a) in ARRAYS.iter().enumerate() {
            assert!((a.stride << l.arrays[k].0) <= 128 << 20);
        }
        let b = l.all_bindings();
        let mut sorted = b.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), b.len(), "bindings are distinct: {b:?}");
        let bytes = vec![0u8; 10_000_000 * 48];
        let parts = l.chunks(1, &bytes);
        assert_eq!(parts.len(), 5);
        assert_eq!(parts.iter().map(|p| p.len()).sum::<usize>(), bytes.len());
        assert!(l.wgsl().contains("triangles_4"));
    }
}
