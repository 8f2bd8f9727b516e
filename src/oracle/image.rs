//! Per-pixel integration: the exact probability of every sample outcome, over the box pixel filter,
//! the aperture and the shutter time, by nested adaptive Gauss–Kronrod quadrature of the exact
//! lens-space outcome areas.
//!
//! Pixel `(i, j)` (column `i` from the left, row `j` from the top) and outcome `k` (a radiance the
//! scene can return, `LayeredScene` outcomes) have
//!
//! `p_k = ∫_j^{j+1} dy ∫_i^{i+1} dx ∫ w(t) A_k(x, y, t)/A dt`,
//!
//! the probability that a one-sample estimate (film point uniform in the pixel, lens point uniform
//! in the aperture, time from the shutter density `w`, ray weight 1) returns outcome `k`; `A_k` is
//! the aperture area whose rays return it. The pixel mean is `Σ p_k c_k` and the one-sample
//! variance `Σ p_k (c_k − μ)²`, both exact from the `p_k` (`papers/layered-oracle.md` §3).
//!
//! A pixel whose footprint reaches one outcome only (no edge within the pixel × aperture ×
//! exposure, `LayeredScene::pixel_footprint`) is that outcome with probability 1: no quadrature.
//! Within the quadrature, a film or time piece that `LayeredScene::single_outcome` proves
//! constant is added exactly. [`Shortcuts::Off`] turns both off (every outcome carried, every
//! piece integrated): the reference the shortcuts are tested against (`papers/layered-oracle.md` §7).

use super::layered::{ABSENT, Layer, LayeredScene, Omit, Outcomes, Scratch, TimeDensity};
use super::lens_cells::{Exact, LensCells, MovingPixel, swept_pixel};
use super::motion_cells::FilmWeight;
use super::oblique_cells::{in_swept_class, oblique_pixel};
use super::rounded_cells::rounded_pixel;
use super::sphere_cells::sphere_pixel;
use super::transpose::swept_along_y;
use crate::optics::FocusSurface;
use crate::stats::quadrature::{ComponentEstimate, ComponentTolerance, integrate_components};
use glam::DVec2;
use rayon::prelude::*;

/// Absolute floor of every outcome probability's accuracy target: `p_k` is integrated to
/// `tolerance·max(p_k, PROBABILITY_FLOOR)` (an estimate, see [`ExpectedImage::probability_errors`]).
pub(crate) const PROBABILITY_FLOOR: f64 = 1e-3;

/// Geometric widening of rays used to find the outcomes a renderer with f32 ray generation can
/// reach (radians); see `oracle::judge::RayPrecision`.
pub(crate) const REACH_DILATION_RAD: f64 = 1.0 / 4_194_304.0;

/// Aperture fraction landing on an outcome the footprint did not predict that is still rounding
/// (cell and background areas computed by differences).
const MISSED_TOLERANCE: f64 = 1e-12;

/// The oracle's answer: per pixel, the probability of each outcome, and what follows from it.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectedImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The outcome colours (RGB radiance), indexed by outcome id.
    pub outcomes: Vec<[f64; 3]>,
    /// Pixel `i`'s entries are `pixel_start[i]..pixel_start[i + 1]` of the three arrays below.
    pub pixel_start: Vec<usize>,
    /// Outcome id of each entry: every outcome a renderer can reach from the pixel (with f32 rays),
    /// including some of probability 0.
    pub outcome_ids: Vec<u32>,
    /// Probability of each entry (summing to 1 per pixel).
    pub probabilities: Vec<f64>,
    /// Error of each probability: a proven bound on pixels integrated in closed form, the
    /// quadrature's estimate on the others (counted in `estimated_error_pixels`).
    pub probability_errors: Vec<f64>,
    /// Per pixel: bound on the probability that a sample lands within angle `ε` of an edge, per
    /// radian of `ε` (the pixel footprint's edge sensitivity).
    pub edge_sensitivity_per_rad: Vec<f64>,
    /// Expected pixel value (the mean radiance), RGB, row-major from the top-left.
    pub mean: Vec<[f64; 3]>,
    /// Variance of a one-sample estimate, RGB (divide by N for the variance of an N-spp mean).
    pub variance_1spp: Vec<[f64; 3]>,
    /// The relative tolerance the image was integrated to.
    pub tolerance: f64,
    /// Number of pixels where some 1D integral hit the subdivision cap before its tolerance (or the
    /// footprint missed an outcome: a bug).
    pub unconverged_pixels: usize,
    /// Number of pixels whose `probability_errors` are quadrature estimates, not proven bounds
    /// ([`ErrorKind::Estimate`]); 0 when every error the judge uses is proven.
    pub estimated_error_pixels: usize,
    /// Per pixel (row-major): what its `probability_errors` are.
    pub error_kinds: Vec<ErrorKind>,
}

/// One pixel's law: outcome ids, probabilities and their error estimates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PixelLaw<'a> {
    /// Outcome ids.
    pub(crate) ids: &'a [u32],
    /// Probabilities.
    pub(crate) probabilities: &'a [f64],
    /// Error estimates.
    pub(crate) errors: &'a [f64],
}

impl ExpectedImage {
    /// Row-major index of pixel `(x, y)`.
    #[must_use]
    pub(crate) fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// Number of pixels whose proven bound stayed above the tolerance's target
    /// ([`ErrorKind::LooseBound`]): judged conservatively, not resolved.
    #[must_use]
    pub(crate) fn loose_bound_pixels(&self) -> usize {
        self.error_kinds
            .iter()
            .filter(|&&k| k == ErrorKind::LooseBound)
            .count()
    }

