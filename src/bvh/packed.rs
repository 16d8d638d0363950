//! The GPU's compact BVH layout: one 32-byte node per interior node holding both
//! children's boxes in half precision, rounded outwards so that every box still contains
//! what it bounds, with leaves folded into the child references.

use crate::types::{
    BvhNode, PACKED_LEAF, PACKED_MAX_LEAF, PACKED_MAX_TRIANGLE, PACKED_NONE, PackedNode,
};
use half::f16;

/// The largest f16 not above `x` (minus infinity below the f16 range).
pub fn f16_down(x: f32) -> f16 {
    let h = f16::from_f32(x);
    if h.to_f32() <= x { h } else { step_down(h) }
}

/// The smallest f16 not below `x` (plus infinity above the f16 range).
pub fn f16_up(x: f32) -> f16 {
    let h = f16::from_f32(x);
    if h.to_f32() >= x { h } else { step_up(h) }
}

fn step_down(h: f16) -> f16 {
    let b = h.to_bits();
    if h.to_f32() == 0.0 {
        f16::from_bits(0x8001) // the smallest negative subnormal
    } else if b & 0x8000 == 0 {
        f16::from_bits(b - 1)
    } else {
        f16::from_bits(b + 1)
    }
}

fn step_up(h: f16) -> f16 {
    let b = h.to_bits();
    if h.to_f32() == 0.0 {
        f16::from_bits(0x0001)
    } else if b & 0x8000 == 0 {
        f16::from_bits(b + 1)
    } else {
        f16::from_bits(b - 1)
    }
}

/// The three coordinates `corner` picks from every node, in half precision and rounded
/// down (`up` false) or up: what [`f16_down`] or [`f16_up`] give, converted with SIMD a
/// block at a time.
fn round_corners(nodes: &[BvhNode], corner: fn(&BvhNode) -> [f32; 3], up: bool) -> Vec<f16> {
    use half::slice::HalfFloatSliceExt;
    const BLOCK: usize = 256;
    let mut out = vec![f16::ZERO; 3 * nodes.len()];
    let (mut xs, mut back) = ([0.0f32; 3 * BLOCK], [0.0f32; 3 * BLOCK]);
    for (block, h) in nodes.chunks(BLOCK).zip(out.chunks_mut(3 * BLOCK)) {
        let xs = &mut xs[..h.len()];
        for (x, n) in xs.chunks_exact_mut(3).zip(block) {
            x.copy_from_slice(&corner(n));
        }
        h.convert_from_f32_slice(xs);
        let back = &mut back[..h.len()];
        h.convert_to_f32_slice(back);
        for ((h, &b), &x) in h.iter_mut().zip(back.iter()).zip(xs.iter()) {
            if up && b < x {
                *h = step_up(*h);
            } else if !up && b > x {
                *h = step_down(*h);
            }
        }
    }
    out
}

/// Two f16s in one word, the first in the low half (as WGSL's `pack2x16float`).
fn pair(a: f16, b: f16) -> u32 {
    a.to_bits() as u32 | (b.to_bits() as u32) << 16
}

/// The child reference of flat node `i`: a leaf's triangles, or the packed index its
/// interior node will get.
fn child_ref(node: &BvhNode, packed_index: u32) -> Option<u32> {
    if node.is_leaf() {
        if node.prim_count > PACKED_MAX_LEAF || node.left_first > PACKED_MAX_TRIANGLE {
            return None;
        }
        Some(PACKED_LEAF | node.prim_count << 27 | node.left_first)
    } else {
        Some(packed_index)
    }
}

/// Pack the flat BVH whose nodes are `nodes[range]`, its root first (flat node indices
/// are absolute in `nodes`; leaves' triangle indices are kept). Packed nodes keep the
/// flat order of the interior nodes, so siblings' packed nodes stay adjacent as in the
/// flat layout; the root is packed node 0. `None` when a leaf is too large or a triangle
/// index too high for a packed reference.
pub fn pack(nodes: &[BvhNode], range: std::ops::Range<usize>) -> Option<Vec<PackedNode>> {
    let base = range.start;
    let flat = &nodes[range];
    // Every node's box in half precision, rounded outwards.
    let lo = round_corners(flat, |n| n.aabb_min, false);
    let hi = round_corners(flat, |n| n.aabb_max, true);
    let node_for = |children: [usize; 2], refs: [u32; 2]| {
        let [a, b] = children.map(|c| 3 * c);
        let lo = |k: usize| pair(lo[a + k], lo[b + k]);
        let hi = |k: usize| pair(hi[a + k], hi[b + k]);
        PackedNode {
            bounds_a: [lo(0), lo(1), lo(2), hi(0)],
            bounds_b_children: [hi(1), hi(2), refs[0], refs[1]],
        }
    };
    let root = flat.first()?;
    if root.is_leaf() {
        // A one-leaf BVH: a packed root with the leaf on the left and no right child.
        let leaf = child_ref(root, 0)?;
        return Some(vec![node_for([0, 0], [leaf, PACKED_NONE])]);
    }
    // Each interior node's packed index is its rank among the interior nodes; every
    // leaf must fit a reference.
    let mut rank = vec![0u32; flat.len()];
    let mut interior = Vec::with_capacity(flat.len() / 2);
    for (i, n) in flat.iter().enumerate() {
        if n.is_leaf() {
            child_ref(n, 0)?;
        } else {
            rank[i] = interior.len() as u32;
            interior.push(i);
        }
    }
    let reference = |c: usize| child_ref(&flat[c], rank[c]).expect("leaves were checked");
    use rayon::prelude::*;
    Some(
        interior
            .par_iter()
            .map(|&i| {
                let l = flat[i].left_first as usize - base;
                node_for([l, l + 1], [reference(l), reference(l + 1)])
            })
            .collect(),
    )
}

