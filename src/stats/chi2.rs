//! Pearson χ² goodness-of-fit test of 2D samples against the uniform density on a planar shape.
//!
//! Modelled on Mitsuba 3's `chi2.py` (`ChiSquareTest`), with exact expected counts:
//! 1. an odd `res × res` histogram over the shape's bounds (odd, so cell edges avoid the symmetry
//!    axes where sharp boundaries sit);
//! 2. expected count of cell `c`: `E_c = N·|shape ∩ c| / |shape|`, the *exact* integral of the
//!    uniform pdf (`UniformRegion::area_in_rect`, e.g. an aperture shape's: Sutherland–Hodgman clipping + shoelace for
//!    polygons, the closed form of `∫ sqrt(r² − x²)` for disks);
//! 3. cells sorted by `E_c` ascending; consecutive cells with `E_c < 5` are pooled until the pool
//!    reaches 5 (a residual pool is merged into the next term);
//! 4. `X² = Σ (O − E)²/E` over the terms, `dof = terms − 1`, `p = P(χ²_dof ≥ X²)` (statrs);
//! 5. a hard failure, whatever the p-value, on any sample outside the shape, non-finite, or in a
//!    cell whose expected count is 0;
//! 6. the per-test level is the Šidák-corrected `α` over `test_count` tests.
//!
//! On failure the observed and expected tables (CSV) and a heat map (PNG: observed | expected |
//! z-score `(O−E)/sqrt(E)`) are written to `dump_dir/<label>/`. Derivation:
//! `papers/chi2-harness.md`.

pub use super::region::UniformRegion;
use super::sidak::{SidakError, sidak_per_test_alpha};
use crate::geometry::Rect;
use crate::io::png_io::heat_rgb8;
use crate::io::{IoError, PngColor, write_bytes_atomic, write_png8};
use glam::DVec2;
use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::path::{Path, PathBuf};

/// Settings of one χ² test.
#[derive(Debug, Clone, PartialEq)]
pub struct Chi2Config {
    /// Histogram cells per axis. Odd, in [3, 1001]. Default 31.
    pub resolution: usize,
    /// Family-wise significance level, in (0, 1). Default 1e-4.
    pub alpha: f64,
    /// Number of tests in the family, for the Šidák correction (≥ 1). Default 1.
    pub test_count: usize,
    /// Minimum expected count of a (pooled) cell, > 0. Default 5.
    pub min_expected: f64,
    /// Directory for failure dumps; `None` writes nothing. Default `None`.
    pub dump_dir: Option<PathBuf>,
    /// Name of this test (dump sub-folder, reports). Default `chi2`.
    pub label: String,
}

impl Default for Chi2Config {
    fn default() -> Self {
        Self {
            resolution: 31,
            alpha: 1e-4,
            test_count: 1,
            min_expected: 5.0,
            dump_dir: None,
            label: "chi2".into(),
        }
    }
}

impl Chi2Config {
    /// Default settings with a label.
    #[must_use]
    pub fn labelled(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            ..Self::default()
        }
    }
}

/// A χ² test that could not be run (bad configuration or inconsistent shape).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Chi2Error {
    /// Resolution must be odd and in [3, 1001].
    #[error("histogram resolution must be an odd integer in [3, 1001], got {0}")]
    BadResolution(usize),
    /// No samples.
    #[error("no samples to test")]
    NoSamples,
    /// Bad significance level or test count.
    #[error(transparent)]
    Sidak(#[from] SidakError),
    /// Minimum expected count must be finite and > 0.
    #[error("minimum expected count must be finite and > 0, got {0}")]
    BadMinExpected(f64),
    /// The shape's bounds are empty or non-finite.
    #[error("the shape's bounds are empty or not finite")]
    BadBounds,
    /// The cell areas do not add up to the shape's area: the shape's `area_in_rect` is wrong.
    #[error("cell areas sum to {sum} but the shape's area is {area}")]
    InconsistentShape {
        /// Σ cell areas.
        sum: f64,
        /// `shape.area()`.
        area: f64,
    },
}

/// Why a test passed or failed; serialised as `"verdict": "outside_domain"` with the variant's
/// fields beside it (`outside_count`, `first_outside`, `zero_pdf_count`), flat in its outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum Chi2Verdict {
    /// `p ≥ α₁`: no evidence against uniformity.
    Pass,
    /// `p < α₁`: uniformity rejected.
    Rejected,
    /// Hard failure: samples outside the shape (or not finite).
    OutsideDomain {
        /// How many.
        #[serde(rename = "outside_count")]
        count: usize,
        /// The first one, `[x, y]`.
        #[serde(rename = "first_outside")]
        first: [f64; 2],
    },
    /// Hard failure: samples in cells the shape does not touch (expected count 0).
    SamplesInZeroPdfCells {
        /// How many.
        #[serde(rename = "zero_pdf_count")]
        count: u64,
    },
    /// Fewer than 2 terms after pooling: too few samples for this resolution.
    TooFewDegreesOfFreedom,
}

