//! The flat layout of a built BVH: every node's children as an adjacent pair after
//! everything before them, depth first, with the subtrees that the build already wrote
//! flat copied to their places in parallel.

use super::Aabb;
use crate::types::BvhNode;
use glam::Vec3;

/// A node of the temporary tree above the flat subtrees.
pub(super) enum Temp {
    /// A subtree in its final layout (root first, children pairs after), with interior
    /// nodes' child indices relative to the subtree's first node.
    Flat(Vec<BvhNode>),
    Interior {
        bounds: Aabb,
        children: Box<[Temp; 2]>,
    },
}

/// Flatten the temporary tree: every node's children as an adjacent pair after
/// everything before them, depth first. The slots are laid out first; then the flat
/// subtrees (nearly all nodes) are copied to theirs in parallel.
pub(super) fn flatten(root: &Temp) -> Vec<BvhNode> {
    let mut len = 1;
    let mut interior = Vec::new();
    let mut flats = Vec::new();
    lay_out(root, 0, &mut len, &mut interior, &mut flats);
    // Zeroed pages straight from the allocator, first touched by the parallel copies.
    let mut nodes: Vec<BvhNode> = bytemuck::zeroed_vec(len);
    for (slot, n) in interior {
        nodes[slot] = n;
    }
    for f in &flats {
        nodes[f.slot] = relocate(f.sub[0], f.base);
    }
    // The subtrees' other nodes go to disjoint ranges, in increasing order.
    let mut jobs = Vec::with_capacity(flats.len());
    let mut rest = &mut nodes[..];
    let mut start = 0;
    for f in &flats {
        let tail = std::mem::take(&mut rest);
        let (_, tail) = tail.split_at_mut(f.base - start);
        let (dst, tail) = tail.split_at_mut(f.sub.len() - 1);
        jobs.push((dst, f));
        rest = tail;
        start = f.base + f.sub.len() - 1;
    }
    use rayon::prelude::*;
    jobs.into_par_iter().for_each(|(dst, f)| {
        for (d, &n) in dst.iter_mut().zip(&f.sub[1..]) {
            *d = relocate(n, f.base);
        }
    });
    nodes
}

/// Where a flat subtree goes: its root at `slot`, its other nodes from `base` on.
struct FlatPlacement<'a> {
    slot: usize,
    base: usize,
    sub: &'a [BvhNode],
}

/// Assign `node` to `slot` and its descendants to slots from `len` on: interior nodes
/// of the temporary tree are returned with their slots, flat subtrees as placements.
fn lay_out<'a>(
    node: &'a Temp,
    slot: usize,
    len: &mut usize,
    interior: &mut Vec<(usize, BvhNode)>,
    flats: &mut Vec<FlatPlacement<'a>>,
) {
    match node {
        Temp::Flat(sub) => {
            flats.push(FlatPlacement {
                slot,
                base: *len,
                sub,
            });
            *len += sub.len() - 1;
        }
        Temp::Interior { bounds, children } => {
            let left = *len;
            *len += 2;
            interior.push((slot, flat_node(bounds, left as u32, 0)));
            lay_out(&children[0], left, len, interior, flats);
            lay_out(&children[1], left + 1, len, interior, flats);
        }
    }
}

/// A flat subtree's node moved to its place: sub[i] for i >= 1 goes to base + i - 1.
fn relocate(mut n: BvhNode, base: usize) -> BvhNode {
    if n.prim_count == 0 {
        n.left_first += base as u32 - 1;
    }
    n
}

/// The flat node of a box with its first child or primitive and primitive count.
pub(super) fn flat_node(b: &Aabb, left_first: u32, prim_count: u32) -> BvhNode {
    let (min, max) = if b.is_empty() {
        (Vec3::ZERO, Vec3::ZERO)
    } else {
        (b.min, b.max)
    };
    BvhNode {
        aabb_min: min.to_array(),
        left_first,
        aabb_max: max.to_array(),
        prim_count,
    }
}

