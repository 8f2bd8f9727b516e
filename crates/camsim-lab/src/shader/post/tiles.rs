//! Tile reductions shared by the scatter-as-gather DoF and McGuire's motion blur: reduce each
//! `k × k` tile to one value, then dilate over the 3 × 3 neighbourhood of tiles.

/// Reduce `values` (row-major `width × height`) over `k × k` tiles with `pick` (an associative
/// "better of two"), then over each tile's 3 × 3 neighbourhood; returns the per-tile results
/// (`ceil(W/k) × ceil(H/k)`, row-major) and the tile-grid width.
pub fn tile_neighbour_reduce<T: Copy>(
    values: &[T],
    width: u32,
    height: u32,
    k: u32,
    pick: impl Fn(T, T) -> T,
) -> (Vec<T>, u32) {
    let (tw, th) = (width.div_ceil(k), height.div_ceil(k));
    let mut tiles: Vec<T> = Vec::with_capacity((tw * th) as usize);
    for ty in 0..th {
        for tx in 0..tw {
            let mut acc: Option<T> = None;
            for y in ty * k..((ty + 1) * k).min(height) {
                for x in tx * k..((tx + 1) * k).min(width) {
                    let v = values[(y * width + x) as usize];
                    acc = Some(acc.map_or(v, |a| pick(a, v)));
                }
            }
            tiles.push(acc.expect("tiles are non-empty"));
        }
    }
    let mut out = tiles.clone();
    for ty in 0..th as i64 {
        for tx in 0..tw as i64 {
            let mut acc = tiles[(ty * i64::from(tw) + tx) as usize];
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (x, y) = (tx + dx, ty + dy);
                    if x >= 0 && y >= 0 && x < i64::from(tw) && y < i64::from(th) {
                        acc = pick(acc, tiles[(y * i64::from(tw) + x) as usize]);
                    }
                }
            }
            out[(ty * i64::from(tw) + tx) as usize] = acc;
        }
    }
    (out, tw)
}

/// The tile-grid index of pixel `(i, j)`.
#[must_use]
#[inline]
pub fn tile_of(i: u32, j: u32, k: u32, tiles_w: u32) -> usize {
    ((j / k) * tiles_w + i / k) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_spreads_to_neighbouring_tiles_only() {
        // 6 × 2 pixels, k = 2: three tiles; a peak in the last tile reaches the middle one only.
        let mut v = vec![0.0f32; 12];
        v[5] = 7.0;
        let (t, tw) = tile_neighbour_reduce(&v, 6, 2, 2, f32::max);
        assert_eq!(tw, 3);
        assert_eq!(t, vec![0.0, 7.0, 7.0]);
        assert_eq!(tile_of(5, 1, 2, tw), 2);
    }
}
