//! Top-down BVH construction: binned SAH (parallel over subtrees) or median split.

use super::{Aabb, BuildOptions, Bvh, SplitMethod};
use crate::types::BvhNode;
use glam::Vec3;

/// Ranges at least this large build their two subtrees in parallel.
const PARALLEL_THRESHOLD: usize = 4096;

/// A node of the temporary tree, before flattening.
enum Temp {
    Leaf {
        bounds: Aabb,
        first: u32,
        count: u32,
    },
    Interior {
        bounds: Aabb,
        children: Box<[Temp; 2]>,
    },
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
    let centroids: Vec<Vec3> = bounds
        .par_iter()
        .map(|b| if b.is_empty() { Vec3::ZERO } else { b.center() })
        .collect();
    let mut indices: Vec<u32> = (0..bounds.len() as u32).collect();
    let ctx = Context {
        bounds,
        centroids: &centroids,
        options,
    };
    let (root_bounds, root_centroids) = range_bounds(&ctx, &indices);
    let root = ctx.node(&mut indices, 0, 0, root_bounds, root_centroids);
    let mut nodes = Vec::with_capacity(2 * bounds.len());
    nodes.push(BvhNode::default());
    flatten(&root, 0, &mut nodes);
    Bvh { nodes, indices }
}

/// Write `node` at `slot`, its children as an adjacent pair after everything so far.
fn flatten(node: &Temp, slot: usize, nodes: &mut Vec<BvhNode>) {
    match node {
        Temp::Leaf {
            bounds,
            first,
            count,
        } => nodes[slot] = flat_node(bounds, *first, *count),
        Temp::Interior { bounds, children } => {
            let left = nodes.len();
            nodes.push(BvhNode::default());
            nodes.push(BvhNode::default());
            nodes[slot] = flat_node(bounds, left as u32, 0);
            flatten(&children[0], left, nodes);
            flatten(&children[1], left + 1, nodes);
        }
    }
}

fn flat_node(b: &Aabb, left_first: u32, prim_count: u32) -> BvhNode {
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

struct Context<'a> {
    bounds: &'a [Aabb],
    centroids: &'a [Vec3],
    options: &'a BuildOptions,
}

/// The per-bin sums of a binned SAH pass.
#[derive(Clone, Copy)]
struct Bin {
    bounds: Aabb,
    count: u32,
}

/// Node sizes from which binning runs in parallel chunks.
const PARALLEL_BINNING: usize = 16384;

/// The bounds and centroid bounds of some primitives.
fn range_bounds(ctx: &Context, indices: &[u32]) -> (Aabb, Aabb) {
    let fold = |idx: &[u32]| {
        idx.iter().fold((Aabb::EMPTY, Aabb::EMPTY), |(b, c), &i| {
            (
                b.union(ctx.bounds[i as usize]),
                c.grow(ctx.centroids[i as usize]),
            )
        })
    };
    if indices.len() < PARALLEL_BINNING {
        return fold(indices);
    }
    use rayon::prelude::*;
    indices.par_chunks(PARALLEL_BINNING / 4).map(fold).reduce(
        || (Aabb::EMPTY, Aabb::EMPTY),
        |a, b| (a.0.union(b.0), a.1.union(b.1)),
    )
}

/// Per-axis bins of a binned SAH pass over `B` bins.
#[derive(Clone, Copy)]
struct Bins<const B: usize> {
    bins: [[Bin; B]; 3],
}

impl<const B: usize> Bins<B> {
    fn new() -> Self {
        let empty = Bin {
            bounds: Aabb::EMPTY,
            count: 0,
        };
        Self {
            bins: [[empty; B]; 3],
        }
    }

