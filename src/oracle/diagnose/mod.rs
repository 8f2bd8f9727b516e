//! A diagnosis that names the parameter: fit the renderer's effective camera, one parameter at a
//! time, by maximum Gaussian quasi-likelihood under the oracle, and test each against the scene's
//! value by a likelihood ratio (`papers/diagnosis.md`, `docs/oracle.md` "Diagnosis").
//!
//! Continuous parameters (aperture scale, focus distance, blade rotation modulo `2π/n`, squeeze,
//! shutter offset) get an estimate, an interval and a Wilks p-value; discrete alternatives (the
//! other focus surface, the squeeze on the other axis, another shutter curve, the other framing)
//! get the one-sided test of the linear statistic `T = Σ a(x − m₀)(m₁ − m₀) ~ N(0, K)`. Multiplicity: Šidák over every test
//! run, so nothing is named on a correct image with probability ≥ 1 − α. Of the significant rows,
//! the one whose fitted camera explains the image best is named.

mod change;
mod fit;

pub(crate) use change::blades;
pub(crate) use change::trial_curves;
pub(crate) use change::{Change, changed_camera};
pub(crate) use fit::Likelihood;
pub(crate) use fit::variance_floor;
pub(crate) use fit::{Axis, Profile, profile};

use super::convert::{NotLayered, layered_from_scene};
use super::image::{ExpectedImage, Shortcuts, integrate_image_with};
use crate::camera::CameraDesc;
use crate::sampling::shutter::Shutter;
use crate::scene::Scene;
use crate::stats::sidak::sidak;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Every parameter a diagnosis can try, in the order it tries them.
pub(crate) const PARAMETERS: [&str; 9] = [
    "aperture_scale",
    "focus_distance_m",
    "blade_rotation_deg",
    "squeeze",
    "shutter_offset_s",
    "focus_surface",
    "squeeze_axis",
    "shutter_curve",
    "framing",
];

/// What a diagnosis needs beyond the image.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DiagnoseOptions {
    /// Samples per pixel of the image, ≥ 1.
    pub(crate) spp: u32,
    /// Family-wise level over every parameter tested, in (0, 1): the chance that a correct image
    /// names anything.
    pub(crate) alpha: f64,
    /// Relative tolerance of the oracle during the search (the scene's value and the estimates
    /// are re-evaluated at the scene oracle's own tolerance).
    pub(crate) search_tolerance: f64,
    /// The parameters to try (names from `PARAMETERS`); empty: every one that applies.
    pub(crate) only: Vec<&'static str>,
}

/// The fit and test of one parameter (continuous) or one alternative (discrete).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ParameterFit {
    /// `aperture_scale`, `focus_distance_m`, `blade_rotation_deg`, `squeeze`, `shutter_offset_s`,
    /// `focus_surface`, `squeeze_axis`, `shutter_curve` or `framing`.
    pub parameter: &'static str,
    /// The scene's value (continuous parameters), in the unit the name carries (`aperture_scale`:
    /// a factor, 1).
    pub scene_value: Option<f64>,
    /// The maximum-quasi-likelihood estimate (continuous parameters).
    pub estimate: Option<f64>,
    /// The interval `{θ : Q(θ) − Q(θ̂) ≤ χ²₁(1 − level)}` at the per-test level (continuous),
    /// with the weights re-taken at the first estimate when the parameter is named.
    pub interval: Option<[f64; 2]>,
    /// Whether the interval reaches the searched range's end (low side, high side).
    pub(crate) interval_open: Option<[bool; 2]>,
    /// The scene's choice (discrete: `plane`, `x`, `box`, `physical`, ...).
    pub scene_choice: Option<String>,
    /// The alternative tried (discrete).
    pub alternative: Option<String>,
    /// The likelihood-ratio statistic `Λ = Q(scene) − Q(fit)` with the scene's weights, less the
    /// oracle's error bound on both (never below 0); for a discrete alternative `2T − K`.
    pub statistic: f64,
    /// p-value of "equals the scene's value": `χ²₁` upper tail of `Λ` (continuous), the normal
    /// upper tail of `T/√K` (discrete).
    pub p_value: f64,
    /// Whether `p_value` is below the per-test level.
    pub named: bool,
    /// One plain sentence on what the fit says.
    pub sentence: String,
}

