//! An anytime-valid sequential judge: a test supermartingale built from the oracle's exact
//! per-pixel laws, updated after every pass of a progressive render (`papers/sequential-judge.md`).
//!
//! One sample of pixel `p` returns one of finitely many RGB outcomes `o_j` with probabilities
//! `q_j` (the oracle's law), so its moment generating function `M_p(λ) = Σ_j q_j·e^{λ·o_j}` is known
//! exactly. For any fixed `λ_p ∈ ℝ³` the process `Π_p exp(λ_p·S_p(n) − n·K_p(λ_p))`, `S_p(n)` the
//! sum of pixel `p`'s first `n` samples and `K_p = ln M_p`, is a martingale in `n` with mean 1 when
//! the samples are independent (the likelihood ratio of the exponentially tilted law). Mixtures
//! over `λ` (fixed weights) stay martingales, so by Ville's inequality the probability that the
//! mixture *ever* reaches `1/α` is at most `α`, at whatever passes it is looked at and whenever
//! the renderer stops.
//!
//! Two mixtures share the evidence, half each:
//! - **camera directions**: `λ_p = t·w_p` along each [`Direction`] (aperture, focus, blade
//!   rotation, shutter curve), `t` on a fixed geometric grid of both signs; one shared scalar per
//!   direction, so the whole image's evidence adds up;
//! - **every pixel**: one channel at a time, `λ = ±u/σ` on the same grid, averaged over pixels
//!   (for local errors no direction describes).
//!
//! The slack makes it a supermartingale instead: `K_p` is replaced by its largest value over every
//! law within the oracle's total-variation error (plus the ray precision's), and the observed sums
//! are lowered by the file's rounding and the renderer's accumulation bound.

use super::image::ExpectedImage;
use super::judge::{JudgeOptions, realised_abs_mean, value_slack};
use super::replicates::Direction;
use statrs::distribution::{ContinuousCDF, Normal};

/// The grid of standardised bets `τ = 2^{k/2}`, `k` in this range: `τ = t·σ_U` for a direction,
/// `u` for a pixel; from `2^-10` (an effect found only after ~10⁶ samples) to `2^3`.
pub(crate) const BET_GRID_HALF_STEPS: std::ops::RangeInclusive<i32> = -20..=6;

/// The directions whose stated power gates [`Status::Pass`]. Blade rotation is reported but does
/// not gate: its 2° step is below what small images resolve (a 5° turn of a 2 px hexagon is found
/// in under a third of 4096-spp sequences, `validation/sequential/results.md`), and the rotation
/// errors renderers make (the π/n convention: 30° for six blades) are gross.
pub(crate) const PASS_DIRECTIONS: [&str; 3] =
    ["aperture radius", "focus distance", "shutter curve"];

/// Which samples a pass's image is the mean of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PassMean {
    /// The mean of the pass's own samples (a separate render with a fresh seed); the pass's spp
    /// is its own sample count.
    #[default]
    Own,
    /// The running mean of every sample so far (a progressive renderer); the pass's spp is the
    /// total so far and must grow.
    Running,
}

impl PassMean {
    /// Both kinds, in the order the CLI lists them.
    pub(crate) const ALL: [PassMean; 2] = [PassMean::Own, PassMean::Running];

    /// The name used by the CLI and Python (`own`, `running`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            PassMean::Own => "own",
            PassMean::Running => "running",
        }
    }
}

/// What a running verdict says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The evidence reached `1/α` at some pass: the renderer is wrong (α controlled at any
    /// stopping time). Final.
    Fail,
    /// Not rejected, and the change of `detect_steps` steps along every direction of
    /// `PASS_DIRECTIONS` would have been found with ≥ 90 % probability by now (normal
    /// approximation): stop, pass.
    Pass,
    /// Not rejected yet, not enough samples for the stated power: render another pass.
    Continue,
}

