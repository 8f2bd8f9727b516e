//! `camsim validate --suite shader`: run every shader study and write its tables and figures
//! (`validation/shader/`): the hash table, the grain property checks, the DoF gather, bokeh and
//! accumulation tables, the velocity-buffer and TAA tables, PNG side-by-sides and error heat maps,
//! and `summary.md` with the headline numbers.

use super::dof::{
    AccumulationRow, BokehRow, DofCase, GatherRow, accumulation_rows, bokeh_rows, gather_rows,
    study_kernels,
};
use super::metrics::SplitError;
use super::motion::{
    EXPONENTIAL_NAME, MotionCase, MotionRow, TaaRate, TaaRow, motion_rows, taa_rows,
};
use super::plot::{Series, legend, write_plot};
use super::scenes::{DOF_SCENES, MOTION_SCENES, load};
use crate::shader::grain::properties::{
    GrainCheckSize, PropertyCheck, boolean_grain_checks, markdown as grain_markdown,
    seed_grain_checks,
};
use crate::shader::hash::quality::BatterySize;
use crate::shader::hash::table::{HashTable, hash_table, parse_dieharder, with_dieharder};
use crate::shader::hash::{HashKind, WINNER};
use crate::shader::post::kernel::KernelKind;
use crate::shader::post::{DofMethod, MotionMethod, MotionSettings};
use crate::shader::taa::{History, Jitter, temporal_accumulate};
use camsim::image::Image;
use camsim::io::{IoError, write_atomic, write_heat_png, write_png_preview};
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