/// The diagnosis of one image.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Diagnosis {
    /// Family-wise level.
    pub alpha: f64,
    /// Tests run (rows of `parameters`).
    pub tests: usize,
    /// Per-test level, Šidák: `1 − (1 − α)^{1/tests}`; the intervals are at `1 −` this.
    pub per_test_level: f64,
    /// One row per parameter or alternative, in the order tried.
    pub parameters: Vec<ParameterFit>,
    /// The named parameter: of those below the per-test level, the one whose fit explains the
    /// image best (least Gaussian deviance with the fitted camera's own variances); `None` when
    /// nothing is named.
    pub named: Option<&'static str>,
    /// The sentence of the named parameter, or the statement that nothing is named.
    pub sentence: String,
    /// Parameters not tried on this scene, and why.
    pub not_applicable: Vec<String>,
    /// `Q` at the scene's camera.
    pub(crate) deviance_at_scene: f64,
    /// Bound on the oracle's error in `Q` at the scene's camera ([`Likelihood::error_bound`]).
    pub(crate) oracle_error_bound: f64,
    /// Oracle integrations spent.
    pub evaluations: usize,
}

/// Grid points of each continuous search.
const GRID: usize = 13;
/// Blade-rotation grid points per period `360°/n`.
const ROTATION_GRID: usize = 12;
/// Grid points of the squeeze search.
const SQUEEZE_GRID: usize = 7;

/// The evaluator: the scene changed by a change, its oracle and `Q`.
struct Evaluator<'a> {
    scene: &'a Scene,
    tolerance: f64,
}

/// The search oracle's means of one continuous parameter, by value (`None`: no valid camera).
/// `Q` needs only the means, so the refit with new weights and the scene's value shared by every
/// parameter cost no integration (`papers/diagnosis.md` §1).
type MeanCache = Mutex<HashMap<u64, Option<Arc<Vec<[f64; 3]>>>>>;

impl Evaluator<'_> {
    fn expected(&self, change: &Change, tolerance: f64) -> Option<ExpectedImage> {
        let camera = changed_camera(&self.scene.camera, change).ok()?;
        let scene = Scene {
            camera,
            ..self.scene.clone()
        };
        let layered = layered_from_scene(&scene).ok()?;
        Some(integrate_image_with(
            &layered,
            tolerance,
            Shortcuts::EstimatesOverLooseBounds,
        ))
    }
    /// `Q` at `value` of `t`, integrating the search oracle only for a value not yet in `cache`;
    /// counts the integrations in `spent`.
    fn deviance(
        &self,
        q: &Likelihood<'_>,
        t: &Continuous,
        value: f64,
        cache: &MeanCache,
        spent: &AtomicUsize,
    ) -> f64 {
        let key = value.to_bits();
        let cached = cache.lock().ok().and_then(|c| c.get(&key).cloned());
        let mean = cached.unwrap_or_else(|| {
            spent.fetch_add(1, Ordering::Relaxed);
            let m = self
                .expected(&(t.change)(value), self.tolerance)
                .map(|e| Arc::new(e.mean));
            if let Ok(mut c) = cache.lock() {
                c.insert(key, m.clone());
            }
            m
        });
        mean.map_or(f64::INFINITY, |m| q.deviance_of_mean(&m))
    }
}

/// A continuous parameter: its name, range and how a value becomes a change.
struct Continuous {
    parameter: &'static str,
    axis: Axis,
    change: fn(f64) -> Change,
}

/// A discrete alternative.
struct Discrete {
    parameter: &'static str,
    scene_choice: String,
    alternative: String,
    change: Change,
}

