//! Lens group: real lens systems and lens-barrel rims against exact references
//! (`papers/real-lens-systems.md` §4, §8; `papers/vignetting.md` §5). Reads `data/lenses/`,
//! the stored exact curves ([`CURVES`]) and the cat's-eye scene ([`RIM_SCENE`]) under the data
//! root.
//!
//! - `relative-illumination/LENS`: the renderer's camera-sample weight (`film_sample`) averaged at
//!   every stored film radius, against the stored exact `E(p)/E_axis`. Judge: Maurer & Pontil's
//!   empirical Bernstein bound (valid at every sample count for weights in `[0, b]`), Šidák over
//!   the film points. Power twin (double-Gauss): the same bounds scaled by 0.95.
//! - `exit-pupil-bounds/LENS`: rays sampled over the whole rear element that pass but fall
//!   outside the bounds; an exact law (correct bounds give 0). Power twin: bounds × 0.95.
//! - `vignetting-rims`: the renderer's lens samples against a brute-force thin-lens trace through
//!   the rims (must agree on every sample), their transmitted fraction and centroid against the
//!   exact cat's-eye moments (Hoeffding, Šidák), and the mirrored-rims twin (lentil #190) at the
//!   film point where it sits 1.25 thresholds from the truth.
//! - `thin-lens-limit`: the stopped singlet's CoC against the thin lens's (`thin_limit`).

use super::{CheckKind, Outcome, Planned, case_seed, sidak};
use crate::lens_study::illumination::{Curve, Curves};
use crate::lens_study::thin_limit::ThinLimit;
use camsim::camera::Camera;
use camsim::optics::lens_system::{BoundsResolution, ExitPupilBounds, LensSystem, film_sample};
use camsim::optics::vignetting::{Disk, RegionMoments, intersection_moments};
use camsim::sampling::rng::keyed_rng;
use camsim::scene::{Scene, SceneFile};
use glam::{DVec2, DVec3};
use rand::RngExt;
use std::path::{Path, PathBuf};

pub(super) const GROUP: &str = "lens";
/// The stored exact relative-illumination curves (this crate's `examples/lens_illumination.rs`).
pub const CURVES: &str = "validation/lenses/relative_illumination.json";
/// The scene whose rims the vignetting checks trace.
pub const RIM_SCENE: &str = "data/scenes/vignetting_cats_eye.json";
/// The prescriptions, whether the 5 %-shrunk-bounds twin runs on the illumination judge (the
/// double-Gauss, where it sits near the threshold) and on the clipping count (not the
/// wide-angle: only 0.9 % of its whole-rear-element samples pass, about 1 900, and the twin
/// clips 1 of them, so no power is claimed there).
const LENSES: [(&str, bool, bool); 4] = [
    ("dgauss.50mm.dat", true, true),
    ("wide.22mm.dat", false, false),
    ("telephoto.250mm.dat", false, true),
    ("fisheye.10mm.dat", false, true),
];
/// Renderer samples per film point of the illumination judge.
const RI_SAMPLES: u32 = 40_000;
/// Whole-rear-element samples per film point of the bounds check.
const BOUNDS_SAMPLES: u32 = 30_000;
/// Film points of the bounds check, as (fraction of the maximum radius, polar angle in rad).
const BOUNDS_POINTS: [(f64, f64); 7] = [
    (0.0, 0.0),
    (0.13, 0.3),
    (0.31, 1.9),
    (0.52, 2.6),
    (0.74, 4.0),
    (0.9, -1.0),
    (0.99, 2.2),
];
/// Lens samples per film point of the rim checks.
const RIM_SAMPLES: u32 = 100_000;
/// Film points (pixels) of the rim checks: the two opposite corners first (a sign error in the
/// rims' projection shows there), the centre, along the middle row, off-axis.
const RIM_FIELDS: [[f64; 2]; 8] = [
    [0.5, 0.5],
    [35.5, 23.5],
    [18.0, 12.0],
    [24.0, 12.0],
    [30.0, 12.0],
    [35.5, 12.0],
    [12.0, 20.0],
    [6.0, 3.0],
];
/// Where the mirrored-rims twin is placed: its centroid `x` this many thresholds from the truth.
const TWIN_OFFSET: f64 = 1.25;
/// The thin-lens limit's tolerance on the paraxial residual and on `K`'s constancy.
const THIN_RESIDUAL_TOLERANCE: f64 = 1e-3;
const THIN_K_TOLERANCE: f64 = 0.05;