    /// Pixel `i`'s law.
    #[must_use]
    pub(crate) fn pixel_law(&self, i: usize) -> PixelLaw<'_> {
        let r = self.pixel_start[i]..self.pixel_start[i + 1];
        PixelLaw {
            ids: &self.outcome_ids[r.clone()],
            probabilities: &self.probabilities[r.clone()],
            errors: &self.probability_errors[r],
        }
    }

    /// Error estimate of `mean[i][c]`: `Σ_k ε_k·|c_k − μ|` (the probabilities sum to 1, so their
    /// errors cancel on a constant).
    #[must_use]
    pub(crate) fn mean_error_estimate(&self, i: usize, c: usize) -> f64 {
        let law = self.pixel_law(i);
        let mu = self.mean[i][c];
        law.ids
            .iter()
            .zip(law.errors)
            .map(|(&id, e)| e * (self.outcomes[id as usize][c] - mu).abs())
            .sum()
    }

    /// Fourth central moment of a one-sample estimate of pixel `i`, channel `c`:
    /// `Σ_k p_k (c_k − μ)⁴`, exact from the outcome law (kurtosis = this / variance²).
    #[must_use]
    pub fn central4(&self, i: usize, c: usize) -> f64 {
        let law = self.pixel_law(i);
        let mu = self.mean[i][c];
        law.ids
            .iter()
            .zip(law.probabilities)
            .map(|(&id, p)| p * (self.outcomes[id as usize][c] - mu).powi(4))
            .sum()
    }

    /// Pixel `i` as an integration result (law, edge sensitivity, error kind), to assemble other
    /// images from ([`ExpectedImage::from_pixel_laws`]). Per-pixel convergence is not stored: the
    /// copy counts as converged when every pixel of this image did.
    #[must_use]
    pub(crate) fn pixel_copy(&self, i: usize) -> PixelResult {
        let law = self.pixel_law(i);
        PixelResult {
            ids: law.ids.to_vec(),
            probabilities: law.probabilities.to_vec(),
            errors: law.errors.to_vec(),
            edge_sensitivity_per_rad: self.edge_sensitivity_per_rad[i],
            converged: self.unconverged_pixels == 0,
            error_kind: self.error_kinds[i],
        }
    }

    /// This image with the pixels where `from_other(x, y)` holds taken from `other` (laws, edge
    /// sensitivities and error kinds): a power twin that differs from an exact image on part of
    /// the frame only. `None` unless both have one size and one outcome table (so an outcome id
    /// names one colour in both). Per-pixel convergence is not stored, so a pixel counts as
    /// unconverged when its source image has any unconverged pixel.
    #[must_use]
    pub fn spliced(
        &self,
        other: &ExpectedImage,
        from_other: impl Fn(u32, u32) -> bool,
    ) -> Option<ExpectedImage> {
        if [self.width, self.height] != [other.width, other.height]
            || self.outcomes != other.outcomes
        {
            return None;
        }
        let laws = (0..self.height)
            .flat_map(|y| (0..self.width).map(move |x| (x, y)))
            .map(|(x, y)| {
                let from = if from_other(x, y) { other } else { self };
                from.pixel_copy(from.index(x, y))
            })
            .collect();
        Some(ExpectedImage::from_pixel_laws(
            self.width,
            self.height,
            self.outcomes.clone(),
            laws,
            self.tolerance,
        ))
    }

    /// Error estimate of pixel `i`'s law in total variation: `½·Σ_k ε_k`.
    #[must_use]
    pub(crate) fn tv_error_estimate(&self, i: usize) -> f64 {
        0.5 * self.pixel_law(i).errors.iter().sum::<f64>()
    }

    /// Assemble an image from per-pixel laws (ids, probabilities, errors, edge sensitivity),
    /// computing the means and variances.
    #[must_use]
    pub(crate) fn from_pixel_laws(
        width: u32,
        height: u32,
        outcomes: Vec<[f64; 3]>,
        laws: Vec<PixelResult>,
        tolerance: f64,
    ) -> Self {
        let n = laws.len();
        let mut img = ExpectedImage {
            width,
            height,
            outcomes,
            pixel_start: Vec::with_capacity(n + 1),
            outcome_ids: Vec::new(),
            probabilities: Vec::new(),
            probability_errors: Vec::new(),
            edge_sensitivity_per_rad: Vec::with_capacity(n),
            mean: Vec::with_capacity(n),
            variance_1spp: Vec::with_capacity(n),
            tolerance,
            unconverged_pixels: 0,
            estimated_error_pixels: 0,
            error_kinds: Vec::with_capacity(n),
        };
        img.pixel_start.push(0);
        for r in laws {
            let total: f64 = r.probabilities.iter().sum();
            let norm = if total > 0.0 { 1.0 / total } else { 0.0 };
            let mut mean = [0.0; 3];
            for (&id, p) in r.ids.iter().zip(&r.probabilities) {
                for (m, colour) in mean.iter_mut().zip(img.outcomes[id as usize]) {
                    *m += p * norm * colour;
                }
            }
            let mut var = [0.0; 3];
            for (&id, p) in r.ids.iter().zip(&r.probabilities) {
                for c in 0..3 {
                    let dv = img.outcomes[id as usize][c] - mean[c];
                    var[c] += p * norm * dv * dv;
                }
            }
            img.outcome_ids.extend_from_slice(&r.ids);
            img.probabilities
                .extend(r.probabilities.iter().map(|p| p * norm));
            img.probability_errors.extend_from_slice(&r.errors);
            img.pixel_start.push(img.outcome_ids.len());
            img.edge_sensitivity_per_rad
                .push(r.edge_sensitivity_per_rad);
            img.mean.push(mean);
            img.variance_1spp.push(var);
            img.unconverged_pixels += usize::from(!r.converged);
            img.estimated_error_pixels += usize::from(r.error_kind == ErrorKind::Estimate);
            img.error_kinds.push(r.error_kind);
        }
        img
    }
}

/// One pixel's integration result.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PixelResult {
    /// Outcome ids (sorted).
    pub(crate) ids: Vec<u32>,
    /// Their probabilities.
    pub(crate) probabilities: Vec<f64>,
    /// Their error estimates.
    pub(crate) errors: Vec<f64>,
    /// See [`ExpectedImage::edge_sensitivity_per_rad`].
    pub(crate) edge_sensitivity_per_rad: f64,
    /// Whether every integral met its tolerance.
    pub(crate) converged: bool,
    /// Whether `errors` are proven bounds or quadrature estimates.
    pub(crate) error_kind: ErrorKind,
}

/// What an outcome probability's reported error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorKind {
    /// A proven bound: the probability is a closed form of a static pixel (or exactly 1), the
    /// error its rounding (`papers/layered-oracle.md` §4).
    Bound,
    /// A proven bound: the closed form of a pixel whose one reachable layer moves along film `x`
    /// (film `x` and time folded), or whose reachable layers all move along `x` (or all along
    /// `y`, through the transposed scene) at their own speeds or rest (time integrated at each
    /// lens node), or whose layers move obliquely (time at each lens point, an `L_x` sweep over
    /// the lens lines where two time breaks coincide; for an ellipse or rounded blades on an
    /// inscribed polygon, plus its gap times `b`'s oscillation), the error its rounding
    /// (`papers/layered-oracle.md` §4, "Moving pixels in closed form", "Pixels with layers
    /// moving along x", "Oblique motion").
    MotionBound,
    /// A proven bound within the tolerance's target, for a static pixel under a sphere focus (the
    /// plane's closed form on each of `n × n` sub-pixels, focused at its centre's sphere depth,
    /// plus a bound on the sphere's difference from it) or with rounded blades (the closed form
    /// on an inscribed polygon plus the gap's share): `papers/layered-oracle.md` §4, "Static
    /// pixels under a sphere focus", "Rounded blades"; also a static pixel of a Brown–Conrady
    /// distorted scene (film cells with a Krawczyk enclosure, `papers/lens-distortion.md` §8).
    SphereBound,
    /// A proven bound, but one that stayed above the tolerance's target at the largest
    /// subdivision: the judge widens the pixel's law by it (conservative) and does not tighten for
    /// it; counted in `JudgeModel::oracle_loose_bound_pixels`.
    LooseBound,
    /// The adaptive quadrature's `|K15 − G7|` estimate plus the inner levels' targets: not a bound
    /// (a layer moving under a sphere focus, or a pixel past the closed form's
    /// budget).
    #[default]
    Estimate,
}