/// Diagnose `image` (row-major RGB, the scene's size) of `scene`, an `o.spp`-spp render,
/// given the scene's oracle `expected` (as the judge integrated it).
///
/// Each continuous parameter: the profile of `Q` with the scene's weights gives the estimate
/// `θ̂₁` and the test (`Λ = Q(θ₀) − Q(θ̂₁)`, Wilks); when it names the parameter, the weights are
/// re-taken from the oracle at `θ̂₁` and the profile repeated for the reported estimate and
/// interval (one quasi-likelihood iteration, §3). Each discrete alternative: the linear
/// statistic `T ~ N(0, K)` under the scene's camera.
pub(crate) fn diagnose(
    scene: &Scene,
    image: &[[f64; 3]],
    expected: &ExpectedImage,
    o: &DiagnoseOptions,
) -> Result<Diagnosis, NotLayered> {
    let layered = layered_from_scene(scene)?;
    let max_radiance = layered.max_radiance_rgb();
    let q0 = Likelihood::new(image, o.spp, expected, max_radiance);
    let eval = Evaluator {
        scene,
        tolerance: o.search_tolerance,
    };
    let (mut continuous, mut discrete, not_applicable) = trials(scene, layered.has_motion());
    if !o.only.is_empty() {
        continuous.retain(|t| o.only.contains(&t.parameter));
        discrete.retain(|t| o.only.contains(&t.parameter));
    }
    let tests = continuous.len() + discrete.len();
    let level = sidak(o.alpha, tests);
    let crit = ChiSquared::new(1.0).map_or(f64::INFINITY, |c| c.inverse_cdf(1.0 - level));
    let d0 = q0.deviance(expected);
    let b0 = q0.error_bound(expected);
    let floor = variance_floor(max_radiance);
    let rank = |e: &ExpectedImage| q0.own_variance_deviance(e, o.spp, expected, floor);
    let spent = AtomicUsize::new(1);
    let ranking = Shortcuts::EstimatesOverLooseBounds;
    let null_mean = Some(Arc::new(
        integrate_image_with(&layered, o.search_tolerance, ranking).mean,
    ));
    let mut rows = Vec::with_capacity(tests);
    // Per row: the Gaussian deviance with the fitted camera's own variances, plus 2 per fitted
    // parameter (Akaike), to rank named rows.
    let mut ranks = Vec::with_capacity(tests);
    for t in &continuous {
        let cache = MeanCache::default();
        if let Ok(mut c) = cache.lock() {
            c.insert(t.axis.searched_null().to_bits(), null_mean.clone());
        }
        let f = |v: f64| eval.deviance(&q0, t, v, &cache, &spent);
        let mut p = profile(&f, &t.axis, crit);
        spent.fetch_add(1, Ordering::Relaxed);
        let at_fit = eval.expected(&(t.change)(p.estimate), expected.tolerance);
        let (d_hat, b_hat) = at_fit.as_ref().map_or((f64::INFINITY, 0.0), |e| {
            (q0.deviance(e), q0.error_bound(e))
        });
        let lambda = (d0 - d_hat - b0 - b_hat).max(0.0);
        let p_value = ChiSquared::new(1.0).map_or(0.0, |c| c.sf(lambda));
        ranks.push(at_fit.as_ref().map_or(f64::INFINITY, |e| rank(e) + 2.0));
        if let (true, Some(e)) = (p_value < level, &at_fit) {
            let q1 = Likelihood::new(image, o.spp, e, max_radiance);
            let f1 = |v: f64| eval.deviance(&q1, t, v, &cache, &spent);
            let refit = profile(&f1, &t.axis, crit);
            p = Profile {
                deviance_at_null: p.deviance_at_null,
                ..refit
            };
        }
        if t.axis.periodic {
            p = wrapped(p, &t.axis);
        }
        rows.push(continuous_row(t, &p, &layered, lambda, p_value, level));
    }
    for t in discrete {
        spent.fetch_add(1, Ordering::Relaxed);
        let alt = eval.expected(&t.change, expected.tolerance);
        ranks.push(alt.as_ref().map_or(f64::INFINITY, rank));
        let (lambda, p_value) = match alt {
            Some(alt) => {
                let (stat, k) = q0.shift_statistic(expected, &alt);
                let stat = (stat - q0.shift_error_bound(expected, &alt)).max(0.0);
                let p = if k > 0.0 {
                    Normal::standard().sf(stat / k.sqrt())
                } else {
                    1.0
                };
                ((2.0 * stat - k).max(0.0), p)
            }
            None => (0.0, 1.0),
        };
        let sentence = discrete_sentence(t.parameter, &t.scene_choice, &t.alternative);
        rows.push(ParameterFit {
            parameter: t.parameter,
            scene_value: None,
            estimate: None,
            interval: None,
            interval_open: None,
            scene_choice: Some(t.scene_choice),
            alternative: Some(t.alternative),
            statistic: lambda,
            p_value,
            named: p_value < level,
            sentence,
        });
    }
    let best = rows
        .iter()
        .zip(&ranks)
        .filter(|(r, _)| r.named)
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(r, _)| r);
    let (named, sentence) = match best {
        Some(r) => (Some(r.parameter), r.sentence.clone()),
        None => (
            None,
            format!(
                "nothing named at α = {:e}: the image is consistent with the scene's value of every parameter tried",
                o.alpha
            ),
        ),
    };
    Ok(Diagnosis {
        alpha: o.alpha,
        tests,
        per_test_level: level,
        parameters: rows,
        named,
        sentence,
        not_applicable,
        deviance_at_scene: d0,
        oracle_error_bound: b0,
        evaluations: spent.into_inner(),
    })
}