    fn add(&mut self, ctx: &Context, indices: &[u32], min: Vec3, scale: Vec3) {
        for &i in indices {
            let c = ctx.centroids[i as usize];
            let b = ctx.bounds[i as usize];
            let k = ((c - min) * scale).as_uvec3();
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
    fn best(&self, extent: Vec3) -> Option<(f32, usize, usize)> {
        let mut best: Option<(f32, usize, usize)> = None;
        let mut right_area = [0.0f32; B];
        let mut right_count = [0u32; B];
        for axis in 0..3 {
            if extent[axis] <= 0.0 {
                continue;
            }
            let bins = &self.bins[axis];
            // Sweep from the right: right_*[k] covers bins k.. .
            let mut acc = Aabb::EMPTY;
            let mut count = 0;
            for k in (1..B).rev() {
                acc = acc.union(bins[k].bounds);
                count += bins[k].count;
                right_area[k] = acc.half_area();
                right_count[k] = count;
            }
            let mut acc = Aabb::EMPTY;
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

impl Context<'_> {
    /// Build the subtree over `indices` (with their bounds and centroid bounds), which
    /// start at leaf slot `offset`.
    fn node(
        &self,
        indices: &mut [u32],
        offset: u32,
        depth: u32,
        bounds: Aabb,
        centroid_bounds: Aabb,
    ) -> Temp {
        let n = indices.len();
        let leaf = || Temp::Leaf {
            bounds,
            first: offset,
            count: n as u32,
        };
        let max_leaf = self.options.max_leaf_size.max(1) as usize;
        if n <= 1 || depth >= self.options.max_depth {
            return leaf();
        }
        // Near the depth bound, split evenly so that leaves stay small: a balanced
        // subtree over n primitives needs ceil(log2(n / max_leaf)) more levels.
        let levels_needed = (n.div_ceil(max_leaf) as u32)
            .next_power_of_two()
            .trailing_zeros();
        let balanced = depth + levels_needed + 1 >= self.options.max_depth;
        let split = match self.options.method {
            _ if balanced && n > max_leaf => Some(self.median_split(indices, &centroid_bounds)),
            SplitMethod::Sah => self.sah_split(indices, &bounds, &centroid_bounds),
            SplitMethod::Median => {
                if n <= max_leaf {
                    None
                } else {
                    Some(self.median_split(indices, &centroid_bounds))
                }
            }
        };
        let mid = match split {
            Some(mid) => mid,
            None if n <= max_leaf => return leaf(),
            // Too many for a leaf but no useful plane (e.g. equal centroids): halve.
            None => n / 2,
        };
        let (left, right) = indices.split_at_mut(mid);
        let right_offset = offset + mid as u32;
        let children = if n >= PARALLEL_THRESHOLD {
            rayon::join(
                || {
                    let (b, c) = range_bounds(self, left);
                    self.node(left, offset, depth + 1, b, c)
                },
                || {
                    let (b, c) = range_bounds(self, right);
                    self.node(right, right_offset, depth + 1, b, c)
                },
            )
        } else {
            let (lb, lc) = range_bounds(self, left);
            let (rb, rc) = range_bounds(self, right);
            (
                self.node(left, offset, depth + 1, lb, lc),
                self.node(right, right_offset, depth + 1, rb, rc),
            )
        };
        Temp::Interior {
            bounds,
            children: Box::new([children.0, children.1]),
        }
    }

    /// Find the cheapest binned SAH plane and partition `indices` by it. Returns the
    /// size of the left part, or `None` when keeping a leaf is cheaper (or nothing
    /// splits). Small nodes use fewer bins than `options.bins`.
    fn sah_split(&self, indices: &mut [u32], bounds: &Aabb, centroids: &Aabb) -> Option<usize> {
        let n = indices.len();
        let bins = if n < 64 {
            8
        } else if n < 1024 {
            16
        } else {
            self.options.bins.clamp(8, 32)
        };
        match bins {
            ..=8 => self.sah_split_with::<8>(indices, bounds, centroids),
            9..=16 => self.sah_split_with::<16>(indices, bounds, centroids),
            _ => self.sah_split_with::<32>(indices, bounds, centroids),
        }
    }

    fn sah_split_with<const B: usize>(
        &self,
        indices: &mut [u32],
        bounds: &Aabb,
        centroids: &Aabb,
    ) -> Option<usize> {
        let n = indices.len();
        let extent = centroids.max - centroids.min;
        let scale = Vec3::select(
            extent.cmpgt(Vec3::ZERO),
            Vec3::splat(B as f32) / extent,
            Vec3::ZERO,
        );
        let bins = if n >= PARALLEL_BINNING {
            use rayon::prelude::*;
            indices
                .par_chunks(PARALLEL_BINNING / 4)
                .map(|chunk| {
                    let mut b = Bins::<B>::new();
                    b.add(self, chunk, centroids.min, scale);
                    b
                })
                .reduce(Bins::<B>::new, |a, b| a.merge(&b))
        } else {
            let mut b = Bins::<B>::new();
            b.add(self, indices, centroids.min, scale);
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
        let mid = partition(indices, |&i| {
            let k = (((self.centroids[i as usize][axis] - min) * s) as usize).min(B - 1);
            k < split_bin
        });
        (mid > 0 && mid < n).then_some(mid)
    }

    /// Split at the median primitive along the longest centroid axis.
    fn median_split(&self, indices: &mut [u32], centroids: &Aabb) -> usize {
        let extent = centroids.max - centroids.min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = indices.len() / 2;
        indices.select_nth_unstable_by(mid, |&a, &b| {
            self.centroids[a as usize][axis].total_cmp(&self.centroids[b as usize][axis])
        });
        mid
    }
}

/// Move the elements for which `pred` holds to the front; returns how many there are.
fn partition<T>(items: &mut [T], pred: impl Fn(&T) -> bool) -> usize {
    let mut mid = 0;
    for j in 0..items.len() {
        if pred(&items[j]) {
            items.swap(mid, j);
            mid += 1;
        }
    }
    mid
}

#[cfg(test)]
mod tests {
    use super::*;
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
