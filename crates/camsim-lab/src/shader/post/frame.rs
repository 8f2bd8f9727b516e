//! The buffers a post-process reads, with texture-fetch semantics: colour bilinear, depth and
//! other buffers nearest, clamp to edge. Pixel `(i, j)` has its centre at `(i + ½, j + ½)`.

/// A frame: colour and depth, row-major from the top-left.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Linear RGB.
    pub rgb: Vec<[f32; 3]>,
    /// Axial depth, metres (+∞ on a miss).
    pub depth_m: Vec<f32>,
}

impl Frame {
    /// A frame from f64 buffers (the oracle's).
    #[must_use]
    pub fn from_f64(width: u32, height: u32, rgb: &[[f64; 3]], depth_m: &[f64]) -> Self {
        Self {
            width,
            height,
            rgb: rgb.iter().map(|c| c.map(|v| v as f32)).collect(),
            depth_m: depth_m.iter().map(|&z| z as f32).collect(),
        }
    }

    /// Row-major index of the pixel containing `(x, y)` (pixel coordinates), clamped to the edge.
    #[must_use]
    #[inline]
    pub fn nearest(&self, x: f32, y: f32) -> usize {
        let i = (x.floor() as i64).clamp(0, i64::from(self.width) - 1) as usize;
        let j = (y.floor() as i64).clamp(0, i64::from(self.height) - 1) as usize;
        j * self.width as usize + i
    }

    /// Index of pixel `(i, j)` clamped to the edge.
    #[must_use]
    #[inline]
    pub fn clamped(&self, i: i64, j: i64) -> usize {
        let i = i.clamp(0, i64::from(self.width) - 1) as usize;
        let j = j.clamp(0, i64::from(self.height) - 1) as usize;
        j * self.width as usize + i
    }

    /// Bilinear colour at `(x, y)` (pixel coordinates; texel centres at half-integers).
    #[must_use]
    #[inline]
    pub fn bilinear(&self, x: f32, y: f32) -> [f32; 3] {
        let (fx, fy) = (x - 0.5, y - 0.5);
        let (i0, j0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - i0, fy - j0);
        let (i0, j0) = (i0 as i64, j0 as i64);
        let c00 = self.rgb[self.clamped(i0, j0)];
        let c10 = self.rgb[self.clamped(i0 + 1, j0)];
        let c01 = self.rgb[self.clamped(i0, j0 + 1)];
        let c11 = self.rgb[self.clamped(i0 + 1, j0 + 1)];
        std::array::from_fn(|c| {
            let top = c00[c] + (c10[c] - c00[c]) * tx;
            let bottom = c01[c] + (c11[c] - c01[c]) * tx;
            top + (bottom - top) * ty
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_hits_texel_centres_and_interpolates_between() {
        let f = Frame {
            width: 2,
            height: 1,
            rgb: vec![[0.0; 3], [1.0; 3]],
            depth_m: vec![1.0, 2.0],
        };
        assert_eq!(f.bilinear(0.5, 0.5), [0.0; 3]);
        assert_eq!(f.bilinear(1.5, 0.5), [1.0; 3]);
        assert_eq!(f.bilinear(1.0, 0.5), [0.5; 3]);
        assert_eq!(f.bilinear(-3.0, 9.0), [0.0; 3]);
        assert_eq!(f.nearest(1.9, 0.0), 1);
    }
}