impl ErrorKind {
    /// Whether the error is a proven bound.
    #[must_use]
    pub(crate) fn is_bound(self) -> bool {
        self != Self::Estimate
    }
}

/// Whether the integration may skip work it can prove constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shortcuts {
    /// The pixel-footprint and single-outcome shortcuts (the default; exact where they apply).
    #[default]
    On,
    /// No shortcut: every pixel carries every outcome of the scene and every piece is integrated.
    /// Slow; the reference the shortcuts are tested against. Each pixel lists all outcomes
    /// (`ExpectedImage::outcome_ids`), including ones no ray can reach.
    Off,
    /// The shortcuts, but static pixels by the adaptive quadrature instead of the closed form
    /// (their errors then estimates): the integration before the closed form existed, for
    /// timing and agreement comparisons.
    QuadratureOnly,
    /// The shortcuts and the static closed form, but folded moving pixels by the adaptive
    /// quadrature ([`ErrorKind::Estimate`]): the integration before their closed form, for
    /// timing and agreement comparisons.
    StaticClosedFormOnly,
    /// The shortcuts, the static closed form and the folded one, but pixels with several layers
    /// moving along `x` (or one moving and others at rest) by the adaptive quadrature
    /// ([`ErrorKind::Estimate`]): the integration before their swept closed form
    /// (`papers/layered-oracle.md` §4, "Pixels with layers moving along x").
    FoldedClosedFormOnly,
    /// [`Shortcuts::On`], but pixels with a layer moving obliquely (or with rounded blades) by
    /// the adaptive quadrature ([`ErrorKind::Estimate`]): the integration before their closed
    /// form (`papers/layered-oracle.md` §4, "Oblique motion"), for timing and agreement
    /// comparisons.
    SweptClosedFormOnly,
    /// [`Shortcuts::On`], but static pixels under a sphere focus or with rounded blades (whose
    /// proven bounds are nearly always loose, [`ErrorKind::LooseBound`]) by the adaptive
    /// quadrature's estimate, as before their closed forms: for
    /// the diagnosis, which ranks candidate cameras by their means and whose statistic a loose
    /// bound would empty; never for a verdict.
    EstimatesOverLooseBounds,
}

/// Integrate every pixel's outcome probabilities to relative `tolerance` (each probability to
/// `tolerance·max(p, PROBABILITY_FLOOR)`), with the shortcuts ([`Shortcuts::On`]).
///
/// The tolerance is split evenly across the nested levels (film y, film x, time), each level
/// using `tolerance/3`: the inner errors enter the outer integrals linearly.
#[must_use]
pub fn integrate_image(scene: &LayeredScene, tolerance: f64) -> ExpectedImage {
    integrate_image_with(scene, tolerance, Shortcuts::On)
}

/// [`integrate_image`] with the shortcuts on or off.
#[must_use]
pub fn integrate_image_with(
    scene: &LayeredScene,
    tolerance: f64,
    shortcuts: Shortcuts,
) -> ExpectedImage {
    integrate_image_observed(scene, tolerance, shortcuts, &|_, _| {})
}

/// [`integrate_image_with`], calling `progress(done, total)` after each pixel (from the worker
/// threads, in no particular order) so that a front end can draw a bar. The image is the same.
#[must_use]
pub(crate) fn integrate_image_observed(
    scene: &LayeredScene,
    tolerance: f64,
    shortcuts: Shortcuts,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> ExpectedImage {
    let decide = (shortcuts != Shortcuts::Off).then_some(scene);
    let exact = ExactPaths {
        on: shortcuts != Shortcuts::Off,
        closed_form: matches!(
            shortcuts,
            Shortcuts::On
                | Shortcuts::StaticClosedFormOnly
                | Shortcuts::FoldedClosedFormOnly
                | Shortcuts::SweptClosedFormOnly
                | Shortcuts::EstimatesOverLooseBounds
        ),
        motion_closed_form: matches!(
            shortcuts,
            Shortcuts::On
                | Shortcuts::FoldedClosedFormOnly
                | Shortcuts::SweptClosedFormOnly
                | Shortcuts::EstimatesOverLooseBounds
        ),
        swept_closed_form: matches!(
            shortcuts,
            Shortcuts::On | Shortcuts::SweptClosedFormOnly | Shortcuts::EstimatesOverLooseBounds
        ),
        oblique_closed_form: matches!(
            shortcuts,
            Shortcuts::On | Shortcuts::EstimatesOverLooseBounds
        ),
        estimate_over_loose: shortcuts == Shortcuts::EstimatesOverLooseBounds,
        omit: Omit::default(),
    };
    integrate_planned_observed(scene, tolerance, decide, exact, progress)
}

/// Whether the exact fast paths are taken (`papers/layered-oracle.md` §4): exact breakpoints
/// with a 2-point Gauss–Legendre rule per piece in film `x` (static scenes, polygonal aperture),
/// and film `x` × time folded into one integral (one moving layer). `omit` breaks the former on
/// purpose (tests).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ExactPaths {
    pub(crate) on: bool,
    /// Static pixels under a plane focus in closed form ([`LensCells`]); off, they take the
    /// quadrature paths (tests of those paths).
    pub(crate) closed_form: bool,
    /// Folded moving pixels in closed form ([`LensCells::weighted`]).
    pub(crate) motion_closed_form: bool,
    /// Pixels with layers moving along `x` at their own speeds in closed form
    /// ([`LensCells::swept`]).
    pub(crate) swept_closed_form: bool,
    /// Pixels with a layer moving obliquely, or moving pixels with rounded blades, in closed form
    /// (`super::oblique_cells`).
    pub(crate) oblique_closed_form: bool,
    /// Static sphere-focus and rounded-blade pixels by the quadrature's estimate
    /// ([`Shortcuts::EstimatesOverLooseBounds`]).
    pub(crate) estimate_over_loose: bool,
    pub(crate) omit: Omit,
}