/// Plan the lens group.
pub fn plan(plans: &mut Vec<Planned>, base_seed: u64, root: &Path) {
    super::lens_psf::plan(plans, base_seed, root);
    for (name, twin, bounds_twin) in LENSES {
        let mut checks = vec![
            (
                format!("relative-illumination/{name}: renderer vs exact curve"),
                CheckKind::GoodnessOfFit,
            ),
            (
                format!("exit-pupil-bounds/{name}: none clipped vs whole rear element"),
                CheckKind::Exact,
            ),
        ];
        if bounds_twin {
            checks.push((
                format!("exit-pupil-bounds/{name}: bounds x0.95 (power twin)"),
                CheckKind::PowerTwin,
            ));
        }
        if twin {
            checks.push((
                format!("relative-illumination/{name}: bounds x0.95 (power twin, near threshold)"),
                CheckKind::PowerTwin,
            ));
        }
        let seed = case_seed(base_seed, GROUP, name);
        let root = root.to_path_buf();
        let count = checks.len();
        plans.push(Planned::several(GROUP, checks, move |alpha1| {
            lens_outcomes(&root, name, [bounds_twin, twin], seed, alpha1)
                .unwrap_or_else(|e| vec![Outcome::Error(e); count])
        }));
    }
    let seed = case_seed(base_seed, GROUP, "vignetting-rims");
    let root: PathBuf = root.to_path_buf();
    plans.push(Planned::several(
        GROUP,
        vec![
            (
                "vignetting-rims: renderer vs brute-force trace, every sample".into(),
                CheckKind::Exact,
            ),
            (
                "vignetting-rims: fraction and centroid vs exact cat's eye".into(),
                CheckKind::GoodnessOfFit,
            ),
            (
                "vignetting-rims: mirrored rims, lentil #190 (power twin, near threshold)".into(),
                CheckKind::PowerTwin,
            ),
        ],
        move |alpha1| {
            rim_outcomes(&root, seed, alpha1).unwrap_or_else(|e| vec![Outcome::Error(e); 3])
        },
    ));
    plans.push(Planned::several(
        GROUP,
        vec![
            (
                "thin-lens-limit: paraxial residual of the stopped singlet".into(),
                CheckKind::Exact,
            ),
            (
                "thin-lens-limit: difference is K/N^2 (spherical aberration)".into(),
                CheckKind::Exact,
            ),
            (
                "thin-lens-limit: thin lensmaker's focal length (power twin)".into(),
                CheckKind::PowerTwin,
            ),
        ],
        |_| thin_limit_outcomes(),
    ));
}

pub(super) fn load_lens(root: &Path, name: &str) -> Result<LensSystem, String> {
    LensSystem::from_file(&root.join("data/lenses").join(name)).map_err(|e| e.to_string())
}

fn load_curve(root: &Path, name: &str) -> Result<Curve, String> {
    let path = root.join(CURVES);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let curves: Curves =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    curves
        .curves
        .into_iter()
        .find(|c| c.lens == name)
        .ok_or_else(|| format!("{} has no curve for {name}", path.display()))
}

/// Maurer & Pontil (2009), Thm 4, on both tails: for i.i.d. `X ∈ [0, 1]` with unbiased sample
/// variance `v` over `n`, `P(|X̄ − μ| ≥ √(2vt/n) + 7t/(3(n − 1))) ≤ 4e^{−t}`.
pub(super) fn bernstein_half_width(v: f64, n: f64, eta: f64) -> f64 {
    let t = (4.0 / eta).ln();
    (2.0 * v * t / n).sqrt() + 7.0 * t / (3.0 * (n - 1.0))
}

