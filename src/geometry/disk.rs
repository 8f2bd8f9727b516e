//! Closed-form area of a disk ∩ axis-aligned rectangle.
//!
//! With the disk centred at the origin and half-height `h(x) = sqrt(r² − x²)`, the area is
//! `∫ max(0, min(y1, h) − max(y0, −h)) dx` over `x ∈ [x0, x1] ∩ [−r, r]`. Between the breakpoints
//! `±sqrt(r² − y0²)`, `±sqrt(r² − y1²)` the integrand is one of `y1 − y0`, `y1 + h`, `h − y0`, `2h`
//! or 0, each integrated exactly with `H(x) = ∫ h = ½ (x h(x) + r² asin(x/r))`.

use super::Rect;
use crate::param::is_finite_positive;
use glam::DVec2;

/// Antiderivative `H(x) = ½ (x sqrt(r² − x²) + r² asin(x/r))` of the half-chord `sqrt(r² − x²)`,
/// for `x ∈ [−r, r]` (clamped outside).
#[must_use]
pub(crate) fn circle_chord_antiderivative(x: f64, r: f64) -> f64 {
    let x = x.clamp(-r, r);
    let h = (r * r - x * x).max(0.0).sqrt();
    0.5 * (x * h + r * r * (x / r).clamp(-1.0, 1.0).asin())
}

/// `rect` relative to `center`, its `x` range clipped to the disk's `[−r, r]`: `[x0, x1, y0,
/// y1]`, or `None` where the two cannot overlap.
#[inline]
fn clip(center: DVec2, r: f64, rect: &Rect) -> Option<[f64; 4]> {
    let (x0, x1) = (
        (rect.min.x - center.x).max(-r),
        (rect.max.x - center.x).min(r),
    );
    let (y0, y1) = (rect.min.y - center.y, rect.max.y - center.y);
    if x0 >= x1 || y0 >= r || y1 <= -r {
        return None;
    }
    Some([x0, x1, y0, y1])
}

/// Exact area of the disk of `radius` about `center` intersected with `rect`.
///
/// Returns 0 for a non-positive or non-finite radius or an empty rectangle.
#[must_use]
pub(crate) fn disk_rect_area(center: DVec2, radius: f64, rect: &Rect) -> f64 {
    if !is_finite_positive(radius) || rect.is_empty() {
        return 0.0;
    }
    let r = radius;
    let Some([x0, x1, y0, y1]) = clip(center, r, rect) else {
        return 0.0;
    };
    // At most six breakpoints: the two ends and ±w for each of y0, y1 (on the stack: the oracle
    // calls this millions of times).
    let mut breaks = [0.0; 6];
    breaks[..2].copy_from_slice(&[x0, x1]);
    let mut n = 2;
    for y in [y0, y1] {
        if y.abs() < r {
            let w = (r * r - y * y).sqrt();
            for b in [-w, w] {
                if b > x0 && b < x1 {
                    breaks[n] = b;
                    n += 1;
                }
            }
        }
    }
    let breaks = &mut breaks[..n];
    breaks.sort_by(f64::total_cmp);
    // H at each breakpoint, computed once and only where a strip needs it.
    let mut h: [Option<f64>; 6] = [None; 6];
    let mut antiderivative =
        |i: usize| *h[i].get_or_insert_with(|| circle_chord_antiderivative(breaks[i], r));
    let mut strips = [0.0; 5];
    for (i, s) in strips.iter_mut().enumerate().take(n - 1) {
        *s = strip_area(breaks[i], breaks[i + 1], y0, y1, r, || {
            antiderivative(i + 1) - antiderivative(i)
        });
    }
    strips[..n - 1].iter().sum::<f64>().max(0.0)
}