/// The result of [`chi2_uniform_2d`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Chi2Outcome {
    /// The config's label.
    pub label: String,
    /// Number of samples tested.
    pub sample_count: usize,
    /// Pearson statistic `X²`.
    pub statistic: f64,
    /// Degrees of freedom (terms after pooling − 1).
    pub dof: usize,
    /// `P(χ²_dof ≥ X²)`; NaN if `dof = 0`.
    pub p_value: f64,
    /// Šidák-corrected per-test level the p-value is compared with.
    pub alpha_per_test: f64,
    /// Whether the test passed.
    pub passed: bool,
    /// Why (serialised flat: `"verdict": "pass"` and the variant's fields).
    #[serde(flatten)]
    pub verdict: Chi2Verdict,
    /// Histogram cells per axis.
    pub resolution: usize,
    /// Cells with `E < min_expected` that were pooled.
    pub pooled_cells: usize,
    /// Where the failure tables were written, if they were.
    pub dump: Option<PathBuf>,
    /// Whether most histogram cells were pooled (expected count below the minimum): the test then
    /// compares a few coarse regions and has little power against local non-uniformity, so a PASS
    /// says little. Fewer samples or a smaller resolution than the test was designed for.
    pub low_power: bool,
}

/// Observed and expected counts on the histogram, row-major with row 0 at the lowest `y`.
#[derive(Debug, Clone)]
struct Tables {
    res: usize,
    observed: Vec<u64>,
    expected: Vec<f64>,
}

/// χ² test of `samples` against the uniform density on `shape`.
///
/// Returns `Err` only when the test cannot be run; a failing sampler gives `Ok` with
/// `passed = false` and a [`Chi2Verdict`] saying why.
pub fn chi2_uniform_2d<R: UniformRegion + ?Sized>(
    shape: &R,
    samples: &[DVec2],
    config: &Chi2Config,
) -> Result<Chi2Outcome, Chi2Error> {
    let res = config.resolution;
    if res.is_multiple_of(2) || !(3..=1001).contains(&res) {
        return Err(Chi2Error::BadResolution(res));
    }
    if samples.is_empty() {
        return Err(Chi2Error::NoSamples);
    }
    if !crate::param::is_finite_positive(config.min_expected) {
        return Err(Chi2Error::BadMinExpected(config.min_expected));
    }
    let alpha_per_test = sidak_per_test_alpha(config.alpha, config.test_count)?;
    let bounds = shape.bounds();
    if !(bounds.min.is_finite() && bounds.max.is_finite()) || bounds.is_empty() {
        return Err(Chi2Error::BadBounds);
    }
    let expected = expected_counts(shape, &bounds, res, samples.len())?;
    let (observed, outside) = histogram(shape, &bounds, res, samples);
    let tables = Tables {
        res,
        observed,
        expected,
    };
    let zero_pdf_hits: u64 = tables
        .observed
        .iter()
        .zip(&tables.expected)
        .filter(|&(_, &e)| e <= 0.0)
        .map(|(&o, _)| o)
        .sum();
    let pooled = pearson_pooled(&tables.observed, &tables.expected, config.min_expected);
    let p_value = if pooled.dof >= 1 {
        ChiSquared::new(pooled.dof as f64)
            .map(|d| d.sf(pooled.statistic))
            .unwrap_or(f64::NAN)
    } else {
        f64::NAN
    };
    let verdict = if let Some((count, first)) = outside {
        Chi2Verdict::OutsideDomain {
            count,
            first: [first.x, first.y],
        }
    } else if zero_pdf_hits > 0 {
        Chi2Verdict::SamplesInZeroPdfCells {
            count: zero_pdf_hits,
        }
    } else if pooled.dof < 1 {
        Chi2Verdict::TooFewDegreesOfFreedom
    } else if p_value >= alpha_per_test {
        Chi2Verdict::Pass
    } else {
        Chi2Verdict::Rejected
    };
    let passed = verdict == Chi2Verdict::Pass;
    let dump = match (&config.dump_dir, passed) {
        (Some(dir), false) => write_dump(&dir.join(sanitize(&config.label)), &tables).ok(),
        _ => None,
    };
    Ok(Chi2Outcome {
        label: config.label.clone(),
        sample_count: samples.len(),
        statistic: pooled.statistic,
        dof: pooled.dof,
        p_value,
        alpha_per_test,
        passed,
        verdict,
        resolution: res,
        pooled_cells: pooled.pooled_cells,
        dump,
        low_power: 2 * pooled.pooled_cells > res * res,
    })
}