/// The integration of `scene` with the shortcuts' decisions (which outcomes a pixel reaches, which
/// pieces are constant) taken on `decide`, or none if `None`. `decide` is `scene` itself except
/// in tests, where a subtly wrong scene makes the shortcuts wrong (a twin); it must have the same
/// layers and background (the same outcomes).
#[cfg(test)]
pub(crate) fn integrate_deciding_on(
    scene: &LayeredScene,
    tolerance: f64,
    decide: Option<&LayeredScene>,
) -> ExpectedImage {
    // The decisions under test are the quadrature's: the closed form takes none.
    let exact = ExactPaths {
        on: decide.is_some(),
        ..ExactPaths::default()
    };
    integrate_planned(scene, tolerance, decide, exact)
}

/// One pixel of [`integrate_image_with`] (tests of single pixels).
#[cfg(test)]
pub(crate) fn pixel_result(
    scene: &LayeredScene,
    [x, y]: [u32; 2],
    tolerance: f64,
    shortcuts: Shortcuts,
) -> PixelResult {
    let outcomes = scene.outcomes();
    let exact = ExactPaths {
        on: true,
        closed_form: shortcuts != Shortcuts::QuadratureOnly,
        motion_closed_form: shortcuts == Shortcuts::On,
        swept_closed_form: shortcuts == Shortcuts::On,
        oblique_closed_form: shortcuts == Shortcuts::On,
        estimate_over_loose: false,
        omit: Omit::default(),
    };
    let mut local = vec![ABSENT; outcomes.colours.len()];
    let at = Pixel { x, y, tolerance };
    let paths = (Some(scene), exact);
    integrate_pixel(
        scene,
        paths,
        &outcomes,
        at,
        &mut Scratch::default(),
        &mut local,
    )
}

/// [`integrate_deciding_on`] with the exact paths on or off.
#[cfg(test)]
pub(crate) fn integrate_planned(
    scene: &LayeredScene,
    tolerance: f64,
    decide: Option<&LayeredScene>,
    exact: ExactPaths,
) -> ExpectedImage {
    integrate_planned_observed(scene, tolerance, decide, exact, &|_, _| {})
}

/// [`integrate_planned`] reporting each finished pixel to `progress(done, total)`.
fn integrate_planned_observed(
    scene: &LayeredScene,
    tolerance: f64,
    decide: Option<&LayeredScene>,
    exact: ExactPaths,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> ExpectedImage {
    let [w, h] = scene.camera.resolution_px;
    let outcomes = scene.outcomes();
    let pixels: Vec<(u32, u32)> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).collect();
    let (done, total) = (std::sync::atomic::AtomicU64::new(0), pixels.len() as u64);
    let laws: Vec<PixelResult> = pixels
        .par_iter()
        .map_init(
            || (Scratch::default(), vec![ABSENT; outcomes.colours.len()]),
            |(s, local), &(x, y)| {
                let at = Pixel { x, y, tolerance };
                let law = integrate_pixel(scene, (decide, exact), &outcomes, at, s, local);
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(n, total);
                law
            },
        )
        .collect();
    ExpectedImage::from_pixel_laws(w, h, outcomes.colours, laws, tolerance)
}

/// A pixel and the tolerance it is integrated to.
#[derive(Debug, Clone, Copy)]
struct Pixel {
    x: u32,
    y: u32,
    tolerance: f64,
}

/// Outcome probabilities of pixel `(x, y)`; shortcuts decided on `decide` (none if `None`).
fn integrate_pixel(
    scene: &LayeredScene,
    (decide, exact): (Option<&LayeredScene>, ExactPaths),
    outcomes: &Outcomes,
    Pixel { x, y, tolerance }: Pixel,
    s: &mut Scratch,
    local: &mut [u32],
) -> PixelResult {
    let mut fp = decide
        .unwrap_or(scene)
        .pixel_footprint(x, y, outcomes, REACH_DILATION_RAD);
    if decide.is_none() {
        fp.reach = (0..outcomes.colours.len()).collect();
        fp.reach_dilated.clone_from(&fp.reach);
    }
    let ids: Vec<u32> = fp.reach_dilated.iter().map(|&i| i as u32).collect();
    let mut result = PixelResult {
        probabilities: vec![0.0; ids.len()],
        errors: vec![0.0; ids.len()],
        ids,
        edge_sensitivity_per_rad: fp.edge_sensitivity_per_rad,
        converged: true,
        error_kind: ErrorKind::Bound,
    };
    let slot = |id: usize| result.ids.iter().position(|&i| i as usize == id);
    if let [only] = fp.reach[..] {
        // No edge within the footprint: the integrand is constant, the answer exact.
        if let Some(j) = slot(only) {
            result.probabilities[j] = 1.0;
        }
        return result;
    }
    let dim = fp.reach.len();
    for (j, &id) in fp.reach.iter().enumerate() {
        local[id] = j as u32;
    }
    s.missed = 0.0;
    let at = Pixel { x, y, tolerance };
    let (p, err, ok, kind) =
        pixel_probabilities(scene, (decide, exact), outcomes, at, dim, local, s);
    result.error_kind = kind;
    for &id in &fp.reach {
        local[id] = ABSENT;
    }
    for (j, &id) in fp.reach.iter().enumerate() {
        if let Some(k) = slot(id) {
            result.probabilities[k] = p[j];
            result.errors[k] = err[j];
        }
    }
    if std::env::var_os("CAMSIM_DEBUG_ORACLE").is_some() && (s.missed > MISSED_TOLERANCE || !ok) {
        eprintln!(
            "pixel ({x},{y}): missed {:e} ok {ok} reach {:?} p {:?}",
            s.missed, fp.reach, p
        );
    }
    result.converged = ok && s.missed <= MISSED_TOLERANCE;
    result
}

/// The quadrature of the `dim` reachable outcomes' areas over the pixel (and the exposure);
/// constant pieces decided on `decide` (none if `None`); the exact paths if `exact.on`.
#[allow(clippy::too_many_lines)]
/// A pixel a closed form resolved: its probabilities, the bound on each, and the bound's kind
/// (`LooseBound` in place of `kind` where the form says its bound stayed loose).
fn closed(
    s: &mut Scratch,
    e: Exact,
    dim: usize,
    (kind, loose): (ErrorKind, bool),
) -> (Vec<f64>, Vec<f64>, bool, ErrorKind) {
    s.missed = e.missed;
    let kind = if loose { ErrorKind::LooseBound } else { kind };
    (e.probabilities, vec![e.bound; dim], true, kind)
}