/// The evidence along one direction.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DirectionEvidence {
    /// The direction's name (`aperture radius`, ...).
    pub name: String,
    /// `log₁₀` of its mixture e-value now.
    pub log10_e: f64,
    /// The change (in the direction's steps: aperture radius 2 %, focus distance 2 %, blade
    /// rotation 2°, the whole other shutter curve) found with 90 % probability by now, by the
    /// normal approximation of `detectable_steps`; `None` if the image does not see it.
    pub detectable_steps: Option<f64>,
    /// Whether it gates [`Status::Pass`] (`PASS_DIRECTIONS`).
    pub gates_pass: bool,
}

/// The running verdict after a pass.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SequentialVerdict {
    /// Fail, pass or continue.
    pub status: Status,
    /// Passes so far.
    pub passes: usize,
    /// Samples per pixel so far.
    pub spp: u64,
    /// Family-wise level: the probability that a correct renderer ever fails.
    pub alpha: f64,
    /// `log₁₀` of the e-value now (`½·directions + ½·pixels`).
    pub log10_e: f64,
    /// `log₁₀ 1/α`: the verdict fails once `log10_e` reaches it.
    pub log10_threshold: f64,
    /// The spp at which it first reached the threshold.
    pub failed_at_spp: Option<u64>,
    /// `log₁₀` of the directions' half (mean over directions).
    pub directions_log10_e: f64,
    /// `log₁₀` of the pixels' half (mean over pixels).
    pub pixels_log10_e: f64,
    /// Per direction.
    pub directions: Vec<DirectionEvidence>,
    /// The judged pixel with the largest e-value `(x, y, log10_e)`.
    pub worst_pixel: Option<(u32, u32, f64)>,
    /// Pixels left out of every statistic (`unproven_pixels` `skip`).
    pub skipped_pixels: usize,
    /// The change each direction must be found at for [`Status::Pass`], in steps.
    pub detect_steps: f64,
}

/// One pixel's law in the form the e-process needs.
#[derive(Debug, Clone)]
struct PixelModel {
    outcomes: Vec<[f64; 3]>,
    probs: Vec<f64>,
    /// Total-variation slack of one sample's law.
    tv: f64,
    mean_abs: [f64; 3],
    lowest: [f64; 3],
    largest_abs: [f64; 3],
    /// Per-channel bet scale `1/σ` (σ floored).
    scale: [f64; 3],
}

impl PixelModel {
    fn new(expected: &ExpectedImage, i: usize, ray_angle_rad: f64) -> Self {
        let law = expected.pixel_law(i);
        let outcomes: Vec<[f64; 3]> = law
            .ids
            .iter()
            .map(|&id| expected.outcomes[id as usize])
            .collect();
        let probs = law.probabilities.to_vec();
        let total: f64 = probs.iter().sum();
        let probs: Vec<f64> = probs
            .iter()
            .map(|p| p / total.max(f64::MIN_POSITIVE))
            .collect();
        let tv = (expected.tv_error_estimate(i)
            + ray_angle_rad * expected.edge_sensitivity_per_rad[i])
            .min(1.0);
        let moment = |f: &dyn Fn([f64; 3]) -> f64| -> f64 {
            outcomes.iter().zip(&probs).map(|(o, p)| p * f(*o)).sum()
        };
        let mean: [f64; 3] = std::array::from_fn(|c| moment(&|o| o[c]));
        let mean_abs: [f64; 3] = std::array::from_fn(|c| moment(&|o| o[c].abs()));
        let lowest =
            std::array::from_fn(|c| outcomes.iter().fold(f64::INFINITY, |m, o| m.min(o[c])));
        let largest_abs =
            std::array::from_fn(|c| outcomes.iter().fold(0.0_f64, |m, o| m.max(o[c].abs())));
        let scale = std::array::from_fn(|c| {
            let var = moment(&|o| (o[c] - mean[c]).powi(2));
            let floor = 1e-4 * largest_abs[c] + 1e-12;
            1.0 / var.sqrt().max(floor)
        });
        Self {
            outcomes,
            probs,
            tv,
            mean_abs,
            lowest,
            largest_abs,
            scale,
        }
    }