// Negated comparisons on purpose: NaN must fail the check.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn expected_counts<R: UniformRegion + ?Sized>(
    shape: &R,
    bounds: &Rect,
    res: usize,
    n: usize,
) -> Result<Vec<f64>, Chi2Error> {
    let area = shape.area();
    let areas: Vec<f64> = bounds
        .grid_cells(res)
        .map(|cell| shape.area_in_rect(&cell))
        .collect();
    let sum: f64 = areas.iter().sum();
    if !((sum - area).abs() <= 1e-9 * area) {
        return Err(Chi2Error::InconsistentShape { sum, area });
    }
    Ok(areas.iter().map(|a| n as f64 * a / area).collect())
}

/// Bin the samples; returns counts and (count, first) of samples outside the shape.
fn histogram<R: UniformRegion + ?Sized>(
    shape: &R,
    bounds: &Rect,
    res: usize,
    samples: &[DVec2],
) -> (Vec<u64>, Option<(usize, DVec2)>) {
    let mut counts = vec![0u64; res * res];
    let mut outside = 0usize;
    let mut first_outside = None;
    let size = bounds.max - bounds.min;
    for &p in samples {
        if !p.is_finite() || !shape.contains(p) {
            outside += 1;
            first_outside.get_or_insert(p);
            continue;
        }
        let rel = (p - bounds.min) / size * res as f64;
        let i = (rel.x.floor().max(0.0) as usize).min(res - 1);
        let j = (rel.y.floor().max(0.0) as usize).min(res - 1);
        counts[j * res + i] += 1;
    }
    (counts, first_outside.map(|p| (outside, p)))
}

struct Pooled {
    statistic: f64,
    dof: usize,
    pooled_cells: usize,
}

/// Pearson statistic after sorting by expected count and pooling cells below `min_expected`.
/// Cells with expected count 0 are left out (samples in them are a hard failure elsewhere).
fn pearson_pooled(observed: &[u64], expected: &[f64], min_expected: f64) -> Pooled {
    let mut cells: Vec<(f64, f64)> = expected
        .iter()
        .zip(observed)
        .filter(|&(&e, _)| e > 0.0)
        .map(|(&e, &o)| (e, o as f64))
        .collect();
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut terms: Vec<(f64, f64)> = Vec::with_capacity(cells.len());
    let (mut pool_e, mut pool_o, mut pooled_cells) = (0.0, 0.0, 0usize);
    for (e, o) in cells {
        if e < min_expected || pool_e > 0.0 {
            pool_e += e;
            pool_o += o;
            pooled_cells += usize::from(e < min_expected);
            if pool_e >= min_expected {
                terms.push((pool_e, pool_o));
                (pool_e, pool_o) = (0.0, 0.0);
            }
        } else {
            terms.push((e, o));
        }
    }
    if pool_e > 0.0 {
        // A residual pool below the threshold joins the smallest full term.
        match terms.first_mut() {
            Some(t) => {
                t.0 += pool_e;
                t.1 += pool_o;
            }
            None => terms.push((pool_e, pool_o)),
        }
    }
    let statistic = terms.iter().map(|&(e, o)| (o - e) * (o - e) / e).sum();
    Pooled {
        statistic,
        dof: terms.len().saturating_sub(1),
        pooled_cells,
    }
}