fn pixel_probabilities(
    scene: &LayeredScene,
    (decide, exact): (Option<&LayeredScene>, ExactPaths),
    outcomes: &Outcomes,
    Pixel { x, y, tolerance }: Pixel,
    dim: usize,
    local: &[u32],
    s: &mut Scratch,
) -> (Vec<f64>, Vec<f64>, bool, ErrorKind) {
    let abs = vec![tolerance * PROBABILITY_FLOOR / 3.0; dim];
    let level = ComponentTolerance {
        abs: &abs,
        rel: tolerance / 3.0,
    };
    // A rolling shutter shifts this row's density by the row's readout delay.
    let time = scene
        .camera
        .row_time(y)
        .unwrap_or_else(|| TimeDensity::uniform(0.0, 1.0).expect("a valid box"));
    let (t0, t1) = time.support_s();
    let knots: Vec<f64> = time.knots().iter().map(|k| k.0).collect();
    // With the exact paths, a pixel none of whose reachable layers moves is static.
    let reachable = if exact.on {
        scene.reachable_layers(x, y)
    } else {
        (0..scene.layers.len()).collect()
    };
    let moving = scene.camera.time.is_some()
        && reachable
            .iter()
            .any(|&li| scene.layers[li].velocity_m_per_s != DVec2::ZERO);
    let folded = if exact.on && moving {
        Folded::new(scene, decide, outcomes, [x, y], &reachable, &time)
    } else {
        None
    };
    // The closed form's bound is fixed; where it exceeds the tolerance asked for, the quadrature
    // (tightenable, but an estimate) takes the pixel, so the judge's tightening always progresses.
    let motion = folded
        .as_ref()
        .filter(|_| exact.motion_closed_form)
        .and_then(|f| f.closed_form(scene, [x, y], local, dim))
        .filter(|e| e.bound <= tolerance);
    let pixel = MovingPixel {
        scene,
        reachable: &reachable,
        outcomes,
        at: [x, y],
        time: &time,
        carried: (local, dim),
    };
    let swept = || {
        (exact.on && exact.swept_closed_form && moving)
            .then(|| swept_pixel(pixel).or_else(|| swept_along_y(pixel)))
            .flatten()
            .filter(|e| e.bound <= tolerance)
    };
    if let Some(e) = motion.or_else(swept) {
        return closed(s, e, dim, (ErrorKind::MotionBound, false));
    }
    // Outside the swept class: oblique motion, rounded blades.
    let oblique =
        (exact.on && exact.oblique_closed_form && moving && !in_swept_class(scene, &reachable))
            .then(|| oblique_pixel(pixel, tolerance))
            .flatten()
            .filter(|(e, loose)| {
                if *loose {
                    !exact.estimate_over_loose
                } else {
                    e.bound <= tolerance
                }
            });
    if let Some((e, loose)) = oblique {
        return closed(s, e, dim, (ErrorKind::MotionBound, loose));
    }
    // Static scenes do not depend on t; an instantaneous shutter samples t = 0.
    let t_mid = if scene.camera.time.is_some() {
        0.5 * (t0 + t1)
    } else {
        0.0
    };
    if exact.closed_form && !moving {
        let at_rest: Vec<Layer> = reachable
            .iter()
            .map(|&li| scene.layers[li].at_time(t_mid))
            .collect();
        let ids: Vec<[usize; 2]> = reachable.iter().map(|&li| outcomes.layer_ids[li]).collect();
        if let Some(cells) = LensCells::new(scene, &at_rest, &ids, [x, y]) {
            return closed(
                s,
                cells.integrate(outcomes, local, dim),
                dim,
                (ErrorKind::Bound, false),
            );
        }
        let carried = (outcomes, local, dim);
        let sphere = || {
            let e = sphere_pixel(scene, &at_rest, &ids, [x, y], carried, tolerance)?;
            Some((e.exact, e.saturated))
        };
        // Their bounds are nearly always loose: the ranking mode skips them (not computed).
        let found = (!exact.estimate_over_loose)
            .then(|| {
                sphere()
                    .or_else(|| rounded_pixel(scene, &at_rest, &ids, [x, y], carried, tolerance))
            })
            .flatten();
        if let Some((e, saturated)) = found {
            return closed(s, e, dim, (ErrorKind::SphereBound, saturated));
        }
    }
    let exact_x = exact.on && !moving && scene.camera.areas_piecewise_quadratic();
    let statics: Vec<Layer> = if exact_x {
        scene.layers.iter().map(|l| l.at_time(t_mid)).collect()
    } else {
        Vec::new()
    };
    let mut all_ok = true;
    let (x0, y0) = (f64::from(x), f64::from(y));
    // Film kinks are known for layers that do not move along that axis; time is innermost.
    let x_breaks = scene.film_breakpoints_px(0, x0, x0 + 1.0, t_mid);
    let y_breaks = scene.film_breakpoints_px(1, y0, y0 + 1.0, t_mid);
    let time_breaks = |px: f64, py: f64| {
        let mut b = scene.time_breakpoints_s(px, py, t0, t1);
        b.extend_from_slice(&knots);
        b.sort_by(f64::total_cmp);
        b
    };
    let lens = |px: f64, py: f64, t: f64, out: &mut [f64], s: &mut Scratch| {
        out.iter_mut().for_each(|v| *v = 0.0);
        scene.lens_outcome_areas(px, py, t, outcomes, local, out, s);
    };
    // Pieces of each level on which the footprint proves the integrand constant are added exactly
    // (the quadrature sees zeros there and never refines them).
    let one = |id: usize| local[id];
    let (xr, yr) = ([x0, x0 + 1.0], [y0, y0 + 1.0]);
    let (e0, e1) = decide.map_or((0.0, 0.0), |d| d.row_exposure_s(y));
    let single = |px: [f64; 2], py: [f64; 2], t: [f64; 2]| {
        decide.and_then(|d| d.single_outcome(px, py, t, outcomes))
    };
    let outer = integrate_with_constant_pieces(
        |py, out_y| {
            if let Some(f) = &folded {
                let e = f.integrate(py, level, local, s, exact.omit);
                all_ok &= e.converged;
                out_y.copy_from_slice(&e.value);
                return;
            }
            let constant_x =
                |xa, xb| single([xa, xb], [py, py], [e0, e1]).map(|id| (one(id), xb - xa));
            let row = if exact_x {
                let breaks = scene.film_x_events_px(&statics, py, xr, exact.omit);
                let f = |px, out_x: &mut [f64]| lens(px, py, t_mid, out_x, s);
                integrate_exact_pieces(f, dim, xr, &breaks, constant_x)
            } else {
                integrate_with_constant_pieces(
                    |px, out_x| {
                        if !moving {
                            lens(px, py, t_mid, out_x, s);
                            return;
                        }
                        let e = integrate_with_constant_pieces(
                            |t, out_t| {
                                lens(px, py, t, out_t, s);
                                let w = time.pdf(t);
                                out_t.iter_mut().for_each(|v| *v *= w);
                            },
                            [t0, t1],
                            &time_breaks(px, py),
                            level,
                            |ta, tb| {
                                single([px, px], [py, py], [ta, tb])
                                    .map(|id| (one(id), time.mass_between(ta, tb)))
                            },
                        );
                        all_ok &= e.converged;
                        out_x.copy_from_slice(&e.value);
                    },
                    xr,
                    &x_breaks,
                    level,
                    constant_x,
                )
            };
            all_ok &= row.converged;
            out_y.copy_from_slice(&row.value);
        },
        yr,
        &y_breaks,
        level,
        |ya, yb| single(xr, [ya, yb], [e0, e1]).map(|id| (one(id), yb - ya)),
    );
    all_ok &= outer.converged;
    // Reported error: the outer estimate plus the inner levels' targets (estimates, not bounds).
    let inner_levels = if moving && folded.is_none() { 2.0 } else { 1.0 };
    let err: Vec<f64> = outer
        .value
        .iter()
        .zip(&outer.error)
        .map(|(p, e)| e + inner_levels * tolerance / 3.0 * p.abs().max(PROBABILITY_FLOOR))
        .collect();
    (outer.value, err, all_ok, ErrorKind::Estimate)
}