    /// `K⁺(λ) = ln sup E e^{λ·X}` over the laws within total variation `tv` of the oracle's, on
    /// the reachable outcomes: `ln(Σ q_j e^{a_j} + tv·(max e^{a} − min e^{a}))`, `a_j = λ·o_j`.
    fn cgf_upper(&self, lambda: [f64; 3]) -> f64 {
        let a: Vec<f64> = self
            .outcomes
            .iter()
            .map(|o| lambda[0] * o[0] + lambda[1] * o[1] + lambda[2] * o[2])
            .collect();
        let top = a.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v));
        if !top.is_finite() {
            return 0.0;
        }
        let low = a.iter().fold(f64::INFINITY, |m, v| m.min(*v));
        let sum: f64 = a
            .iter()
            .zip(&self.probs)
            .map(|(v, p)| p * (v - top).exp())
            .sum();
        top + (sum + self.tv * (1.0 - (low - top).exp())).ln()
    }

    /// The per-sample variance of `w·X`.
    fn variance_along(&self, w: [f64; 3]) -> f64 {
        let dot = |o: &[f64; 3]| w[0] * o[0] + w[1] * o[1] + w[2] * o[2];
        let m: f64 = self
            .outcomes
            .iter()
            .zip(&self.probs)
            .map(|(o, p)| p * dot(o))
            .sum();
        self.outcomes
            .iter()
            .zip(&self.probs)
            .map(|(o, p)| p * (dot(o) - m).powi(2))
            .sum()
    }
}

/// One direction's precomputed mixture.
#[derive(Debug, Clone)]
struct DirectionModel {
    name: String,
    weights: Vec<[f64; 3]>,
    /// Grid bets `t_k` (both signs).
    bets: Vec<f64>,
    /// `Σ_p K⁺_p(t_k·w_p)` per bet.
    cgf_sums: Vec<f64>,
    /// Per-sample standard deviation of `U = Σ_p w_p·X_p`.
    sd: f64,
    /// `Σ_p w_p·(μ_alt − μ)_p` for one step: the shift of `E U` a one-step change makes.
    shift_per_step: f64,
}

/// The bets `±2^{k/2}/scale` of the grid.
fn bets(scale: f64) -> Vec<f64> {
    BET_GRID_HALF_STEPS
        .flat_map(|k| {
            let t = 2f64.powf(f64::from(k) / 2.0) / scale;
            [t, -t]
        })
        .collect()
}

/// Why a sequential judge cannot be built or updated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum SequentialError {
    /// The image has another pixel count than the oracle.
    #[error("the image has {got} pixels, the scene has {want}")]
    SizeMismatch {
        /// Its pixel count.
        got: usize,
        /// The scene's.
        want: usize,
    },
    /// A running-mean pass must have more samples than the one before.
    #[error("running-mean pass at {got} spp after {previous} spp: the total must grow")]
    SppNotIncreasing {
        /// This pass's total.
        got: u64,
        /// The previous one's.
        previous: u64,
    },
    /// A pass must have between 1 and 2^20 samples per pixel.
    #[error("spp must be in 1..=1048576, got {0}")]
    BadSpp(u64),
    /// A direction's weights do not match the image.
    #[error("direction {0} does not have one weight per pixel")]
    BadDirection(String),
    /// The level must lie in (0, 1).
    #[error("alpha must be in (0, 1), got {0}")]
    BadAlpha(f64),
}

/// The state of a sequential judgement: the cumulative sums, their slack and the e-processes.
#[derive(Debug, Clone)]
pub(crate) struct SequentialState {
    width: u32,
    alpha: f64,
    pass_mean: PassMean,
    pixels: Vec<PixelModel>,
    /// Whether each pixel is judged (`false`: left out of every statistic, chosen without the
    /// image, e.g. an oracle error that is only an estimate).
    judged: Vec<bool>,
    directions: Vec<DirectionModel>,
    /// Per pixel, channel, sign and grid point: `K⁺` of the single-channel bet.
    pixel_cgf: Vec<f64>,
    /// The grid [`bets`] at scale 1.
    unit_bets: Vec<f64>,
    /// Cumulative sums `Ŝ` and their slack `D` (`|S − Ŝ| ≤ D` per entry).
    sums: Vec<[f64; 3]>,
    slack: Vec<[f64; 3]>,
    spp: u64,
    passes: usize,
    failed_at_spp: Option<u64>,
    detect_steps: f64,
}

