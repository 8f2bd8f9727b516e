//! `summary.md`: the headline numbers of every shader study and the suite's own pass/fail
//! checks, from the study rows.

use super::motion::EXPONENTIAL_NAME;
use super::report::rates_rows;
use super::results::StudyResults;
use super::scenes::{DOF_SCENES, MOTION_SCENES};
use crate::shader::hash::WINNER;
use crate::shader::hash::table::HashTable;
use crate::shader::post::DofMethod;

/// Lookups of the headline numbers in the study rows (NaN where a row is missing).
impl StudyResults {
    fn gather_edge(&self, scene: &str, method: &str, kernel: &str) -> f64 {
        self.gathers
            .iter()
            .find(|r| {
                r.scene == scene
                    && r.method == method
                    && r.kernel == kernel
                    && r.foreground_scale == 1.0
            })
            .map_or(f64::NAN, |r| r.error.edge.rmse)
    }
    fn accumulation_all(&self, seq: &str, k: usize) -> f64 {
        self.accumulation
            .iter()
            .find(|r| r.sequence.starts_with(seq) && r.passes == k)
            .map_or(f64::NAN, |r| r.error.all.rmse)
    }
    fn motion_edge(&self, scene: &str, method: &str) -> f64 {
        self.motion
            .iter()
            .find(|r| r.scene == scene && r.method == method && r.taps == 15)
            .map_or(f64::NAN, |r| r.error.edge.rmse)
    }
    fn taa_all(&self, scene: &str, history: &str, frames: usize) -> f64 {
        self.taa
            .iter()
            .find(|r| {
                r.scene == scene
                    && r.history == history
                    && r.jitter.starts_with("random")
                    && r.frames == frames
            })
            .map_or(f64::NAN, |r| r.error.all.rmse)
    }
    fn max_count(&self) -> usize {
        *self.counts.last().unwrap_or(&1)
    }
    fn half_count(&self) -> usize {
        self.counts[self.counts.len() - 2]
    }
}

/// The exponential history's floor per motion scene: `(scene, e(F = 1), e(F = half),
/// e(F = max), predicted floor)`. The floor is the stationary variance α/(2 − α) of one frame's
/// (`papers/motion-blur-post.md` §3), against the uniform history's one-frame error.
fn taa_floors(r: &StudyResults) -> Vec<(&'static str, f64, f64, f64, f64)> {
    let alpha = crate::shader::study::motion::EXPONENTIAL_ALPHA;
    MOTION_SCENES
        .iter()
        .map(|&s| {
            let e1 = r.taa_all(s, "uniform", 1);
            let eh = r.taa_all(s, EXPONENTIAL_NAME, r.half_count());
            let el = r.taa_all(s, EXPONENTIAL_NAME, r.max_count());
            (s, e1, eh, el, e1 * (alpha / (2.0 - alpha)).sqrt())
        })
        .collect()
}

/// The suite's own pass/fail checks, in report order.
pub(super) fn checks(r: &StudyResults) -> Vec<(String, bool)> {
    let winner_ok = r
        .hash
        .rows
        .iter()
        .any(|h| h.name == WINNER.name() && h.fitness.sampling);
    let twins_rejected = r
        .hash
        .rows
        .iter()
        .filter(|h| h.twin)
        .all(|h| !h.rejected.is_empty());
    let (acc, kmax) = (|s, k| r.accumulation_all(s, k), r.max_count());
    let floors_ok = taa_floors(r)
        .iter()
        .all(|&(_, _, eh, el, floor)| el / eh > 0.85 && (el / floor - 1.0).abs() < 0.5);
    vec![
        (format!("hash: the winner {} passes every test", WINNER.name()), winner_ok),
        ("hash: every twin is rejected".into(), twins_rejected),
        (
            "grain: every model check passes and every twin is rejected".into(),
            r.grain.iter().all(|c| c.passed),
        ),
        (
            "accumulation: the 16-point sets stop converging (K = max equals K = 16)".into(),
            (acc("seed16", kmax) - acc("seed16", 16)).abs() < 1e-12,
        ),
        (
            "accumulation: R2 at K = max beats every 16-point set".into(),
            acc("r2", kmax) < acc("disk16", kmax).min(acc("seed16", kmax)),
        ),
        (
            "motion: McGuire beats the seed's method on the moving occluder".into(),
            r.motion_edge("moving_occluder", "mcguire") < r.motion_edge("moving_occluder", "seed"),
        ),
        (
            "taa: uniform history with random jitter converges (slope < −0.3)".into(),
            r.taa_rates
                .iter()
                .filter(|x| x.history == "uniform" && x.jitter.starts_with("random"))
                .all(|x| x.slope < -0.3),
        ),
        ("taa: the exponential history stops at its predicted floor (within 50%; last doubling ratio > 0.85)".into(), floors_ok),
    ]
}