/// The two-sided p-value of [`bernstein_half_width`] for an observed `excess`: `4e^{−t}` at the
/// `t` whose half-width is `excess` (a quadratic in `√t`).
pub(super) fn bernstein_p_value(excess: f64, v: f64, n: f64) -> f64 {
    if excess.is_nan() {
        return 0.0;
    }
    if excess <= 0.0 {
        return 1.0;
    }
    let (a, c) = ((2.0 * v / n).sqrt(), 7.0 / (3.0 * (n - 1.0)));
    let s = (-a + (a * a + 4.0 * c * excess).sqrt()) / (2.0 * c);
    (4.0 * (-s * s).exp()).min(1.0)
}

/// Šidák's family p-value of the smallest of `m` p-values.
pub(super) fn family_p(p_min: f64, m: usize) -> f64 {
    -(m as f64 * (-p_min).ln_1p()).exp_m1()
}

/// One film point's weights, scaled to `[0, 1]` by their bound `b`: mean, variance, `b`.
fn scaled_weights(
    lens: &LensSystem,
    bounds: &ExitPupilBounds,
    e_axis: f64,
    film: DVec2,
    seed: u64,
) -> (f64, f64, f64) {
    let b =
        weight_bound(lens, bounds, e_axis, film.length()).map_or(1.0, |b| b.max(f64::MIN_POSITIVE));
    let mut rng = keyed_rng(seed, &[film.x.to_bits(), film.y.to_bits()]);
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..RI_SAMPLES {
        let (_, w) = film_sample(
            lens,
            bounds,
            e_axis,
            film,
            DVec2::new(rng.random(), rng.random()),
        );
        s += w / b;
        s2 += (w / b) * (w / b);
    }
    let (m, v) = mean_and_variance(s, s2, f64::from(RI_SAMPLES));
    (m, v, b)
}

/// The bound on a film sample's weight at film radius `r_mm`: `w = A·cos⁴θ/(Δz²·E_axis) ≤
/// A/(Δz²·E_axis)`, `A` the exit-pupil rectangle's area there (`None`: no ray passes).
pub(super) fn weight_bound(
    lens: &LensSystem,
    bounds: &ExitPupilBounds,
    e_axis: f64,
    r_mm: f64,
) -> Option<f64> {
    let dz = bounds.film_z_mm() - lens.rear_vertex_z_mm();
    bounds.rect(r_mm).map(|r| {
        let d = r.max - r.min;
        d.x * d.y / (dz * dz * e_axis)
    })
}

/// Mean and unbiased variance of `n` values from their sum and sum of squares (the variance
/// clamped at 0: rounding can make it slightly negative, and a NaN would pass every test).
pub(super) fn mean_and_variance(sum: f64, sum2: f64, n: f64) -> (f64, f64) {
    let m = sum / n;
    (m, ((sum2 - n * m * m) / (n - 1.0)).max(0.0))
}

/// The illumination judge over a curve's film points: family p-value, worst excess in units of
/// the per-point half-width at `α₁`, and where.
fn illumination_outcome(
    lens: &LensSystem,
    bounds: &ExitPupilBounds,
    curve: &Curve,
    seed: u64,
    alpha1: f64,
) -> Outcome {
    let e_axis = lens.axial_irradiance_sr(curve.film_z_mm);
    let m = curve.points.len();
    let eta = sidak(alpha1, m);
    let n = f64::from(RI_SAMPLES);
    let (mut p_min, mut worst, mut at) = (1.0f64, 0.0f64, 0.0);
    for (k, point) in curve.points.iter().enumerate() {
        // Rotated off the +x axis: the bounds' rotation is part of what is judged.
        let phi = 0.9 * k as f64;
        let film = point.film_radius_mm * DVec2::new(phi.cos(), phi.sin());
        let (mean, v, b) = scaled_weights(lens, bounds, e_axis, film, seed);
        let excess =
            (mean - point.relative_illumination / b).abs() - point.quadrature_difference / b;
        p_min = p_min.min(bernstein_p_value(excess, v, n));
        let ratio = excess / bernstein_half_width(v, n, eta);
        if ratio > worst {
            (worst, at) = (ratio, point.film_radius_mm);
        }
    }
    Outcome::PValue {
        statistic: worst,
        p_value: family_p(p_min, m),
        detail: format!(
            "worst |mean weight − exact| / empirical-Bernstein half-width {worst:.3} at r = \
             {at:.2} mm over {m} film points × {RI_SAMPLES} samples (> 1 rejects)"
        ),
    }
}

