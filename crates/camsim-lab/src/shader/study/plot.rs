//! Error-against-cost figures: log–log polylines of (cost, error) series on a white canvas with a
//! grey grid at every power of ten, written as sRGB PNGs. Colours are listed with the figure in
//! the markdown that references it.

use std::path::Path;

/// One curve: a name and its (cost, error) points (non-positive values are skipped).
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend name.
    pub name: String,
    /// `(cost, error)` points in cost order.
    pub points: Vec<(f64, f64)>,
}

/// Line colours, linear RGB, in series order (cycled).
pub const PALETTE: [([f32; 3], &str); 8] = [
    ([0.8, 0.1, 0.1], "red"),
    ([0.1, 0.3, 0.9], "blue"),
    ([0.1, 0.6, 0.1], "green"),
    ([0.9, 0.5, 0.0], "orange"),
    ([0.5, 0.1, 0.7], "purple"),
    ([0.0, 0.6, 0.7], "teal"),
    ([0.4, 0.4, 0.4], "grey"),
    ([0.0, 0.0, 0.0], "black"),
];

const W: u32 = 480;
const H: u32 = 320;
const MARGIN: f64 = 24.0;

/// Render `series` as a log–log plot; returns the image (row-major linear RGB, `W × H`).
#[must_use]
pub fn log_log_plot(series: &[Series]) -> (u32, u32, Vec<[f32; 3]>) {
    let mut img = vec![[1.0f32; 3]; (W * H) as usize];
    let pts = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0 > 0.0 && p.1 > 0.0)
    };
    let lo_hi = |f: &dyn Fn(&(f64, f64)) -> f64| {
        let (lo, hi) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(f(p)), b.max(f(p)))
        });
        if lo.is_finite() {
            (
                lo.log10().floor(),
                hi.log10().ceil().max(lo.log10().floor() + 1.0),
            )
        } else {
            (0.0, 1.0)
        }
    };
    let (x0, x1) = lo_hi(&|p| p.0);
    let (y0, y1) = lo_hi(&|p| p.1);
    let to_px = |c: f64, e: f64| {
        let u = (c.log10() - x0) / (x1 - x0);
        let v = (e.log10() - y0) / (y1 - y0);
        (
            MARGIN + u * (f64::from(W) - 2.0 * MARGIN),
            f64::from(H) - MARGIN - v * (f64::from(H) - 2.0 * MARGIN),
        )
    };
    let put = |img: &mut Vec<[f32; 3]>, x: f64, y: f64, c: [f32; 3]| {
        let (i, j) = (x.round() as i64, y.round() as i64);
        if i >= 0 && j >= 0 && i < i64::from(W) && j < i64::from(H) {
            img[(j * i64::from(W) + i) as usize] = c;
        }
    };
    let grid = [0.85f32; 3];
    for d in x0 as i64..=x1 as i64 {
        let (x, _) = to_px(10f64.powi(d as i32), 10f64.powf(y0));
        for j in MARGIN as i64..=(f64::from(H) - MARGIN) as i64 {
            put(&mut img, x, j as f64, grid);
        }
    }
    for d in y0 as i64..=y1 as i64 {
        let (_, y) = to_px(10f64.powf(x0), 10f64.powi(d as i32));
        for i in MARGIN as i64..=(f64::from(W) - MARGIN) as i64 {
            put(&mut img, i as f64, y, grid);
        }
    }
    for (k, s) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()].0;
        let p: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|p| p.0 > 0.0 && p.1 > 0.0)
            .map(|&(c, e)| to_px(c, e))
            .collect();
        for w in p.windows(2) {
            let steps = ((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) * 2.0)
                .ceil()
                .max(1.0) as usize;
            for t in 0..=steps {
                let f = t as f64 / steps as f64;
                put(
                    &mut img,
                    w[0].0 + f * (w[1].0 - w[0].0),
                    w[0].1 + f * (w[1].1 - w[0].1),
                    colour,
                );
            }
        }
        for &(x, y) in &p {
            for dy in -2..=2 {
                for dx in -2..=2 {
                    put(&mut img, x + f64::from(dx), y + f64::from(dy), colour);
                }
            }
        }
    }
    (W, H, img)
}

/// Markdown caption: axis ranges and each series' colour.
#[must_use]
pub fn legend(series: &[Series], cost: &str, error: &str) -> String {
    let mut s = format!("log–log; x: {cost}, y: {error}; grid lines at powers of ten. ");
    let names: Vec<String> = series
        .iter()
        .enumerate()
        .map(|(k, s)| format!("{} = {}", PALETTE[k % PALETTE.len()].1, s.name))
        .collect();
    s.push_str(&names.join("; "));
    s
}

/// Write the plot of `series` to `path`.
pub fn write_plot(path: &Path, series: &[Series]) -> Result<(), String> {
    let (w, h, img) = log_log_plot(series);
    super::report::write_rgb_png(path, w, h, &img)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_lands_inside_the_canvas_in_its_colour() {
        let s = [Series {
            name: "a".into(),
            points: vec![(1.0, 1.0), (100.0, 0.01)],
        }];
        let (w, h, img) = log_log_plot(&s);
        let red = img.iter().filter(|c| **c == PALETTE[0].0).count();
        assert!(red > 100, "{red}");
        assert_eq!(img.len(), (w * h) as usize);
        assert!(legend(&s, "taps", "RMSE").contains("red = a"));
    }
}
