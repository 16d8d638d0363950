//! Top-down BVH construction: binned SAH (parallel over subtrees) or median split.
//!
//! The build works on an array of primitive references (box in SIMD lanes and index)
//! that it partitions in place, so that every pass over a node reads memory front to
//! back; each partition also gathers the two children's bounds. Subtrees below
//! [`PARALLEL_THRESHOLD`] primitives are written straight into their final flat layout.

use super::flatten::{Temp, flat_node, flatten};
use super::{Aabb, BuildOptions, Bvh, SplitMethod};
use crate::types::BvhNode;
use glam::Vec3A;

/// Ranges at least this large build their two subtrees in parallel.
const PARALLEL_THRESHOLD: usize = 4096;

/// Node sizes from which binning and bounds run in parallel chunks.
const PARALLEL_BINNING: usize = 16384;

/// A primitive during the build: its box (SIMD lanes) and its index.
#[derive(Clone, Copy)]
struct PrimRef {
    min: Vec3A,
    max: Vec3A,
    index: u32,
}

impl PrimRef {
    /// The box's centre (the origin for an empty box, which can never be hit).
    fn centroid(&self) -> Vec3A {
        let c = (self.min + self.max) * 0.5;
        if self.min.cmple(self.max).all() {
            c
        } else {
            Vec3A::ZERO
        }
    }
}

/// A box in SIMD lanes, the build's working twin of [`Aabb`].
#[derive(Clone, Copy)]
struct Box3 {
    min: Vec3A,
    max: Vec3A,
}

impl Box3 {
    const EMPTY: Box3 = Box3 {
        min: Vec3A::INFINITY,
        max: Vec3A::NEG_INFINITY,
    };

    fn union(self, other: Box3) -> Box3 {
        Box3 {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    fn grow(self, p: Vec3A) -> Box3 {
        Box3 {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// As [`Aabb::half_area`] (the same operations in the same order), in SIMD lanes.
    fn half_area(&self) -> f32 {
        if self.min.cmpgt(self.max).any() {
            return 0.0;
        }
        let d = self.max - self.min;
        let p = d * Vec3A::new(d.y, d.z, d.x);
        p.x + p.y + p.z
    }

    fn aabb(&self) -> Aabb {
        Aabb {
            min: self.min.into(),
            max: self.max.into(),
        }
    }
}

/// A range's bounds and the bounds of its centroids.
type RangeBounds = (Box3, Box3);

const NO_BOUNDS: RangeBounds = (Box3::EMPTY, Box3::EMPTY);

fn join_bounds(a: RangeBounds, b: RangeBounds) -> RangeBounds {
    (a.0.union(b.0), a.1.union(b.1))
}

fn add_bounds(acc: RangeBounds, r: &PrimRef) -> RangeBounds {
    (
        acc.0.union(Box3 {
            min: r.min,
            max: r.max,
        }),
        acc.1.grow(r.centroid()),
    )
}

/// Build a BVH over primitives given by their boxes.
///
/// Primitives with empty boxes are still placed in some leaf (they can never be hit).
/// The result's `indices` map leaf slots to primitive indices.
pub fn build(bounds: &[Aabb], options: &BuildOptions) -> Bvh {
    if bounds.is_empty() {
        return Bvh::default();
    }
    use rayon::prelude::*;
    let mut refs: Vec<PrimRef> = bounds
        .par_iter()
        .enumerate()
        .map(|(i, b)| PrimRef {
            min: b.min.into(),
            max: b.max.into(),
            index: i as u32,
        })
        .collect();
    let ctx = Context { options };
    let root_bounds = range_bounds(&refs);
    let root = ctx.node(&mut refs, 0, 0, root_bounds);
    let nodes = flatten(&root);
    let indices = refs.par_iter().map(|r| r.index).collect();
    Bvh { nodes, indices }
}

struct Context<'a> {
    options: &'a BuildOptions,
}

/// The per-bin sums of a binned SAH pass.
#[derive(Clone, Copy)]
struct Bin {
    bounds: Box3,
    count: u32,
}

/// The bounds and centroid bounds of some primitives.
fn range_bounds(refs: &[PrimRef]) -> RangeBounds {
    let fold = |chunk: &[PrimRef]| chunk.iter().fold(NO_BOUNDS, add_bounds);
    if refs.len() < PARALLEL_BINNING {
        return fold(refs);
    }
    use rayon::prelude::*;
    refs.par_chunks(PARALLEL_BINNING / 4)
        .map(fold)
        .reduce(|| NO_BOUNDS, join_bounds)
}

/// Per-axis bins of a binned SAH pass over `B` bins.
#[derive(Clone, Copy)]
struct Bins<const B: usize> {
    bins: [[Bin; B]; 3],
}

impl<const B: usize> Bins<B> {
    fn new() -> Self {
        let empty = Bin {
            bounds: Box3::EMPTY,
            count: 0,
        };
        Self {
            bins: [[empty; B]; 3],
        }
    }

    fn add(&mut self, refs: &[PrimRef], min: Vec3A, scale: Vec3A) {
        for r in refs {
            let b = Box3 {
                min: r.min,
                max: r.max,
            };
            let k = ((r.centroid() - min) * scale).as_uvec3();
            for axis in 0..3 {
                let bin = &mut self.bins[axis][(k[axis] as usize).min(B - 1)];
                bin.bounds = bin.bounds.union(b);
                bin.count += 1;
            }
        }
    }

    fn merge(mut self, other: &Self) -> Self {
        for axis in 0..3 {
            for k in 0..B {
                let (a, b) = (&mut self.bins[axis][k], &other.bins[axis][k]);
                a.bounds = a.bounds.union(b.bounds);
                a.count += b.count;
            }
        }
        self
    }

    /// The cheapest plane: (cost, axis, first bin on the right).
    fn best(&self, extent: Vec3A) -> Option<(f32, usize, usize)> {
        let mut best: Option<(f32, usize, usize)> = None;
        let mut right_area = [0.0f32; B];
        let mut right_count = [0u32; B];
        for axis in 0..3 {
            if extent[axis] <= 0.0 {
                continue;
            }
            let bins = &self.bins[axis];
            // Sweep from the right: right_*[k] covers bins k.. .
            let mut acc = Box3::EMPTY;
            let mut count = 0;
            for k in (1..B).rev() {
                acc = acc.union(bins[k].bounds);
                count += bins[k].count;
                right_area[k] = acc.half_area();
                right_count[k] = count;
            }
            let mut acc = Box3::EMPTY;
            let mut count = 0;
            for k in 1..B {
                acc = acc.union(bins[k - 1].bounds);
                count += bins[k - 1].count;
                if count == 0 || right_count[k] == 0 {
                    continue;
                }
                let cost = acc.half_area() * count as f32 + right_area[k] * right_count[k] as f32;
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, axis, k));
                }
            }
        }
        best
    }
}

