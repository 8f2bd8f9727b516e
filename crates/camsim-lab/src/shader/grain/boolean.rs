//! The physically-based film grain of Newson, Delon & Galerne ("Realistic Film Grain Rendering",
//! IPOL 7, 2017): an inhomogeneous Boolean model of disk-shaped grains, filtered by a Gaussian
//! and evaluated by Monte Carlo (their pixel-wise algorithm). Derivations and the reference
//! code's deviations: `papers/film-grain.md` §2.
//!
//! As implemented, in input-pixel units:
//! - grain centres form a Poisson process; in the cell of side `δ = 1/⌈1/μ_r⌉` (cells tile
//!   pixels) whose corner lies in input pixel `p`, the intensity is
//!   `λ(u_p) = ln(1/(1 − u_p)) / (π·E[r²])`, so that the covered fraction is `u_p`;
//! - radii are constant `r`, or log-normal with mean `μ_r` and standard deviation `σ_r`
//!   (`s² = ln(1 + σ_r²/μ_r²)`, `m = ln μ_r − s²/2`), clamped at the 0.999 quantile
//!   `r_max = exp(m + 3.0902·s)` as the reference does, *with `E[r²]` the clamped law's exact
//!   second moment* (the reference uses `μ_r² + σ_r²`, which makes the coverage slightly less
//!   than `u`);
//! - output pixel `(i, j)` of a `zoom`-times larger image is
//!   `v = (1/N)·Σ_k 1[(i + ½, j + ½)/zoom + (σ/zoom)·g_k is covered]`, `g_k ~ N(0, I₂)` drawn
//!   once for the whole image (the reference's shared offsets), `σ` in output pixels. The
//!   reference's pixel-wise path multiplies its `N(0, σ²)` offsets by `σ` again (an effective
//!   filter of `σ²`); this implementation applies `σ` once.
//!
//! Random numbers: a counter stream of the winning hash `pcg3d(cell x, cell y, stream + i)`,
//! so the grain of a cell is the same whichever pixel asks for it.

use crate::shader::hash::functions::{pcg, pcg3d};
use camsim::stats::quadrature::{Tolerance, integrate};
use statrs::distribution::{ContinuousCDF, Normal};
use std::f64::consts::PI;

/// Standard normal quantile at 0.999, the reference's radius cut-off.
pub const RADIUS_QUANTILE_Z: f64 = 3.0902;

/// The grey level is clamped to `[0, U_MAX]` so that `λ` stays finite.
pub const U_MAX: f64 = 1.0 - 1.0 / 1024.0;

/// Law of the grain radius, input pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RadiusLaw {
    /// Every grain has radius `radius_px`.
    Constant {
        /// Radius, input pixels, > 0.
        radius_px: f64,
    },
    /// Log-normal with this mean and standard deviation, clamped at its 0.999 quantile.
    LogNormal {
        /// Mean radius `μ_r`, input pixels, > 0.
        mean_px: f64,
        /// Standard deviation `σ_r`, input pixels, > 0.
        std_px: f64,
    },
}

impl RadiusLaw {
    /// The law with mean `mean_px` and standard deviation `std_px` (input pixels): constant when
    /// `std_px` is 0, log-normal when it is positive; a negative or non-finite `std_px` is an
    /// error (the mean is checked by [`BooleanGrain::new`]).
    pub fn from_mean_std(mean_px: f64, std_px: f64) -> Result<Self, BooleanGrainError> {
        match std_px {
            0.0 => Ok(Self::Constant { radius_px: mean_px }),
            s if s.is_finite() && s > 0.0 => Ok(Self::LogNormal { mean_px, std_px }),
            _ => Err(BooleanGrainError::Radius {
                mean: mean_px,
                std: std_px,
            }),
        }
    }
}

