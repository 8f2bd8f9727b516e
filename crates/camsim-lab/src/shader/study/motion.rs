//! The motion-blur study: velocity-buffer methods against the exact motion-blurred image, and
//! the TAA hybrid's convergence with frames.

use super::dof::{log_log_slope, rms_errors};
use super::metrics::{SplitError, edge_mask, split_error};
use super::scenes::StudyScene;
use crate::shader::post::{Frame, MotionMethod, MotionSettings, motion_blur};
use crate::shader::taa::{History, Jitter, temporal_accumulate};
use crate::shader::truth::raster::motion_blurred_rgb;
use crate::shader::truth::{PinholeBuffers, pinhole_buffers};
use glam::DVec2;
use serde::Serialize;

/// Everything a motion study needs from one scene.
pub struct MotionCase {
    /// The scene.
    pub scene: StudyScene,
    /// The sharp mid-shutter input with its buffers.
    pub pinhole: PinholeBuffers,
    /// The input as a frame.
    pub frame: Frame,
    /// Screen motion over the shutter, px.
    pub motion_px: Vec<[f32; 2]>,
    /// The exact motion-blurred image (stochastic time sampling's expectation).
    pub truth: Vec<[f64; 3]>,
    /// Pixels within half the largest motion (+1 px) of a layer boundary at mid-shutter.
    pub edge: Vec<bool>,
}

impl MotionCase {
    /// Build the case.
    #[must_use]
    pub fn new(scene: StudyScene) -> Self {
        let l = &scene.layered;
        let mid = l.camera.time.as_ref().map_or(0.0, |t| {
            let (a, b) = t.support_s();
            0.5 * (a + b)
        });
        let pinhole = pinhole_buffers(l, DVec2::ZERO, mid, 1e-4);
        let frame = Frame::from_f64(
            pinhole.width,
            pinhole.height,
            &pinhole.rgb,
            &pinhole.depth_m,
        );
        let motion_px: Vec<[f32; 2]> = pinhole
            .motion_px
            .iter()
            .map(|m| [m[0] as f32, m[1] as f32])
            .collect();
        let d = motion_px
            .iter()
            .fold(0.0f32, |a, m| a.max(m[0].hypot(m[1])));
        let edge = edge_mask(
            &pinhole.layer,
            pinhole.width,
            pinhole.height,
            f64::from(d) / 2.0 + 1.0,
        );
        let truth = motion_blurred_rgb(l, DVec2::ZERO);
        Self {
            scene,
            pinhole,
            frame,
            motion_px,
            truth,
            edge,
        }
    }

    /// Run one velocity-buffer method.
    #[must_use]
    pub fn blur(&self, s: &MotionSettings) -> (Vec<[f32; 3]>, SplitError) {
        let out = motion_blur(&self.frame, &self.motion_px, s);
        let e = split_error(&out, &self.truth, &self.edge);
        (out, e)
    }
}

/// One row of the velocity-buffer table.
#[derive(Debug, Clone, Serialize)]
pub struct MotionRow {
    /// Scene.
    pub scene: String,
    /// Method (`seed`, `box`, `mcguire`, or a McGuire variant).
    pub method: String,
    /// Taps `S` (the cost).
    pub taps: u32,
    /// McGuire tile `k`.
    pub tile_px: u32,
    /// McGuire soft-Z extent, m.
    pub soft_z_m: f32,
    /// Errors.
    pub error: SplitError,
}