/// Area over `x ∈ [a, b]` where the active bounds (constant on the strip) are read at its middle;
/// `int_h()` is `H(b) − H(a)`, asked for only when a chord bounds the strip.
fn strip_area(a: f64, b: f64, y0: f64, y1: f64, r: f64, mut int_h: impl FnMut() -> f64) -> f64 {
    if b <= a {
        return 0.0;
    }
    let mid = 0.5 * (a + b);
    let h_mid = (r * r - mid * mid).max(0.0).sqrt();
    if y1.min(h_mid) <= y0.max(-h_mid) {
        return 0.0;
    }
    let width = b - a;
    // Ties happen only where the chord touches a bound at one point (e.g. y1 = r), so `h` is active.
    let upper = if h_mid <= y1 { int_h() } else { y1 * width };
    let lower = if -h_mid >= y0 { -int_h() } else { y0 * width };
    upper - lower
}

/// Exact area of the disk of `radius` about `center` intersected with a convex polygon (either
/// orientation; also correct for any simple polygon).
///
/// Sum over edges `(a, b)` of the signed area of disk ∩ triangle `(center, a, b)`: each edge is
/// split where it crosses the circle; a piece inside the circle contributes its triangle
/// `½ (p × q)`, a piece outside contributes the circular sector `½ r² ∠(p, q)`.
#[must_use]
pub(crate) fn disk_convex_polygon_area(center: DVec2, radius: f64, poly: &[DVec2]) -> f64 {
    if !is_finite_positive(radius) || poly.len() < 3 {
        return 0.0;
    }
    let n = poly.len();
    let signed: f64 = (0..n)
        .map(|k| disk_triangle_signed_area(poly[k] - center, poly[(k + 1) % n] - center, radius))
        .sum();
    signed.abs()
}