const MAX_PASS_SPP: u64 = 1 << 20;

fn grid_len() -> usize {
    2 * BET_GRID_HALF_STEPS.count()
}

impl SequentialState {
    /// A judgement of `expected`'s scene at level `alpha`; `alternatives[j]` is the expected image
    /// of the scene moved one step along `directions[j]` (for the stated power only); passes are
    /// [`PassMean`] images; [`Status::Pass`] once each direction's 90 %-power change is at most
    /// `detect_steps` steps. Pixels `i` with `left_out(i)` enter no statistic: the e-process
    /// stays valid for any such choice made without the image (it costs power only).
    pub(crate) fn new(
        expected: &ExpectedImage,
        directions: &[(Direction, &ExpectedImage)],
        alpha: f64,
        pass_mean: PassMean,
        ray_angle_rad: f64,
        detect_steps: f64,
        left_out: &dyn Fn(usize) -> bool,
    ) -> Result<Self, SequentialError> {
        if !(alpha > 0.0 && alpha < 1.0) {
            return Err(SequentialError::BadAlpha(alpha));
        }
        let n = expected.mean.len();
        let pixels: Vec<PixelModel> = (0..n)
            .map(|i| PixelModel::new(expected, i, ray_angle_rad))
            .collect();
        let judged: Vec<bool> = (0..n).map(|i| !left_out(i)).collect();
        let models = directions
            .iter()
            .map(|(d, alt)| direction_model(&pixels, expected, &judged_only(d, &judged), alt))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .flatten()
            .collect();
        let unit_bets = bets(1.0);
        let pixel_cgf = pixels
            .iter()
            .flat_map(|p| {
                (0..3).flat_map(move |c| {
                    bets(1.0).into_iter().map(move |u| {
                        let mut l = [0.0; 3];
                        l[c] = u * p.scale[c];
                        p.cgf_upper(l)
                    })
                })
            })
            .collect();
        debug_assert_eq!(unit_bets.len(), grid_len());
        Ok(Self {
            width: expected.width,
            alpha,
            pass_mean,
            pixels,
            judged,
            directions: models,
            pixel_cgf,
            unit_bets,
            sums: vec![[0.0; 3]; n],
            slack: vec![[0.0; 3]; n],
            spp: 0,
            passes: 0,
            failed_at_spp: None,
            detect_steps,
        })
    }

    /// Samples per pixel so far.
    #[must_use]
    pub(crate) fn spp(&self) -> u64 {
        self.spp
    }

    /// Add a pass: `image` is the mean of `spp` samples (its own, or all so far for
    /// [`PassMean::Running`]); `options` give its sample types, accumulator and level (its `spp`
    /// is ignored).
    pub(crate) fn update(
        &mut self,
        image: &[[f64; 3]],
        spp: u64,
        options: &JudgeOptions,
    ) -> Result<SequentialVerdict, SequentialError> {
        if image.len() != self.pixels.len() {
            return Err(SequentialError::SizeMismatch {
                got: image.len(),
                want: self.pixels.len(),
            });
        }
        if spp == 0 || spp > MAX_PASS_SPP {
            return Err(SequentialError::BadSpp(spp));
        }
        let (mean_n, total) = match self.pass_mean {
            PassMean::Own => (spp, self.spp + spp),
            PassMean::Running if spp > self.spp => (spp, spp),
            PassMean::Running => {
                return Err(SequentialError::SppNotIncreasing {
                    got: spp,
                    previous: self.spp,
                });
            }
        };
        let nf = mean_n as f64;
        for (i, x) in image.iter().enumerate() {
            if !self.judged[i] {
                continue;
            }
            let p = &self.pixels[i];
            for (c, &xc) in x.iter().enumerate() {
                // A non-finite value is impossible under H0: it fails at once.
                let v = if xc.is_finite() { xc } else { f64::INFINITY };
                let abs_mean = realised_abs_mean(v, p.mean_abs[c], p.lowest[c], p.largest_abs[c]);
                let d = nf
                    * value_slack(
                        v,
                        abs_mean,
                        mean_n as u32,
                        options.sample_types[c],
                        options.accumulator,
                    );
                match self.pass_mean {
                    PassMean::Own => {
                        self.sums[i][c] += nf * v;
                        self.slack[i][c] += d;
                    }
                    PassMean::Running => {
                        self.sums[i][c] = nf * v;
                        self.slack[i][c] = d;
                    }
                }
            }
        }
        self.spp = total;
        self.passes += 1;
        Ok(self.verdict())
    }