/// Why a Boolean-model setting is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BooleanGrainError {
    /// A radius parameter is not finite and positive, or the mean is outside [0.01, 16] px.
    #[error(
        "grain radius: mean must be in [0.01, 16] input px and std ≥ 0, got mean {mean} std {std}"
    )]
    Radius {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        std: f64,
    },
    /// Filter σ outside [0, 16] output px.
    #[error("filter sigma must be in [0, 16] output px, got {0}")]
    Sigma(f64),
    /// Monte Carlo samples outside [1, 100000].
    #[error("Monte Carlo samples must be in [1, 100000], got {0}")]
    Samples(u32),
    /// Zoom outside [0.125, 16].
    #[error("zoom must be in [0.125, 16], got {0}")]
    Zoom(f64),
}

/// The Boolean grain model with its evaluation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct BooleanGrain {
    law: RadiusLaw,
    sigma_px: f64,
    samples: u32,
    zoom: f64,
    seed: u64,
    cell_px: f64,
    r_max_px: f64,
    mean_r2: f64,
    offsets: Vec<[f64; 2]>,
    /// Power-twin switches (not reachable from the CLI).
    pub twin: BooleanTwin,
}

/// Deliberate mistakes, for power tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BooleanTwin {
    /// The model.
    #[default]
    None,
    /// `λ = u/(π·E[r²])` (coverage `1 − e^{−u}` instead of `u`).
    LinearLambda,
    /// Square grains of the same area `π r²` (coverage right, covariance wrong).
    SquareGrains,
    /// The reference's pixel-wise path: offsets `σ·N(0, σ²)`.
    SigmaTwice,
}

/// A lognormal's `(m, s)` from its mean and standard deviation.
fn lognormal_params(mean: f64, std: f64) -> (f64, f64) {
    let s2 = (1.0 + (std / mean).powi(2)).ln();
    (mean.ln() - s2 / 2.0, s2.sqrt())
}

impl BooleanGrain {
    /// A model with radius law `law`, Gaussian filter `sigma_px` (output pixels, 0 = none), `samples`
    /// Monte Carlo offsets, output `zoom` (output px per input px) and `seed`.
    pub fn new(
        law: RadiusLaw,
        sigma_px: f64,
        samples: u32,
        zoom: f64,
        seed: u64,
    ) -> Result<Self, BooleanGrainError> {
        let (mean, std) = match law {
            RadiusLaw::Constant { radius_px } => (radius_px, 0.0),
            RadiusLaw::LogNormal { mean_px, std_px } => (mean_px, std_px),
        };
        let ok_std = match law {
            RadiusLaw::Constant { .. } => true,
            RadiusLaw::LogNormal { .. } => std.is_finite() && std > 0.0,
        };
        if !(mean.is_finite() && (0.01..=16.0).contains(&mean) && ok_std) {
            return Err(BooleanGrainError::Radius { mean, std });
        }
        if !(sigma_px.is_finite() && (0.0..=16.0).contains(&sigma_px)) {
            return Err(BooleanGrainError::Sigma(sigma_px));
        }
        if !(1..=100_000).contains(&samples) {
            return Err(BooleanGrainError::Samples(samples));
        }
        if !(zoom.is_finite() && (0.125..=16.0).contains(&zoom)) {
            return Err(BooleanGrainError::Zoom(zoom));
        }
        let cell_px = 1.0 / (1.0 / mean).ceil();
        let (r_max_px, mean_r2) = match law {
            RadiusLaw::Constant { radius_px } => (radius_px, radius_px * radius_px),
            RadiusLaw::LogNormal { mean_px, std_px } => {
                let (m, s) = lognormal_params(mean_px, std_px);
                let c = (m + RADIUS_QUANTILE_Z * s).exp();
                let n = Normal::standard();
                // E[min(r, c)²] = e^{2m+2s²}·Φ((ln c − m − 2s²)/s) + c²·(1 − Φ((ln c − m)/s)).
                let below = (2.0 * m + 2.0 * s * s).exp() * n.cdf((c.ln() - m - 2.0 * s * s) / s);
                let above = c * c * n.sf((c.ln() - m) / s);
                (c, below + above)
            }
        };
        let offsets = gaussian_offsets(samples, seed);
        Ok(Self {
            law,
            sigma_px,
            samples,
            zoom,
            seed,
            cell_px,
            r_max_px,
            mean_r2,
            offsets,
            twin: BooleanTwin::None,
        })
    }

