//! Cycles' shutter table, and the curve and interval the exporter writes so that the table
//! realises camsim's shutter law (`papers/cycles-conventions.md`, "The shutter table").
//!
//! Blender 5.0.1 turns the shutter CurveMapping into a time law in four steps (read for
//! convention in Cycles' `scene/camera.cpp`, `util/math_cdf.{h,cpp}`,
//! `kernel/util/lookup_table.h` and Blender's curve mapping; the cell-0 rule was measured, probe
//! `table_ends`):
//! 1. a ramp of 256 values `r_j`, the curve at `j/255` (through Blender's own 257-entry table);
//! 2. 255 CDF cells `k = 0…254` of weight `|ramp(256·k/254 − 1)|` (linear in the ramp index);
//!    cell 0 reads index −1, which Cycles 5.0.1 takes as the ramp's **last** entry;
//! 3. the inverse of that piecewise-linear CDF (knots at `y = k/256`) at `u = (i + ½)/256`, 256
//!    entries in `[0, 255/256]`;
//! 4. per camera ray, uniform `u ∈ [0, 1)` looked up linearly in those 256 entries.
//!
//! So the kernel never reaches the first and last `½/256` of the table's mass. The exporter puts
//! exactly that mass on a flat shelf of [`SHELF_CELLS`] cells at each end, maps camsim's open
//! interval onto the cells in between, and sets each ramp entry to the cell mass it controls.
//! The realised law is then camsim's to second order in the cell width, apart from the kernel's
//! linear lookup between 256 entries (a piecewise-uniform law with 255 equal-mass pieces); the
//! exporter replays steps 1–4 in `f32` and reports the remaining difference ([`RealisedLaw`]).

use crate::sampling::shutter::UnitCurve;
use serde::Serialize;

/// Cycles' `SHUTTER_TABLE_SIZE` (also `RAMP_TABLE_SIZE`, the ramp's length).
const TABLE: usize = 256;
/// Cells of Cycles' shutter CDF: `util_cdf_inverted` evaluates `TABLE − 1` of them.
const CELLS: usize = TABLE - 1;
/// Blender's `CM_TABLE`: a CurveMapping is tabulated at 257 points before it is evaluated.
const CURVE_MAP_TABLE: usize = 256;
/// Cells at each end of the table that hold the mass the kernel never reads. With 4, the ramp
/// value of cell 0 (the last entry), its extrapolation `2r₀ − r₁` and the shelf agree, and the
/// step to camsim's law falls where a ramp entry weighs only 3/127 on its neighbour.
pub(crate) const SHELF_CELLS: usize = 4;
/// Table mass below the first (above the last) entry the kernel reads.
const UNREAD_MASS: f64 = 0.5 / TABLE as f64;
/// Largest accepted difference between the realised and camsim's time CDF: one table entry's
/// share, 1/255, the finest step the table can place. Above it the curve is refused.
pub(crate) const MAX_CDF_ERROR: f64 = 1.0 / CELLS as f64;
/// Fixed-point corrections of the ramp against the replayed cell weights: Blender's curve table
/// smooths the ramp and each cell reads two ramp entries, so the first guess is off at the
/// shelves' steps; each pass removes most of what is left.
const CORRECTIONS: usize = 40;
/// Points per lookup segment at which the realised CDF is compared with camsim's.
const CHECK_POINTS_PER_SEGMENT: usize = 64;

/// What the exporter writes for one shutter curve.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ShutterTable {
    /// CurveMapping points `(j/255, r_j)`, `j = 0…255`, max 1, vector handles.
    pub(crate) curve_points: Vec<[f64; 2]>,
    /// camsim's unit time `x = (t − open)/(close − open)` at Cycles' normalised time τ = 0.
    pub(crate) unit_time_at_tau0: f64,
    /// Unit time per unit of τ: Cycles' shutter is this many camsim open intervals long.
    pub(crate) unit_time_per_tau: f64,
    /// The law Cycles realises from this table, against camsim's.
    pub(crate) law: RealisedLaw,
}

/// The realised time law against camsim's, in camsim's unit time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct RealisedLaw {
    /// `sup_t |F_Cycles(t) − F_camsim(t)|`.
    pub(crate) max_cdf_error: f64,
    /// `E_Cycles[x] − E_camsim[x]`, fraction of the open interval.
    pub(crate) mean_error: f64,
    /// `Var_Cycles[x]/Var_camsim[x] − 1`.
    pub(crate) variance_relative_error: f64,
    /// Earliest and latest unit time Cycles samples.
    pub(crate) support: [f64; 2],
}