/// The parameters and alternatives that apply to `scene`, and the ones that do not (with why).
fn trials(scene: &Scene, moving: bool) -> (Vec<Continuous>, Vec<Discrete>, Vec<String>) {
    let c = &scene.camera;
    let shutter = c.shutter.as_ref().filter(|_| moving);
    let mut skipped = Vec::new();
    let cont = continuous_trials(c, shutter, &mut skipped);
    let disc = discrete_trials(c, shutter, &mut skipped);
    (cont, disc, skipped)
}

/// The continuous parameters that apply (their search axes); the skipped ones go to `skipped`.
fn continuous_trials(
    c: &CameraDesc,
    shutter: Option<&Shutter>,
    skipped: &mut Vec<String>,
) -> Vec<Continuous> {
    let mut cont = vec![Continuous {
        parameter: "aperture_scale",
        axis: Axis {
            lo: 0.25,
            hi: 4.0,
            null: 1.0,
            log: true,
            periodic: false,
            grid: GRID,
        },
        change: Change::ApertureScale,
    }];
    let s1 = c.lens.focus_distance_m();
    cont.push(Continuous {
        parameter: "focus_distance_m",
        axis: Axis {
            lo: (0.5 * s1).max(1.001 * c.lens.focal_length_m()),
            hi: 2.0 * s1,
            null: s1,
            log: true,
            periodic: false,
            grid: GRID,
        },
        change: Change::FocusDistanceM,
    });
    match blades(&c.aperture) {
        Some((n, r)) => {
            let half = 180.0 / f64::from(n);
            cont.push(Continuous {
                parameter: "blade_rotation_deg",
                axis: Axis {
                    lo: r - half,
                    hi: r + half,
                    null: r,
                    log: false,
                    periodic: true,
                    grid: ROTATION_GRID,
                },
                change: Change::BladeRotationDeg,
            });
        }
        None => skipped.push("blade_rotation_deg: the aperture has no blades".to_string()),
    }
    let sq = c.aperture.squeeze();
    cont.push(Continuous {
        parameter: "squeeze",
        axis: Axis {
            lo: (0.5 * sq).max(0.01),
            hi: (2.0 * sq).min(100.0),
            null: sq,
            log: true,
            periodic: false,
            grid: SQUEEZE_GRID,
        },
        change: Change::Squeeze,
    });
    if let Some(s) = shutter {
        let d = s.duration_s();
        cont.push(Continuous {
            parameter: "shutter_offset_s",
            axis: Axis {
                lo: -d,
                hi: d,
                null: 0.0,
                log: false,
                periodic: false,
                grid: GRID,
            },
            change: Change::ShutterOffsetS,
        });
    } else {
        skipped.push("shutter_offset_s, shutter_curve: nothing moves during the exposure".into());
    }
    cont
}

/// The discrete alternatives that apply; the skipped ones go to `skipped`.
fn discrete_trials(
    c: &CameraDesc,
    shutter: Option<&Shutter>,
    skipped: &mut Vec<String>,
) -> Vec<Discrete> {
    let sq = c.aperture.squeeze();
    let mut disc = vec![Discrete {
        parameter: "focus_surface",
        scene_choice: c.focus_surface.name().into(),
        alternative: other_surface_name(c.focus_surface).into(),
        change: Change::OtherFocusSurface,
    }];
    if sq == 1.0 {
        skipped.push("squeeze_axis: the scene has no squeeze".into());
    } else {
        disc.push(Discrete {
            parameter: "squeeze_axis",
            scene_choice: "x".into(),
            alternative: "y".into(),
            change: Change::SqueezeOnY,
        });
    }
    if let Some(s) = shutter {
        for curve in trial_curves() {
            if curve != *s.curve() {
                disc.push(Discrete {
                    parameter: "shutter_curve",
                    scene_choice: s.curve().name().into(),
                    alternative: curve.name().into(),
                    change: Change::ShutterCurve(curve),
                });
            }
        }
    }
    disc.push(Discrete {
        parameter: "framing",
        scene_choice: framing_name(c.framing).into(),
        alternative: framing_name(other_framing(c.framing)).into(),
        change: Change::OtherFraming,
    });
    disc
}

fn other_surface_name(s: crate::optics::FocusSurface) -> &'static str {
    match s {
        crate::optics::FocusSurface::Plane => "sphere",
        crate::optics::FocusSurface::Sphere => "plane",
    }
}

fn other_framing(f: crate::optics::Framing) -> crate::optics::Framing {
    use crate::optics::Framing;
    match f {
        Framing::Physical => Framing::FocalLength,
        Framing::FocalLength => Framing::Physical,
    }
}

fn framing_name(f: crate::optics::Framing) -> &'static str {
    match f {
        crate::optics::Framing::Physical => "physical",
        crate::optics::Framing::FocalLength => "focal_length",
    }
}