    /// `ln` of the e-value of direction `d` now.
    fn direction_ln_e(&self, d: &DirectionModel) -> f64 {
        let n = self.spp as f64;
        let (mut u, mut slack) = (0.0, 0.0);
        for ((w, s), e) in d.weights.iter().zip(&self.sums).zip(&self.slack) {
            for c in 0..3 {
                u += w[c] * s[c];
                slack += w[c].abs() * e[c];
            }
        }
        let terms = d
            .bets
            .iter()
            .zip(&d.cgf_sums)
            .map(|(t, k)| guarded(t * u - t.abs() * slack - n * k));
        ln_mean_exp(terms)
    }

    /// `ln` of pixel `i`'s e-value now.
    fn pixel_ln_e(&self, i: usize) -> f64 {
        let n = self.spp as f64;
        let g = grid_len();
        let p = &self.pixels[i];
        let terms = (0..3).flat_map(|c| {
            let (s, e) = (self.sums[i][c], self.slack[i][c]);
            let cgf = &self.pixel_cgf[(3 * i + c) * g..(3 * i + c + 1) * g];
            self.unit_bets.iter().zip(cgf).map(move |(u, k)| {
                let l = u * p.scale[c];
                guarded(l * s - l.abs() * e - n * k)
            })
        });
        ln_mean_exp(terms)
    }

    fn verdict(&mut self) -> SequentialVerdict {
        let ln10 = std::f64::consts::LN_10;
        let dir_ln: Vec<f64> = self
            .directions
            .iter()
            .map(|d| self.direction_ln_e(d))
            .collect();
        let pixel_ln: Vec<(usize, f64)> = (0..self.pixels.len())
            .filter(|&i| self.judged[i])
            .map(|i| (i, self.pixel_ln_e(i)))
            .collect();
        let directions_ln = ln_mean_exp(dir_ln.iter().copied());
        let pixels_ln = ln_mean_exp(pixel_ln.iter().map(|p| p.1));
        // Without directions the pixels' half is the whole e-value.
        let ln_e = if self.directions.is_empty() {
            pixels_ln
        } else {
            ln_mean_exp([directions_ln, pixels_ln].into_iter())
        };
        let threshold = -self.alpha.ln();
        if ln_e >= threshold && self.failed_at_spp.is_none() {
            self.failed_at_spp = Some(self.spp);
        }
        let share = if self.directions.is_empty() {
            0.0
        } else {
            0.5 / self.directions.len() as f64
        };
        let evidence: Vec<DirectionEvidence> = self
            .directions
            .iter()
            .zip(&dir_ln)
            .map(|(d, l)| DirectionEvidence {
                name: d.name.clone(),
                log10_e: l / ln10,
                detectable_steps: detectable_steps(
                    d.sd,
                    d.shift_per_step,
                    self.spp,
                    self.alpha,
                    share,
                ),
                gates_pass: PASS_DIRECTIONS.contains(&d.name.as_str()),
            })
            .collect();
        let gating: Vec<&DirectionEvidence> = evidence.iter().filter(|e| e.gates_pass).collect();
        let powered = !gating.is_empty()
            && gating
                .iter()
                .all(|e| e.detectable_steps.is_some_and(|s| s <= self.detect_steps));
        let status = if self.failed_at_spp.is_some() {
            Status::Fail
        } else if powered {
            Status::Pass
        } else {
            Status::Continue
        };
        let worst = pixel_ln
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|&(i, l)| {
                let w = self.width.max(1) as usize;
                ((i % w) as u32, (i / w) as u32, l / ln10)
            });
        SequentialVerdict {
            status,
            passes: self.passes,
            spp: self.spp,
            alpha: self.alpha,
            log10_e: ln_e / ln10,
            log10_threshold: threshold / ln10,
            failed_at_spp: self.failed_at_spp,
            directions_log10_e: if self.directions.is_empty() {
                f64::NEG_INFINITY
            } else {
                directions_ln / ln10
            },
            pixels_log10_e: pixels_ln / ln10,
            directions: evidence,
            worst_pixel: worst,
            skipped_pixels: self.judged.iter().filter(|j| !**j).count(),
            detect_steps: self.detect_steps,
        }
    }
}