/// Passing rays sampled over the whole rear element that fall outside `bounds`, summed over
/// [`BOUNDS_POINTS`]: (passing, outside) per bounds.
fn clipped_counts(
    lens: &LensSystem,
    bounds: [&ExitPupilBounds; 2],
    r_max: f64,
    seed: u64,
) -> (u32, [u32; 2]) {
    let film_z = bounds[0].film_z_mm();
    let r = lens.rear_search_radius_mm(film_z, r_max);
    let (mut passing, mut outside) = (0, [0, 0]);
    for (t, phi) in BOUNDS_POINTS {
        let p = t * r_max * DVec2::new(phi.cos(), phi.sin());
        let film = DVec3::new(p.x, p.y, film_z);
        let mut rng = keyed_rng(seed, &[p.x.to_bits(), p.y.to_bits(), 1]);
        for _ in 0..BOUNDS_SAMPLES {
            let x = DVec2::splat(-r) + 2.0 * r * DVec2::new(rng.random(), rng.random());
            if lens.ray_from_film(film, x).is_some() {
                passing += 1;
                for (o, b) in outside.iter_mut().zip(bounds) {
                    *o += u32::from(!b.contains(p, x));
                }
            }
        }
    }
    (passing, outside)
}

fn lens_outcomes(
    root: &Path,
    name: &str,
    [bounds_twin, twin]: [bool; 2],
    seed: u64,
    alpha1: f64,
) -> Result<Vec<Outcome>, String> {
    let lens = load_lens(root, name)?;
    let curve = load_curve(root, name)?;
    let r_max = curve.film_radius_max_mm;
    let bounds = ExitPupilBounds::new(&lens, curve.film_z_mm, r_max, BoundsResolution::default());
    let shrunk = bounds.scaled(0.95);
    let (passing, [outside, outside_twin]) = clipped_counts(&lens, [&bounds, &shrunk], r_max, seed);
    let points = BOUNDS_POINTS.len() as u32 * BOUNDS_SAMPLES;
    let mut out = vec![
        illumination_outcome(&lens, &bounds, &curve, seed, alpha1),
        Outcome::Measured {
            error: f64::from(outside),
            tolerance: 0.0,
            detail: format!(
                "{outside} of {passing} passing rays ({points} sampled over the rear element at 7 \
                 film points) outside the bounds; 0 bounds the clipped fraction below \
                 ln(1/α)/{passing} at confidence 1 − α"
            ),
        },
    ];
    if bounds_twin {
        out.push(Outcome::Measured {
            error: f64::from(outside_twin),
            tolerance: 0.0,
            detail: format!("{outside_twin} of {passing} passing rays outside the shrunk bounds"),
        });
    }
    if twin {
        out.push(illumination_outcome(&lens, &shrunk, &curve, seed, alpha1));
    }
    Ok(out)
}

/// The cat's-eye scene, and its rims `(radius_m, axial_m)` read from the file itself (not
/// through the vignetting model).
fn rim_scene(root: &Path) -> Result<(Scene, Vec<(f64, f64)>), String> {
    let path = root.join(RIM_SCENE);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let scene = SceneFile::from_json_str(&text)
        .and_then(|f| f.validate())
        .map_err(|e| e.to_string())?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let rims = value["camera"]["vignetting"]["rims"]
        .as_array()
        .ok_or_else(|| format!("{}: no camera.vignetting.rims", path.display()))?
        .iter()
        .map(|r| {
            let mm = |k: &str| r[k].as_f64().map(|v| v * 1e-3);
            mm("radius_mm").zip(mm("axial_mm"))
        })
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| format!("{}: a rim without radius_mm and axial_mm", path.display()))?;
    Ok((scene, rims))
}

/// Brute force: the straight ray from lens point `l` towards focus point `p` on the object side,
/// refracted by the ideal thin lens (slope + `l/f`) on the image side, inside every rim's radius
/// at its plane.
fn traced_through(rims: &[(f64, f64)], f_m: f64, p: DVec3, l: DVec2) -> bool {
    let object = (p.truncate() - l) / p.z;
    let image = object + l / f_m;
    rims.iter().all(|&(radius, z)| {
        let slope = if z >= 0.0 { object } else { image };
        (l + slope * z).length() <= radius
    })
}

