//! `psf-footprint`: the renderer's camera samples (`film_sample`) against the stored exact
//! footprint of a small disk source through the double-Gauss lens, on and off the axis at three
//! defocus depths (`validation/lenses/psf_footprint.json`, `examples/lens_psf.rs`;
//! `papers/real-lens-systems.md` §12).
//!
//! Per film cell `C` the renderer's estimator is `X = w·[ray meets the disk]` at a film point
//! uniform in `C` and a lens sample uniform in `[0,1)²`, whose mean is exactly `Φ(C)/|C|`.
//! `X ≤ b = A/(Δz²E_axis)` (the largest bounds rectangle over the cell's film radii), so
//! `X/b ∈ [0, 1]` and the empirical Bernstein bound of the relative-illumination judge applies,
//! the excess reduced by the stored quadrature bound; Šidák over every cell of every case.
//! Near-threshold power twin: the renderer with its film moved by [`TWIN_SHIFT_MM`] (the bounds
//! and film points of a film placed that far from the focus).

use super::lens::{
    GROUP, bernstein_half_width, bernstein_p_value, family_p, mean_and_variance, weight_bound,
};
use super::{CheckKind, Outcome, Planned, case_seed, sidak};
use crate::lens_study::psf::{Case, Study};
use camsim::optics::lens_system::{BoundsResolution, ExitPupilBounds, LensSystem, film_sample};
use camsim::sampling::rng::keyed_rng;
use glam::DVec2;
use rand::RngExt;
use std::path::{Path, PathBuf};

/// The stored exact footprints (`examples/lens_psf.rs`).
pub const FOOTPRINTS: &str = "validation/lenses/psf_footprint.json";
/// Renderer samples per film cell.
const SAMPLES: u32 = 2_000;
/// The film radius the bounds cover, mm (36 × 24 mm half-diagonal, as in the scenes).
const FILM_RADIUS_MAX_MM: f64 = 21.63;
/// The twin's film displacement, mm: statistic 0.33 at 0, 0.55 at 0.03 mm, 0.79 at 0.05 mm (seed
/// 7), 1.02 at 0.08 mm and 1.32 at 0.1 mm (seed 0).
pub const TWIN_SHIFT_MM: f64 = 0.1;

/// Plan the footprint check and its twin.
pub fn plan(plans: &mut Vec<Planned>, base_seed: u64, root: &Path) {
    let seed = case_seed(base_seed, GROUP, "psf-footprint");
    let root: PathBuf = root.to_path_buf();
    plans.push(Planned::several(
        GROUP,
        vec![
            (
                "psf-footprint: renderer vs exact per film cell, on/off axis at 3 depths".into(),
                CheckKind::GoodnessOfFit,
            ),
            (
                format!(
                    "psf-footprint: film moved by {TWIN_SHIFT_MM} mm (power twin, near threshold)"
                ),
                CheckKind::PowerTwin,
            ),
        ],
        move |alpha1| outcomes(&root, seed, alpha1).unwrap_or_else(|e| vec![Outcome::Error(e); 2]),
    ));
}

fn load(root: &Path) -> Result<Study, String> {
    let path = root.join(FOOTPRINTS);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn outcomes(root: &Path, seed: u64, alpha1: f64) -> Result<Vec<Outcome>, String> {
    let study = load(root)?;
    let lens = super::lens::load_lens(root, &study.lens)?;
    let bounds_at = |film_z| {
        ExitPupilBounds::new(
            &lens,
            film_z,
            FILM_RADIUS_MAX_MM,
            BoundsResolution::default(),
        )
    };
    let judge = |bounds: &ExitPupilBounds| footprint_outcome(&lens, bounds, &study, seed, alpha1);
    Ok(vec![
        judge(&bounds_at(study.film_z_mm)),
        judge(&bounds_at(study.film_z_mm + TWIN_SHIFT_MM)),
    ])
}

/// The renderer's `X/b` over one cell: mean, variance, `b`.
fn cell_estimate(
    lens: &LensSystem,
    bounds: &ExitPupilBounds,
    e_axis: f64,
    case: &Case,
    (min, cell): (DVec2, f64),
    (seed, key): (u64, [u64; 2]),
) -> (f64, f64, f64) {
    let centre = min + DVec2::splat(0.5 * cell);
    let reach = 0.5 * std::f64::consts::SQRT_2 * cell;
    let b = [(centre.length() - reach).max(0.0), centre.length() + reach]
        .iter()
        .filter_map(|&r| weight_bound(lens, bounds, e_axis, r))
        .fold(f64::MIN_POSITIVE, f64::max);
    let source = case.source();
    let mut rng = keyed_rng(seed, &key);
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..SAMPLES {
        let film = min + cell * DVec2::new(rng.random(), rng.random());
        let u = DVec2::new(rng.random(), rng.random());
        if let (Some(ray), w) = film_sample(lens, bounds, e_axis, film, u)
            && source.is_hit_by(&ray)
        {
            s += w / b;
            s2 += (w / b) * (w / b);
        }
    }
    let (m, v) = mean_and_variance(s, s2, f64::from(SAMPLES));
    (m, v, b)
}

/// Every cell of every case judged; the family p-value over all of them.
fn footprint_outcome(
    lens: &LensSystem,
    bounds: &ExitPupilBounds,
    study: &Study,
    seed: u64,
    alpha1: f64,
) -> Outcome {
    // The design film's on-axis irradiance normalises every weight (the renderer's convention).
    let e_axis = lens.axial_irradiance_sr(study.film_z_mm);
    let cell = study.cell_mm;
    let m: usize = study.cases.iter().map(|c| c.flux_mm2.len()).sum();
    let eta = sidak(alpha1, m);
    let n = f64::from(SAMPLES);
    let (mut p_min, mut worst, mut at) = (1.0f64, 0.0f64, String::new());
    for (k, case) in study.cases.iter().enumerate() {
        let [nx, ny] = case.cells;
        for j in 0..ny {
            for i in 0..nx {
                let min = case.cell_min_mm(i, j, cell);
                let key = [k as u64, (j * nx + i) as u64];
                let (mean, v, b) =
                    cell_estimate(lens, bounds, e_axis, case, (min, cell), (seed, key));
                let area = cell * cell;
                let exact = case.flux_mm2[j * nx + i] / (area * b);
                let excess = (mean - exact).abs() - case.bound_mm2[j * nx + i] / (area * b);
                p_min = p_min.min(bernstein_p_value(excess, v, n));
                let ratio = excess / bernstein_half_width(v, n, eta);
                if ratio > worst {
                    worst = ratio;
                    at = format!(
                        "depth {:.0} mm, field {:.0}°, cell ({i}, {j})",
                        case.depth_mm, case.field_deg
                    );
                }
            }
        }
    }
    Outcome::PValue {
        statistic: worst,
        p_value: family_p(p_min, m),
        detail: format!(
            "worst |mean weight − exact| / empirical-Bernstein half-width {worst:.3} at {at} \
             over {m} film cells × {SAMPLES} samples (> 1 rejects)"
        ),
    }
}