/// The velocity-buffer table of one case: every method at `S ∈ taps`, McGuire's soft-Z sweep and
/// its swapped-depth twin at the defaults.
#[must_use]
pub fn motion_rows(case: &MotionCase, taps: &[u32]) -> Vec<MotionRow> {
    let mut rows = Vec::new();
    let mut push = |name: &str, s: MotionSettings| {
        let (_, error) = case.blur(&s);
        rows.push(MotionRow {
            scene: case.scene.name.clone(),
            method: name.into(),
            taps: s.taps,
            tile_px: s.tile_px,
            soft_z_m: s.soft_z_m,
            error,
        });
    };
    for m in MotionMethod::ALL {
        for &t in taps {
            let mut s = MotionSettings::new(m);
            s.taps = t;
            push(m.name(), s);
        }
    }
    for z in [0.001, 0.1, 1.0] {
        let mut s = MotionSettings::new(MotionMethod::McGuire);
        s.soft_z_m = z;
        push("mcguire (soft-Z sweep)", s);
    }
    let mut s = MotionSettings::new(MotionMethod::McGuire);
    s.swap_depth_roles = true;
    push("mcguire, depth roles swapped (twin)", s);
    rows
}

/// The exponential history's weight of the new frame in the studies.
pub const EXPONENTIAL_ALPHA: f64 = 0.1;
/// Its name in the tables.
pub const EXPONENTIAL_NAME: &str = "exponential α = 0.1";

/// One row of the TAA table.
#[derive(Debug, Clone, Serialize)]
pub struct TaaRow {
    /// Scene.
    pub scene: String,
    /// Jitter sequence.
    pub jitter: String,
    /// History.
    pub history: String,
    /// Frames accumulated (the cost).
    pub frames: usize,
    /// Errors.
    pub error: SplitError,
}

/// Fitted convergence of one TAA configuration: slope of log RMSE against log frames.
#[derive(Debug, Clone, Serialize)]
pub struct TaaRate {
    /// Scene.
    pub scene: String,
    /// Jitter.
    pub jitter: String,
    /// History.
    pub history: String,
    /// Slope over `frames ≥ from_frames`.
    pub slope: f64,
    /// Fit start.
    pub from_frames: usize,
}

/// TAA errors for frame counts `counts` and the fitted rates (random jitter: RMS over
/// `random_seeds` sequences).
#[must_use]
pub fn taa_rows(
    case: &MotionCase,
    counts: &[usize],
    random_seeds: u32,
    fit_from: usize,
) -> (Vec<TaaRow>, Vec<TaaRate>) {
    let l = &case.scene.layered;
    let errors = |j: Jitter, h: History| -> Vec<SplitError> {
        temporal_accumulate(l, j, h, counts)
            .iter()
            .map(|img| {
                let f: Vec<[f32; 3]> = img.iter().map(|c| c.map(|v| v as f32)).collect();
                split_error(&f, &case.truth, &case.edge)
            })
            .collect()
    };
    let mut rows = Vec::new();
    let mut rates = Vec::new();
    let exponential = History::Exponential {
        alpha: EXPONENTIAL_ALPHA,
    };
    for (hn, h) in [
        ("uniform", History::Uniform),
        (EXPONENTIAL_NAME, exponential),
    ] {
        let runs: Vec<Vec<SplitError>> = (1..=random_seeds.max(1))
            .map(|s| errors(Jitter::Random { seed: s }, h))
            .collect();
        let random: Vec<SplitError> = (0..counts.len())
            .map(|ci| rms_errors(runs.iter().map(|r| r[ci])))
            .collect();
        let golden = errors(Jitter::Golden, h);
        for (jn, errs) in [
            (format!("random (RMS over {} seeds)", runs.len()), random),
            ("golden ratio".to_owned(), golden),
        ] {
            let pts: Vec<(f64, f64)> = counts
                .iter()
                .zip(&errs)
                .map(|(&c, e)| (c as f64, e.all.rmse))
                .collect();
            rates.push(TaaRate {
                scene: case.scene.name.clone(),
                jitter: jn.clone(),
                history: hn.into(),
                slope: log_log_slope(&pts, fit_from as f64),
                from_frames: fit_from,
            });
            for (&c, e) in counts.iter().zip(errs) {
                rows.push(TaaRow {
                    scene: case.scene.name.clone(),
                    jitter: jn.clone(),
                    history: hn.into(),
                    frames: c,
                    error: e,
                });
            }
        }
    }
    (rows, rates)
}