/// Film `x` and time folded into one integral, for a pixel whose only reachable layer moves along
/// `x` alone (plane focus; `papers/layered-oracle.md` §4). The lens-space picture at film `x` and
/// time `t` is the one at `u = x − γ·t` and time 0 (`γ` the layer's image speed, pixels per
/// second), so `∫dx ∫w(t) A(x, t) dt = ∫ A(u, 0)·h(u) du` with `h(u) = P(u + γ·t ∈ [x₀, x₀ + 1])`,
/// piecewise quadratic in `u` (the shutter density is piecewise linear), kinks known.
struct Folded {
    /// The scene with that layer alone, at rest at its t = 0 position, instantaneous shutter.
    solo: LayeredScene,
    /// The same built from the scene the shortcuts are decided on (`None`: no shortcuts).
    check: Option<LayeredScene>,
    outcomes: Outcomes,
    /// `h` and its kinks.
    weight: FilmWeight,
    span: [f64; 2],
}

impl Folded {
    fn new(
        scene: &LayeredScene,
        decide: Option<&LayeredScene>,
        outcomes: &Outcomes,
        [x, y]: [u32; 2],
        reachable: &[usize],
        time: &TimeDensity,
    ) -> Option<Self> {
        let cam = &scene.camera;
        let &[li] = reachable else { return None };
        let v = scene.layers[li].velocity_m_per_s;
        if cam.focus_surface != FocusSurface::Plane || v.y != 0.0 || v.x == 0.0 {
            return None;
        }
        if decide.is_some_and(|d| d.reachable_layers(x, y) != reachable) {
            return None;
        }
        let z = scene.layers[li].depth_m;
        let gamma = v.x * cam.sensor_distance_m * f64::from(cam.resolution_px[0])
            / (z * cam.sensor_width_m);
        let weight = FilmWeight::new(f64::from(x), gamma, time);
        let kinks = weight.kinks();
        let span = [kinks[0], kinks[kinks.len() - 1]];
        let solo = |s: &LayeredScene| {
            let mut camera = s.camera.clone();
            camera.time = None;
            camera.rolling = None;
            LayeredScene {
                camera,
                layers: vec![s.layers[li].at_time(0.0)],
                background: s.background,
            }
        };
        Some(Self {
            solo: solo(scene),
            check: decide.map(solo),
            outcomes: Outcomes {
                colours: outcomes.colours.clone(),
                layer_ids: vec![outcomes.layer_ids[li]],
                background: outcomes.background,
            },
            weight,
            span,
        })
    }

    /// The closed form ([`LensCells::weighted`] with the folded weight `h`), or `None` outside
    /// its class (as [`LensCells::new`]).
    fn closed_form(
        &self,
        scene: &LayeredScene,
        at: [u32; 2],
        local: &[u32],
        dim: usize,
    ) -> Option<Exact> {
        let o = &self.outcomes;
        let weight = Some(self.weight.clone());
        let cells = LensCells::weighted(scene, &self.solo.layers, &o.layer_ids, at, weight)?;
        Some(cells.integrate(o, local, dim))
    }

    /// `∫_a^b h`, exact (`H(b) − H(a)`).
    fn weight_between(&self, a: f64, b: f64) -> f64 {
        self.weight.cumulative(b) - self.weight.cumulative(a)
    }

    /// The folded integral at film row `py`: adaptive, split at the layer's events and `h`'s kinks.
    fn integrate(
        &self,
        py: f64,
        level: ComponentTolerance<'_>,
        local: &[u32],
        s: &mut Scratch,
        omit: Omit,
    ) -> ComponentEstimate {
        let mut breaks = self
            .solo
            .film_x_events_px(&self.solo.layers, py, self.span, omit);
        breaks.extend_from_slice(self.weight.kinks());
        breaks.sort_by(f64::total_cmp);
        let o = &self.outcomes;
        integrate_with_constant_pieces(
            |u, out| {
                out.iter_mut().for_each(|v| *v = 0.0);
                self.solo.lens_outcome_areas(u, py, 0.0, o, local, out, s);
                let w = self.weight.density(u);
                out.iter_mut().for_each(|v| *v *= w);
            },
            self.span,
            &breaks,
            level,
            |ua, ub| {
                let c = self.check.as_ref()?;
                let id = c.single_outcome([ua, ub], [py, py], [0.0, 0.0], o)?;
                Some((local[id], self.weight_between(ua, ub)))
            },
        )
    }
}

/// `∫_a^b f` by a 2-point Gauss–Legendre rule on every piece between `breaks`: exact (to
/// rounding) where `f` is quadratic on each piece (`papers/layered-oracle.md` §4); pieces that
/// `constant` resolves are added exactly, as in [`integrate_with_constant_pieces`]. The error
/// estimate is 0: the caller's level target stands for it.
fn integrate_exact_pieces<F, C>(
    mut f: F,
    dim: usize,
    [a, b]: [f64; 2],
    breaks: &[f64],
    mut constant: C,
) -> ComponentEstimate
where
    F: FnMut(f64, &mut [f64]),
    C: FnMut(f64, f64) -> Option<(u32, f64)>,
{
    let mut value = vec![0.0; dim];
    let mut buf = vec![0.0; dim];
    let node = 0.5 / 3.0_f64.sqrt();
    for w in piece_edges(a, b, breaks).windows(2) {
        let (lo, hi) = (w[0], w[1]);
        if let Some((j, m)) = constant(lo, hi).filter(|(j, _)| *j != ABSENT) {
            value[j as usize] += m;
            continue;
        }
        let (c, len) = (0.5 * (lo + hi), hi - lo);
        for x in [c - node * len, c + node * len] {
            f(x, &mut buf);
            for (v, y) in value.iter_mut().zip(&buf) {
                *v += 0.5 * len * y;
            }
        }
    }
    ComponentEstimate {
        value,
        error: vec![0.0; dim],
        converged: true,
    }
}