/// How a range divides: the size of the left part and both parts' bounds.
type Split = (usize, [RangeBounds; 2]);

impl Context<'_> {
    /// Build the subtree over `refs` (with their bounds and centroid bounds), which
    /// start at leaf slot `offset`.
    fn node(&self, refs: &mut [PrimRef], offset: u32, depth: u32, bounds: RangeBounds) -> Temp {
        let n = refs.len();
        if n < PARALLEL_THRESHOLD {
            return Temp::Flat(self.flat(refs, offset, depth, bounds));
        }
        let Some((mid, [lb, rb])) = self.split(refs, depth, &bounds) else {
            return Temp::Flat(self.flat(refs, offset, depth, bounds));
        };
        let (left, right) = refs.split_at_mut(mid);
        let right_offset = offset + mid as u32;
        let children = rayon::join(
            || self.node(left, offset, depth + 1, lb),
            || self.node(right, right_offset, depth + 1, rb),
        );
        Temp::Interior {
            bounds: bounds.0.aabb(),
            children: Box::new([children.0, children.1]),
        }
    }

    /// Build the subtree over `refs` sequentially in its final layout.
    fn flat(
        &self,
        refs: &mut [PrimRef],
        offset: u32,
        depth: u32,
        bounds: RangeBounds,
    ) -> Vec<BvhNode> {
        let mut sub = Vec::with_capacity(2 * refs.len());
        sub.push(BvhNode::default());
        self.node_flat(refs, offset, depth, bounds, 0, &mut sub);
        sub
    }

    /// Build the subtree over `refs` sequentially into `out`, its root at `slot`.
    fn node_flat(
        &self,
        refs: &mut [PrimRef],
        offset: u32,
        depth: u32,
        bounds: RangeBounds,
        slot: usize,
        out: &mut Vec<BvhNode>,
    ) {
        let aabb = bounds.0.aabb();
        let Some((mid, [lb, rb])) = self.split(refs, depth, &bounds) else {
            out[slot] = flat_node(&aabb, offset, refs.len() as u32);
            return;
        };
        let left = out.len();
        out.push(BvhNode::default());
        out.push(BvhNode::default());
        out[slot] = flat_node(&aabb, left as u32, 0);
        let (l, r) = refs.split_at_mut(mid);
        self.node_flat(l, offset, depth + 1, lb, left, out);
        self.node_flat(r, offset + mid as u32, depth + 1, rb, left + 1, out);
    }

    /// Divide `refs` for two children, or `None` when they stay one leaf.
    fn split(&self, refs: &mut [PrimRef], depth: u32, bounds: &RangeBounds) -> Option<Split> {
        let n = refs.len();
        let max_leaf = self.options.max_leaf_size.max(1) as usize;
        if n <= 1 || depth >= self.options.max_depth {
            return None;
        }
        // Near the depth bound, split evenly so that leaves stay small: a balanced
        // subtree over n primitives needs ceil(log2(n / max_leaf)) more levels.
        let levels_needed = (n.div_ceil(max_leaf) as u32)
            .next_power_of_two()
            .trailing_zeros();
        let balanced = depth + levels_needed + 1 >= self.options.max_depth;
        let mid = if self.options.method == SplitMethod::Sah && !(balanced && n > max_leaf) {
            if let Some(split) = self.sah_split(refs, &bounds.0, &bounds.1) {
                return Some(split);
            }
            if n <= max_leaf {
                return None;
            }
            // Too many for a leaf but no useful plane (e.g. equal centroids): halve.
            n / 2
        } else {
            if n <= max_leaf {
                return None;
            }
            median_split(refs, &bounds.1)
        };
        let (l, r) = refs.split_at(mid);
        Some((mid, [range_bounds(l), range_bounds(r)]))
    }

    /// Find the cheapest binned SAH plane and partition `refs` by it. Returns `None`
    /// when keeping a leaf is cheaper (or nothing splits). Small nodes use fewer bins
    /// than `options.bins`.
    fn sah_split(&self, refs: &mut [PrimRef], bounds: &Box3, centroids: &Box3) -> Option<Split> {
        let n = refs.len();
        let bins = if n < 64 {
            8
        } else if n < 1024 {
            16
        } else {
            self.options.bins.clamp(8, 32)
        };
        match bins {
            ..=8 => self.sah_split_with::<8>(refs, bounds, centroids),
            9..=16 => self.sah_split_with::<16>(refs, bounds, centroids),
            _ => self.sah_split_with::<32>(refs, bounds, centroids),
        }
    }

    fn sah_split_with<const B: usize>(
        &self,
        refs: &mut [PrimRef],
        bounds: &Box3,
        centroids: &Box3,
    ) -> Option<Split> {
        let n = refs.len();
        let extent = centroids.max - centroids.min;
        let scale = Vec3A::select(
            extent.cmpgt(Vec3A::ZERO),
            Vec3A::splat(B as f32) / extent,
            Vec3A::ZERO,
        );
        let bins = if n >= PARALLEL_BINNING {
            use rayon::prelude::*;
            refs.par_chunks(PARALLEL_BINNING / 4)
                .map(|chunk| {
                    let mut b = Bins::<B>::new();
                    b.add(chunk, centroids.min, scale);
                    b
                })
                .reduce(Bins::<B>::new, |a, b| a.merge(&b))
        } else {
            let mut b = Bins::<B>::new();
            b.add(refs, centroids.min, scale);
            b
        };
        let (cost, axis, split_bin) = bins.best(extent)?;
        let parent_area = bounds.half_area().max(f32::MIN_POSITIVE);
        let split_cost = self.options.traversal_cost + cost / parent_area;
        let leaf_cost = n as f32;
        if n <= self.options.max_leaf_size.max(1) as usize && split_cost >= leaf_cost {
            return None;
        }
        let min = centroids.min[axis];
        let s = scale[axis];
        let (mid, parts) = partition(refs, |r| {
            let k = (((r.centroid()[axis] - min) * s) as usize).min(B - 1);
            k < split_bin
        });
        (mid > 0 && mid < n).then_some((mid, parts))
    }
}