/// A NaN term (∞ − ∞ of an impossible value with an infinite bet) counts as +∞ evidence.
fn guarded(v: f64) -> f64 {
    if v.is_nan() { f64::INFINITY } else { v }
}

/// `ln((1/m)·Σ e^{v})`.
fn ln_mean_exp(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    if v.is_empty() {
        return 0.0;
    }
    let top = v.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x));
    if !top.is_finite() {
        return top;
    }
    top + (v.iter().map(|x| (x - top).exp()).sum::<f64>() / v.len() as f64).ln()
}

/// `d` with zero weight on the pixels that are not judged.
fn judged_only(d: &Direction, judged: &[bool]) -> Direction {
    let weights = d
        .weights
        .iter()
        .zip(judged)
        .map(|(w, &j)| if j { *w } else { [0.0; 3] })
        .collect();
    Direction {
        name: d.name.clone(),
        weights,
    }
}

fn direction_model(
    pixels: &[PixelModel],
    expected: &ExpectedImage,
    d: &Direction,
    alternative: &ExpectedImage,
) -> Result<Option<DirectionModel>, SequentialError> {
    if d.weights.len() != pixels.len() || alternative.mean.len() != pixels.len() {
        return Err(SequentialError::BadDirection(d.name.clone()));
    }
    let variance: f64 = pixels
        .iter()
        .zip(&d.weights)
        .map(|(p, w)| p.variance_along(*w))
        .sum();
    if variance <= 0.0 || !variance.is_finite() {
        return Ok(None);
    }
    let sd = variance.sqrt();
    let bets = bets(sd);
    let cgf_sums = bets
        .iter()
        .map(|&t| {
            pixels
                .iter()
                .zip(&d.weights)
                .map(|(p, w)| p.cgf_upper(w.map(|x| t * x)))
                .sum()
        })
        .collect();
    let shift_per_step = d
        .weights
        .iter()
        .zip(alternative.mean.iter().zip(&expected.mean))
        .map(|(w, (a, m))| (0..3).map(|c| w[c] * (a[c] - m[c])).sum::<f64>())
        .sum();
    Ok(Some(DirectionModel {
        name: d.name.clone(),
        weights: d.weights.clone(),
        bets,
        cgf_sums,
        sd,
        shift_per_step,
    }))
}