/// `a`, the `breaks` inside `(a, b)`, and `b`, sorted and distinct.
fn piece_edges(a: f64, b: f64, breaks: &[f64]) -> Vec<f64> {
    let mut edges = vec![a];
    edges.extend(breaks.iter().copied().filter(|&x| x > a && x < b));
    edges.push(b);
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    edges
}

/// `∫_a^b f` for a vector integrand (one component per entry of `tol.abs`), split first at
/// `breaks`; a piece `[lo, hi]` for which `constant(lo, hi)` returns `(j, w)` integrates to `w` in
/// component `j` and 0 elsewhere, exactly, and is not evaluated (`w` is the piece's length, or its
/// shutter mass in time).
fn integrate_with_constant_pieces<F, C>(
    mut f: F,
    [a, b]: [f64; 2],
    breaks: &[f64],
    tol: ComponentTolerance<'_>,
    mut constant: C,
) -> ComponentEstimate
where
    F: FnMut(f64, &mut [f64]),
    C: FnMut(f64, f64) -> Option<(u32, f64)>,
{
    let dim = tol.abs.len();
    let edges = piece_edges(a, b, breaks);
    let pieces: Vec<Option<(u32, f64)>> = edges
        .windows(2)
        .map(|w| constant(w[0], w[1]).filter(|(j, _)| *j != ABSENT))
        .collect();
    let mut exact = vec![0.0; dim];
    for &(j, w) in pieces.iter().flatten() {
        exact[j as usize] += w;
    }
    if pieces.iter().all(Option::is_some) {
        return ComponentEstimate {
            value: exact,
            error: vec![0.0; dim],
            converged: true,
        };
    }
    let inner = &edges[1..edges.len() - 1];
    let mut e = integrate_components(
        |x, out| {
            let i = edges
                .partition_point(|&e| e <= x)
                .saturating_sub(1)
                .min(pieces.len() - 1);
            if pieces[i].is_some() {
                out.iter_mut().for_each(|v| *v = 0.0);
            } else {
                f(x, out);
            }
        },
        dim,
        a,
        b,
        inner,
        tol,
    );
    for (v, x) in e.value.iter_mut().zip(&exact) {
        *v += x;
    }
    e
}

#[cfg(test)]
mod tests {
    //! The shortcuts against the full integration: the fast oracle at the default tolerance
    //! agrees with [`Shortcuts::Off`] at a 100× tighter one, per pixel and outcome, within the
    //! coarse tolerance; shortcuts decided on a subtly wrong scene (twins) do not.

    use super::*;
    use crate::oracle::layered_from_scene;
    use crate::scene::Scene;
    use serde_json::Value;

    const TOL: f64 = 1e-6;

    fn load(name: &str, resolution_px: [u32; 2]) -> LayeredScene {
        load_edited(name, resolution_px, |_| {})
    }

    fn load_edited(
        name: &str,
        resolution_px: [u32; 2],
        edit: impl FnOnce(&mut Value),
    ) -> LayeredScene {
        let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
        let mut j: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        j["camera"]["resolution_px"] = serde_json::json!(resolution_px);
        edit(&mut j);
        let scene = Scene::from_json_str(&j.to_string()).unwrap();
        layered_from_scene(&scene).unwrap()
    }

    /// Worst `|p_fast − p_full| / (TOL·max(p_full, PROBABILITY_FLOOR))` over pixels and outcomes;
    /// an outcome the fast image omits counts with `p_fast = 0`.
    fn worst_ratio(fast: &ExpectedImage, full: &ExpectedImage) -> f64 {
        let mut worst = 0.0_f64;
        for i in 0..full.mean.len() {
            let (a, b) = (fast.pixel_law(i), full.pixel_law(i));
            for (&id, &p) in b.ids.iter().zip(b.probabilities) {
                let q = a
                    .ids
                    .iter()
                    .position(|&j| j == id)
                    .map_or(0.0, |k| a.probabilities[k]);
                worst = worst.max((q - p).abs() / (TOL * p.max(PROBABILITY_FLOOR)));
            }
        }
        worst
    }

    /// The fast image of `scene`, its shortcuts decided on `decide`, against the full one.
    fn ratio(scene: &LayeredScene, decide: &LayeredScene, full: &ExpectedImage) -> f64 {
        worst_ratio(&integrate_deciding_on(scene, TOL, Some(decide)), full)
    }

    fn full(scene: &LayeredScene) -> ExpectedImage {
        let e = integrate_image_with(scene, TOL / 100.0, Shortcuts::Off);
        assert_eq!(e.unconverged_pixels, 0);
        e
    }

    /// A splice takes each pixel's law, edge sensitivity and error kind from the image it names
    /// and refuses an image of another size.
    #[test]
    fn spliced_takes_each_pixel_from_the_image_it_names() {
        let a = integrate_image(&load("oracle_occlusion", [8, 6]), TOL);
        let mut wider = load("oracle_occlusion", [8, 6]);
        wider.camera.aperture_radius_m *= 1.5;
        let b = integrate_image(&wider, TOL);
        assert_eq!(a.outcomes, b.outcomes, "same layers, same outcome table");
        let s = a.spliced(&b, |x, _| x >= 4).unwrap();
        for (x, y) in (0..6).flat_map(|y| (0..8).map(move |x| (x, y))) {
            let (from, i) = (if x >= 4 { &b } else { &a }, a.index(x, y));
            assert_eq!(s.pixel_law(i).ids, from.pixel_law(i).ids, "({x}, {y})");
            assert_eq!(s.error_kinds[i], from.error_kinds[i]);
            assert_eq!(
                s.edge_sensitivity_per_rad[i],
                from.edge_sensitivity_per_rad[i]
            );
            for c in 0..3 {
                assert!(
                    (s.mean[i][c] - from.mean[i][c]).abs() <= 1e-12,
                    "({x}, {y}) {c}"
                );
            }
        }
        assert_ne!(
            s.mean, a.mean,
            "the wider aperture changes the spliced half"
        );
        let small = integrate_image(&load("oracle_occlusion", [4, 3]), TOL);
        assert!(a.spliced(&small, |_, _| true).is_none());
    }

    /// The progress hook sees every pixel once and changes no bit of the image.
    #[test]
    fn progress_counts_every_pixel_and_leaves_the_image_unchanged() {
        use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
        let s = load("oracle_occlusion", [8, 6]);
        let (calls, last) = (AtomicU64::new(0), AtomicU64::new(0));
        let seen = integrate_image_observed(&s, TOL, Shortcuts::On, &|done, total| {
            assert_eq!(total, 48);
            calls.fetch_add(1, Relaxed);
            last.fetch_max(done, Relaxed);
        });
        assert_eq!((calls.into_inner(), last.into_inner()), (48, 48));
        let plain = integrate_image_with(&s, TOL, Shortcuts::On);
        let bits = |e: &ExpectedImage| -> Vec<u64> {
            e.probabilities.iter().map(|p| p.to_bits()).collect()
        };
        assert_eq!(bits(&seen), bits(&plain));
    }