    /// The radius law.
    #[must_use]
    pub fn law(&self) -> RadiusLaw {
        self.law
    }
    /// Filter σ, output pixels.
    #[must_use]
    pub fn sigma_px(&self) -> f64 {
        self.sigma_px
    }
    /// Output pixels per input pixel.
    #[must_use]
    pub fn zoom(&self) -> f64 {
        self.zoom
    }
    /// Monte Carlo samples per output pixel.
    #[must_use]
    pub fn samples(&self) -> u32 {
        self.samples
    }
    /// Cell side `δ`, input pixels.
    #[must_use]
    pub fn cell_px(&self) -> f64 {
        self.cell_px
    }
    /// Largest radius, input pixels.
    #[must_use]
    pub fn r_max_px(&self) -> f64 {
        self.r_max_px
    }
    /// `E[r²]` of the (clamped) radius law, input px².
    #[must_use]
    pub fn mean_r2(&self) -> f64 {
        self.mean_r2
    }
    /// The shared Monte Carlo offsets `g_k` (standard normal pairs).
    #[must_use]
    pub fn offsets(&self) -> &[[f64; 2]] {
        &self.offsets
    }

    /// Grain intensity `λ(u)`, grains per input px².
    #[must_use]
    pub fn lambda(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, U_MAX);
        match self.twin {
            BooleanTwin::LinearLambda => u / (PI * self.mean_r2),
            _ => -(1.0 - u).ln() / (PI * self.mean_r2),
        }
    }

    /// Whether point `(x, y)` (input pixels) is covered in channel `channel`, with grey levels
    /// `grey(px, py)` for input pixel `(px, py)` (any integers; clamp at the borders yourself).
    pub fn covered(&self, x: f64, y: f64, channel: u32, grey: &dyn Fn(i64, i64) -> f64) -> bool {
        let d = self.cell_px;
        let r = self.r_max_px;
        let (cx0, cx1) = (((x - r) / d).floor() as i64, ((x + r) / d).floor() as i64);
        let (cy0, cy1) = (((y - r) / d).floor() as i64, ((y + r) / d).floor() as i64);
        for cy in cy0..=cy1 {
            for cx in cx0..=cx1 {
                if self.cell_covers(cx, cy, x, y, channel, grey) {
                    return true;
                }
            }
        }
        false
    }

    fn cell_covers(
        &self,
        cx: i64,
        cy: i64,
        x: f64,
        y: f64,
        channel: u32,
        grey: &dyn Fn(i64, i64) -> f64,
    ) -> bool {
        let d = self.cell_px;
        let (ox, oy) = (cx as f64 * d, cy as f64 * d);
        let u = grey(ox.floor() as i64, oy.floor() as i64);
        let mean_count = self.lambda(u) * d * d;
        if mean_count <= 0.0 {
            return false;
        }
        let mut rng = CellStream::new(cx, cy, self.stream_id(channel));
        let count = rng.poisson(mean_count);
        for _ in 0..count {
            let gx = ox + d * rng.unit();
            let gy = oy + d * rng.unit();
            let radius = self.radius(&mut rng);
            let (dx, dy) = (gx - x, gy - y);
            let hit = match self.twin {
                BooleanTwin::SquareGrains => {
                    let half = radius * PI.sqrt() / 2.0;
                    dx.abs() < half && dy.abs() < half
                }
                _ => dx * dx + dy * dy < radius * radius,
            };
            if hit {
                return true;
            }
        }
        false
    }

    fn stream_id(&self, channel: u32) -> u32 {
        pcg((self.seed as u32) ^ pcg((self.seed >> 32) as u32) ^ pcg(0xC4A_0000 + channel))
    }

    fn radius(&self, rng: &mut CellStream) -> f64 {
        match self.law {
            RadiusLaw::Constant { radius_px } => radius_px,
            RadiusLaw::LogNormal { mean_px, std_px } => {
                let (m, s) = lognormal_params(mean_px, std_px);
                (m + s * rng.gaussian()).exp().min(self.r_max_px)
            }
        }
    }

    /// The Monte Carlo value of output pixel `(i, j)` in channel `channel`.
    pub fn pixel(&self, i: u32, j: u32, channel: u32, grey: &dyn Fn(i64, i64) -> f64) -> f64 {
        let cx = (f64::from(i) + 0.5) / self.zoom;
        let cy = (f64::from(j) + 0.5) / self.zoom;
        let scale = match self.twin {
            BooleanTwin::SigmaTwice => self.sigma_px * self.sigma_px / self.zoom,
            _ => self.sigma_px / self.zoom,
        };
        let hits = self
            .offsets
            .iter()
            .filter(|g| self.covered(cx + scale * g[0], cy + scale * g[1], channel, grey))
            .count();
        hits as f64 / f64::from(self.samples)
    }

    /// Output size for an input of `width × height` pixels: `round(zoom·size)`, at least 1.
    #[must_use]
    pub fn output_size(&self, width: u32, height: u32) -> (u32, u32) {
        let s = |n: u32| ((f64::from(n) * self.zoom).round() as u32).max(1);
        (s(width), s(height))
    }

    /// Render one channel of an image (`grey` row-major, values in [0, 1], border pixels
    /// extended), in parallel over rows; bitwise reproducible.
    #[must_use]
    pub fn render_channel(&self, grey: &[f32], width: u32, height: u32, channel: u32) -> Vec<f32> {
        self.render_channel_with(grey, width, height, channel, &|| {})
    }

    /// [`Self::render_channel`], calling `row_done` after each output row (from any thread):
    /// the CLI's progress bar. The image does not depend on it.
    #[must_use]
    pub fn render_channel_with(
        &self,
        grey: &[f32],
        width: u32,
        height: u32,
        channel: u32,
        row_done: &(dyn Fn() + Sync),
    ) -> Vec<f32> {
        use rayon::prelude::*;
        let (w_out, h_out) = self.output_size(width, height);
        let lookup = |px: i64, py: i64| {
            let x = px.clamp(0, i64::from(width) - 1) as usize;
            let y = py.clamp(0, i64::from(height) - 1) as usize;
            f64::from(grey[y * width as usize + x])
        };
        let rows: Vec<Vec<f32>> = (0..h_out)
            .into_par_iter()
            .map(|j| {
                let row = (0..w_out)
                    .map(|i| self.pixel(i, j, channel, &lookup) as f32)
                    .collect();
                row_done();
                row
            })
            .collect();
        rows.concat()
    }

    /// Expected lens area `E[A_r(d)]` of two grains at distance `d` (input px), over the
    /// (clamped) radius law.
    #[must_use]
    pub fn expected_lens_area(&self, d: f64) -> f64 {
        match self.law {
            RadiusLaw::Constant { radius_px } => lens_area(radius_px, d),
            RadiusLaw::LogNormal { mean_px, std_px } => {
                let (m, s) = lognormal_params(mean_px, std_px);
                let z_lo = if d > 0.0 {
                    ((d / 2.0).ln() - m) / s
                } else {
                    -12.0
                };
                let z_lo = z_lo.max(-12.0);
                let phi = |z: f64| (-0.5 * z * z).exp() / (2.0 * PI).sqrt();
                let below = if z_lo < RADIUS_QUANTILE_Z {
                    integrate(
                        |z| [lens_area((m + s * z).exp(), d) * phi(z)],
                        z_lo,
                        RADIUS_QUANTILE_Z,
                        &[],
                        Tolerance {
                            abs: 1e-14,
                            rel: 1e-11,
                        },
                    )
                    .value[0]
                } else {
                    0.0
                };
                below + Normal::standard().sf(RADIUS_QUANTILE_Z) * lens_area(self.r_max_px, d)
            }
        }
    }

    /// Covariance of the coverage indicator at two points `d` apart in a region of grey `u`:
    /// `(1 − u)²·(exp(λ·E[A(d)]) − 1)` (equals `u(1 − u)` at `d = 0`).
    #[must_use]
    pub fn covariance(&self, u: f64, d: f64) -> f64 {
        let u = u.clamp(0.0, U_MAX);
        (1.0 - u).powi(2) * ((self.lambda(u) * self.expected_lens_area(d)).exp() - 1.0)
    }

    /// Variance of the continuously filtered coverage, `∫ C(d)·ρ(d) dd` with `ρ` the Rayleigh
    /// density of the distance between two independent `N(0, σ²I)` points,
    /// `d/(2σ'²)·exp(−d²/(4σ'²))`, `σ' = σ/zoom` (the `N → ∞` limit of the Monte Carlo pixel).
    #[must_use]
    pub fn filtered_variance(&self, u: f64) -> f64 {
        let s = self.sigma_px / self.zoom;
        if s == 0.0 {
            return self.covariance(u, 0.0);
        }
        let rho = |d: f64| d / (2.0 * s * s) * (-d * d / (4.0 * s * s)).exp();
        integrate(
            |d| [self.covariance(u, d) * rho(d)],
            0.0,
            2.0 * self.r_max_px,
            &[],
            Tolerance {
                abs: 1e-14,
                rel: 1e-9,
            },
        )
        .value[0]
    }

    /// Exact variance of the Monte Carlo pixel for these shared offsets:
    /// `(1/N²)·Σ_k Σ_l C(σ'·|g_k − g_l|)`.
    #[must_use]
    pub fn pixel_variance(&self, u: f64) -> f64 {
        let s = self.sigma_px / self.zoom;
        let n = self.offsets.len();
        let mut total = 0.0;
        for a in &self.offsets {
            for b in &self.offsets {
                let d = s * ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                if d < 2.0 * self.r_max_px {
                    total += self.covariance(u, d);
                }
            }
        }
        total / (n * n) as f64
    }
}

