//! Error metrics against an exact image: RMSE and max absolute error over all pixels and split
//! into an *edge* region (pixels within `radius` px of a layer boundary of the sharp frame) and
//! the *interior* (the rest).

use serde::Serialize;

/// RMSE and max error of one region.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegionError {
    /// Root mean square error over the region's pixels and the three channels.
    pub rmse: f64,
    /// Largest absolute error of any channel of any pixel in the region.
    pub max: f64,
    /// Pixels in the region.
    pub pixels: usize,
}

/// Errors over the whole image and its two regions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SplitError {
    /// Every pixel.
    pub all: RegionError,
    /// Within the edge band.
    pub edge: RegionError,
    /// Outside it.
    pub interior: RegionError,
}

fn region(err: &[[f64; 3]], pick: impl Fn(usize) -> bool) -> RegionError {
    let (mut s2, mut mx, mut n) = (0.0, 0.0f64, 0usize);
    for (_, e) in err.iter().enumerate().filter(|(i, _)| pick(*i)) {
        for v in e {
            s2 += v * v;
            mx = mx.max(v.abs());
        }
        n += 1;
    }
    RegionError {
        rmse: if n > 0 {
            (s2 / (3 * n) as f64).sqrt()
        } else {
            0.0
        },
        max: mx,
        pixels: n,
    }
}

/// Error of `image` against `truth`, split by `edge_mask`.
#[must_use]
pub fn split_error(image: &[[f32; 3]], truth: &[[f64; 3]], edge_mask: &[bool]) -> SplitError {
    let err: Vec<[f64; 3]> = image
        .iter()
        .zip(truth)
        .map(|(a, b)| std::array::from_fn(|c| f64::from(a[c]) - b[c]))
        .collect();
    SplitError {
        all: region(&err, |_| true),
        edge: region(&err, |i| edge_mask[i]),
        interior: region(&err, |i| !edge_mask[i]),
    }
}

/// Pixels within `radius + ½` px (centre to centre) of either pixel of a 4-neighbour pair with
/// different labels: a band symmetric about the boundary.
#[must_use]
pub fn edge_mask(labels: &[Option<usize>], width: u32, height: u32, radius: f64) -> Vec<bool> {
    let (w, h) = (width as i64, height as i64);
    let at = |i: i64, j: i64| labels[(j * w + i) as usize];
    let mut boundary = Vec::new();
    for j in 0..h {
        for i in 0..w {
            // Both pixels of a differing pair, so the band is symmetric about the boundary.
            let l = at(i, j);
            for (dx, dy) in [(1, 0), (0, 1)] {
                let (x, y) = (i + dx, j + dy);
                if x < w && y < h && at(x, y) != l {
                    boundary.push((i, j));
                    boundary.push((x, y));
                }
            }
        }
    }
    let r = radius.ceil() as i64 + 1;
    let mut mask = vec![false; (w * h) as usize];
    for &(bi, bj) in &boundary {
        for y in (bj - r).max(0)..=(bj + r).min(h - 1) {
            for x in (bi - r).max(0)..=(bi + r).min(w - 1) {
                // Distance from pixel centre to the boundary between the two pixels (≈ ½ px).
                let d = (((x - bi) as f64).powi(2) + ((y - bj) as f64).powi(2)).sqrt();
                if d <= radius + 0.5 {
                    mask[(y * w + x) as usize] = true;
                }
            }
        }
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_error_counts_regions_and_errors() {
        let truth = vec![[0.0; 3]; 4];
        let img = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0; 3], [0.0; 3]];
        let mask = vec![false, true, true, false];
        let e = split_error(&img, &truth, &mask);
        assert_eq!(e.edge.pixels, 2);
        assert_eq!(e.edge.max, 1.0);
        assert!((e.edge.rmse - (1.0f64 / 6.0).sqrt()).abs() < 1e-12);
        assert_eq!(e.interior.max, 0.0);
    }

    #[test]
    fn edge_mask_is_a_band_around_the_label_change() {
        let labels: Vec<Option<usize>> = (0..20).map(|i| Some(usize::from(i % 10 >= 5))).collect();
        let m = edge_mask(&labels, 10, 2, 1.0);
        // Boundary between columns 4 and 5: columns 3..=6 are within 1.5 px of column 4.
        let row: Vec<bool> = m[..10].to_vec();
        assert_eq!(
            row,
            vec![
                false, false, false, true, true, true, true, false, false, false
            ]
        );
    }
}
