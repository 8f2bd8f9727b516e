//! `error_vs_cost.md`: log–log figures of each shader technique's error against its cost
//! (taps, passes, frames), from the study rows.

use super::plot::{Series, legend, write_plot};
use super::report::write_text;
use super::results::StudyResults;
use super::scenes::{DOF_SCENES, MOTION_SCENES};
use crate::shader::post::{DofMethod, MotionMethod};
use std::path::Path;

/// `error_vs_cost.md` and its log–log figures.
pub(super) fn write_error_vs_cost(out: &Path, figs: &Path, r: &StudyResults) -> Result<(), String> {
    let mut md = String::from(
        "# Error against cost\n\nEach figure in `figures/` is log–log; the numbers are in the tables named.\n\n",
    );
    for (file, title, cost, error, series) in cost_figures(r) {
        let plain_title = title.replace('`', "");
        write_plot(&figs.join(&file), &plain_title, &series, cost, error)?;
        md.push_str(&format!("## {title}\n\n![{title}](figures/{file})\n\n{}\n\n| series | points (cost, error) |\n|---|---|\n", legend(&series, cost, error)));
        for s in &series {
            let pts: Vec<String> = s
                .points
                .iter()
                .map(|(c, e)| format!("({c}, {e:.4})"))
                .collect();
            md.push_str(&format!("| {} | {} |\n", s.name, pts.join(" ")));
        }
        md.push('\n');
    }
    write_text(&out.join("error_vs_cost.md"), &md)
}

/// One error-against-cost figure: file, title, cost axis, error axis, series.
type CostFigure = (String, String, &'static str, &'static str, Vec<Series>);

/// Every figure of `error_vs_cost.md`, in order: gather DoF per scene, accumulation DoF, then
/// velocity-buffer blur and TAA per motion scene.
fn cost_figures(r: &StudyResults) -> Vec<CostFigure> {
    let mut figures = Vec::new();
    for scene in DOF_SCENES {
        figures.push((
            format!("cost_dof_{scene}.png"),
            format!("Gather DoF on `{scene}`: edge RMSE against taps (`dof_gather.md`)"),
            "taps (per pixel)",
            "edge RMSE (linear radiance)",
            gather_series(r, scene),
        ));
    }
    let series = distinct(r.accumulation.iter().map(|a| a.sequence.clone()))
        .into_iter()
        .map(|q| Series {
            points: r
                .accumulation
                .iter()
                .filter(|a| a.sequence == q)
                .map(|a| (a.passes as f64, a.error.all.rmse))
                .collect(),
            name: q,
        })
        .collect();
    figures.push((
        "cost_accumulation.png".into(),
        "Accumulation DoF on `depth_edge`: RMSE against passes (`dof_accumulation.md`)".into(),
        "passes K (pinhole frames)",
        "all-pixel RMSE (linear radiance)",
        series,
    ));
    for scene in MOTION_SCENES {
        figures.push((
            format!("cost_motion_{scene}.png"),
            format!(
                "Velocity-buffer blur on `{scene}`: edge RMSE against taps (`motion_velocity.md`)"
            ),
            "taps S (per pixel)",
            "edge RMSE (linear radiance)",
            motion_series(r, scene),
        ));
        figures.push((
            format!("cost_taa_{scene}.png"),
            format!("TAA hybrid on `{scene}`: RMSE against frames (`motion_taa.md`)"),
            "frames F (accumulated frames)",
            "all-pixel RMSE (linear radiance)",
            taa_series(r, scene),
        ));
    }
    figures
}

/// The items in first-seen order, each once.
fn distinct<T: PartialEq>(items: impl Iterator<Item = T>) -> Vec<T> {
    items.fold(Vec::new(), |mut v, x| {
        if !v.contains(&x) {
            v.push(x);
        }
        v
    })
}

fn gather_series(r: &StudyResults, scene: &str) -> Vec<Series> {
    DofMethod::ALL
        .iter()
        .map(|m| Series {
            name: format!("{} (poisson:N)", m.name()),
            points: r
                .gathers
                .iter()
                .filter(|g| {
                    g.scene == scene
                        && g.method == m.name()
                        && g.kernel.starts_with("poisson:")
                        && g.foreground_scale == 1.0
                })
                .map(|g| (g.taps as f64, g.error.edge.rmse))
                .collect(),
        })
        .collect()
}

fn motion_series(r: &StudyResults, scene: &str) -> Vec<Series> {
    MotionMethod::ALL
        .iter()
        .map(|m| Series {
            name: m.name().to_owned(),
            points: r
                .motion
                .iter()
                .filter(|x| x.scene == scene && x.method == m.name())
                .map(|x| (f64::from(x.taps), x.error.edge.rmse))
                .collect(),
        })
        .collect()
}

fn taa_series(r: &StudyResults, scene: &str) -> Vec<Series> {
    let rows = || r.taa.iter().filter(|a| a.scene == scene);
    distinct(rows().map(|a| (a.jitter.clone(), a.history.clone())))
        .into_iter()
        .map(|(j, h)| Series {
            name: format!("{j}, {h}"),
            points: rows()
                .filter(|a| a.jitter == j && a.history == h)
                .map(|a| (a.frames as f64, a.error.all.rmse))
                .collect(),
        })
        .collect()
}