/// The (left, right) boxes of a packed node as f32.
pub fn unpack_boxes(n: &PackedNode) -> [([f32; 3], [f32; 3]); 2] {
    let half = |w: u32, high: bool| {
        f16::from_bits(if high { (w >> 16) as u16 } else { w as u16 }).to_f32()
    };
    let a = n.bounds_a;
    let b = n.bounds_b_children;
    let side = |s: bool| {
        (
            [half(a[0], s), half(a[1], s), half(a[2], s)],
            [half(a[3], s), half(b[0], s), half(b[1], s)],
        )
    };
    [side(false), side(true)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slice_rounding_matches_the_scalar_one() {
        let xs: Vec<f32> = (0..2002)
            .map(|i| (i as f32 - 1000.0) * 0.0137 + (i % 7) as f32 * 1e-5)
            .chain([0.0, -0.0, 1e-8, -1e-8, 65504.0, 70000.0, -70000.0, 1.0])
            .collect();
        let nodes: Vec<BvhNode> = xs
            .chunks_exact(3)
            .map(|c| BvhNode {
                aabb_min: [c[0], c[1], c[2]],
                aabb_max: [c[2], c[0], c[1]],
                ..Default::default()
            })
            .collect();
        let down = round_corners(&nodes, |n| n.aabb_min, false);
        let up = round_corners(&nodes, |n| n.aabb_max, true);
        let maxs: Vec<f32> = nodes.iter().flat_map(|n| n.aabb_max).collect();
        assert_eq!(down.len(), xs.len());
        for (k, &x) in xs.iter().enumerate() {
            assert_eq!(down[k].to_f32(), f16_down(x).to_f32(), "{x}");
            assert_eq!(up[k].to_f32(), f16_up(maxs[k]).to_f32(), "{}", maxs[k]);
        }
    }

    #[test]
    fn rounding_goes_outwards() {
        for x in [
            0.0f32,
            1e-8,
            -1e-8,
            0.1,
            -0.1,
            1.0 / 3.0,
            -7.77,
            1000.1,
            -65000.0,
            70000.0,
            -70000.0,
        ] {
            assert!(f16_down(x).to_f32() <= x, "{x}");
            assert!(f16_up(x).to_f32() >= x, "{x}");
        }
        assert_eq!(f16_down(0.5).to_f32(), 0.5);
        assert_eq!(f16_up(0.5).to_f32(), 0.5);
        assert!(f16_up(70000.0).is_infinite());
    }

    #[test]
    fn packed_boxes_contain_the_flat_boxes() {
        let boxes: Vec<crate::bvh::Aabb> = (0..500)
            .map(|i| {
                let c = glam::Vec3::new(
                    (i * 37 % 100) as f32 * 0.173,
                    (i * 11 % 50) as f32 * 0.31,
                    (i % 7) as f32,
                );
                crate::bvh::Aabb {
                    min: c,
                    max: c + 0.05,
                }
            })
            .collect();
        let bvh = crate::bvh::build(&boxes, &Default::default());
        let out = pack(&bvh.nodes, 0..bvh.nodes.len()).unwrap();
        let interior = bvh.nodes.iter().filter(|n| !n.is_leaf()).count();
        assert_eq!(out.len(), interior);
        // Walk both trees together.
        let mut stack = vec![(0u32, 0u32)];
        let mut leaves = 0;
        while let Some((flat, packed)) = stack.pop() {
            let n = bvh.nodes[flat as usize];
            let p = out[packed as usize];
            let boxes = unpack_boxes(&p);
            for side in 0..2 {
                let child = bvh.nodes[(n.left_first + side) as usize];
                let (lo, hi) = boxes[side as usize];
                for k in 0..3 {
                    assert!(lo[k] <= child.aabb_min[k] && hi[k] >= child.aabb_max[k]);
                }
                let r = p.bounds_b_children[2 + side as usize];
                if child.is_leaf() {
                    assert_eq!(r, PACKED_LEAF | child.prim_count << 27 | child.left_first);
                    leaves += 1;
                } else {
                    stack.push((n.left_first + side, r));
                }
            }
        }
        assert_eq!(leaves, bvh.nodes.iter().filter(|n| n.is_leaf()).count());
        // The same BVH after other nodes (as a mesh's after the top level) packs the same.
        let mut shifted = vec![BvhNode::default()];
        shifted.extend(bvh.nodes.iter().map(|&n| BvhNode {
            left_first: n.left_first + u32::from(!n.is_leaf()),
            ..n
        }));
        assert_eq!(pack(&shifted, 1..shifted.len()), Some(out));
    }
}
