//! Area and first moment of an intersection of disks, exactly: Green's theorem over the arcs of
//! each circle that lie inside every other disk (`papers/vignetting.md` §3).

use glam::DVec2;
use std::f64::consts::TAU;

/// A closed disk in the lens plane (camera-space `x, y`, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    /// Centre, metres.
    pub centre_m: DVec2,
    /// Radius, metres (≥ 0).
    pub radius_m: f64,
}

impl Disk {
    /// Whether `p` lies in the closed disk.
    #[must_use]
    pub fn contains(&self, p: DVec2) -> bool {
        (p - self.centre_m).length_squared() <= self.radius_m * self.radius_m
    }

    fn point(&self, t: f64) -> DVec2 {
        self.centre_m + self.radius_m * DVec2::new(t.cos(), t.sin())
    }
}

/// Area and first moments of a plane region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionMoments {
    /// Area, m².
    pub area_m2: f64,
    /// `(∬x dA, ∬y dA)`, m³.
    pub first_moment_m3: DVec2,
}

impl RegionMoments {
    /// Centroid, metres; `None` for an empty region.
    #[must_use]
    pub fn centroid_m(&self) -> Option<DVec2> {
        (self.area_m2 > 0.0).then(|| self.first_moment_m3 / self.area_m2)
    }
}

/// `(area, ∬x, ∬y)` contributed by the counter-clockwise arc `t ∈ [a, b]` of `disk`'s circle:
/// `½∮(x dy − y dx)`, `∮½x² dy`, `−∮½y² dx` in closed form.
fn arc_moments(disk: &Disk, a: f64, b: f64) -> [f64; 3] {
    let (c, r) = (disk.centre_m, disk.radius_m);
    let (sa, ca, sb, cb) = (a.sin(), a.cos(), b.sin(), b.cos());
    let area = 0.5 * (r * r * (b - a) + c.x * r * (sb - sa) - c.y * r * (cb - ca));
    // ∫cos² = t/2 + sin2t/4, ∫cos³ = sin − sin³/3; ∫sin² = t/2 − sin2t/4, ∫sin³ = −cos + cos³/3.
    let cos2 = 0.5 * (b - a) + 0.25 * ((2.0 * b).sin() - (2.0 * a).sin());
    let sin2 = 0.5 * (b - a) - 0.25 * ((2.0 * b).sin() - (2.0 * a).sin());
    let cos3 = (sb - sb.powi(3) / 3.0) - (sa - sa.powi(3) / 3.0);
    let sin3 = (-cb + cb.powi(3) / 3.0) - (-ca + ca.powi(3) / 3.0);
    let mx = 0.5 * (c.x * c.x * r * (sb - sa) + 2.0 * c.x * r * r * cos2 + r.powi(3) * cos3);
    let my = 0.5 * (c.y * c.y * r * (ca - cb) + 2.0 * c.y * r * r * sin2 + r.powi(3) * sin3);
    [area, mx, my]
}

/// Angles in `[0, 2π)` where circle `i` crosses circle `j` (none when they do not cross).
fn crossings(i: &Disk, j: &Disk) -> Option<[f64; 2]> {
    let w = j.centre_m - i.centre_m;
    let d = w.length();
    if d == 0.0 || i.radius_m == 0.0 {
        return None;
    }
    let kappa = (i.radius_m.powi(2) + d * d - j.radius_m.powi(2)) / (2.0 * i.radius_m * d);
    if kappa.abs() >= 1.0 {
        return None;
    }
    let (phi, half) = (w.y.atan2(w.x), kappa.acos());
    Some([(phi - half).rem_euclid(TAU), (phi + half).rem_euclid(TAU)])
}

/// Whether point `p` of circle `i` belongs to the boundary of the intersection: inside every
/// other disk. A circle that coincides with an earlier one contributes nothing (ties go to the
/// lowest index), so identical disks are counted once.
fn on_boundary(disks: &[Disk], i: usize, p: DVec2) -> bool {
    disks.iter().enumerate().all(|(j, d)| {
        if j == i {
            return true;
        }
        let slack = 1e-12 * (d.radius_m + d.centre_m.length() + p.length());
        let dist = (p - d.centre_m).length();
        if j < i {
            dist < d.radius_m - slack
        } else {
            dist <= d.radius_m + slack
        }
    })
}

/// Exact area and first moment of `∩ disks` (the empty region for no disks).
#[must_use]
pub fn intersection_moments(disks: &[Disk]) -> RegionMoments {
    let mut sum = [0.0; 3];
    for (i, disk) in disks.iter().enumerate() {
        if disk.radius_m <= 0.0 {
            return RegionMoments {
                area_m2: 0.0,
                first_moment_m3: DVec2::ZERO,
            };
        }
        let mut cuts: Vec<f64> = disks
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .filter_map(|(_, other)| crossings(disk, other))
            .flatten()
            .collect();
        cuts.sort_by(f64::total_cmp);
        if cuts.is_empty() {
            cuts.push(0.0);
        }
        for (k, &a) in cuts.iter().enumerate() {
            let b = cuts.get(k + 1).copied().unwrap_or(cuts[0] + TAU);
            if b > a && on_boundary(disks, i, disk.point(0.5 * (a + b))) {
                let m = arc_moments(disk, a, b);
                sum.iter_mut().zip(m).for_each(|(s, m)| *s += m);
            }
        }
    }
    RegionMoments {
        area_m2: sum[0].max(0.0),
        first_moment_m3: DVec2::new(sum[1], sum[2]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn disk(x: f64, y: f64, r: f64) -> Disk {
        Disk {
            centre_m: DVec2::new(x, y),
            radius_m: r,
        }
    }

    /// The lens area of two circles (the textbook formula) and its centroid on the centre line.
    fn two_disk_area(r1: f64, r2: f64, d: f64) -> f64 {
        let a1 = ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1)).acos();
        let a2 = ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2)).acos();
        r1 * r1 * (a1 - a1.sin() * a1.cos()) + r2 * r2 * (a2 - a2.sin() * a2.cos())
    }

    #[test]
    fn one_disk_has_its_area_and_centre() {
        let m = intersection_moments(&[disk(0.3, -0.2, 2.0)]);
        assert!((m.area_m2 - 4.0 * PI).abs() < 1e-12);
        let c = m.centroid_m().unwrap();
        assert!((c - DVec2::new(0.3, -0.2)).length() < 1e-12, "{c}");
    }

    #[test]
    fn two_disks_match_the_lens_formula_and_a_nested_disk_is_itself() {
        let m = intersection_moments(&[disk(0.0, 0.0, 1.0), disk(0.0, 1.2, 0.8)]);
        assert!((m.area_m2 - two_disk_area(1.0, 0.8, 1.2)).abs() < 1e-12);
        assert!(m.centroid_m().unwrap().x.abs() < 1e-12);
        let nested = intersection_moments(&[disk(0.0, 0.0, 1.0), disk(0.1, 0.2, 0.5)]);
        assert!((nested.area_m2 - 0.25 * PI).abs() < 1e-12);
        let same = intersection_moments(&[disk(0.0, 0.0, 1.0), disk(0.0, 0.0, 1.0)]);
        assert!((same.area_m2 - PI).abs() < 1e-12, "{}", same.area_m2);
        let apart = intersection_moments(&[disk(0.0, 0.0, 1.0), disk(2.5, 0.0, 1.0)]);
        assert_eq!(apart.area_m2, 0.0);
        assert!(apart.centroid_m().is_none());
    }
}