/// Signed area of disk(0, r) ∩ triangle (0, a, b).
fn disk_triangle_signed_area(a: DVec2, b: DVec2, r: f64) -> f64 {
    let d = b - a;
    let (qa, qb, qc) = (
        d.length_squared(),
        2.0 * a.dot(d),
        a.length_squared() - r * r,
    );
    let mut ts = vec![0.0];
    let disc = qb * qb - 4.0 * qa * qc;
    if qa > 0.0 && disc > 0.0 {
        let sq = disc.sqrt();
        for t in [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)] {
            if t > 0.0 && t < 1.0 {
                ts.push(t);
            }
        }
    }
    ts.push(1.0);
    // Without a crossing the edge is wholly inside or outside: decide by its endpoints (a chord's
    // endpoints lie on the circle up to rounding, hence the slack), because a tangent edge's
    // midpoint sits on the circle and rounding could call it inside.
    let no_crossing = ts.len() == 2;
    ts.windows(2)
        .map(|w| {
            let (p, q) = (a + d * w[0], a + d * w[1]);
            let inside = if no_crossing {
                0.5 * (p.length_squared() + q.length_squared()) <= r * r * (1.0 + 1e-12)
            } else {
                (0.5 * (p + q)).length_squared() <= r * r
            };
            if inside {
                0.5 * p.perp_dot(q)
            } else {
                0.5 * r * r * p.perp_dot(q).atan2(p.dot(q))
            }
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Reference by composite Gauss–Legendre (5 points) over many x-strips of the chord length.
    fn quadrature(center: DVec2, r: f64, rect: &Rect) -> f64 {
        let nodes = [
            (0.0, 128.0 / 225.0),
            (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
            (0.538_469_310_105_683, 0.478_628_670_499_366_5),
            (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
            (0.906_179_845_938_664, 0.236_926_885_056_189_1),
        ];
        let chord = |x: f64| {
            let dx = x - center.x;
            let h = (r * r - dx * dx).max(0.0).sqrt();
            let lo = rect.min.y.max(center.y - h);
            let hi = rect.max.y.min(center.y + h);
            (hi - lo).max(0.0)
        };
        let m = 20_000;
        let (a, b) = (rect.min.x, rect.max.x);
        let dx = (b - a) / m as f64;
        let mut s = 0.0;
        for i in 0..m {
            let c = a + (i as f64 + 0.5) * dx;
            for (t, w) in nodes {
                s += w * chord(c + 0.5 * dx * t) * 0.5 * dx;
            }
        }
        s
    }

    /// The allocating form this module had before the stack breakpoints and the shared `H`
    /// values: the fast path must equal it bitwise (dataset items are bitwise reproducible).
    fn reference_area(center: DVec2, r: f64, rect: &Rect) -> f64 {
        let Some([x0, x1, y0, y1]) = clip(center, r, rect) else {
            return 0.0;
        };
        let mut breaks = vec![x0, x1];
        for y in [y0, y1] {
            if y.abs() < r {
                let w = (r * r - y * y).sqrt();
                breaks.extend([-w, w].into_iter().filter(|&b| b > x0 && b < x1));
            }
        }
        breaks.sort_by(f64::total_cmp);
        breaks
            .windows(2)
            .map(|w| {
                let int_h =
                    circle_chord_antiderivative(w[1], r) - circle_chord_antiderivative(w[0], r);
                strip_area(w[0], w[1], y0, y1, r, || int_h)
            })
            .sum::<f64>()
            .max(0.0)
    }

    #[test]
    fn stack_breakpoints_equal_the_allocating_form_bitwise() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(17);
        let mut cases = awkward_cases();
        for _ in 0..20_000 {
            let c = DVec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let (a, b) = (
                DVec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)),
                DVec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)),
            );
            cases.push((c, rng.random_range(0.1..1.5), Rect::from_corners(a, b)));
        }
        for (c, r, rect) in cases {
            let fast = disk_rect_area(c, r, &rect);
            assert_eq!(
                fast.to_bits(),
                reference_area(c, r, &rect).to_bits(),
                "{c} {r} {rect:?}"
            );
        }
    }

    #[test]
    fn full_containment_is_pi_r_squared() {
        let c = DVec2::new(0.3, -1.7);
        let r = 2.5;
        let big = Rect::new(DVec2::splat(-10.0), DVec2::splat(10.0));
        assert!((disk_rect_area(c, r, &big) - PI * r * r).abs() < 1e-13);
        let tight = Rect::new(c - DVec2::splat(r), c + DVec2::splat(r));
        assert!((disk_rect_area(c, r, &tight) - PI * r * r).abs() < 1e-13);
    }

    #[test]
    fn known_pieces() {
        // Quarter disk.
        let q = Rect::new(DVec2::ZERO, DVec2::splat(2.0));
        assert!((disk_rect_area(DVec2::ZERO, 1.0, &q) - PI / 4.0).abs() < 1e-15);
        // Square inscribed in the disk is fully inside.
        let s = Rect::centered_square(0.5_f64.sqrt());
        assert!((disk_rect_area(DVec2::ZERO, 1.0, &s) - 2.0).abs() < 1e-14);
        // Disjoint and degenerate inputs.
        let far = Rect::new(DVec2::splat(0.8), DVec2::splat(2.0));
        assert_eq!(disk_rect_area(DVec2::ZERO, 1.0, &far), 0.0);
        assert_eq!(disk_rect_area(DVec2::ZERO, 0.0, &q), 0.0);
        assert_eq!(disk_rect_area(DVec2::ZERO, f64::NAN, &q), 0.0);
    }

    /// Disks and rectangles that cut each other at corners, edges and off-centre.
    fn awkward_cases() -> Vec<(DVec2, f64, Rect)> {
        vec![
            (
                DVec2::ZERO,
                1.0,
                Rect::new(DVec2::new(-0.3, 0.2), DVec2::new(0.9, 1.4)),
            ),
            (
                DVec2::new(0.1, -0.2),
                0.7,
                Rect::new(DVec2::new(-1.0, -0.5), DVec2::new(0.2, 0.05)),
            ),
            (
                DVec2::new(2.0, 3.0),
                1.3,
                Rect::new(DVec2::new(1.0, 3.5), DVec2::new(2.9, 4.6)),
            ),
            (
                DVec2::ZERO,
                1.0,
                Rect::new(DVec2::new(0.6, 0.6), DVec2::new(0.8, 0.9)),
            ),
        ]
    }

    #[test]
    fn matches_quadrature_on_awkward_rects() {
        let mut cases = awkward_cases();
        cases.push((
            DVec2::ZERO,
            1.0,
            Rect::new(DVec2::new(-0.05, -2.0), DVec2::new(0.05, 2.0)),
        ));
        for (c, r, rect) in cases {
            let exact = disk_rect_area(c, r, &rect);
            let quad = quadrature(c, r, &rect);
            // The reference converges slowly at the sqrt endpoint singularity (error ~ dx^1.5).
            assert!(
                (exact - quad).abs() < 1e-7,
                "{c} {r} {rect:?}: {exact} vs {quad}"
            );
        }
    }

    #[test]
    fn disk_polygon_area_agrees_with_disk_rect_area() {
        // Two independent closed forms on the same rectangles.
        let mut cases = awkward_cases();
        cases.extend([
            (DVec2::ZERO, 1.0, Rect::centered_square(3.0)),
            (DVec2::ZERO, 1.0, Rect::centered_square(0.5)),
            (
                DVec2::ZERO,
                1.0,
                Rect::new(DVec2::splat(0.8), DVec2::splat(2.0)),
            ),
        ]);
        for (c, r, rect) in cases {
            let by_rect = disk_rect_area(c, r, &rect);
            let by_poly = disk_convex_polygon_area(c, r, &rect.corners());
            assert!(
                (by_rect - by_poly).abs() < 1e-14,
                "{rect:?}: {by_rect} vs {by_poly}"
            );
        }
    }

    #[test]
    fn disk_polygon_area_known_values() {
        // Half-plane through the centre: half the disk; clockwise input too.
        let mut half = [
            DVec2::new(-10.0, -10.0),
            DVec2::new(0.3, -10.0),
            DVec2::new(0.3, 10.0),
            DVec2::new(-10.0, 10.0),
        ];
        let c = DVec2::new(0.3, 0.0);
        assert!((disk_convex_polygon_area(c, 2.0, &half) - 2.0 * PI).abs() < 1e-13);
        half.reverse();
        assert!((disk_convex_polygon_area(c, 2.0, &half) - 2.0 * PI).abs() < 1e-13);
        // Hexagon inscribed in the unit circle lies inside it.
        let hex: Vec<DVec2> = (0..6)
            .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / 6.0))
            .collect();
        assert!(
            (disk_convex_polygon_area(DVec2::ZERO, 1.0, &hex) - 1.5 * 3f64.sqrt()).abs() < 1e-14
        );
        // Chords exactly on the circle, slightly rotated copies (rounding on either side).
        for rot in [1e-3, 0.1, 0.7] {
            let h: Vec<DVec2> = hex
                .iter()
                .map(|v| DVec2::from_angle(rot).rotate(*v))
                .collect();
            assert!(
                (disk_convex_polygon_area(DVec2::ZERO, 1.0, &h) - 1.5 * 3f64.sqrt()).abs() < 1e-14
            );
        }
        // Disk inscribed in the hexagon (radius = apothem) lies inside it.
        let apothem = 3f64.sqrt() / 2.0;
        assert!(
            (disk_convex_polygon_area(DVec2::ZERO, apothem, &hex) - PI * apothem * apothem).abs()
                < 1e-14
        );
    }

    #[test]
    fn partition_sums_to_disk_area() {
        let c = DVec2::new(0.17, -0.05);
        let r = 0.93;
        let sum: f64 = Rect::centered_square(1.2)
            .grid_cells(17)
            .map(|cell| disk_rect_area(c, r, &cell))
            .sum();
        assert!((sum - PI * r * r).abs() < 1e-12, "{sum}");
    }
}