/// The compensating table for `curve`.
///
/// The kernel's linear lookup spreads each of its 255 equal-mass pieces uniformly, which adds
/// variance where the density changes across a piece (+0.15 % for a triangle). A second pass
/// draws the table's law narrower about the mean by the factor that cancels it (a change of the
/// CDF by at most `ε·max p·max|x − μ|`, a few 1e-4), so the realised mean and variance match.
pub(crate) fn compensated(curve: &dyn UnitCurve) -> ShutterTable {
    let first = table_for(curve, 1.0);
    let narrowing = (1.0 + first.law.variance_relative_error).sqrt().recip();
    table_for(curve, narrowing)
}

/// The table for `curve` drawn `narrowing` times as wide about its mean (1: as it is).
fn table_for(curve: &dyn UnitCurve, narrowing: f64) -> ShutterTable {
    let m = SHELF_CELLS as f64;
    let law_cells = CELLS as f64 - 2.0 * m;
    let unit_time = |k: f64| (k - m) / law_cells;
    let shelf = UNREAD_MASS / m;
    let mean = curve.mean();
    let law = |x: f64| curve.cdf(mean + (x - mean) / narrowing);
    let (low, high) = (law(0.0), law(1.0));
    let (slope0, slope1) = end_densities(&law);
    // The law on [0, 1] (renormalised if widened past it), continued linearly half a cell out.
    let extended_cdf = |x: f64| {
        let y = if x < 0.0 {
            low + slope0 * x
        } else if x > 1.0 {
            high + slope1 * (x - 1.0)
        } else {
            law(x)
        };
        (y - low) / (high - low)
    };
    // The mass of cell [k, k + 1] for a real k (the ramp entry j is read at cell 254(j+1)/256).
    let cell_mass = |k: f64| {
        if k < m - 0.5 || k > CELLS as f64 - m - 0.5 {
            shelf
        } else {
            (1.0 - 2.0 * UNREAD_MASS)
                * (extended_cdf(unit_time(k + 1.0)) - extended_cdf(unit_time(k)))
        }
    };
    let target: Vec<f64> = (0..CELLS).map(|k| cell_mass(k as f64)).collect();
    let mut ramp: Vec<f64> = (0..TABLE)
        .map(|j| cell_mass(ramp_cell(j)).max(0.0))
        .collect();
    for _ in 0..CORRECTIONS {
        let points = ramp_points(&ramp);
        let cells = cycles_cells(&blender_ramp(&points));
        let residual = |k: f64| {
            let i = (k as usize).min(CELLS - 2);
            let f = k - i as f64;
            let e = |i: usize| target[i] - f64::from(cells[i]);
            (1.0 - f) * e(i) + f * e(i + 1)
        };
        for (j, r) in ramp.iter_mut().enumerate() {
            *r = (*r + residual(ramp_cell(j))).max(0.0);
        }
    }
    let top = ramp.iter().copied().fold(0.0, f64::max);
    let curve_points = ramp_points(&ramp.iter().map(|r| r / top).collect::<Vec<_>>());
    let unit_time_at_tau0 = unit_time(0.0);
    let unit_time_per_tau = TABLE as f64 / law_cells;
    let law = realised_law(&curve_points, unit_time_at_tau0, unit_time_per_tau, curve);
    ShutterTable {
        curve_points,
        unit_time_at_tau0,
        unit_time_per_tau,
        law,
    }
}

/// The cell whose weight ramp entry `j` mostly sets: cell k reads the ramp at `256·k/254 − 1`.
fn ramp_cell(j: usize) -> f64 {
    (CELLS - 1) as f64 * (j + 1) as f64 / TABLE as f64
}

/// CurveMapping points `(j/255, r_j)`.
fn ramp_points(ramp: &[f64]) -> Vec<[f64; 2]> {
    ramp.iter()
        .enumerate()
        .map(|(j, &r)| [j as f64 / (TABLE - 1) as f64, r])
        .collect()
}

/// One-sided densities of a CDF at 0 and 1 (for continuing it half a cell out).
fn end_densities(cdf: &dyn Fn(f64) -> f64) -> (f64, f64) {
    let h = 1e-6;
    ((cdf(h) - cdf(0.0)) / h, (cdf(1.0) - cdf(1.0 - h)) / h)
}

/// The law Cycles realises from CurveMapping `points` when τ = 0 is unit time `x0` and one unit
/// of τ is `per_tau` unit times, against `curve`.
pub(crate) fn realised_law(
    points: &[[f64; 2]],
    x0: f64,
    per_tau: f64,
    curve: &dyn UnitCurve,
) -> RealisedLaw {
    let table = cycles_table(&blender_ramp(points));
    let nodes: Vec<f64> = table.iter().map(|&y| x0 + f64::from(y) * per_tau).collect();
    compare(&nodes, curve)
}