fn continuous_row(
    t: &Continuous,
    p: &Profile,
    layered: &super::LayeredScene,
    lambda: f64,
    p_value: f64,
    level: f64,
) -> ParameterFit {
    ParameterFit {
        parameter: t.parameter,
        scene_value: Some(t.axis.null),
        estimate: Some(p.estimate),
        interval: Some(p.interval),
        interval_open: Some(p.open),
        scene_choice: None,
        alternative: None,
        statistic: lambda,
        p_value,
        named: p_value < level,
        sentence: continuous_sentence(t, p, layered),
    }
}

/// `p` with its estimate moved by whole periods into `[lo, hi)`, the interval with it.
fn wrapped(p: Profile, axis: &Axis) -> Profile {
    let period = axis.hi - axis.lo;
    let shift = (p.estimate - axis.lo).div_euclid(period) * period;
    Profile {
        estimate: p.estimate - shift,
        interval: [p.interval[0] - shift, p.interval[1] - shift],
        ..p
    }
}

/// Whether `v` lies in `interval` (modulo `period` when given).
fn covers(interval: [f64; 2], v: f64, period: Option<f64>) -> bool {
    match period {
        None => interval[0] <= v && v <= interval[1],
        Some(p) => {
            let shift = ((interval[0] - v) / p).ceil() * p;
            v + shift <= interval[1]
        }
    }
}

fn continuous_sentence(t: &Continuous, p: &Profile, layered: &super::LayeredScene) -> String {
    let (est, null, ci) = (p.estimate, t.axis.null, p.interval);
    match t.parameter {
        "aperture_scale" => {
            if covers(ci, 2.0, None) {
                format!("the aperture is {est:.3}× the scene's: the diameter used as the radius?")
            } else if covers(ci, 0.5, None) {
                format!("the aperture is {est:.3}× the scene's: the radius used as the diameter?")
            } else {
                format!(
                    "the aperture is {:.1} % {} than the scene's ({est:.4}×)",
                    100.0 * (est - 1.0).abs(),
                    if est > 1.0 { "larger" } else { "smaller" }
                )
            }
        }
        "focus_distance_m" => format!(
            "focus is at {est:.4} m, not {null} m ({:+.1} %)",
            100.0 * (est / null - 1.0)
        ),
        "blade_rotation_deg" => {
            let period = t.axis.hi - t.axis.lo;
            let off = (est - null + 0.5 * period).rem_euclid(period) - 0.5 * period;
            if covers(ci, null + 0.5 * period, Some(period)) {
                format!(
                    "blade rotation is {:.1}° = π/n off: Cycles' convention (rotation_deg = bladesrotation + 180°/n)?",
                    off.abs()
                )
            } else {
                format!("blade rotation is {off:+.1}° off ({est:.1}° instead of {null}°)")
            }
        }
        "squeeze" => format!("the squeeze is {est:.3}, not {null}"),
        "shutter_offset_s" => {
            let (t0, t1) = layered.exposure_s();
            let d = t1 - t0;
            if covers(ci, 0.5 * d, None) || covers(ci, -0.5 * d, None) {
                format!(
                    "the shutter is shifted by {est:+.4e} s, half the exposure: times measured from its centre instead of its opening?"
                )
            } else {
                format!(
                    "the shutter is shifted by {est:+.4e} s ({:+.0} % of the exposure)",
                    100.0 * est / d
                )
            }
        }
        _ => format!("{} is {est}, not {null}", t.parameter),
    }
}

fn discrete_sentence(parameter: &str, scene: &str, alternative: &str) -> String {
    match parameter {
        "focus_surface" => format!("focus lies on a {alternative}, not a {scene}"),
        "squeeze_axis" => {
            "the squeeze is applied along y instead of x: the axis swapped?".to_string()
        }
        "shutter_curve" => format!("the shutter curve is a {alternative}, not a {scene}"),
        "framing" => format!(
            "the sensor sits at {} ({alternative} framing), not at {} ({scene})",
            if alternative == "physical" { "v" } else { "f" },
            if scene == "physical" { "v" } else { "f" }
        ),
        _ => format!("{parameter} is {alternative}, not {scene}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_cover_values_modulo_a_period() {
        assert!(covers([1.0, 2.0], 1.5, None));
        assert!(!covers([1.0, 2.0], 2.5, None));
        assert!(covers([25.0, 35.0], -30.0, Some(60.0)));
        assert!(!covers([5.0, 10.0], -30.0, Some(60.0)));
    }
}
