//! The depth-of-field study: every gather method × kernel against the oracle's exact defocused
//! image, the bokeh-shape error of each kernel, and accumulation DoF's convergence with passes.

use super::metrics::{SplitError, edge_mask, split_error};
use super::scenes::StudyScene;
use crate::shader::accumulate::{LensSequence, accumulate};
use crate::shader::post::kernel::{KernelKind, second_moment};
use crate::shader::post::{DofMethod, DofSettings, Frame, coc_px_from_depth, depth_of_field};
use crate::shader::truth::{PinholeBuffers, expected, pinhole_buffers};
use glam::DVec2;
use serde::Serialize;

/// Relative tolerance of the oracle's exact images in the studies.
pub const TRUTH_TOLERANCE: f64 = 1e-4;

/// Everything a DoF study needs from one scene.
pub struct DofCase {
    /// The scene.
    pub scene: StudyScene,
    /// The sharp input (pinhole through the lens centre).
    pub pinhole: PinholeBuffers,
    /// The input as a frame.
    pub frame: Frame,
    /// Signed CoC per pixel, px (the crate's thin lens).
    pub coc_px: Vec<f32>,
    /// The oracle's exact defocused image.
    pub truth: Vec<[f64; 3]>,
    /// Pixels within the largest CoC radius (+1 px) of a depth discontinuity.
    pub edge: Vec<bool>,
}

impl DofCase {
    /// Build the case: pinhole buffers, CoC, exact answer, edge band.
    #[must_use]
    pub fn new(scene: StudyScene) -> Self {
        let l = &scene.layered;
        let pinhole = pinhole_buffers(l, DVec2::ZERO, 0.0, TRUTH_TOLERANCE);
        let frame = Frame::from_f64(
            pinhole.width,
            pinhole.height,
            &pinhole.rgb,
            &pinhole.depth_m,
        );
        let c = &scene.scene.camera;
        let coc_px = coc_px_from_depth(
            &frame.depth_m,
            &c.lens,
            c.framing,
            c.sensor_width_m,
            c.width_px,
        );
        let r = coc_px.iter().fold(0.0f32, |m, v| m.max(v.abs())) as f64 / 2.0;
        let edge = edge_mask(&pinhole.layer, pinhole.width, pinhole.height, r + 1.0);
        let truth = expected(l, TRUTH_TOLERANCE);
        Self {
            scene,
            pinhole,
            frame,
            coc_px,
            truth,
            edge,
        }
    }

    /// Run one gather.
    #[must_use]
    pub fn gather(
        &self,
        kernel: KernelKind,
        method: DofMethod,
        foreground_scale: f32,
    ) -> (Vec<[f32; 3]>, SplitError) {
        let ap = &self.scene.scene.camera.aperture;
        let points = kernel.points(ap).expect("study kernels build");
        let mut s = DofSettings::new(points, method, ap.clone());
        s.foreground_scale = foreground_scale;
        let out = depth_of_field(&self.frame, &self.coc_px, &s);
        let e = split_error(&out, &self.truth, &self.edge);
        (out, e)
    }
}

/// One row of the gather table.
#[derive(Debug, Clone, Serialize)]
pub struct GatherRow {
    /// Scene.
    pub scene: String,
    /// Method.
    pub method: String,
    /// Kernel.
    pub kernel: String,
    /// Taps per pixel (the cost).
    pub taps: usize,
    /// Scatter-gather foreground factor `F` (1 for the other methods).
    pub foreground_scale: f32,
    /// Errors.
    pub error: SplitError,
}

/// Kernels of the table.
#[must_use]
pub fn study_kernels() -> Vec<KernelKind> {
    let mut k = vec![KernelKind::Seed16, KernelKind::Disk16];
    for n in [8, 16, 32, 64, 128] {
        k.push(KernelKind::Poisson(n));
    }
    k.push(KernelKind::Polygon(64));
    k
}

/// The gather table of one case: every method × kernel (and the talk's `F = 2` and the exact
/// `F = 1` for scatter-gather).
#[must_use]
pub fn gather_rows(case: &DofCase, kernels: &[KernelKind]) -> Vec<GatherRow> {
    let mut rows = Vec::new();
    for &k in kernels {
        let taps = k
            .points(&case.scene.scene.camera.aperture)
            .map_or(0, |p| p.len());
        for m in DofMethod::ALL {
            let scales: &[f32] = if m == DofMethod::ScatterGather {
                &[2.0, 1.0]
            } else {
                &[1.0]
            };
            for &f in scales {
                let (_, error) = case.gather(k, m, f);
                rows.push(GatherRow {
                    scene: case.scene.name.clone(),
                    method: m.name().into(),
                    kernel: k.name(),
                    taps: taps + usize::from(m != DofMethod::Naive),
                    foreground_scale: f,
                    error,
                });
            }
        }
    }
    rows
}

/// Bokeh shape of one kernel on the highlights scene (naive gather) against the exact bokeh.
#[derive(Debug, Clone, Serialize)]
pub struct BokehRow {
    /// Kernel.
    pub kernel: String,
    /// `E|k|²` of the kernel (½ for a uniform disk).
    pub kernel_second_moment: f64,
    /// RMS radius of the gathered bokeh over the exact bokeh's.
    pub rms_radius_ratio: f64,
    /// `Σ|b/Σb − t/Σt|` over the window: 0 for the exact shape, 2 for disjoint.
    pub shape_l1: f64,
    /// Energy of the gathered bokeh over the exact one.
    pub energy_ratio: f64,
}

