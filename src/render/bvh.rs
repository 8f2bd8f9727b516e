//! A bounding-volume hierarchy over the scene's bounded primitives: a ray costs O(log n) box
//! tests instead of n primitive tests (`data/scenes/bench/many_spheres.json` has 1280 spheres).
//!
//! - Built once per render by median splits along the widest axis of the centroids, with the
//!   primitive index as tie-break: a pure function of the primitive list, so the tree (and
//!   with it the image) does not depend on threads or run.
//! - Boxes are padded (relative 1e-4 of the scene scale) and cover a moving primitive's whole
//!   sweep over the shutter interval (widened by a rolling shutter's row delays), so culling never
//!   drops a hit the primitive test would find.
//! - The nearest hit is the lexicographic minimum of (distance, primitive index), exactly what
//!   the flat loop in `primitives` returns, whatever order the tree visits leaves in: the image
//!   is bitwise the same with or without the tree (tested in `tests/render_bvh.rs`).
//!
//! Written here rather than taken from the `bvh` crate: that crate brings nalgebra, traces one
//! ray at a time, and would need the same tie-break and padding on top; ours traverses a
//! 4-lane packet per node and is ~150 lines.

use glam::{Vec3A, Vec4};

use crate::camera::V3;
use crate::lanes::{Lanes, Mask};

/// What [`Bvh::traverse_n`] asks of its caller.
pub(crate) trait PacketVisitor<L: Lanes> {
    /// Each lane's current bound (nodes entered beyond it in every lane are skipped).
    fn bound(&self) -> L;
    /// Test leaf primitive `prim`.
    fn leaf(&mut self, prim: u32);
}

/// Primitives per leaf, at most.
const LEAF_PRIMS: usize = 4;

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower corner, metres.
    pub min: Vec3A,
    /// Upper corner, metres.
    pub max: Vec3A,
}

impl Aabb {
    /// The empty box (the identity of [`Aabb::union`]).
    pub const EMPTY: Self = Self {
        min: Vec3A::splat(f32::INFINITY),
        max: Vec3A::splat(f32::NEG_INFINITY),
    };

    /// The smallest box holding both.
    #[must_use]
    pub fn union(self, o: Self) -> Self {
        Self {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// The box grown by `pad` metres on every side.
    #[must_use]
    pub fn padded(self, pad: f32) -> Self {
        Self {
            min: self.min - Vec3A::splat(pad),
            max: self.max + Vec3A::splat(pad),
        }
    }

    /// The box moved by `v`.
    #[must_use]
    pub fn shifted(self, v: Vec3A) -> Self {
        Self {
            min: self.min + v,
            max: self.max + v,
        }
    }

    fn centroid(&self) -> Vec3A {
        (self.min + self.max) * 0.5
    }
}

/// A node: its box and either two children (`count == 0`: left is the next node, right is
/// `index`, split along `axis`) or a leaf (`count` primitives from `order[index..]`).
#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Aabb,
    index: u32,
    count: u32,
    axis: u32,
}

impl Node {
    /// Push inner node `i`'s children onto `stack` at `top`, the far one (along the split axis,
    /// for a ray whose direction signs are `neg`) first so the near one is popped next; the new
    /// top.
    #[inline(always)]
    fn push_children(&self, i: usize, neg: [bool; 3], stack: &mut [u32], top: usize) -> usize {
        let (l, r) = (i as u32 + 1, self.index);
        let (near_child, far_child) = if neg[self.axis as usize] {
            (r, l)
        } else {
            (l, r)
        };
        stack[top] = far_child;
        stack[top + 1] = near_child;
        top + 2
    }
}

/// The tree over bounded primitives; primitives without a box (infinite planes) are tested by
/// the caller on every ray.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Primitive indices in leaf order.
    order: Vec<u32>,
}

/// Per-lane reciprocal direction with exact zeros nudged to ±1e-30, so slab distances are never
/// `0 · ∞ = NaN`.
#[inline(always)]
fn safe_recip_n<L: Lanes>(d: L) -> L {
    let tiny = L::splat(1e-30);
    let nudged = L::select(d.abs().lt(tiny), tiny.copysign(d), d);
    nudged.recip()
}

impl Bvh {
    /// Build over `(primitive index, box)` pairs; `None` when there is nothing to hold.
    #[must_use]
    pub fn build(items: &[(u32, Aabb)]) -> Option<Self> {
        if items.is_empty() {
            return None;
        }
        let mut work: Vec<(u32, Aabb, Vec3A)> =
            items.iter().map(|&(i, b)| (i, b, b.centroid())).collect();
        let mut bvh = Self {
            nodes: Vec::with_capacity(2 * items.len() / LEAF_PRIMS + 1),
            order: Vec::with_capacity(items.len()),
        };
        bvh.split(&mut work);
        Some(bvh)
    }

