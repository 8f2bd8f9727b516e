//! `camsim validate --suite shader`: run every shader study and write its tables and figures
//! (`validation/shader/`): the hash table, the grain property checks, the DoF gather, bokeh and
//! accumulation tables, the velocity-buffer and TAA tables, PNG side-by-sides and error heat maps,
//! and `summary.md` with the headline numbers. The studies run first ([`super::results`]); the
//! tables are written here from their rows, `error_vs_cost.md` and `summary.md` by the `cost` and
//! `summary` modules.

use super::cost::write_error_vs_cost;
use super::metrics::SplitError;
use super::motion::TaaRate;
use super::results::{StudyResults, run_studies};
use super::summary::{checks, summary_markdown};
use crate::figure::{ColourScale, HeatFigure, HeatPanel, Raster, write_figure};
use crate::shader::grain::properties::{PropertyCheck, markdown as grain_markdown};
use crate::shader::hash::table::HashTable;
use camsim::io::{IoError, write_atomic};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// How big a study to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudySize {
    /// The scenes as authored (96 × 64), the full hash battery, up to 256 frames and passes.
    Full,
    /// Half resolution, the reduced hash battery, up to 64 frames and passes (what tests run).
    Reduced,
}

/// The headline numbers and the suite's own pass/fail checks.
#[derive(Debug, Clone, Serialize)]
pub struct StudySummary {
    /// Markdown summary (also written to `summary.md`).
    pub markdown: String,
    /// Checks that must hold; `(name, passed)`.
    pub checks: Vec<(String, bool)>,
}

impl StudySummary {
    /// Whether every check passed.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.1)
    }
}

fn io_err(e: IoError) -> String {
    e.to_string()
}

pub(super) fn write_text(path: &Path, text: &str) -> Result<(), String> {
    write_atomic(path, |w| {
        w.write_all(text.as_bytes()).map_err(|e| IoError::Io {
            path: path.display().to_string(),
            source: e,
        })
    })
    .map_err(io_err)
}

fn fmt_err(e: &SplitError) -> String {
    format!(
        "{:.4} | {:.3} | {:.4} | {:.3} | {:.4}",
        e.edge.rmse, e.edge.max, e.interior.rmse, e.interior.max, e.all.rmse
    )
}

const ERR_HEAD: &str = "edge RMSE | edge max | interior RMSE | interior max | all RMSE";

/// Linear RGB as sRGB 8-bit (clipped to [0, 1]), the PNG preview's transfer.
fn srgb8(rgb: &[[f32; 3]]) -> Vec<[u8; 3]> {
    rgb.iter()
        .map(|c| c.map(camsim::io::linear_to_srgb8))
        .collect()
}

/// Captioned images side by side (`width × height` each), with axes in pixels: `STEM.png/svg`
/// where `path` is `STEM.png`.
pub(super) fn write_panels(
    path: &Path,
    title: &str,
    width: u32,
    height: u32,
    panels: &[(String, Vec<[f32; 3]>)],
) -> Result<(), String> {
    let grid = (width as usize, height as usize);
    let fig = HeatFigure {
        title: title.to_owned(),
        panels: panels
            .iter()
            .map(|(caption, rgb)| HeatPanel::image(caption, grid, Raster::Rgb(srgb8(rgb))))
            .collect(),
        plot_px: 240,
    };
    write_figure(&path.with_extension(""), &fig)
        .map(|_| ())
        .map_err(io_err)
}

pub(super) fn to_f32(img: &[[f64; 3]]) -> Vec<[f32; 3]> {
    img.iter().map(|c| c.map(|v| v as f32)).collect()
}

/// Signed luminance error heat map (`img` − `truth`, the channel mean), saturating at `limit`,
/// with its colour bar: `STEM.png/svg` where `path` is `STEM.png`.
pub(super) fn heat(
    path: &Path,
    title: &str,
    (width, height): (u32, u32),
    img: &[[f32; 3]],
    truth: &[[f64; 3]],
    limit: f64,
) -> Result<(), String> {
    let v: Vec<f64> = img
        .iter()
        .zip(truth)
        .map(|(a, t)| (0..3).map(|c| f64::from(a[c]) - t[c]).sum::<f64>() / 3.0)
        .collect();
    let fig = HeatFigure {
        title: title.to_owned(),
        panels: vec![HeatPanel::image(
            "method − exact (red too bright, blue too dark)",
            (width as usize, height as usize),
            Raster::Scalar {
                values: v,
                scale: ColourScale::Diverging { limit },
                bar_label: "signed error, mean of R, G, B (linear)".into(),
            },
        )],
        plot_px: 384,
    };
    write_figure(&path.with_extension(""), &fig)
        .map(|_| ())
        .map_err(io_err)
}

