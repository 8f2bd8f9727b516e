//! The HTML report each command writes beside its results (`camsim_lab::html`): the page's rows
//! from each command's results.

use super::CliError;
use camsim::oracle::judge::Verdict;
use camsim_lab::html::{Image, Page, Row, RunInfo, images_in, write};
use std::path::{Path, PathBuf};

fn rt(e: camsim::io::IoError) -> CliError {
    CliError::Runtime(e.to_string())
}

/// Every PNG figure directly in `dir`, sorted by name.
pub(super) fn pngs_in(dir: &Path) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    paths.sort();
    paths
}

fn caption(stem: &str) -> String {
    stem.replace(['-', '_'], " ")
}

/// `check-image --out` and `compare --out`: the verdict's global and pixel tests, the figures.
pub(super) fn check_image_report(
    dir: &Path,
    title: &str,
    v: &Verdict,
    figures: &[PathBuf],
) -> Result<PathBuf, CliError> {
    let mut rows: Vec<Row> = ["R", "G", "B"]
        .iter()
        .zip(&v.channels)
        .map(|(name, t)| Row {
            group: "global".into(),
            name: format!("channel {name}"),
            statistic: Some(t.statistic),
            p_value: Some(t.p_value),
            threshold: Some(0.5 * v.alpha),
            passed: t.p_value >= 0.5 * v.alpha / 3.0,
            detail: format!("over {} entries", t.dof),
        })
        .collect();
    rows.push(Row {
        group: "pixels".into(),
        name: "worst pixel (max test, Šidák)".into(),
        statistic: Some(v.failing_pixels as f64),
        p_value: Some(v.min_pixel_p),
        threshold: Some(v.pixel_level),
        passed: v.failing_pixels == 0,
        detail: format!(
            "{} of {} pixels below the per-pixel level",
            v.failing_pixels,
            v.z_image.len()
        ),
    });
    rows.extend(v.worst.iter().map(|w| Row {
        group: "worst entries".into(),
        name: format!("({}, {}) {}", w.x, w.y, ["R", "G", "B"][w.channel]),
        statistic: Some(w.score),
        p_value: Some(w.p_value),
        threshold: Some(v.pixel_level),
        passed: w.p_value >= v.pixel_level,
        detail: format!("value {:.6e}, expected {:.6e}", w.value, w.expected),
    }));
    let page = Page {
        title: title.into(),
        passed: v.passed,
        headline: format!(
            "global p = {:.3e} (level α/2 = {:e}); {} of {} pixels fail the per-pixel level {:.3e}",
            v.p_value,
            0.5 * v.alpha,
            v.failing_pixels,
            v.z_image.len(),
            v.pixel_level
        ),
        rows,
        images: images_in(dir, figures, |s| match s {
            "verdict" => "the two images' luminance and the signed worst-channel score".into(),
            "pvalues" => "per-entry p-values: flat for a correct image".into(),
            other => caption(other),
        }),
        notes: Vec::new(),
        run: RunInfo::here(),
    };
    write(dir, &page).map_err(rt)
}

/// `validate`: every check of the report and every figure in `dir`.
pub(super) fn validate_report(
    dir: &Path,
    report: &camsim_lab::validate::Report,
) -> Result<PathBuf, CliError> {
    let rows = report
        .checks
        .iter()
        .map(|c| Row {
            group: c.group.clone(),
            name: c.name.clone(),
            statistic: Some(c.statistic),
            p_value: c.p_value,
            threshold: Some(c.threshold),
            passed: c.passed,
            detail: format!("{:?}: {}", c.kind, c.detail),
        })
        .collect();
    let failed = report.checks.iter().filter(|c| !c.passed).count();
    let page = Page {
        title: "camsim validate".into(),
        passed: report.passed,
        headline: format!(
            "{} checks, {failed} failed; family α = {:e} Šidák-split over {} goodness-of-fit checks (α₁ = {:.3e})",
            report.checks.len(),
            report.family_alpha,
            report.fit_checks,
            report.per_check_alpha
        ),
        rows,
        images: images_in(dir, &pngs_in(dir), caption),
        notes: Vec::new(),
        run: RunInfo::here(),
    };
    write(dir, &page).map_err(rt)
}

/// A suite that reports named pass/fail checks and a Markdown summary (calibration, compare,
/// shader), with the figures under `figures`.
pub(super) fn suite_report(
    dir: &Path,
    title: &str,
    checks: Vec<Row>,
    figures: &Path,
    markdown: &str,
) -> Result<PathBuf, CliError> {
    let passed = checks.iter().all(|c| c.passed);
    let failed = checks.iter().filter(|c| !c.passed).count();
    let images: Vec<Image> = images_in(dir, &pngs_in(figures), caption);
    let page = Page {
        title: title.to_owned(),
        passed,
        headline: format!("{} checks, {failed} failed", checks.len()),
        rows: checks,
        images,
        notes: vec![markdown.to_owned()],
        run: RunInfo::here(),
    };
    write(dir, &page).map_err(rt)
}

/// Previews embedded per page at most (data URIs keep the page self-contained).
const MAX_PREVIEWS: usize = 48;

/// `dataset verify --html DIR`: problems first, then one row per listed file with its SHA-256
/// and size, and the items' PNG previews embedded.
pub(super) fn verify_report(
    out: &Path,
    dataset: &Path,
    report: &camsim_lab::dataset::VerifyReport,
) -> Result<PathBuf, CliError> {
    use base64::Engine;
    let mut rows: Vec<Row> = report
        .problems
        .iter()
        .map(|p| Row {
            group: "problem".into(),
            name: p.to_string(),
            passed: false,
            ..Row::default()
        })
        .collect();
    let mut images = Vec::new();
    for item in &report.entries {
        for f in &item.files {
            let bad = report
                .problems
                .iter()
                .any(|p| p.to_string().contains(&f.path));
            rows.push(Row {
                group: format!("item {}", item.id),
                name: f.path.clone(),
                statistic: Some(f.size_bytes as f64),
                passed: !bad,
                detail: format!("{} sha256 {}", f.kind, f.sha256),
                ..Row::default()
            });
            if f.path.ends_with(".png")
                && images.len() < MAX_PREVIEWS
                && let Ok(bytes) = std::fs::read(dataset.join(&f.path))
            {
                images.push(Image {
                    src: format!(
                        "data:image/png;base64,{}",
                        base64::engine::general_purpose::STANDARD.encode(bytes)
                    ),
                    caption: format!("item {}: {}", item.id, f.path),
                });
            }
        }
    }
    rows.sort_by_key(|r| r.passed); // failures first, stable
    let page = Page {
        title: format!("camsim dataset verify {}", dataset.display()),
        passed: report.is_clean(),
        headline: format!(
            "{} items, {} files re-hashed, {} re-rendered, {} problems (statistic column: size in bytes)",
            report.items,
            report.files_checked,
            report.rerendered.len(),
            report.problems.len()
        ),
        rows,
        images,
        notes: Vec::new(),
        run: RunInfo::here(),
    };
    camsim::io::create_dir_all(out).map_err(rt)?;
    write(out, &page).map_err(rt)
}