/// Split at the median primitive along the longest centroid axis.
fn median_split(refs: &mut [PrimRef], centroids: &Box3) -> usize {
    let extent = centroids.max - centroids.min;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = refs.len() / 2;
    refs.select_nth_unstable_by(mid, |a, b| {
        a.centroid()[axis].total_cmp(&b.centroid()[axis])
    });
    mid
}

/// Move the references for which `left` holds to the front, gathering both parts'
/// bounds on the way; returns how many went left.
fn partition(refs: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> Split {
    let mut mid = 0;
    let mut parts = [NO_BOUNDS; 2];
    for j in 0..refs.len() {
        let r = refs[j];
        if left(&r) {
            parts[0] = add_bounds(parts[0], &r);
            refs.swap(mid, j);
            mid += 1;
        } else {
            parts[1] = add_bounds(parts[1], &r);
        }
    }
    (mid, parts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use crate::bvh::node_box;

    fn random_boxes(n: usize, seed: u32) -> Vec<Aabb> {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(747796405).wrapping_add(2891336453);
            (state >> 8) as f32 / (1 << 24) as f32
        };
        (0..n)
            .map(|_| {
                let c = Vec3::new(next(), next(), next()) * 10.0;
                let h = Vec3::new(next(), next(), next()) * 0.2;
                Aabb {
                    min: c - h,
                    max: c + h,
                }
            })
            .collect()
    }

    fn check_tree(bvh: &Bvh, boxes: &[Aabb], max_leaf: u32) {
        let mut seen = vec![false; boxes.len()];
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = bvh.nodes[i];
            let b = node_box(&n);
            if n.is_leaf() {
                assert!(n.prim_count <= max_leaf.max(1) || boxes.len() < 2);
                for k in n.left_first..n.left_first + n.prim_count {
                    let p = bvh.indices[k as usize] as usize;
                    assert!(!seen[p], "primitive {p} in two leaves");
                    seen[p] = true;
                    let pb = boxes[p];
                    assert!(pb.min.cmpge(b.min).all() && pb.max.cmple(b.max).all());
                }
            } else {
                let l = n.left_first as usize;
                for c in [l, l + 1] {
                    let cb = node_box(&bvh.nodes[c]);
                    assert!(cb.min.cmpge(b.min).all() && cb.max.cmple(b.max).all());
                    stack.push(c);
                }
            }
        }
        assert!(seen.iter().all(|&s| s), "every primitive is in a leaf");
    }

    #[test]
    fn sah_tree_is_complete_and_nested() {
        let boxes = random_boxes(10_000, 1);
        let options = BuildOptions::default();
        let bvh = build(&boxes, &options);
        check_tree(&bvh, &boxes, options.max_leaf_size);
        assert!(bvh.nodes.len() < 2 * boxes.len());
    }

    #[test]
    fn median_tree_is_complete_and_balanced() {
        let boxes = random_boxes(4096, 2);
        let options = BuildOptions {
            method: SplitMethod::Median,
            max_leaf_size: 1,
            ..Default::default()
        };
        let bvh = build(&boxes, &options);
        check_tree(&bvh, &boxes, 1);
        assert_eq!(bvh.depth(), 12);
    }

    #[test]
    fn sah_beats_median_on_clustered_input() {
        let mut boxes = random_boxes(2000, 3);
        for b in boxes.iter_mut().take(1000) {
            b.min *= 0.01;
            b.max *= 0.01;
        }
        let sah = build(&boxes, &BuildOptions::default());
        let median = build(
            &boxes,
            &BuildOptions {
                method: SplitMethod::Median,
                ..Default::default()
            },
        );
        assert!(sah.sah_cost(1.0) < median.sah_cost(1.0));
    }

    #[test]
    fn identical_centroids_still_split_into_small_leaves() {
        let b = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        let boxes = vec![b; 100];
        let bvh = build(&boxes, &BuildOptions::default());
        check_tree(&bvh, &boxes, 4);
    }

    #[test]
    fn depth_is_bounded() {
        let boxes = random_boxes(5000, 4);
        let options = BuildOptions {
            max_depth: 5,
            ..Default::default()
        };
        let bvh = build(&boxes, &options);
        assert!(bvh.depth() <= 5);
    }

    #[test]
    fn leaves_stay_small_when_the_depth_bound_allows() {
        // 4096 boxes in leaves of one need depth 12; a bound of 14 must still give
        // single-primitive leaves, even for inputs SAH would split unevenly.
        let mut boxes = random_boxes(4096, 5);
        for (i, b) in boxes.iter_mut().enumerate() {
            let s = 0.5f32.powi((i % 20) as i32);
            b.min *= s;
            b.max *= s;
        }
        let options = BuildOptions {
            max_leaf_size: 1,
            max_depth: 14,
            ..Default::default()
        };
        let bvh = build(&boxes, &options);
        assert!(bvh.depth() <= 14);
        check_tree(&bvh, &boxes, 1);
    }
}
