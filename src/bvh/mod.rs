//! Bounding volume hierarchies: building (binned SAH, or the report's median split) and
//! flattening depth-first into 32-byte [`BvhNode`]s, siblings side by side.

mod build;
mod flatten;
pub mod packed;

pub use build::build;

use crate::types::BvhNode;
use glam::Vec3;

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The empty box (grows to whatever it is joined with).
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The box around some points.
    pub fn from_points(points: &[Vec3]) -> Self {
        points.iter().fold(Self::EMPTY, |b, &p| b.grow(p))
    }

    /// This box grown to contain `p`.
    pub fn grow(self, p: Vec3) -> Self {
        Self {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The smallest box containing both.
    pub fn union(self, other: Aabb) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Whether the box contains nothing.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    /// Centre point.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Half the surface area (the SAH's measure; zero for an empty box).
    pub fn half_area(&self) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let d = self.max - self.min;
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// How a node's primitives are divided between its children.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SplitMethod {
    /// Binned surface area heuristic (the default).
    Sah,
    /// The report's split: half the primitives on each side, along the longest axis.
    Median,
}

/// Settings of a BVH build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildOptions {
    /// How nodes are split.
    pub method: SplitMethod,
    /// Most primitives in a leaf.
    pub max_leaf_size: u32,
    /// Bins per axis for the SAH in large nodes (8 to 32; small nodes use fewer).
    pub bins: usize,
    /// Deepest level a node may have (the root is level 0); deeper ranges become leaves.
    pub max_depth: u32,
    /// SAH cost of traversing a node, relative to intersecting one primitive.
    pub traversal_cost: f32,
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self {
            method: SplitMethod::Sah,
            max_leaf_size: 4,
            bins: 32,
            max_depth: 40,
            traversal_cost: 1.0,
        }
    }
}

/// A flattened BVH over some primitives.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    /// Nodes, root first; interior nodes' children are adjacent.
    pub nodes: Vec<BvhNode>,
    /// For each leaf slot, the index of the primitive it holds.
    pub indices: Vec<u32>,
}

impl Bvh {
    /// The SAH cost of the tree: expected node visits and primitive tests of a random
    /// ray that hits the root box.
    pub fn sah_cost(&self, traversal_cost: f32) -> f32 {
        let Some(root) = self.nodes.first() else {
            return 0.0;
        };
        let root_area = node_box(root).half_area().max(f32::MIN_POSITIVE);
        self.nodes
            .iter()
            .map(|n| {
                let weight = node_box(n).half_area() / root_area;
                if n.is_leaf() {
                    weight * n.prim_count as f32
                } else {
                    weight * traversal_cost
                }
            })
            .sum()
    }

    /// Histogram of leaf sizes: `hist[k]` leaves hold `k` primitives.
    pub fn leaf_histogram(&self) -> Vec<usize> {
        let mut hist = Vec::new();
        for n in self.nodes.iter().filter(|n| n.is_leaf()) {
            let k = n.prim_count as usize;
            if hist.len() <= k {
                hist.resize(k + 1, 0);
            }
            hist[k] += 1;
        }
        hist
    }

    /// Depth of the deepest leaf (the root alone is depth 0).
    pub fn depth(&self) -> u32 {
        fn walk(nodes: &[BvhNode], i: usize, d: u32) -> u32 {
            let n = &nodes[i];
            if n.is_leaf() {
                d
            } else {
                let l = n.left_first as usize;
                walk(nodes, l, d + 1).max(walk(nodes, l + 1, d + 1))
            }
        }
        if self.nodes.is_empty() {
            0
        } else {
            walk(&self.nodes, 0, 0)
        }
    }
}

/// The box of a flat node.
pub fn node_box(n: &BvhNode) -> Aabb {
    Aabb {
        min: Vec3::from(n.aabb_min),
        max: Vec3::from(n.aabb_max),
    }
}