/// Step 1: Blender's CurveMapping (piecewise linear, vector handles) tabulated at `t/256`, then
/// evaluated at `j/255` (`BKE_curvemap_evaluateF`), in `f32`.
fn blender_ramp(points: &[[f64; 2]]) -> Vec<f32> {
    let table: Vec<f32> = (0..=CURVE_MAP_TABLE)
        .map(|t| polyline(points, t as f64 / CURVE_MAP_TABLE as f64) as f32)
        .collect();
    (0..TABLE)
        .map(|j| {
            let fi = (j as f32 / (TABLE - 1) as f32) * CURVE_MAP_TABLE as f32;
            let i = fi as usize;
            if i >= CURVE_MAP_TABLE {
                return table[CURVE_MAP_TABLE];
            }
            let f = fi - i as f32;
            (1.0 - f) * table[i] + f * table[i + 1]
        })
        .collect()
}

fn polyline(points: &[[f64; 2]], x: f64) -> f64 {
    let i = points
        .partition_point(|p| p[0] <= x)
        .clamp(1, points.len() - 1);
    let ([x0, y0], [x1, y1]) = (points[i - 1], points[i]);
    if x1 <= x0 {
        return y1;
    }
    y0 + (y1 - y0) * ((x - x0) / (x1 - x0)).clamp(0.0, 1.0)
}

/// Step 2: the weights of Cycles' 255 CDF cells, `|ramp(256·k/254 − 1)|`, in `f32`.
fn cycles_cells(ramp: &[f32]) -> Vec<f32> {
    let n = ramp.len() as f32;
    let last = ramp[ramp.len() - 1];
    let eval = |x: f32| {
        let xi = x.clamp(0.0, 1.0) * n - 1.0;
        if xi <= -1.0 {
            // Cell 0: `(int)(0·n − 1)` is −1; Cycles 5.0.1 reads the last entry there.
            return last;
        }
        // `(int)` truncates toward zero: in (−1, 0) Cycles extrapolates from entries 0 and 1.
        let i = (xi.max(0.0) as usize).min(ramp.len() - 1);
        if i + 1 < ramp.len() {
            ramp[i] + (xi - i as f32) * (ramp[i + 1] - ramp[i])
        } else {
            last
        }
    };
    (0..CELLS)
        .map(|k| eval(k as f32 / (CELLS - 1) as f32).abs())
        .collect()
}

/// Steps 2–3: Cycles' 256-entry inverse-CDF table from the ramp, in `f32`.
fn cycles_table(ramp: &[f32]) -> Vec<f32> {
    let mut cdf = vec![0.0f32; CELLS + 1];
    for (k, w) in cycles_cells(ramp).into_iter().enumerate() {
        cdf[k + 1] = cdf[k] + w;
    }
    let total = cdf[CELLS];
    for c in &mut cdf {
        *c /= total;
    }
    (0..TABLE)
        .map(|i| {
            let u = (i as f32 + 0.5) / TABLE as f32;
            let index = cdf.partition_point(|&c| c <= u) - 1;
            if index < CELLS {
                let t = (u - cdf[index]) / (cdf[index + 1] - cdf[index]);
                (index as f32 + t) / TABLE as f32
            } else {
                1.0
            }
        })
        .collect()
}

/// Step 4 against camsim: the kernel's linear lookup makes the realised law uniform on each of
/// the 255 segments `[nodes[i], nodes[i+1]]`, each of mass 1/255.
fn compare(nodes: &[f64], curve: &dyn UnitCurve) -> RealisedLaw {
    let segments = (nodes.len() - 1) as f64;
    let mut worst: f64 = 0.0;
    let (mut mean, mut second) = (0.0, 0.0);
    for (i, w) in nodes.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        mean += (a + b) / 2.0 / segments;
        second += (a * a + a * b + b * b) / 3.0 / segments;
        for s in 0..=CHECK_POINTS_PER_SEGMENT {
            let f = s as f64 / CHECK_POINTS_PER_SEGMENT as f64;
            let u = (i as f64 + f) / segments;
            worst = worst.max((curve.cdf(a + f * (b - a)) - u).abs());
        }
    }
    let variance = second - mean * mean;
    RealisedLaw {
        max_cdf_error: worst,
        mean_error: mean - curve.mean(),
        variance_relative_error: variance / curve.variance() - 1.0,
        support: [nodes[0], nodes[nodes.len() - 1]],
    }
}

#[cfg(test)]
#[path = "cycles_shutter_tests.rs"]
mod tests;