/// The exact moments of the cat's eye at `film`, optionally with every rim disk point-mirrored.
fn cats_eye(cam: &Camera, film: DVec2, mirrored: bool) -> Option<[f64; 3]> {
    let v = cam.desc().vignetting_model.as_ref()?;
    let sign = if mirrored { -1.0 } else { 1.0 };
    let disks: Vec<Disk> = v
        .effective_aperture(cam.focus_point_camera(film))
        .into_iter()
        .map(|d| Disk {
            centre_m: sign * d.centre_m,
            ..d
        })
        .collect();
    let m: RegionMoments = intersection_moments(&disks);
    let r = cam.lens().aperture_radius_m();
    let a = std::f64::consts::PI * r * r;
    Some([
        m.area_m2 / a,
        m.first_moment_m3.x / (a * r),
        m.first_moment_m3.y / (a * r),
    ])
}

/// The renderer's samples at `film`: means of `1[pass]`, `x/R·1[pass]`, `y/R·1[pass]`, and the
/// samples on which renderer and brute force disagree.
fn rim_means(cam: &Camera, rims: &[(f64, f64)], film: DVec2, seed: u64) -> ([f64; 3], u32) {
    let (r, f) = (cam.lens().aperture_radius_m(), cam.lens().focal_length_m());
    let p = cam.focus_point_camera(film);
    let mut rng = keyed_rng(seed, &[film.x.to_bits(), film.y.to_bits()]);
    let (mut sum, mut disagree) = ([0.0; 3], 0);
    for _ in 0..RIM_SAMPLES {
        let u = DVec2::new(rng.random(), rng.random());
        let pass = cam.generate_ray_f64(film, u, 0.0).weight > 0.0;
        let l = cam.lens_point_m(u);
        disagree += u32::from(pass != traced_through(rims, f, p, l));
        if pass {
            sum[0] += 1.0;
            sum[1] += l.x / r;
            sum[2] += l.y / r;
        }
    }
    (sum.map(|s| s / f64::from(RIM_SAMPLES)), disagree)
}

/// Hoeffding's two-sided p-values of the three means (ranges 1, 2, 2) against `want`.
fn hoeffding_p(got: [f64; 3], want: [f64; 3]) -> f64 {
    let n = f64::from(RIM_SAMPLES);
    (0..3)
        .map(|i| {
            let range = if i == 0 { 1.0 } else { 2.0 };
            let d = (got[i] - want[i]).abs() / range;
            (2.0 * (-2.0 * n * d * d).exp()).min(1.0)
        })
        .fold(1.0, f64::min)
}

/// Hoeffding's threshold on a centroid mean (range 2) at level `eta`.
fn hoeffding_threshold(eta: f64) -> f64 {
    2.0 * ((2.0 / eta).ln() / (2.0 * f64::from(RIM_SAMPLES))).sqrt()
}