    #[test]
    fn shortcuts_agree_with_the_full_integration_at_a_100x_tighter_tolerance() {
        for (name, res) in [
            ("oracle_occlusion", [32, 24]),
            ("oracle_motion_box", [24, 16]),
            ("cycles_rolling", [32, 16]),
        ] {
            let s = load(name, res);
            let fast = integrate_image(&s, TOL);
            let reference = full(&s);
            assert_eq!(fast.unconverged_pixels, 0, "{name}");
            let r = worst_ratio(&fast, &reference);
            eprintln!("{name}: worst |Δp| / target {r:.3}");
            assert!(r <= 1.0, "{name}: {r}");
        }
    }

    /// Shortcuts decided with the aperture radius scaled by `1 − shrink`: the bounds miss the
    /// outermost sliver of the aperture.
    fn shrunk_aperture_ratio(s: &LayeredScene, full: &ExpectedImage, shrink: f64) -> f64 {
        let mut small = s.clone();
        small.camera.aperture_radius_m *= 1.0 - shrink;
        ratio(s, &small, full)
    }

    /// Measured (2026-12-16): shrunk by 1e-2 the worst ratio is 700; by 1e-3 … 1e-6 it is 0.25,
    /// 0.23, 0.23, 0.23 (the correct image's own 0.23): below 1e-3 of the radius the sliver the
    /// bounds miss carries less than the tolerance on this scene. The threshold lies in between.
    #[test]
    fn shortcuts_on_an_aperture_a_hair_too_small_are_caught() {
        let s = load("oracle_occlusion", [32, 24]);
        let reference = full(&s);
        let r = shrunk_aperture_ratio(&s, &reference, 1e-2);
        eprintln!("aperture shrunk by 1e-2: worst |Δp| / target {r:.3e}");
        assert!(r > 1.0, "{r}");
    }

    /// The exact x rule with the event classes `omit` dropped, its outer (adaptive) level at the
    /// reference's tolerance so that only the x rule's error is left, against the full image.
    fn omitted_ratio(s: &LayeredScene, full: &ExpectedImage, omit: Omit) -> f64 {
        let exact = ExactPaths {
            on: true,
            closed_form: false,
            motion_closed_form: false,
            swept_closed_form: false,
            oblique_closed_form: false,
            estimate_over_loose: false,
            omit,
        };
        worst_ratio(&integrate_planned(s, TOL / 100.0, Some(s), exact), full)
    }

    /// The 2-point rule is exact only with every event. On `oracle_occlusion` the card's edge and
    /// a checker line meet on the optical axis, at a pixel corner; the card moved 4 mm makes
    /// them cross inside the aperture . With every event the exact rule
    /// agrees with the full integration; without the outline crossings of the horizontal lens
    /// lines, or without the crossings of two layers' vertical lens lines, it does not. Measured
    /// (2026-12-16): 0.019 with every event; the twins below. (At τ on this scene the outer
    /// film-y level's estimate is optimistic, 1.17, with or without the exact rule.)
    #[test]
    fn exact_rule_without_an_event_class_is_caught() {
        let s = load_edited("oracle_occlusion", [32, 24], |j| {
            j["objects"][0]["center_m"][0] = serde_json::json!(0.034);
        });
        let reference = full(&s);
        let correct = omitted_ratio(&s, &reference, Omit::default());
        eprintln!("every event: worst |Δp| / target {correct:.3}");
        assert!(correct <= 1.0, "{correct}");
        for omit in [
            Omit {
                crossings: true,
                pairs: false,
            },
            Omit {
                crossings: false,
                pairs: true,
            },
        ] {
            let r = omitted_ratio(&s, &reference, omit);
            eprintln!("{omit:?}: worst |Δp| / target {r:.3e}");
            assert!(r > 1.0, "{omit:?}: {r}");
        }
    }

    #[test]
    fn shortcuts_on_the_global_exposure_under_a_rolling_shutter_are_caught() {
        let s = load("cycles_rolling", [32, 16]);
        let mut global = s.clone();
        global.camera.rolling = None;
        let r = ratio(&s, &global, &full(&s));
        eprintln!("global-exposure twin: worst |Δp| / target {r:.3e}");
        assert!(r > 1.0, "{r}");
    }

    /// Entries where the quadrature's reported error misses its true error (against the closed
    /// form, whose bound is added to the allowance), and the worst `|Δp| / (TOL·max(p, floor))`.
    fn estimate_misses(quadrature: &ExpectedImage, closed: &ExpectedImage) -> (usize, f64) {
        let mut misses = 0;
        let mut worst = 0.0_f64;
        for i in 0..closed.mean.len() {
            let (q, c) = (quadrature.pixel_law(i), closed.pixel_law(i));
            assert_eq!(q.ids, c.ids);
            for k in 0..c.ids.len() {
                let d = (q.probabilities[k] - c.probabilities[k]).abs();
                misses += usize::from(d > q.errors[k] + c.errors[k]);
                worst = worst.max(d / (TOL * c.probabilities[k].max(PROBABILITY_FLOOR)));
            }
        }
        (misses, worst)
    }

    /// The closed form (every static pixel, polygon and disk apertures) against the adaptive
    /// quadrature at the same tolerance: they agree within the quadrature's target, every error
    /// of the closed form is a proven bound, and — the twin that shows why the judge needs
    /// one — the quadrature's `|K15 − G7|`-based estimate is below its true error on some
    /// entries.
    #[test]
    fn closed_form_agrees_with_the_quadrature_whose_estimate_can_err_low() {
        let moved = load_edited("oracle_occlusion", [32, 24], |j| {
            j["objects"][0]["center_m"][0] = serde_json::json!(0.034);
        });
        let mut misses_total = 0;
        for (name, s) in [
            ("oracle_occlusion, card moved", moved),
            ("mitsuba_dof_layers", load("mitsuba_dof_layers", [32, 24])),
        ] {
            let closed = integrate_image(&s, TOL);
            assert_eq!(closed.estimated_error_pixels, 0, "{name}");
            assert_eq!(closed.unconverged_pixels, 0, "{name}");
            let adaptive = ExactPaths {
                on: true,
                ..ExactPaths::default()
            };
            let quadrature = integrate_planned(&s, TOL, Some(&s), adaptive);
            let (misses, worst) = estimate_misses(&quadrature, &closed);
            eprintln!(
                "{name}: worst |Δp| / target {worst:.3}, estimate below the true error on {misses} entries"
            );
            assert!(worst <= 2.0, "{name}: {worst}");
            misses_total += misses;
        }
        assert!(misses_total > 0);
    }
}