/// `summary.md`: the hash and grain overview, the headline numbers of every study, the checks.
pub(super) fn summary_markdown(r: &StudyResults, checks: &[(String, bool)]) -> String {
    let mut md = String::from("# Shader techniques against exact answers: summary\n\n");
    md.push_str("Regenerate: `cargo run --release -- validate --suite shader --out validation/shader` (from the repository root; without `--out` it writes to the git-ignored `validation/out/shader/`).\n\n");
    md.push_str(&hash_summary(&r.hash));
    md.push_str("\n## Film grain\n\n`grain_properties.md`: ");
    md.push_str(&format!(
        "{} checks, {} passed.\n",
        r.grain.len(),
        r.grain.iter().filter(|c| c.passed).count()
    ));
    md.push_str(&dof_summary(r));
    md.push_str(&motion_summary(r));
    md.push_str("\n## Checks\n\n");
    for (c, ok) in checks {
        md.push_str(&format!(
            "- {} {c}\n",
            if *ok { "PASS" } else { "**FAIL**" }
        ));
    }
    md
}

fn hash_summary(table: &HashTable) -> String {
    let mut md = String::from(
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
    md
}

fn dof_summary(r: &StudyResults) -> String {
    let mut md = String::from(
        "\n## Gather DoF: edge RMSE, seed16 vs disk16 (`dof_gather.md`; scatter-gather at the area-exact F = 1)\n\n| scene | method | seed16 | disk16 |\n|---|---|---|---|\n",
    );
    for s in DOF_SCENES {
        for m in DofMethod::ALL {
            md.push_str(&format!(
                "| {s} | {} | {:.4} | {:.4} |\n",
                m.name(),
                r.gather_edge(s, m.name(), "seed16"),
                r.gather_edge(s, m.name(), "disk16")
            ));
        }
    }
    md.push_str("\n## Bokeh shape (`dof_bokeh.md`)\n\n| kernel | RMS radius / exact | shape L1 |\n|---|---|---|\n");
    for b in &r.bokeh {
        md.push_str(&format!(
            "| {} | {:.3} | {:.3} |\n",
            b.kernel, b.rms_radius_ratio, b.shape_l1
        ));
    }
    let (acc, kmax) = (|s, k| r.accumulation_all(s, k), r.max_count());
    md.push_str(&format!(
        "\n## Accumulation DoF (`dof_accumulation.md`), all-pixel RMSE\n\n| sequence | K = 16 | K = {kmax} |\n|---|---|---|\n| seed16 | {:.4} | {:.4} |\n| disk16 | {:.4} | {:.4} |\n| random | {:.4} | {:.4} |\n| r2 | {:.4} | {:.4} |\n",
        acc("seed16", 16), acc("seed16", kmax), acc("disk16", 16), acc("disk16", kmax), acc("random", 16), acc("random", kmax), acc("r2", 16), acc("r2", kmax)
    ));
    md
}

fn motion_summary(r: &StudyResults) -> String {
    let mut md = String::from(
        "\n## Velocity-buffer motion blur, S = 15: edge RMSE (`motion_velocity.md`)\n\n| scene | seed (triangle) | box | McGuire |\n|---|---|---|---|\n",
    );
    for s in MOTION_SCENES {
        md.push_str(&format!(
            "| {s} | {:.4} | {:.4} | {:.4} |\n",
            r.motion_edge(s, "seed"),
            r.motion_edge(s, "box"),
            r.motion_edge(s, "mcguire")
        ));
    }
    md.push_str("\n## TAA convergence rate (`motion_taa.md`)\n\n| scene | jitter | history | slope |\n|---|---|---|---|\n");
    md.push_str(&rates_rows(&r.taa_rates));
    let alpha = crate::shader::study::motion::EXPONENTIAL_ALPHA;
    let (half, kmax) = (r.half_count(), r.max_count());
    md.push_str(&format!(
        "\nExponential history (α = {alpha}, random jitter): error at F = {kmax} against the predicted floor √(α/(2 − α))·(error at F = 1), and the last doubling's ratio (1/√2 = 0.71 for a converging mean):\n\n| scene | F = 1 | F = {half} | F = {kmax} | predicted floor | ratio {kmax}/{half} |\n|---|---|---|---|---|---|\n"
    ));
    for (s, e1, eh, el, floor) in taa_floors(r) {
        md.push_str(&format!(
            "| {s} | {e1:.4} | {eh:.4} | {el:.4} | {floor:.4} | {:.2} |\n",
            el / eh
        ));
    }
    md
}