/// Run every study and write everything to `out`; `data_dir` is the repository's `data/`.
pub fn run_all(out: &Path, data_dir: &Path, size: StudySize) -> Result<StudySummary, String> {
    run_all_with_progress(out, data_dir, size, &|_| {})
}

/// The steps [`run_all_with_progress`] reports: the four studies, then the tables and figures.
pub const STUDY_STEPS: u64 = 5;

/// [`run_all`], calling `done(step)` after each of its [`STUDY_STEPS`] steps (the CLI draws a
/// bar from it; the output does not depend on it).
///
/// # Errors
/// As [`run_all`].
pub fn run_all_with_progress(
    out: &Path,
    data_dir: &Path,
    size: StudySize,
    done: &dyn Fn(&str),
) -> Result<StudySummary, String> {
    let figs = out.join("figures");
    std::fs::create_dir_all(&figs).map_err(|e| format!("{}: {e}", figs.display()))?;
    let r = run_studies(out, &figs, data_dir, size, done)?;
    write_hash_table(out, &r.hash)?;
    write_grain_table(out, &r.grain)?;
    write_dof_tables(out, &r)?;
    write_motion_tables(out, &r)?;
    write_error_vs_cost(out, &figs, &r)?;
    let checks = checks(&r);
    let md = summary_markdown(&r, &checks);
    write_text(&out.join("summary.md"), &md)?;
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "gather": r.gathers, "bokeh": r.bokeh, "accumulation": r.accumulation, "motion": r.motion, "taa": r.taa, "taa_rates": r.taa_rates, "grain": r.grain, "checks": checks,
    }))
    .map_err(|e| e.to_string())?;
    write_text(&out.join("shader_study.json"), &json)?;
    done("tables and figures");
    Ok(StudySummary {
        markdown: md,
        checks,
    })
}

/// A Markdown table and its CSV twin, one row each per item.
struct Tables {
    md: String,
    csv: String,
}

impl Tables {
    fn new(md_head: String, csv_head: &str) -> Self {
        Self {
            md: md_head,
            csv: csv_head.to_owned(),
        }
    }
    fn row(&mut self, md: String, csv: String) {
        self.md.push_str(&md);
        self.csv.push_str(&csv);
    }
    fn write(&self, out: &Path, stem: &str) -> Result<(), String> {
        write_text(&out.join(format!("{stem}.md")), &self.md)?;
        write_text(&out.join(format!("{stem}.csv")), &self.csv)
    }
}

/// `edge_rmse,edge_max,interior_rmse,interior_max,all_rmse` of an error split.
fn csv_err(e: &SplitError) -> String {
    format!(
        "{:.6},{:.6},{:.6},{:.6},{:.6}",
        e.edge.rmse, e.edge.max, e.interior.rmse, e.interior.max, e.all.rmse
    )
}

/// `edge_rmse,interior_rmse,all_rmse` of an error split.
fn csv_rmse(e: &SplitError) -> String {
    format!(
        "{:.6},{:.6},{:.6}",
        e.edge.rmse, e.interior.rmse, e.all.rmse
    )
}

fn write_hash_table(out: &Path, table: &HashTable) -> Result<(), String> {
    write_text(
        &out.join("hash_table.md"),
        &format!(
            "# GPU hash quality table\n\nRegenerate: `camsim validate --suite shader --out validation/shader` (or `camsim hash table --out validation/shader --dieharder validation/shader/dieharder`); dieharder reports: `validation/shader/dieharder.sh`.\n\n{}",
            table.markdown()
        ),
    )?;
    write_text(&out.join("hash_table.csv"), &table.csv())
}

fn write_grain_table(out: &Path, grain: &[PropertyCheck]) -> Result<(), String> {
    write_text(
        &out.join("grain_properties.md"),
        &format!(
            "# Film grain property checks\n\nEach property is a z-test (two-sided p) at the Šidák per-test level of its family (α = 1e-4 per family). Model rows must pass; twin rows must be rejected.\n\n{}",
            grain_markdown(grain)
        ),
    )
}

