//! One self-contained HTML page per run: the verdict first, a table of every check (statistic,
//! p, threshold, verdict) that sorts by a click on a heading and filters as you type, the
//! figures (files beside the page), and the command, revision, machine and time. No network:
//! the style and the few lines of script are inline. Every inserted text is escaped.

use camsim::io::{IoError, write_bytes_atomic};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The first line of every report (atomic writes replace only a file with camsim's first line).
pub const FIRST_LINE: &str = "<!DOCTYPE html><!-- camsim report -->";

/// One check of the table.
#[derive(Debug, Clone, Default)]
pub struct Row {
    /// Group (`aperture`, a scene, a dataset item).
    pub group: String,
    /// The check's name.
    pub name: String,
    /// Its statistic, if it has one.
    pub statistic: Option<f64>,
    /// Its p-value, if it has one.
    pub p_value: Option<f64>,
    /// The level the p-value is compared with (or the statistic's threshold).
    pub threshold: Option<f64>,
    /// Whether the check passed.
    pub passed: bool,
    /// What the check is, or why it failed.
    pub detail: String,
}

/// A figure shown on the page.
#[derive(Debug, Clone)]
pub struct Image {
    /// `src`: a path relative to the page, or a `data:` URI.
    pub src: String,
    /// The caption under it.
    pub caption: String,
}

/// Where and when the run happened.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// The command line.
    pub command: String,
    /// The git revision camsim was built from.
    pub revision: String,
    /// Host, OS, architecture and cores.
    pub machine: String,
    /// UTC time, ISO 8601.
    pub time_utc: String,
}

impl RunInfo {
    /// This process: its command line, camsim's build revision, this machine, now.
    #[must_use]
    pub fn here() -> Self {
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .map(|h| h.trim().to_owned())
            .unwrap_or_else(|_| "unknown host".into());
        let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        Self {
            command: std::env::args().collect::<Vec<_>>().join(" "),
            revision: camsim::io::git_revision().unwrap_or_else(|| "unknown".into()),
            machine: format!(
                "{host} ({} {}, {cores} cores)",
                std::env::consts::OS,
                std::env::consts::ARCH
            ),
            time_utc: utc_now(),
        }
    }
}

/// Now as `YYYY-MM-DDTHH:MM:SSZ`.
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    utc_from_unix(secs)
}