/// The bokeh-shape table: for the highlight nearest the image centre, window `±(r + 3)` px.
#[must_use]
pub fn bokeh_rows(case: &DofCase, kernels: &[KernelKind]) -> Vec<BokehRow> {
    let (w, h) = (case.pinhole.width as i64, case.pinhole.height as i64);
    // The brightest pixel of the sharp input nearest the centre is the highlight.
    let centre = (0..(w * h) as usize)
        .filter(|&i| case.frame.rgb[i][0] > 1.0)
        .min_by_key(|&i| {
            let (x, y) = ((i as i64 % w) - w / 2, (i as i64 / w) - h / 2);
            x * x + y * y
        })
        .unwrap_or(0);
    let (cx, cy) = (centre as i64 % w, centre as i64 / w);
    let r = (case.coc_px[centre].abs() / 2.0).ceil() as i64 + 3;
    let bg = case.truth[((cy + r).min(h - 1) * w + cx) as usize][0].min(case.truth[0][0]);
    let window: Vec<(usize, f64)> = (-r..=r)
        .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
        .filter_map(|(dx, dy)| {
            let (x, y) = (cx + dx, cy + dy);
            (x >= 0 && y >= 0 && x < w && y < h)
                .then(|| ((y * w + x) as usize, ((dx * dx + dy * dy) as f64)))
        })
        .collect();
    let profile = |img: &dyn Fn(usize) -> f64| -> (Vec<f64>, f64, f64) {
        let v: Vec<f64> = window
            .iter()
            .map(|&(i, _)| (img(i) - bg).max(0.0))
            .collect();
        let sum: f64 = v.iter().sum();
        let m2 = window
            .iter()
            .zip(&v)
            .map(|((_, r2), b)| r2 * b)
            .sum::<f64>()
            / sum;
        (v, sum, m2.sqrt())
    };
    let (tv, ts, tr) = profile(&|i| case.truth[i][0]);
    kernels
        .iter()
        .map(|&k| {
            let (out, _) = case.gather(k, DofMethod::Naive, 1.0);
            let (bv, bs, br) = profile(&|i| f64::from(out[i][0]));
            let l1 = bv
                .iter()
                .zip(&tv)
                .map(|(b, t)| (b / bs - t / ts).abs())
                .sum();
            let pts = k
                .points(&case.scene.scene.camera.aperture)
                .expect("kernel builds");
            BokehRow {
                kernel: k.name(),
                kernel_second_moment: second_moment(&pts),
                rms_radius_ratio: br / tr,
                shape_l1: l1,
                energy_ratio: bs / ts,
            }
        })
        .collect()
}

/// One row of the accumulation table.
#[derive(Debug, Clone, Serialize)]
pub struct AccumulationRow {
    /// Scene.
    pub scene: String,
    /// Lens-point sequence.
    pub sequence: String,
    /// Passes `K` (the cost, in pinhole frames).
    pub passes: usize,
    /// Errors.
    pub error: SplitError,
}

/// Accumulation DoF errors for each sequence and pass count (seed 1..=`random_seeds` averaged
/// into RMS for the random sequence).
#[must_use]
pub fn accumulation_rows(
    case: &DofCase,
    counts: &[usize],
    random_seeds: u32,
) -> Vec<AccumulationRow> {
    let l = &case.scene.layered;
    let mut rows = Vec::new();
    let run = |seq: LensSequence| -> Vec<SplitError> {
        accumulate(l, seq, counts)
            .iter()
            .map(|img| {
                let f: Vec<[f32; 3]> = img.iter().map(|c| c.map(|v| v as f32)).collect();
                split_error(&f, &case.truth, &case.edge)
            })
            .collect()
    };
    for seq in [LensSequence::Seed16, LensSequence::Disk16, LensSequence::R2] {
        for (e, &k) in run(seq).into_iter().zip(counts) {
            rows.push(AccumulationRow {
                scene: case.scene.name.clone(),
                sequence: seq.name(),
                passes: k,
                error: e,
            });
        }
    }
    let runs: Vec<Vec<SplitError>> = (1..=random_seeds.max(1))
        .map(|s| run(LensSequence::Random { seed: s }))
        .collect();
    for (ci, &k) in counts.iter().enumerate() {
        rows.push(AccumulationRow {
            scene: case.scene.name.clone(),
            sequence: format!("random (RMS over {} seeds)", runs.len()),
            passes: k,
            error: rms_errors(runs.iter().map(|r| r[ci])),
        });
    }
    rows
}

/// RMS of RMSEs and max of max errors over runs.
#[must_use]
pub fn rms_errors(errs: impl Iterator<Item = SplitError>) -> SplitError {
    let v: Vec<SplitError> = errs.collect();
    let n = v.len() as f64;
    let f = |g: &dyn Fn(&SplitError) -> super::metrics::RegionError| super::metrics::RegionError {
        rmse: (v.iter().map(|e| g(e).rmse.powi(2)).sum::<f64>() / n).sqrt(),
        max: v.iter().map(|e| g(e).max).fold(0.0, f64::max),
        pixels: g(&v[0]).pixels,
    };
    SplitError {
        all: f(&|e| e.all),
        edge: f(&|e| e.edge),
        interior: f(&|e| e.interior),
    }
}

/// Least-squares slope of `log(error)` against `log(cost)` over the points with `cost ≥ from`.
#[must_use]
pub fn log_log_slope(points: &[(f64, f64)], from: f64) -> f64 {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(c, e)| *c >= from && *e > 0.0)
        .map(|(c, e)| (c.ln(), e.ln()))
        .collect();
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    sxy / sxx
}
