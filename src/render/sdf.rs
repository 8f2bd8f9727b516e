//! Signed distance fields rendered by sphere tracing (Hart 1996).
//!
//! - Step rule: advance by the field value, `t ← t + d(o + t·dir)`. Every node below is a true
//!   distance bound (1-Lipschitz), so a step never crosses the surface; the smooth union is a
//!   bound too (the polynomial smin lowers the field by at most `k/4`).
//! - Hit: `d < ε(t) = SDF_EPSILON_M · max(1, t)` (relative, because f32 positions near `t` carry
//!   `t·2⁻²⁴` of rounding). The returned distance is `t`, and the normal is the central-difference
//!   gradient with step `SDF_NORMAL_STEP_M · max(1, t)`.
//! - Give up: after `SDF_MAX_STEPS` steps, or when `t` leaves the node's bounding sphere.
//!   Rays that run out of steps count as misses (they graze the surface).

use glam::Vec3A;

/// Hit threshold at unit distance, metres.
pub(crate) const SDF_EPSILON_M: f32 = 1e-5;
/// Central-difference step for the normal at unit distance, metres.
pub(crate) const SDF_NORMAL_STEP_M: f32 = 1e-4;
/// Iteration cap.
pub(crate) const SDF_MAX_STEPS: u32 = 512;

/// A compiled f32 SDF tree (postfix-free: a small recursive enum is fast enough here).
#[derive(Debug, Clone)]
pub(crate) enum SdfNode {
    /// `|p − c| − r`.
    Sphere {
        /// Centre.
        center: Vec3A,
        /// Radius.
        radius: f32,
    },
    /// Exact box distance.
    Box {
        /// Centre.
        center: Vec3A,
        /// Half-extents.
        half: Vec3A,
    },
    /// Polynomial smooth min (Quílez): `h = max(k − |a − b|, 0)/k`, `min(a, b) − h²·k/4`.
    SmoothUnion {
        /// Blend radius, metres.
        k: f32,
        /// Children.
        children: Vec<SdfNode>,
    },
}

/// Polynomial smooth minimum; `k = 0` is the hard minimum.
#[inline]
#[must_use]
pub(crate) fn smooth_min(a: f32, b: f32, k: f32) -> f32 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

impl SdfNode {
    /// Build from the scene description.
    #[must_use]
    pub(crate) fn from_scene(s: &crate::scene::Sdf) -> Self {
        use crate::scene::Sdf;
        match s {
            Sdf::Sphere { center, radius } => SdfNode::Sphere {
                center: center.as_vec3().into(),
                radius: *radius as f32,
            },
            Sdf::Box {
                center,
                half_extents,
            } => SdfNode::Box {
                center: center.as_vec3().into(),
                half: half_extents.as_vec3().into(),
            },
            Sdf::SmoothUnion { blend_m, children } => SdfNode::SmoothUnion {
                k: *blend_m as f32,
                children: children.iter().map(SdfNode::from_scene).collect(),
            },
        }
    }

    /// Signed distance at `p`, metres (negative inside).
    #[must_use]
    pub(crate) fn distance(&self, p: Vec3A) -> f32 {
        match self {
            SdfNode::Sphere { center, radius } => (p - *center).length() - radius,
            SdfNode::Box { center, half } => {
                let q = (p - *center).abs() - *half;
                q.max(Vec3A::ZERO).length() + q.max_element().min(0.0)
            }
            SdfNode::SmoothUnion { k, children } => {
                let mut d = f32::INFINITY;
                for c in children {
                    let dc = c.distance(p);
                    d = if d.is_infinite() {
                        dc
                    } else {
                        smooth_min(d, dc, *k)
                    };
                }
                d
            }
        }
    }

    /// A sphere containing the surface: (centre, radius).
    #[must_use]
    pub(crate) fn bounding_sphere(&self) -> (Vec3A, f32) {
        match self {
            SdfNode::Sphere { center, radius } => (*center, *radius),
            SdfNode::Box { center, half } => (*center, half.length()),
            SdfNode::SmoothUnion { k, children } => {
                let spheres: Vec<_> = children.iter().map(SdfNode::bounding_sphere).collect();
                let c = spheres.iter().map(|s| s.0).sum::<Vec3A>() / spheres.len() as f32;
                let r = spheres
                    .iter()
                    .map(|(sc, sr)| (*sc - c).length() + sr)
                    .fold(0.0f32, f32::max);
                (c, r + 0.25 * k)
            }
        }
    }

    /// Unit outward normal by central differences.
    #[must_use]
    pub(crate) fn normal(&self, p: Vec3A, h: f32) -> Vec3A {
        let dx = Vec3A::new(h, 0.0, 0.0);
        let dy = Vec3A::new(0.0, h, 0.0);
        let dz = Vec3A::new(0.0, 0.0, h);
        Vec3A::new(
            self.distance(p + dx) - self.distance(p - dx),
            self.distance(p + dy) - self.distance(p - dy),
            self.distance(p + dz) - self.distance(p - dz),
        )
        .normalize_or_zero()
    }
}

/// Sphere-trace `o + t·d` (unit `d`) within `[t_min, t_max]`; the first `t` where the field drops
/// below the relative epsilon, or `None`.
#[must_use]
pub(crate) fn sphere_trace(
    node: &SdfNode,
    o: Vec3A,
    d: Vec3A,
    t_min: f32,
    t_max: f32,
) -> Option<f32> {
    let mut t = t_min;
    for _ in 0..SDF_MAX_STEPS {
        if t > t_max {
            return None;
        }
        let dist = node.distance(o + d * t);
        if dist < SDF_EPSILON_M * t.max(1.0) {
            return Some(t);
        }
        t += dist;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_distance_is_exact_outside_and_inside() {
        let b = SdfNode::Box {
            center: Vec3A::ZERO,
            half: Vec3A::new(1.0, 2.0, 3.0),
        };
        assert!((b.distance(Vec3A::new(2.0, 0.0, 0.0)) - 1.0).abs() < 1e-6);
        assert!((b.distance(Vec3A::new(2.0, 3.0, 0.0)) - 2f32.sqrt()).abs() < 1e-6);
        assert!((b.distance(Vec3A::ZERO) + 1.0).abs() < 1e-6);
    }

    #[test]
    fn smooth_union_lowers_by_at_most_k_over_4() {
        for (a, b) in [(0.3f32, 0.3f32), (0.0, 0.05), (1.0, 0.0)] {
            let m = smooth_min(a, b, 0.2);
            assert!(m <= a.min(b) && m >= a.min(b) - 0.05 - 1e-7);
        }
        assert_eq!(smooth_min(0.3, 0.3, 0.2), 0.3 - 0.05);
    }

    #[test]
    fn tracing_hits_a_sphere_at_the_analytic_distance() {
        let s = SdfNode::Sphere {
            center: Vec3A::new(0.0, 0.0, 5.0),
            radius: 1.0,
        };
        let t = sphere_trace(&s, Vec3A::ZERO, Vec3A::Z, 0.0, 10.0).unwrap();
        assert!((t - 4.0).abs() < 1e-4, "{t}");
        assert!(sphere_trace(&s, Vec3A::ZERO, Vec3A::X, 0.0, 10.0).is_none());
    }
}