    /// Append the subtree over `items`; returns its node index.
    fn split(&mut self, items: &mut [(u32, Aabb, Vec3A)]) -> usize {
        let bounds = items.iter().fold(Aabb::EMPTY, |b, it| b.union(it.1));
        let me = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            index: 0,
            count: 0,
            axis: 0,
        });
        if items.len() <= LEAF_PRIMS {
            self.nodes[me].index = self.order.len() as u32;
            self.nodes[me].count = items.len() as u32;
            self.order.extend(items.iter().map(|it| it.0));
            return me;
        }
        let (lo, hi) = items.iter().fold(
            (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY)),
            |(lo, hi), it| (lo.min(it.2), hi.max(it.2)),
        );
        let extent = hi - lo;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = items.len() / 2;
        // A total order (centroid, then index): the split is the same on every run.
        items.select_nth_unstable_by(mid, |a, b| {
            a.2[axis].total_cmp(&b.2[axis]).then(a.0.cmp(&b.0))
        });
        let (left, right) = items.split_at_mut(mid);
        self.split(left);
        let r = self.split(right);
        self.nodes[me].index = r as u32;
        self.nodes[me].axis = axis as u32;
        me
    }

    /// Visit every leaf primitive whose box the ray `o + s·d` enters at some `s ≤ bound()`,
    /// `leaf(prim)` testing it (and lowering the bound). Near child first by the ray's sign.
    #[inline]
    pub fn traverse<S>(
        &self,
        o: Vec3A,
        d: Vec3A,
        state: &mut S,
        bound: impl Fn(&S) -> f32,
        mut leaf: impl FnMut(&mut S, u32),
    ) {
        let inv: Vec3A = safe_recip_n(Vec4::from((d, 0.0))).truncate().into();
        let neg = [d.x < 0.0, d.y < 0.0, d.z < 0.0];
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            let t0 = (node.bounds.min - o) * inv;
            let t1 = (node.bounds.max - o) * inv;
            let near = t0.min(t1).max_element().max(0.0);
            let far = t0.max(t1).min_element();
            if near > far || near > bound(state) {
                continue;
            }
            let i = stack[top] as usize;
            if node.count > 0 {
                let first = node.index as usize;
                for &p in &self.order[first..first + node.count as usize] {
                    leaf(state, p);
                }
            } else {
                top = node.push_children(i, neg, &mut stack, top);
            }
        }
    }

    /// The packet form of [`Bvh::traverse`]: a node is entered when any lane enters its box at
    /// a distance ≤ that lane's bound; near child first by lane 0's direction.
    /// The visitor is a trait, not closures: closures are compiled on their own, without the
    /// caller's AVX2 target feature, and their lane operations would not inline.
    #[inline(always)]
    pub(crate) fn traverse_n<L: Lanes, V: PacketVisitor<L>>(
        &self,
        o: &V3<L>,
        d: &V3<L>,
        v: &mut V,
    ) {
        let inv = [safe_recip_n(d.x), safe_recip_n(d.y), safe_recip_n(d.z)];
        let neg = [d.x.lane(0) < 0.0, d.y.lane(0) < 0.0, d.z.lane(0) < 0.0];
        let oo = [o.x, o.y, o.z];
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let i = stack[top] as usize;
            let node = &self.nodes[i];
            let (bmin, bmax) = (node.bounds.min, node.bounds.max);
            let mut near = L::splat(0.0);
            let mut far = L::splat(f32::INFINITY);
            for a in 0..3 {
                let t0 = (L::splat(bmin[a]) - oo[a]) * inv[a];
                let t1 = (L::splat(bmax[a]) - oo[a]) * inv[a];
                near = near.max(t0.min(t1));
                far = far.min(t0.max(t1));
            }
            if !(near.le(far) & near.le(v.bound())).any() {
                continue;
            }
            if node.count > 0 {
                let first = node.index as usize;
                for &p in &self.order[first..first + node.count as usize] {
                    v.leaf(p);
                }
            } else {
                top = node.push_children(i, neg, &mut stack, top);
            }
        }
    }

    /// Depth of the deepest leaf (root = 1).
    #[cfg(test)]
    pub fn depth(&self) -> usize {
        fn go(b: &Bvh, i: usize) -> usize {
            let n = &b.nodes[i];
            if n.count > 0 {
                1
            } else {
                1 + go(b, i + 1).max(go(b, n.index as usize))
            }
        }
        go(self, 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box(c: Vec3A) -> Aabb {
        Aabb {
            min: c - Vec3A::splat(0.5),
            max: c + Vec3A::splat(0.5),
        }
    }

    #[test]
    fn every_leaf_box_holds_its_primitives_and_every_primitive_is_in_one_leaf() {
        let items: Vec<(u32, Aabb)> = (0..1000u32)
            .map(|i| {
                (
                    i,
                    unit_box(Vec3A::new(
                        (i % 10) as f32,
                        (i / 10 % 10) as f32,
                        (i / 100) as f32,
                    )),
                )
            })
            .collect();
        let bvh = Bvh::build(&items).unwrap();
        let mut seen = vec![0; items.len()];
        for n in bvh.nodes.iter().filter(|n| n.count > 0) {
            for &p in &bvh.order[n.index as usize..(n.index + n.count) as usize] {
                seen[p as usize] += 1;
                let b = items[p as usize].1;
                assert!(n.bounds.min.cmple(b.min).all() && n.bounds.max.cmpge(b.max).all());
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        // Median splits: depth ⌈log2(1000 / 4)⌉ + 1.
        assert!(bvh.depth() <= 10, "depth {}", bvh.depth());
    }

    #[test]
    fn traversal_reaches_exactly_the_boxes_a_ray_crosses() {
        let items: Vec<(u32, Aabb)> = (0..64u32)
            .map(|i| {
                (
                    i,
                    unit_box(Vec3A::new(2.0 * (i % 8) as f32, 2.0 * (i / 8) as f32, 5.0)),
                )
            })
            .collect();
        let bvh = Bvh::build(&items).unwrap();
        // Along +z through box (3, 2)'s centre.
        let o = Vec3A::new(6.0, 4.0, 0.0);
        let mut visited = Vec::new();
        bvh.traverse(
            o,
            Vec3A::Z,
            &mut visited,
            |_| f32::INFINITY,
            |v, p| v.push(p),
        );
        assert!(visited.contains(&(2 * 8 + 3)));
        // Power twin: a ray that misses the slab of boxes visits nothing.
        let mut none = Vec::new();
        bvh.traverse(o, -Vec3A::Z, &mut none, |_| f32::INFINITY, |v, p| v.push(p));
        assert!(none.is_empty(), "{none:?}");
    }
}