/// The change (in steps) that a direction's mixture finds with 90 % probability by `n` samples,
/// by the normal approximation (`papers/sequential-judge.md` §5): `U_n/(σ_U√n)` is
/// `N(δ·A·√n/σ_U, 1)`; grid point `t` (`τ = t·σ_U·√n`) crosses when `τZ − τ²/2 ≥ ln(1/(α·share·π))`, `π` its
/// weight; `δ₉₀ = (Z* + z₀.₉)·σ_U/(|A|·√n)` with `Z*` the lowest crossing over the grid.
#[must_use]
pub(crate) fn detectable_steps(
    sd: f64,
    shift_per_step: f64,
    n: u64,
    alpha: f64,
    share: f64,
) -> Option<f64> {
    if n == 0 || shift_per_step == 0.0 || share <= 0.0 {
        return None;
    }
    let weight = 1.0 / grid_len() as f64;
    let bar = -(alpha * share * weight).ln();
    let z_star = BET_GRID_HALF_STEPS
        .map(|k| {
            // The grid's bet on the standardised sum at n samples.
            let tau = 2f64.powf(f64::from(k) / 2.0) * (n as f64).sqrt();
            (bar + 0.5 * tau * tau) / tau
        })
        .fold(f64::INFINITY, f64::min);
    let z90 = Normal::standard().inverse_cdf(0.9);
    Some((z_star + z90) * sd / (shift_per_step.abs() * (n as f64).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::SampleType;
    use crate::oracle::Accumulator;

    /// A one-pixel oracle with grey outcomes `values` and probabilities `probs`, exact (no error).
    fn one_pixel(values: &[f64], probs: &[f64]) -> ExpectedImage {
        let mean: f64 = values.iter().zip(probs).map(|(v, p)| v * p).sum();
        let var: f64 = values
            .iter()
            .zip(probs)
            .map(|(v, p)| p * (v - mean).powi(2))
            .sum();
        ExpectedImage {
            width: 1,
            height: 1,
            outcomes: values.iter().map(|v| [*v; 3]).collect(),
            pixel_start: vec![0, values.len()],
            outcome_ids: (0..values.len() as u32).collect(),
            probabilities: probs.to_vec(),
            probability_errors: vec![0.0; values.len()],
            edge_sensitivity_per_rad: vec![0.0],
            mean: vec![[mean; 3]],
            variance_1spp: vec![[var; 3]],
            tolerance: 1e-12,
            unconverged_pixels: 0,
            estimated_error_pixels: 0,
            error_kinds: vec![crate::oracle::ErrorKind::Bound],
        }
    }

    /// `one_pixel` twice side by side (2×1 px); the second pixel's error kind is `second`.
    fn two_pixels(
        values: &[f64],
        probs: &[f64],
        second: crate::oracle::ErrorKind,
    ) -> ExpectedImage {
        let one = one_pixel(values, probs);
        let k = values.len();
        ExpectedImage {
            width: 2,
            outcome_ids: one
                .outcome_ids
                .iter()
                .chain(&one.outcome_ids)
                .copied()
                .collect(),
            pixel_start: vec![0, k, 2 * k],
            probabilities: [one.probabilities.clone(), one.probabilities.clone()].concat(),
            probability_errors: vec![0.0; 2 * k],
            edge_sensitivity_per_rad: vec![0.0; 2],
            mean: vec![one.mean[0]; 2],
            variance_1spp: vec![one.variance_1spp[0]; 2],
            error_kinds: vec![crate::oracle::ErrorKind::Bound, second],
            ..one
        }
    }

    #[test]
    fn a_left_out_pixel_enters_no_statistic() {
        // Pixel 1 is wildly wrong (NaN, or far too bright). Left out, the verdict equals the
        // verdict of pixel 0 alone judged over a mean of one pixel; judged (the twin), it fails.
        let (values, probs) = ([0.2, 1.0], [0.94, 0.06]);
        let expected = two_pixels(&values, &probs, crate::oracle::ErrorKind::Estimate);
        let state = |left_out: &dyn Fn(usize) -> bool| {
            SequentialState::new(&expected, &[], 1e-4, PassMean::Own, 0.0, 1.0, left_out).unwrap()
        };
        let alone = SequentialState::new(
            &one_pixel(&values, &probs),
            &[],
            1e-4,
            PassMean::Own,
            0.0,
            1.0,
            &|_| false,
        )
        .unwrap()
        .update(&[[0.25; 3]], 256, &options())
        .unwrap();
        for wrong in [f64::NAN, 0.9] {
            let image = [[0.25; 3], [wrong; 3]];
            let skipped = state(&|i| i == 1).update(&image, 256, &options()).unwrap();
            assert_eq!(skipped.skipped_pixels, 1);
            assert_eq!(skipped.log10_e, alone.log10_e);
            assert_eq!(skipped.status, Status::Continue);
            assert_eq!(skipped.worst_pixel.map(|w| (w.0, w.1)), Some((0, 0)));
            let judged = state(&|_| false).update(&image, 256, &options()).unwrap();
            assert_eq!(judged.status, Status::Fail, "{wrong}: {judged:?}");
        }
    }

    fn options() -> JudgeOptions {
        JudgeOptions {
            sample_types: [SampleType::F64; 3],
            accumulator: Accumulator::F64,
            ..JudgeOptions::new(1, 0.5)
        }
    }

    /// The e-value after `n` samples of which `k` were bright: one running-mean pass of their mean.
    fn ln_e_after(state: &SequentialState, n: u32, k: u32, values: [f64; 2]) -> f64 {
        let mean = (f64::from(k) * values[1] + f64::from(n - k) * values[0]) / f64::from(n);
        let v = state
            .clone()
            .update(&[[mean; 3]], u64::from(n), &options())
            .unwrap();
        v.log10_e * std::f64::consts::LN_10
    }

    #[test]
    fn the_crossing_probability_of_a_correct_renderer_is_at_most_alpha_exactly() {
        // One pixel looked at after every sample, up to 160: the probability that the e-value ever
        // reaches 1/α, computed exactly over the binomial paths (the e-value depends on the count
        // of bright samples only). Ville bounds it by α; a wrong cumulant (a missing ln, a sign)
        // makes it far larger. The twin (bright 16 % instead of 6 %) crosses far more often.
        let (values, alpha, steps) = ([0.2, 1.0], 0.05, 160u32);
        let state = SequentialState::new(
            &one_pixel(&values, &[0.94, 0.06]),
            &[],
            alpha,
            PassMean::Running,
            0.0,
            1.0,
            &|_| false,
        )
        .unwrap();
        // crossed[n][k]: the e-value after n samples with k bright ones is at or above 1/α.
        let crossed: Vec<Vec<bool>> = (0..=steps)
            .map(|n| {
                (0..=n)
                    .map(|k| n > 0 && ln_e_after(&state, n, k, values) >= -alpha.ln())
                    .collect()
            })
            .collect();
        let crossing = |q: f64| {
            let mut alive = vec![1.0];
            let mut hit = 0.0;
            for (n, row) in crossed.iter().enumerate().skip(1) {
                let mut next = vec![0.0; n + 1];
                for (k, m) in alive.iter().enumerate() {
                    next[k] += m * (1.0 - q);
                    next[k + 1] += m * q;
                }
                for (k, m) in next.iter_mut().enumerate() {
                    if row[k] {
                        hit += *m;
                        *m = 0.0;
                    }
                }
                alive = next;
            }
            hit
        };
        let null = crossing(0.06);
        let twin = crossing(0.16);
        assert!(null <= alpha, "null crossing {null}");
        assert!(null > 0.1 * alpha, "the bound is not vacuous: {null}");
        assert!(twin > 0.4, "twin crossing {twin}");
    }

    #[test]
    fn the_cumulant_bound_covers_every_law_within_its_total_variation() {
        let e = one_pixel(&[0.0, 0.3, 1.0], &[0.5, 0.3, 0.2]);
        let mut p = PixelModel::new(&e, 0, 0.0);
        p.tv = 0.01;
        let mut rng = crate::sampling::rng::keyed_rng(7, &[1]);
        for _ in 0..200 {
            use rand::RngExt;
            let lambda = [rng.random_range(-20.0..20.0), 0.0, 0.0];
            // A random law within total variation 0.01: move mass from one outcome to another.
            let (from, to) = (rng.random_range(0..3), rng.random_range(0..3));
            let mut q = p.probs.clone();
            let moved = q[from].min(0.01);
            q[from] -= moved;
            q[to] += moved;
            let m: f64 = q
                .iter()
                .zip(&p.outcomes)
                .map(|(q, o)| q * (lambda[0] * o[0]).exp())
                .sum();
            assert!(p.cgf_upper(lambda) >= m.ln() - 1e-12, "{lambda:?}");
        }
        // At tv = 0 it is the exact cumulant generating function.
        p.tv = 0.0;
        let exact = (0.5 + 0.3 * 0.9f64.exp() + 0.2 * 3f64.exp()).ln();
        assert!((p.cgf_upper([3.0, 0.0, 0.0]) - exact).abs() < 1e-14);
    }

    #[test]
    fn the_detectable_change_falls_as_one_over_root_n() {
        let a = detectable_steps(2.0, 0.5, 100, 1e-4, 0.25).unwrap();
        let b = detectable_steps(2.0, 0.5, 400, 1e-4, 0.25).unwrap();
        assert!((a / b - 2.0).abs() < 0.05, "{a} {b}");
        assert_eq!(detectable_steps(2.0, 0.0, 100, 1e-4, 0.25), None);
    }
}