fn write_dof_tables(out: &Path, r: &StudyResults) -> Result<(), String> {
    let mut t = Tables::new(
        format!(
            "# Post-process depth of field against the oracle\n\nInput: the exact pinhole frame with Z; truth: the oracle's defocused image (tolerance 1e-4). Edge = within the largest CoC radius + 1 px of a depth discontinuity. Taps = kernel points (+ the centre for the depth-tested methods). Figures: `figures/dof_<scene>.png` = input | naive seed16 | naive disk16 | depth-aware disk16 | scatter-gather disk16 | exact; heat maps `figures/dof_<scene>_<kernel>_<method>_error.png` (signed luminance error: red too bright, blue too dark, white exact, saturating at ±0.25). Figures are magnified 4× (pixel replication).\n\n| scene | method | kernel | taps | F | {ERR_HEAD} |\n|---|---|---|---|---|---|---|---|---|---|\n"
        ),
        "scene,method,kernel,taps,foreground_scale,edge_rmse,edge_max,interior_rmse,interior_max,all_rmse\n",
    );
    for g in &r.gathers {
        let key = [&g.scene, &g.method, &g.kernel];
        let (taps, f) = (g.taps, g.foreground_scale);
        t.row(
            format!(
                "| {} | {} | {} | {taps} | {f} | {} |\n",
                key[0],
                key[1],
                key[2],
                fmt_err(&g.error)
            ),
            format!(
                "{},{},{},{taps},{f},{}\n",
                key[0],
                key[1],
                key[2],
                csv_err(&g.error)
            ),
        );
    }
    t.write(out, "dof_gather")?;
    let mut md = String::from(
        "# Bokeh shape: naive gather of one highlight against the exact bokeh (`highlights` scene)\n\n| kernel | E|k|² (disk ½) | RMS radius / exact | shape L1 | energy / exact |\n|---|---|---|---|---|\n",
    );
    for b in &r.bokeh {
        md.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} |\n",
            b.kernel, b.kernel_second_moment, b.rms_radius_ratio, b.shape_l1, b.energy_ratio
        ));
    }
    write_text(&out.join("dof_bokeh.md"), &md)?;
    let mut t = Tables::new(
        format!(
            "# Accumulation DoF (multipass buffers) on `depth_edge`: error against passes K\n\n| sequence | K | {ERR_HEAD} |\n|---|---|---|---|---|---|---|\n"
        ),
        "sequence,passes,edge_rmse,interior_rmse,all_rmse\n",
    );
    for a in &r.accumulation {
        t.row(
            format!(
                "| {} | {} | {} |\n",
                a.sequence,
                a.passes,
                fmt_err(&a.error)
            ),
            format!("{},{},{}\n", a.sequence, a.passes, csv_rmse(&a.error)),
        );
    }
    t.write(out, "dof_accumulation")
}

fn write_motion_tables(out: &Path, r: &StudyResults) -> Result<(), String> {
    let mut t = Tables::new(
        format!(
            "# Velocity-buffer motion blur against the exact motion-blurred image\n\nInput: the exact mid-shutter pinhole frame with Z and forward.u/v; truth: the exact time integral (what stochastic time sampling converges to). Edge = within half the largest motion + 1 px of a layer boundary. Figures: `figures/motion_<scene>.png` = input | seed (S = 15) | McGuire (k = 20, S = 15) | TAA 16 frames (golden jitter) | exact; heat maps `figures/motion_<scene>_<method>_error.png` (signed luminance error: red too bright, blue too dark, white exact, saturating at ±0.25). Figures are magnified 4× (pixel replication).\n\n| scene | method | S | k | soft-Z (m) | {ERR_HEAD} |\n|---|---|---|---|---|---|---|---|---|---|\n"
        ),
        "scene,method,taps,tile_px,soft_z_m,edge_rmse,edge_max,interior_rmse,interior_max,all_rmse\n",
    );
    for m in &r.motion {
        let cols = format!(
            "{} | {} | {} | {} | {}",
            m.scene, m.method, m.taps, m.tile_px, m.soft_z_m
        );
        t.row(
            format!("| {cols} | {} |\n", fmt_err(&m.error)),
            format!("{},{}\n", cols.replace(" | ", ","), csv_err(&m.error)),
        );
    }
    t.write(out, "motion_velocity")?;
    let mut md = String::from(
        "# TAA-style hybrid: error against frames (one jittered shutter time per frame)\n\n## Fitted rates (slope of log RMSE vs log frames, frames ≥ 8)\n\n| scene | jitter | history | slope |\n|---|---|---|---|\n",
    );
    md.push_str(&rates_rows(&r.taa_rates));
    md.push_str(&format!("\n## Errors\n\n| scene | jitter | history | frames | {ERR_HEAD} |\n|---|---|---|---|---|---|---|---|---|\n"));
    let mut t = Tables::new(
        md,
        "scene,jitter,history,frames,edge_rmse,interior_rmse,all_rmse\n",
    );
    for a in &r.taa {
        let cols = format!("{} | {} | {} | {}", a.scene, a.jitter, a.history, a.frames);
        t.row(
            format!("| {cols} | {} |\n", fmt_err(&a.error)),
            format!("{},{}\n", cols.replace(" | ", ","), csv_rmse(&a.error)),
        );
    }
    t.write(out, "motion_taa")
}

/// `| scene | jitter | history | slope |` rows of the fitted TAA rates.
pub(super) fn rates_rows(rates: &[TaaRate]) -> String {
    rates
        .iter()
        .map(|r| {
            format!(
                "| {} | {} | {} | {:.2} |\n",
                r.scene, r.jitter, r.history, r.slope
            )
        })
        .collect()
}