/// Civil date of a Unix time (Hinnant, "chrono-Compatible Low-Level Date Algorithms",
/// `civil_from_days`).
fn utc_from_unix(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// A page.
#[derive(Debug, Clone)]
pub struct Page {
    /// The page's title (`camsim validate`).
    pub title: String,
    /// The overall verdict.
    pub passed: bool,
    /// One line under the verdict (counts, the level).
    pub headline: String,
    /// Every check.
    pub rows: Vec<Row>,
    /// The figures.
    pub images: Vec<Image>,
    /// Preformatted text shown after the figures (a summary table in Markdown).
    pub notes: Vec<String>,
    /// Where and when.
    pub run: RunInfo,
}

/// `s` safe inside HTML text and double-quoted attributes.
#[must_use]
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;color:#222}\
.verdict{font-size:2em;font-weight:bold;padding:.3em .6em;display:inline-block;border-radius:.2em}\
.pass{background:#d7f0d7;color:#1a5e1a}.fail{background:#f6d3d3;color:#8b1a1a}\
table{border-collapse:collapse;font-size:.9em}th,td{border:1px solid #ccc;padding:.2em .5em}\
th{background:#eee;cursor:pointer}tr.failed td{background:#fbeaea}td.num{text-align:right;font-family:monospace}\
figure{display:inline-block;margin:.5em;vertical-align:top}figure img{max-width:100%;border:1px solid #ddd}\
figcaption{font-size:.85em;max-width:40em}pre{background:#f6f6f6;padding:.5em;overflow-x:auto}\
dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}dt{font-weight:bold}";

/// Sort on a heading's click (numbers by `data-v`), filter on input; failures-only checkbox.
const SCRIPT: &str = "const t=document.getElementById('checks'),b=t.tBodies[0];\
t.querySelectorAll('th').forEach((h,i)=>h.addEventListener('click',()=>{\
const up=h.dataset.up!=='1';h.dataset.up=up?'1':'0';\
const key=r=>{const c=r.cells[i];return c.dataset.v!==undefined?parseFloat(c.dataset.v):c.textContent};\
[...b.rows].sort((x,y)=>{const a=key(x),c=key(y);return (a<c?-1:a>c?1:0)*(up?1:-1)}).forEach(r=>b.appendChild(r))}));\
const f=document.getElementById('filter'),o=document.getElementById('failed');\
function apply(){const q=f.value.toLowerCase();[...b.rows].forEach(r=>{\
r.hidden=!(r.textContent.toLowerCase().includes(q)&&(!o.checked||r.classList.contains('failed')))})}\
f.addEventListener('input',apply);o.addEventListener('change',apply);";

fn num_cell(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("<td class=\"num\" data-v=\"{x:e}\">{x:.4e}</td>"),
        Some(x) => format!(
            "<td class=\"num\" data-v=\"0\">{}</td>",
            escape(&x.to_string())
        ),
        None => "<td class=\"num\" data-v=\"-1\">–</td>".into(),
    }
}

/// The page as HTML.
#[must_use]
pub fn render(page: &Page) -> String {
    let (class, word) = if page.passed {
        ("pass", "PASS")
    } else {
        ("fail", "FAIL")
    };
    let failed = page.rows.iter().filter(|r| !r.passed).count();
    let mut h = format!(
        "{FIRST_LINE}\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>\n<h1>{}</h1>\n<p><span class=\"verdict {class}\">{word}</span></p>\n<p>{}</p>\n",
        escape(&page.title),
        escape(&page.title),
        escape(&page.headline)
    );
    let _ = write!(
        h,
        "<h2>Checks ({} rows, {failed} failed)</h2>\n<p><label>Filter <input id=\"filter\" type=\"search\"></label> <label><input id=\"failed\" type=\"checkbox\"> failures only</label> (click a heading to sort)</p>\n<table id=\"checks\"><thead><tr><th>verdict</th><th>group</th><th>check</th><th>statistic</th><th>p</th><th>threshold</th><th>detail</th></tr></thead><tbody>\n",
        page.rows.len()
    );
    for r in &page.rows {
        let _ = writeln!(
            h,
            "<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td>{}{}{}<td>{}</td></tr>",
            if r.passed { "passed" } else { "failed" },
            if r.passed { "pass" } else { "FAIL" },
            escape(&r.group),
            escape(&r.name),
            num_cell(r.statistic),
            num_cell(r.p_value),
            num_cell(r.threshold),
            escape(&r.detail)
        );
    }
    h.push_str("</tbody></table>\n");
    if !page.images.is_empty() {
        h.push_str("<h2>Figures</h2>\n");
    }
    for im in &page.images {
        let _ = writeln!(
            h,
            "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
            escape(&im.src),
            escape(&im.caption),
            escape(&im.caption)
        );
    }
    for n in &page.notes {
        let _ = writeln!(h, "<pre>{}</pre>", escape(n));
    }
    let run = &page.run;
    let _ = write!(
        h,
        "<h2>Run</h2>\n<dl><dt>command</dt><dd><code>{}</code></dd><dt>revision</dt><dd><code>{}</code></dd><dt>machine</dt><dd>{}</dd><dt>time</dt><dd>{}</dd></dl>\n<script>{SCRIPT}</script>\n</body></html>\n",
        escape(&run.command),
        escape(&run.revision),
        escape(&run.machine),
        escape(&run.time_utc)
    );
    h
}

/// Write `dir/index.html` atomically; returns its path.
///
/// # Errors
/// The OS's.
pub fn write(dir: &Path, page: &Page) -> Result<PathBuf, IoError> {
    let path = dir.join("index.html");
    write_bytes_atomic(&path, render(page).as_bytes())?;
    Ok(path)
}

/// `paths`' file names relative to `dir`, as images captioned by their stem (PNGs only: the
/// SVGs beside them are for papers).
#[must_use]
pub fn images_in(dir: &Path, paths: &[PathBuf], caption: impl Fn(&str) -> String) -> Vec<Image> {
    paths
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .filter_map(|p| {
            let rel = p.strip_prefix(dir).unwrap_or(p);
            let stem = p.file_stem()?.to_string_lossy().into_owned();
            Some(Image {
                src: rel.to_string_lossy().into_owned(),
                caption: caption(&stem),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_the_verdict_comes_first() {
        let page = Page {
            title: "t <b>".into(),
            passed: false,
            headline: "a & b".into(),
            rows: vec![Row {
                name: "<script>x</script>".into(),
                p_value: Some(1e-9),
                ..Row::default()
            }],
            images: vec![],
            notes: vec![],
            run: RunInfo::here(),
        };
        let h = render(&page);
        assert!(h.starts_with(FIRST_LINE));
        assert!(!h.contains("<script>x") && h.contains("&lt;script&gt;x"));
        assert!(h.contains("t &lt;b&gt;") && h.contains("a &amp; b"));
        assert!(h.find("FAIL").unwrap() < h.find("<table").unwrap());
        assert!(h.contains("data-v=\"1e-9\""));
    }

    #[test]
    fn unix_times_become_civil_dates() {
        assert_eq!(utc_from_unix(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc_from_unix(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc_from_unix(1_798_148_292), "2026-12-24T21:38:12Z");
    }
}