fn rim_outcomes(root: &Path, seed: u64, alpha1: f64) -> Result<Vec<Outcome>, String> {
    let (scene, rims) = rim_scene(root)?;
    let cam = Camera::new(&scene.camera);
    let exact = |f: DVec2, m| cats_eye(&cam, f, m).ok_or("the scene has no vignetting model");
    let (mut disagree, mut p_min) = (0, 1.0f64);
    for film in RIM_FIELDS.map(DVec2::from) {
        let (got, d) = rim_means(&cam, &rims, film, seed);
        disagree += d;
        p_min = p_min.min(hoeffding_p(got, exact(film, false)?));
    }
    let tests = 3 * RIM_FIELDS.len();
    // The twin's point: the first on the middle row where the mirrored centroid's x sits
    // TWIN_OFFSET thresholds (its own family of 3 means at α₁) from the truth.
    let t = hoeffding_threshold(sidak(alpha1, 3));
    let mut near = None;
    for k in 0..3600 {
        let f = DVec2::new(18.0 + 0.005 * f64::from(k), 12.0);
        if (exact(f, false)?[1] - exact(f, true)?[1]).abs() > TWIN_OFFSET * t {
            near = Some(f);
            break;
        }
    }
    let near = near.ok_or("no film point where the mirrored rims differ enough")?;
    let (got, _) = rim_means(&cam, &rims, near, seed ^ 1);
    let twin_p = family_p(hoeffding_p(got, exact(near, true)?), 3);
    let samples = RIM_SAMPLES * RIM_FIELDS.len() as u32;
    Ok(vec![
        Outcome::Measured {
            error: f64::from(disagree),
            tolerance: 0.0,
            detail: format!("{disagree} of {samples} lens samples disagree with the trace"),
        },
        Outcome::PValue {
            statistic: p_min,
            p_value: family_p(p_min, tests),
            detail: format!(
                "smallest Hoeffding p {p_min:.3e} over {tests} means ({} film points × fraction, \
                 centroid x, y; {RIM_SAMPLES} samples each)",
                RIM_FIELDS.len()
            ),
        },
        Outcome::PValue {
            statistic: (got[1] - exact(near, true)?[1]).abs() / t,
            p_value: twin_p,
            detail: format!(
                "at film ({:.3}, {:.0}) px, mirrored centroid {TWIN_OFFSET} thresholds off; \
                 statistic: |x̄ − mirrored| / threshold",
                near.x, near.y
            ),
        },
    ])
}

fn thin_limit_outcomes() -> Vec<Outcome> {
    let (Some(study), Some(twin)) = (
        ThinLimit::measure(ThinLimit::singlet_efl_mm()),
        ThinLimit::measure(100.0),
    ) else {
        return vec![Outcome::Error("a thin-limit ray was blocked".into()); 3];
    };
    let k = study.k();
    let k_spread = k
        .iter()
        .map(|&v| (v / k[2] - 1.0).abs())
        .fold(0.0, f64::max);
    vec![
        Outcome::Measured {
            error: study.paraxial_residual().abs(),
            tolerance: THIN_RESIDUAL_TOLERANCE,
            detail: format!(
                "(4e(f/32) − e(f/16))/3 of the relative CoC differences {:.4?} (f/8, f/16, f/32)",
                study.relative_difference
            ),
        },
        Outcome::Measured {
            error: k_spread,
            tolerance: THIN_K_TOLERANCE,
            detail: format!("K = e·N² = {k:.3?}: largest relative spread"),
        },
        Outcome::Measured {
            error: twin.paraxial_residual().abs(),
            tolerance: THIN_RESIDUAL_TOLERANCE,
            detail: "residual with f = R/(2(n − 1)) = 100 mm (thickness ignored); must exceed"
                .into(),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bernstein_p_value_inverts_its_half_width() {
        for (v, n, eta) in [(0.05, 4e4, 1e-7), (0.2, 1e3, 1e-3), (0.0, 1e5, 1e-9)] {
            let h = bernstein_half_width(v, n, eta);
            assert!(
                (bernstein_p_value(h, v, n) / eta - 1.0).abs() < 1e-9,
                "{v} {n} {eta}"
            );
        }
        assert_eq!(bernstein_p_value(-1.0, 0.1, 100.0), 1.0);
        assert!((family_p(1e-9, 10) - 1e-8).abs() < 1e-15);
    }

    /// The whole group on the checkout, at the suite's usual per-check level: every check passes.
    #[test]
    fn the_lens_group_passes_with_its_twins_caught() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let mut plans = Vec::new();
        plan(&mut plans, 0, &root);
        // The level of the whole suite's split (planning runs nothing).
        let alpha1 = super::super::per_check_alpha(
            &super::super::plan(&super::super::ValidateOptions::default()),
            1e-4,
        );
        eprintln!("α₁ = {alpha1:.3e}");
        for p in plans {
            let outcomes = (p.run)(alpha1);
            for ((name, kind), o) in p.checks.into_iter().zip(outcomes) {
                let r = super::super::CheckResult::judge(GROUP, name, kind, o, alpha1);
                eprintln!(
                    "{} [{}] {:.4e} p={:?}: {}",
                    r.name,
                    r.verdict(),
                    r.statistic,
                    r.p_value,
                    r.detail
                );
                assert!(r.passed, "{r:?}");
            }
        }
    }
}