fn sanitize(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Write `observed.csv`, `expected.csv` and `heatmap.png` into `dir`, each atomically.
fn write_dump(dir: &Path, t: &Tables) -> Result<PathBuf, IoError> {
    crate::io::create_dir_all(dir)?;
    let csv = |values: &dyn Fn(usize) -> String| {
        let mut s = String::from("# row 0 = lowest y; column 0 = lowest x\n");
        for j in 0..t.res {
            let row: Vec<String> = (0..t.res).map(|i| values(j * t.res + i)).collect();
            s.push_str(&row.join(","));
            s.push('\n');
        }
        s
    };
    write_bytes_atomic(
        &dir.join("observed.csv"),
        csv(&|k| t.observed[k].to_string()).as_bytes(),
    )?;
    write_bytes_atomic(
        &dir.join("expected.csv"),
        csv(&|k| format!("{:.6}", t.expected[k])).as_bytes(),
    )?;
    let (w, h, rgb) = heatmap_rgb(t);
    write_png8(&dir.join("heatmap.png"), w, h, PngColor::Rgb, &rgb)?;
    Ok(dir.to_path_buf())
}

/// Three panels side by side: observed, expected (grey, common scale, darker = more) and the z-score
/// `(O − E)/sqrt(E)` (blue < 0 < red, saturating at ±4). Top row of the image = highest `y`.
/// Returns width, height and RGB bytes.
fn heatmap_rgb(t: &Tables) -> (u32, u32, Vec<u8>) {
    let scale = (256 / t.res).max(1);
    let gap = 4;
    let panel = t.res * scale;
    let (w, h) = (3 * panel + 2 * gap, panel);
    let mut rgb = vec![255u8; w * h * 3];
    let max = t
        .expected
        .iter()
        .copied()
        .chain(t.observed.iter().map(|&o| o as f64))
        .fold(0.0, f64::max)
        .max(1.0);
    for j in 0..t.res {
        for i in 0..t.res {
            let k = j * t.res + i;
            let (o, e) = (t.observed[k] as f64, t.expected[k]);
            let grey = |v: f64| {
                let g = (255.0 * (1.0 - v / max)).round() as u8;
                [g, g, g]
            };
            let z = if e > 0.0 {
                (o - e) / e.sqrt()
            } else if o > 0.0 {
                4.0
            } else {
                0.0
            };
            let diverging = heat_rgb8(z, 4.0);
            for (p, colour) in [grey(o), grey(e), diverging].into_iter().enumerate() {
                let x0 = p * (panel + gap) + i * scale;
                let y0 = (t.res - 1 - j) * scale;
                for y in y0..y0 + scale {
                    for x in x0..x0 + scale {
                        rgb[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&colour);
                    }
                }
            }
        }
    }
    (w as u32, h as u32, rgb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::aperture::Circle;

    #[test]
    fn pooling_merges_small_cells_and_counts_dof() {
        // Expected: 1,1,1,2 (pooled into 5) and 10, 10 → three terms, dof 2.
        let e = [1.0, 1.0, 1.0, 2.0, 10.0, 10.0];
        let o = [1, 1, 1, 2, 10, 10];
        let p = pearson_pooled(&o, &e, 5.0);
        assert_eq!(p.dof, 2);
        assert_eq!(p.pooled_cells, 4);
        assert_eq!(p.statistic, 0.0);
        // A residual pool joins the smallest full term.
        let p = pearson_pooled(&[0, 12, 12], &[1.0, 10.0, 10.0], 5.0);
        assert_eq!(p.dof, 1);
        assert!((p.statistic - (1.0 / 11.0 + 0.4)).abs() < 1e-12);
    }

    #[test]
    fn config_errors_are_typed() {
        let s = [DVec2::ZERO];
        let even = Chi2Config {
            resolution: 10,
            ..Chi2Config::default()
        };
        assert_eq!(
            chi2_uniform_2d(&Circle, &s, &even),
            Err(Chi2Error::BadResolution(10))
        );
        assert_eq!(
            chi2_uniform_2d(&Circle, &[], &Chi2Config::default()),
            Err(Chi2Error::NoSamples)
        );
        let bad_alpha = Chi2Config {
            alpha: 1.5,
            ..Chi2Config::default()
        };
        assert!(matches!(
            chi2_uniform_2d(&Circle, &s, &bad_alpha),
            Err(Chi2Error::Sidak(_))
        ));
    }

    #[test]
    fn outside_samples_fail_hard_and_dump_tables() {
        let dir = std::env::temp_dir().join(format!("camsim-chi2-unit-{}", std::process::id()));
        let cfg = Chi2Config {
            resolution: 5,
            dump_dir: Some(dir.clone()),
            label: "outside".into(),
            ..Chi2Config::default()
        };
        let samples = vec![DVec2::new(0.1, 0.1), DVec2::new(0.9, 0.9)];
        let out = chi2_uniform_2d(&Circle, &samples, &cfg).unwrap();
        assert!(!out.passed);
        assert_eq!(
            out.verdict,
            Chi2Verdict::OutsideDomain {
                count: 1,
                first: [0.9, 0.9]
            }
        );
        // Serialised flat: the tag and the variant's fields beside the statistic, not nested.
        let v = serde_json::to_value(&out).unwrap();
        assert_eq!(
            (&v["verdict"], &v["outside_count"], &v["first_outside"]),
            (
                &serde_json::json!("outside_domain"),
                &serde_json::json!(1),
                &serde_json::json!([0.9, 0.9])
            )
        );
        let dump = out.dump.expect("tables written");
        for f in ["observed.csv", "expected.csv", "heatmap.png"] {
            assert!(dump.join(f).is_file(), "{f}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