fn write_text(path: &Path, text: &str) -> Result<(), String> {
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

/// Write an RGB buffer as an sRGB PNG preview (clipped to [0, 1]).
pub fn write_rgb_png(path: &Path, width: u32, height: u32, rgb: &[[f32; 3]]) -> Result<(), String> {
    let img = Image::from_rgb(width, height, rgb.to_vec());
    write_png_preview(path, &img).map_err(io_err)
}

/// Nearest-neighbour magnification of the image figures (the study scenes are 96 × 64 px).
const FIGURE_SCALE: u32 = 4;

/// `img` (`width × height`) magnified `FIGURE_SCALE` times by pixel replication.
fn magnify<T: Copy>(width: u32, img: &[T]) -> Vec<T> {
    let s = FIGURE_SCALE as usize;
    img.chunks(width as usize)
        .flat_map(|row| {
            let wide: Vec<T> = row
                .iter()
                .flat_map(|&v| std::iter::repeat_n(v, s))
                .collect();
            std::iter::repeat_n(wide, s).flatten()
        })
        .collect()
}

/// Images side by side with a 2 px dark-grey gap.
fn side_by_side(width: u32, height: u32, panels: &[Vec<[f32; 3]>]) -> (u32, Vec<[f32; 3]>) {
    let gap = 2;
    let total = panels.len() as u32 * width + (panels.len() as u32 - 1) * gap;
    let mut out = vec![[0.2f32; 3]; (total * height) as usize];
    for (p, img) in panels.iter().enumerate() {
        let x0 = p as u32 * (width + gap);
        for j in 0..height {
            for i in 0..width {
                out[(j * total + x0 + i) as usize] = img[(j * width + i) as usize];
            }
        }
    }
    (total, out)
}

/// A side-by-side figure, magnified `FIGURE_SCALE` times.
fn write_figure(path: &Path, width: u32, height: u32, rgb: &[[f32; 3]]) -> Result<(), String> {
    let s = FIGURE_SCALE;
    write_rgb_png(path, width * s, height * s, &magnify(width, rgb))
}

fn to_f32(img: &[[f64; 3]]) -> Vec<[f32; 3]> {
    img.iter().map(|c| c.map(|v| v as f32)).collect()
}

/// Signed luminance error heat map, saturating at `limit`, magnified `FIGURE_SCALE` times.
fn heat(
    path: &Path,
    width: u32,
    height: u32,
    img: &[[f32; 3]],
    truth: &[[f64; 3]],
    limit: f64,
) -> Result<(), String> {
    let v: Vec<f64> = img
        .iter()
        .zip(truth)
        .map(|(a, t)| (0..3).map(|c| f64::from(a[c]) - t[c]).sum::<f64>() / 3.0)
        .collect();
    let (w, h) = (width * FIGURE_SCALE, height * FIGURE_SCALE);
    write_heat_png(path, w, h, &magnify(width, &v), limit).map_err(io_err)
}

/// Run every study and write everything to `out`; `data_dir` is the repository's `data/`.
pub fn run_all(out: &Path, data_dir: &Path, size: StudySize) -> Result<StudySummary, String> {
    let figs = out.join("figures");
    std::fs::create_dir_all(&figs).map_err(|e| format!("{}: {e}", figs.display()))?;
    let mut checks: Vec<(String, bool)> = Vec::new();
    let mut md = String::from("# Shader techniques against exact answers: summary\n\n");
    md.push_str("Regenerate: `cargo run --release -- validate --suite shader --out validation/shader` (from the repository root; without `--out` it writes to the git-ignored `validation/out/shader/`).\n\n");

    // Hashes.
    let battery = if size == StudySize::Full {
        BatterySize::FULL
    } else {
        BatterySize::REDUCED
    };
    let mut table: HashTable = hash_table(battery, 1e-4, 1);
    let dh_dir = out.join("dieharder");
    let dh: Vec<(String, (u32, u32, u32))> = HashKind::ALL
        .iter()
        .filter_map(|h| {
            std::fs::read_to_string(dh_dir.join(format!("{}.txt", h.name())))
                .ok()
                .map(|t| (h.name().to_owned(), parse_dieharder(&t)))
        })
        .collect();
    with_dieharder(&mut table, &dh);
    write_text(
        &out.join("hash_table.md"),
        &format!(
            "# GPU hash quality table\n\nRegenerate: `camsim validate --suite shader --out validation/shader` (or `camsim hash table --out validation/shader --dieharder validation/shader/dieharder`); dieharder reports: `validation/shader/dieharder.sh`.\n\n{}",
            table.markdown()
        ),
    )?;
    write_text(&out.join("hash_table.csv"), &table.csv())?;
    let winner_ok = table
        .rows
        .iter()
        .any(|r| r.name == WINNER.name() && r.fitness.sampling);
    checks.push((
        format!("hash: the winner {} passes every test", WINNER.name()),
        winner_ok,
    ));
    checks.push((
        "hash: every twin is rejected".into(),
        table
            .rows
            .iter()
            .filter(|r| r.twin)
            .all(|r| !r.rejected.is_empty()),
    ));
    md.push_str(
        "## Hashes\n\n| hash | rejected | grain | sampling | dieharder |\n|---|---|---|---|---|\n",
    );
    for r in &table.rows {
        md.push_str(&format!(
            "| {} | {}/{} | {} | {} | {} |\n",
            r.name,
            r.rejected.len(),
            r.tests.len(),
            r.fitness.grain,
            r.fitness.sampling,
            r.dieharder
                .map_or("not run".into(), |(p, w, f)| format!("{p}/{w}/{f}"))
        ));
    }

    // Grain.
    let mut grain: Vec<PropertyCheck> = seed_grain_checks(GrainCheckSize::STANDARD);
    grain.extend(boolean_grain_checks(GrainCheckSize::STANDARD));
    write_text(
        &out.join("grain_properties.md"),
        &format!(
            "# Film grain property checks\n\nEach property is a z-test (two-sided p) at the Šidák per-test level of its family (α = 1e-4 per family). Model rows must pass; twin rows must be rejected.\n\n{}",
            grain_markdown(&grain)
        ),
    )?;
    checks.push((
        "grain: every model check passes and every twin is rejected".into(),
        grain.iter().all(|c| c.passed),
    ));
    md.push_str("\n## Film grain\n\n`grain_properties.md`: ");
    md.push_str(&format!(
        "{} checks, {} passed.\n",
        grain.len(),
        grain.iter().filter(|c| c.passed).count()
    ));

    let down = if size == StudySize::Full { 1 } else { 2 };
    let counts: Vec<usize> = if size == StudySize::Full {
        vec![1, 2, 4, 8, 16, 32, 64, 128, 256]
    } else {
        vec![1, 2, 4, 8, 16, 32, 64]
    };
    let seeds = if size == StudySize::Full { 8 } else { 4 };

    // Depth of field.
    let kernels = study_kernels();
    let mut gathers: Vec<GatherRow> = Vec::new();
    let mut bokeh: Vec<BokehRow> = Vec::new();
    let mut accum: Vec<AccumulationRow> = Vec::new();
    for name in DOF_SCENES {
        let case = DofCase::new(load(data_dir, name, down)?);
        gathers.extend(gather_rows(&case, &kernels));
        if name == "highlights" {
            bokeh = bokeh_rows(
                &case,
                &[
                    KernelKind::Seed16,
                    KernelKind::Disk16,
                    KernelKind::Poisson(64),
                    KernelKind::Polygon(64),
                ],
            );
        }
        if name == "depth_edge" {
            accum = accumulation_rows(&case, &counts, seeds);
        }
        let (w, h) = (case.pinhole.width, case.pinhole.height);
        let mut panels = vec![case.frame.rgb.clone()];
        for (k, m) in [
            (KernelKind::Seed16, DofMethod::Naive),
            (KernelKind::Disk16, DofMethod::Naive),
            (KernelKind::Disk16, DofMethod::DepthAware),
            (KernelKind::Disk16, DofMethod::ScatterGather),
        ] {
            let (img, _) = case.gather(k, m, 1.0);
            heat(
                &figs.join(format!("dof_{name}_{}_{}_error.png", k.name(), m.name())),
                w,
                h,
                &img,
                &case.truth,
                0.25,
            )?;
            panels.push(img);
        }
        panels.push(to_f32(&case.truth));
        let (tw, img) = side_by_side(w, h, &panels);
        write_figure(&figs.join(format!("dof_{name}.png")), tw, h, &img)?;
    }
    let mut t = format!(
        "# Post-process depth of field against the oracle\n\nInput: the exact pinhole frame with Z; truth: the oracle's defocused image (tolerance 1e-4). Edge = within the largest CoC radius + 1 px of a depth discontinuity. Taps = kernel points (+ the centre for the depth-tested methods). Figures: `figures/dof_<scene>.png` = input | naive seed16 | naive disk16 | depth-aware disk16 | scatter-gather disk16 | exact; heat maps `figures/dof_<scene>_<kernel>_<method>_error.png` (signed luminance error: red too bright, blue too dark, white exact, saturating at ±0.25). Figures are magnified 4× (pixel replication).\n\n| scene | method | kernel | taps | F | {ERR_HEAD} |\n|---|---|---|---|---|---|---|---|---|---|\n"
    );
    let mut csv = String::from(
        "scene,method,kernel,taps,foreground_scale,edge_rmse,edge_max,interior_rmse,interior_max,all_rmse\n",
    );
    for r in &gathers {
        t.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.scene,
            r.method,
            r.kernel,
            r.taps,
            r.foreground_scale,
            fmt_err(&r.error)
        ));
        let e = &r.error;
        csv.push_str(&format!(
            "{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6}\n",
            r.scene,
            r.method,
            r.kernel,
            r.taps,
            r.foreground_scale,
            e.edge.rmse,
            e.edge.max,
            e.interior.rmse,
            e.interior.max,
            e.all.rmse
        ));
    }
    write_text(&out.join("dof_gather.md"), &t)?;
    write_text(&out.join("dof_gather.csv"), &csv)?;
    let mut t = String::from(
        "# Bokeh shape: naive gather of one highlight against the exact bokeh (`highlights` scene)\n\n| kernel | E|k|² (disk ½) | RMS radius / exact | shape L1 | energy / exact |\n|---|---|---|---|---|\n",
    );
    for r in &bokeh {
        t.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} |\n",
            r.kernel, r.kernel_second_moment, r.rms_radius_ratio, r.shape_l1, r.energy_ratio
        ));
    }
    write_text(&out.join("dof_bokeh.md"), &t)?;
    let mut t = format!(
        "# Accumulation DoF (multipass buffers) on `depth_edge`: error against passes K\n\n| sequence | K | {ERR_HEAD} |\n|---|---|---|---|---|---|---|\n"
    );
    let mut csv = String::from("sequence,passes,edge_rmse,interior_rmse,all_rmse\n");
    for r in &accum {
        t.push_str(&format!(
            "| {} | {} | {} |\n",
            r.sequence,
            r.passes,
            fmt_err(&r.error)
        ));
        csv.push_str(&format!(
            "{},{},{:.6},{:.6},{:.6}\n",
            r.sequence, r.passes, r.error.edge.rmse, r.error.interior.rmse, r.error.all.rmse
        ));
    }
    write_text(&out.join("dof_accumulation.md"), &t)?;
    write_text(&out.join("dof_accumulation.csv"), &csv)?;

    // Motion.
    let mut mrows: Vec<MotionRow> = Vec::new();
    let mut trows: Vec<TaaRow> = Vec::new();
    let mut rates: Vec<TaaRate> = Vec::new();
    for name in MOTION_SCENES {
        let case = MotionCase::new(load(data_dir, name, down)?);
        mrows.extend(motion_rows(&case, &[5, 9, 15, 31]));
        let (tr, ra) = taa_rows(&case, &counts, 4 * seeds, 8);
        trows.extend(tr);
        rates.extend(ra);
        let (w, h) = (case.pinhole.width, case.pinhole.height);
        let mut panels = vec![case.frame.rgb.clone()];
        for m in [MotionMethod::Seed, MotionMethod::McGuire] {
            let (img, _) = case.blur(&MotionSettings::new(m));
            heat(
                &figs.join(format!("motion_{name}_{}_error.png", m.name())),
                w,
                h,
                &img,
                &case.truth,
                0.25,
            )?;
            panels.push(img);
        }
        let taa = temporal_accumulate(&case.scene.layered, Jitter::Golden, History::Uniform, &[16]);
        panels.push(to_f32(&taa[0]));
        panels.push(to_f32(&case.truth));
        let (tw, img) = side_by_side(w, h, &panels);
        write_figure(&figs.join(format!("motion_{name}.png")), tw, h, &img)?;
    }
    let mut t = format!(
        "# Velocity-buffer motion blur against the exact motion-blurred image\n\nInput: the exact mid-shutter pinhole frame with Z and forward.u/v; truth: the exact time integral (what stochastic time sampling converges to). Edge = within half the largest motion + 1 px of a layer boundary. Figures: `figures/motion_<scene>.png` = input | seed (S = 15) | McGuire (k = 20, S = 15) | TAA 16 frames (golden jitter) | exact; heat maps `figures/motion_<scene>_<method>_error.png` (signed luminance error: red too bright, blue too dark, white exact, saturating at ±0.25). Figures are magnified 4× (pixel replication).\n\n| scene | method | S | k | soft-Z (m) | {ERR_HEAD} |\n|---|---|---|---|---|---|---|---|---|---|\n"
    );
    let mut csv = String::from(
        "scene,method,taps,tile_px,soft_z_m,edge_rmse,edge_max,interior_rmse,interior_max,all_rmse\n",
    );
    for r in &mrows {
        t.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.scene,
            r.method,
            r.taps,
            r.tile_px,
            r.soft_z_m,
            fmt_err(&r.error)
        ));
        let e = &r.error;
        csv.push_str(&format!(
            "{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6}\n",
            r.scene,
            r.method,
            r.taps,
            r.tile_px,
            r.soft_z_m,
            e.edge.rmse,
            e.edge.max,
            e.interior.rmse,
            e.interior.max,
            e.all.rmse
        ));
    }
    write_text(&out.join("motion_velocity.md"), &t)?;
    write_text(&out.join("motion_velocity.csv"), &csv)?;
    let mut t = String::from(
        "# TAA-style hybrid: error against frames (one jittered shutter time per frame)\n\n## Fitted rates (slope of log RMSE vs log frames, frames ≥ 8)\n\n| scene | jitter | history | slope |\n|---|---|---|---|\n",
    );
    for r in &rates {
        t.push_str(&format!(
            "| {} | {} | {} | {:.2} |\n",
            r.scene, r.jitter, r.history, r.slope
        ));
    }
    t.push_str(&format!("\n## Errors\n\n| scene | jitter | history | frames | {ERR_HEAD} |\n|---|---|---|---|---|---|---|---|---|\n"));
    let mut csv = String::from("scene,jitter,history,frames,edge_rmse,interior_rmse,all_rmse\n");
    for r in &trows {
        t.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            r.scene,
            r.jitter,
            r.history,
            r.frames,
            fmt_err(&r.error)
        ));
        csv.push_str(&format!(
            "{},{},{},{},{:.6},{:.6},{:.6}\n",
            r.scene,
            r.jitter,
            r.history,
            r.frames,
            r.error.edge.rmse,
            r.error.interior.rmse,
            r.error.all.rmse
        ));
    }
    write_text(&out.join("motion_taa.md"), &t)?;
    write_text(&out.join("motion_taa.csv"), &csv)?;

    // Error against cost.
    let mut cost_md = String::from(
        "# Error against cost\n\nEach figure in `figures/` is log–log; the numbers are in the tables named.\n\n",
    );
    let mut figure = |file: &str,
                      title: &str,
                      cost: &str,
                      error: &str,
                      series: Vec<Series>|
     -> Result<(), String> {
        write_plot(&figs.join(file), &series)?;
        cost_md.push_str(&format!("## {title}\n\n![{title}](figures/{file})\n\n{}\n\n| series | points (cost, error) |\n|---|---|\n", legend(&series, cost, error)));
        for s in &series {
            let pts: Vec<String> = s
                .points
                .iter()
                .map(|(c, e)| format!("({c}, {e:.4})"))
                .collect();
            cost_md.push_str(&format!("| {} | {} |\n", s.name, pts.join(" ")));
        }
        cost_md.push('\n');
        Ok(())
    };
    for scene in DOF_SCENES {
        let series: Vec<Series> = DofMethod::ALL
            .iter()
            .map(|m| Series {
                name: format!("{} (poisson:N)", m.name()),
                points: gathers
                    .iter()
                    .filter(|r| {
                        r.scene == scene
                            && r.method == m.name()
                            && r.kernel.starts_with("poisson:")
                            && r.foreground_scale == 1.0
                    })
                    .map(|r| (r.taps as f64, r.error.edge.rmse))
                    .collect(),
            })
            .collect();
        figure(
            &format!("cost_dof_{scene}.png"),
            &format!("Gather DoF on `{scene}`: edge RMSE against taps (`dof_gather.md`)"),
            "taps per pixel",
            "edge RMSE",
            series,
        )?;
    }
    let sequences: Vec<String> =
        accum
            .iter()
            .map(|r| r.sequence.clone())
            .fold(Vec::new(), |mut v, s| {
                if !v.contains(&s) {
                    v.push(s);
                }
                v
            });
    let series = sequences
        .iter()
        .map(|q| Series {
            name: q.clone(),
            points: accum
                .iter()
                .filter(|r| &r.sequence == q)
                .map(|r| (r.passes as f64, r.error.all.rmse))
                .collect(),
        })
        .collect();
    figure(
        "cost_accumulation.png",
        "Accumulation DoF on `depth_edge`: RMSE against passes (`dof_accumulation.md`)",
        "passes K (pinhole frames)",
        "all-pixel RMSE",
        series,
    )?;
    for scene in MOTION_SCENES {
        let series = MotionMethod::ALL
            .iter()
            .map(|m| Series {
                name: m.name().to_owned(),
                points: mrows
                    .iter()
                    .filter(|r| r.scene == scene && r.method == m.name())
                    .map(|r| (f64::from(r.taps), r.error.edge.rmse))
                    .collect(),
            })
            .collect();
        figure(
            &format!("cost_motion_{scene}.png"),
            &format!(
                "Velocity-buffer blur on `{scene}`: edge RMSE against taps (`motion_velocity.md`)"
            ),
            "taps S",
            "edge RMSE",
            series,
        )?;
        let mut keys: Vec<(String, String)> = Vec::new();
        for r in trows.iter().filter(|r| r.scene == scene) {
            let k = (r.jitter.clone(), r.history.clone());
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        let series = keys
            .iter()
            .map(|(j, h)| Series {
                name: format!("{j}, {h}"),
                points: trows
                    .iter()
                    .filter(|r| r.scene == scene && &r.jitter == j && &r.history == h)
                    .map(|r| (r.frames as f64, r.error.all.rmse))
                    .collect(),
            })
            .collect();
        figure(
            &format!("cost_taa_{scene}.png"),
            &format!("TAA hybrid on `{scene}`: RMSE against frames (`motion_taa.md`)"),
            "frames F",
            "all-pixel RMSE",
            series,
        )?;
    }
    write_text(&out.join("error_vs_cost.md"), &cost_md)?;

    // Headlines.
    let edge = |scene: &str, method: &str, kernel: &str| {
        gathers
            .iter()
            .find(|r| {
                r.scene == scene
                    && r.method == method
                    && r.kernel == kernel
                    && r.foreground_scale == 1.0
            })
            .map_or(f64::NAN, |r| r.error.edge.rmse)
    };
    md.push_str("\n## Gather DoF: edge RMSE, seed16 vs disk16 (`dof_gather.md`; scatter-gather at the area-exact F = 1)\n\n| scene | method | seed16 | disk16 |\n|---|---|---|---|\n");
    for s in DOF_SCENES {
        for m in DofMethod::ALL {
            md.push_str(&format!(
                "| {s} | {} | {:.4} | {:.4} |\n",
                m.name(),
                edge(s, m.name(), "seed16"),
                edge(s, m.name(), "disk16")
            ));
        }
    }
    md.push_str("\n## Bokeh shape (`dof_bokeh.md`)\n\n| kernel | RMS radius / exact | shape L1 |\n|---|---|---|\n");
    for r in &bokeh {
        md.push_str(&format!(
            "| {} | {:.3} | {:.3} |\n",
            r.kernel, r.rms_radius_ratio, r.shape_l1
        ));
    }
    let acc_at = |seq: &str, k: usize| {
        accum
            .iter()
            .find(|r| r.sequence.starts_with(seq) && r.passes == k)
            .map_or(f64::NAN, |r| r.error.all.rmse)
    };
    let kmax = *counts.last().unwrap_or(&1);
    md.push_str(&format!(
        "\n## Accumulation DoF (`dof_accumulation.md`), all-pixel RMSE\n\n| sequence | K = 16 | K = {kmax} |\n|---|---|---|\n| seed16 | {:.4} | {:.4} |\n| disk16 | {:.4} | {:.4} |\n| random | {:.4} | {:.4} |\n| r2 | {:.4} | {:.4} |\n",
        acc_at("seed16", 16), acc_at("seed16", kmax), acc_at("disk16", 16), acc_at("disk16", kmax), acc_at("random", 16), acc_at("random", kmax), acc_at("r2", 16), acc_at("r2", kmax)
    ));
    checks.push((
        "accumulation: the 16-point sets stop converging (K = max equals K = 16)".into(),
        (acc_at("seed16", kmax) - acc_at("seed16", 16)).abs() < 1e-12,
    ));
    checks.push((
        "accumulation: R2 at K = max beats every 16-point set".into(),
        acc_at("r2", kmax) < acc_at("disk16", kmax).min(acc_at("seed16", kmax)),
    ));
    let mot = |scene: &str, method: &str| {
        mrows
            .iter()
            .find(|r| r.scene == scene && r.method == method && r.taps == 15)
            .map_or(f64::NAN, |r| r.error.edge.rmse)
    };
    md.push_str("\n## Velocity-buffer motion blur, S = 15: edge RMSE (`motion_velocity.md`)\n\n| scene | seed (triangle) | box | McGuire |\n|---|---|---|---|\n");
    for s in MOTION_SCENES {
        md.push_str(&format!(
            "| {s} | {:.4} | {:.4} | {:.4} |\n",
            mot(s, "seed"),
            mot(s, "box"),
            mot(s, "mcguire")
        ));
    }
    checks.push((
        "motion: McGuire beats the seed's method on the moving occluder".into(),
        mot("moving_occluder", "mcguire") < mot("moving_occluder", "seed"),
    ));
    md.push_str("\n## TAA convergence rate (`motion_taa.md`)\n\n| scene | jitter | history | slope |\n|---|---|---|---|\n");
    for r in &rates {
        md.push_str(&format!(
            "| {} | {} | {} | {:.2} |\n",
            r.scene, r.jitter, r.history, r.slope
        ));
    }
    checks.push((
        "taa: uniform history with random jitter converges (slope < −0.3)".into(),
        rates
            .iter()
            .filter(|r| r.history == "uniform" && r.jitter.starts_with("random"))
            .all(|r| r.slope < -0.3),
    ));
    // The exponential history's floor: stationary variance α/(2 − α) of one frame's
    // (`papers/motion-blur-post.md` §3), against the uniform history's one-frame error.
    let alpha = crate::shader::study::motion::EXPONENTIAL_ALPHA;
    let taa_at = |scene: &str, history: &str, frames: usize| {
        trows
            .iter()
            .find(|r| {
                r.scene == scene
                    && r.history == history
                    && r.jitter.starts_with("random")
                    && r.frames == frames
            })
            .map_or(f64::NAN, |r| r.error.all.rmse)
    };
    let half = counts[counts.len() - 2];
    md.push_str(&format!(
        "\nExponential history (α = {alpha}, random jitter): error at F = {kmax} against the predicted floor √(α/(2 − α))·(error at F = 1), and the last doubling's ratio (1/√2 = 0.71 for a converging mean):\n\n| scene | F = 1 | F = {half} | F = {kmax} | predicted floor | ratio {kmax}/{half} |\n|---|---|---|---|---|---|\n"
    ));
    let mut floors_ok = true;
    for s in MOTION_SCENES {
        let e1 = taa_at(s, "uniform", 1);
        let (eh, el) = (
            taa_at(s, EXPONENTIAL_NAME, half),
            taa_at(s, EXPONENTIAL_NAME, kmax),
        );
        let floor = e1 * (alpha / (2.0 - alpha)).sqrt();
        floors_ok &= el / eh > 0.85 && (el / floor - 1.0).abs() < 0.5;
        md.push_str(&format!(
            "| {s} | {e1:.4} | {eh:.4} | {el:.4} | {floor:.4} | {:.2} |\n",
            el / eh
        ));
    }
    checks.push(("taa: the exponential history stops at its predicted floor (within 50%; last doubling ratio > 0.85)".into(), floors_ok));
    md.push_str("\n## Checks\n\n");
    for (c, ok) in &checks {
        md.push_str(&format!(
            "- {} {c}\n",
            if *ok { "PASS" } else { "**FAIL**" }
        ));
    }
    write_text(&out.join("summary.md"), &md)?;
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "gather": gathers, "bokeh": bokeh, "accumulation": accum, "motion": mrows, "taa": trows, "taa_rates": rates, "grain": grain, "checks": checks,
    }))
    .map_err(|e| e.to_string())?;
    write_text(&out.join("shader_study.json"), &json)?;
    Ok(StudySummary {
        markdown: md,
        checks,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn magnify_replicates_each_pixel_into_a_square_block() {
        let s = FIGURE_SCALE as usize;
        let img = [1, 2, 3, 4, 5, 6]; // 3 × 2
        let big = magnify(3, &img);
        assert_eq!(big.len(), 6 * s * s);
        for (k, v) in big.iter().enumerate() {
            let (x, y) = (k % (3 * s), k / (3 * s));
            assert_eq!(*v, img[(y / s) * 3 + x / s], "at ({x}, {y})");
        }
    }
}