/// Area of the lens-shaped intersection of two disks of radius `r` whose centres are `d` apart:
/// `2r²·acos(d/2r) − (d/2)·√(4r² − d²)` for `d < 2r`, else 0.
#[must_use]
pub fn lens_area(r: f64, d: f64) -> f64 {
    if d >= 2.0 * r {
        return 0.0;
    }
    2.0 * r * r * (d / (2.0 * r)).acos() - 0.5 * d * (4.0 * r * r - d * d).sqrt()
}

/// `n` standard normal pairs from the winning hash (Box–Muller), deterministic in `seed`.
fn gaussian_offsets(n: u32, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = CellStream::new(
        -1,
        -1,
        pcg(seed as u32 ^ 0x00FF_5E75) ^ pcg((seed >> 32) as u32),
    );
    (0..n).map(|_| [rng.gaussian(), rng.gaussian()]).collect()
}

/// A counter-based stream of uniforms for one cell: `pcg3d(cx, cy, stream + i)`, three 32-bit
/// outputs per call.
struct CellStream {
    key: [u32; 2],
    stream: u32,
    counter: u32,
    buf: [u32; 3],
    used: usize,
}

impl CellStream {
    fn new(cx: i64, cy: i64, stream: u32) -> Self {
        Self {
            key: [cx as u32, cy as u32],
            stream,
            counter: 0,
            buf: [0; 3],
            used: 3,
        }
    }
    /// Uniform in (0, 1): `(h + ½)/2³²`.
    fn unit(&mut self) -> f64 {
        if self.used == 3 {
            self.buf = pcg3d([
                self.key[0],
                self.key[1],
                self.stream.wrapping_add(self.counter),
            ]);
            self.counter = self.counter.wrapping_add(1);
            self.used = 0;
        }
        let h = self.buf[self.used];
        self.used += 1;
        (f64::from(h) + 0.5) / 4_294_967_296.0
    }
    fn gaussian(&mut self) -> f64 {
        let (a, b) = (self.unit(), self.unit());
        (-2.0 * a.ln()).sqrt() * (2.0 * PI * b).cos()
    }
    /// Poisson(mean) by inversion (means here are below ~10).
    fn poisson(&mut self, mean: f64) -> u32 {
        let u = self.unit();
        let mut p = (-mean).exp();
        let mut f = p;
        let mut k = 0u32;
        while u > f && k < 10_000 {
            k += 1;
            p *= mean / f64::from(k);
            f += p;
        }
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lens_area_limits() {
        let r = 0.3;
        assert!((lens_area(r, 0.0) - PI * r * r).abs() < 1e-15);
        assert_eq!(lens_area(r, 0.6), 0.0);
        // d = r: 2r²·acos(½) − (r/2)·√3·r = r²(2π/3 − √3/2).
        let expect = r * r * (2.0 * PI / 3.0 - 3f64.sqrt() / 2.0);
        assert!((lens_area(r, r) - expect).abs() < 1e-15);
    }

    #[test]
    fn clamped_lognormal_second_moment_is_below_the_unclamped_one() {
        let g = BooleanGrain::new(
            RadiusLaw::LogNormal {
                mean_px: 0.1,
                std_px: 0.05,
            },
            0.8,
            16,
            1.0,
            1,
        )
        .unwrap();
        let unclamped = 0.1f64.powi(2) + 0.05f64.powi(2);
        assert!(g.mean_r2() < unclamped && g.mean_r2() > 0.995 * unclamped);
        // E[A(0)] is the mean grain area π·E[r²].
        assert!((g.expected_lens_area(0.0) - PI * g.mean_r2()).abs() < 1e-9 * PI * g.mean_r2());
    }

    #[test]
    fn constructor_validates() {
        let c = RadiusLaw::Constant { radius_px: 0.1 };
        assert!(BooleanGrain::new(c, 0.8, 16, 1.0, 0).is_ok());
        assert!(BooleanGrain::new(c, -1.0, 16, 1.0, 0).is_err());
        assert!(BooleanGrain::new(c, 0.8, 0, 1.0, 0).is_err());
        assert!(BooleanGrain::new(c, 0.8, 16, 0.0, 0).is_err());
        assert!(
            BooleanGrain::new(RadiusLaw::Constant { radius_px: 0.0 }, 0.8, 16, 1.0, 0).is_err()
        );
        let ln = RadiusLaw::LogNormal {
            mean_px: 0.1,
            std_px: 0.0,
        };
        assert!(BooleanGrain::new(ln, 0.8, 16, 1.0, 0).is_err());
        // The CLI's pair of flags: std 0 is the constant law, a positive std the log-normal one.
        assert_eq!(
            RadiusLaw::from_mean_std(0.1, 0.0),
            Ok(RadiusLaw::Constant { radius_px: 0.1 })
        );
        assert!(matches!(
            RadiusLaw::from_mean_std(0.1, 0.02),
            Ok(RadiusLaw::LogNormal { .. })
        ));
        for std in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(RadiusLaw::from_mean_std(0.1, std).is_err(), "{std}");
        }
    }

    #[test]
    fn covariance_at_zero_is_the_bernoulli_variance() {
        let g = BooleanGrain::new(RadiusLaw::Constant { radius_px: 0.2 }, 0.8, 8, 1.0, 3).unwrap();
        for u in [0.1, 0.5, 0.9] {
            assert!((g.covariance(u, 0.0) - u * (1.0 - u)).abs() < 1e-12);
            assert_eq!(g.covariance(u, 0.4), 0.0);
        }
    }
}
