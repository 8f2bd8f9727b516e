//! The HTML reports in a real browser: Debian's `chromium --headless` loads each report camsim
//! writes (validate, check-image --out, a suite), and the test checks that no script raised an
//! error, that every `<img>` decoded (`naturalWidth > 0`), that sorting and filtering the table
//! work, and that a screenshot of the page is not blank. Skipped, with a message, only where
//! chromium is not installed and CI is not set (`.ci/run` installs it).

use crate::cli_common;
use camsim::io::write_exr_channels;
use camsim::oracle::{convert::layered_from_scene, image::integrate_image};
use camsim::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::Command;

const SCENE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/scenes/oracle_squeeze.json"
);

fn chromium() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser"].iter().find_map(|name| {
        std::env::var_os("PATH").and_then(|paths| {
            std::env::split_paths(&paths)
                .map(|d| d.join(name))
                .find(|p| p.is_file())
        })
    });
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but chromium is missing: .ci/run installs it (apt-get install -y chromium)"
        );
        eprintln!(
            "SKIPPED: chromium is not installed (apt-get install chromium); the HTML reports were not loaded in a browser"
        );
    }
    found
}

/// A page beside the report that loads it in an iframe and writes what it finds into the DOM:
/// images that did not decode, and whether sorting and filtering ran.
const PROBE: &str = r#"<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="r" src="index.html" style="width:1200px;height:900px"></iframe><script>
document.getElementById('r').addEventListener('load', () => {
  const out = document.getElementById('result');
  try {
    const d = document.getElementById('r').contentDocument;
    const imgs = [...d.images];
    const bad = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src);
    const th = d.querySelectorAll('#checks th');
    th[4].click(); th[4].click();
    const f = d.getElementById('filter');
    f.value = 'zzz-no-such-check'; f.dispatchEvent(new Event('input'));
    const shown = [...d.querySelectorAll('#checks tbody tr')].filter(r => !r.hidden).length;
    f.value = ''; f.dispatchEvent(new Event('input'));
    out.textContent = 'images=' + imgs.length + ' undecoded=' + JSON.stringify(bad) + ' shown_after_filter=' + shown;
  } catch (e) { out.textContent = 'probe error: ' + e; }
});
</script></body></html>"#;

fn browser(chrome: &Path, args: &[&str], page: &Path) -> (String, String) {
    let out = Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--allow-file-access-from-files",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=5000",
            "--window-size=1280,1000",
        ])
        .args(args)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Console errors in chromium's log: uncaught exceptions and `console.error`.
fn console_errors(log: &str) -> Vec<&str> {
    log.lines()
        .filter(|l| l.contains("CONSOLE") && (l.contains("Uncaught") || l.contains("Error")))
        .collect()
}

/// Load `dir/index.html` and check it.
fn check_report(chrome: &Path, dir: &Path, min_images: usize) {
    let index = dir.join("index.html");
    assert!(index.is_file(), "{} missing", index.display());
    let probe = dir.join("probe.html");
    std::fs::write(&probe, PROBE).unwrap();
    // One browser start per report: the DOM after the probe ran, and a screenshot of the page
    // with the report in its frame.
    let shot = dir.join("screenshot.png");
    let shot_flag = format!("--screenshot={}", shot.display());
    let (dom, log) = browser(chrome, &["--dump-dom", &shot_flag], &probe);
    let errors = console_errors(&log);
    assert!(errors.is_empty(), "console errors: {errors:?}");
    let result = dom
        .split("<pre id=\"result\">")
        .nth(1)
        .and_then(|s| s.split("</pre>").next())
        .unwrap_or_default();
    assert!(
        result.contains("undecoded=[]"),
        "{}: {result}",
        dir.display()
    );
    assert!(result.contains("shown_after_filter=0"), "{result}");
    let images: usize = result
        .split("images=")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!(images >= min_images, "{images} images in {}", dir.display());
    assert_not_blank(&shot);
}

fn assert_not_blank(png_path: &Path) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png_path).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = &buf[..info.buffer_size()];
    let first = &px[..3];
    let differing = px
        .chunks(info.color_type.samples())
        .filter(|p| &p[..3] != first)
        .count();
    assert!(
        differing > px.len() / 200,
        "{}: {differing} non-background pixels",
        png_path.display()
    );
}

fn tmp(name: &str) -> PathBuf {
    cli_common::tmp_in("html_reports", name)
}

/// The oracle mean plus `offset`: a wrong image the judge rejects.
fn offset_image(path: &Path, offset: f64) {
    let l = layered_from_scene(&Scene::load(Path::new(SCENE)).unwrap()).unwrap();
    let e = integrate_image(&l, 1e-5);
    let ch = |c: usize| {
        e.mean
            .iter()
            .map(|m| (m[c] + offset) as f32)
            .collect::<Vec<f32>>()
    };
    write_exr_channels(
        path,
        e.width as usize,
        e.height as usize,
        vec![("R", ch(0)), ("G", ch(1)), ("B", ch(2))],
        &camsim::io::ExrHeader::default(),
    )
    .unwrap();
}

#[test]
fn every_report_loads_in_chromium_without_errors_and_its_images_decode() {
    let Some(chrome) = chromium() else { return };
    let bad = tmp("bad.exr");
    offset_image(&bad, 0.02);
    let diag = tmp("check-image");
    let (code, text) = cli_common::camsim_text(&[
        "check-image",
        SCENE,
        bad.to_str().unwrap(),
        "--spp",
        "4096",
        "--no-fit",
        "--out",
        diag.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{text}");
    check_report(&chrome, &diag, 2);
    // compare --out writes the same page under its own title.
    let cmp = tmp("compare");
    let (code, text) = cli_common::camsim_text(&[
        "compare",
        bad.to_str().unwrap(),
        bad.to_str().unwrap(),
        "--spp-a",
        "4096",
        "--spp-b",
        "4096",
        "--sample-max",
        "2",
        "--out",
        cmp.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    let title = |dir: &Path| std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(title(&diag).contains("camsim image verdict"));
    assert!(title(&cmp).contains("camsim compare verdict"));
    let val = tmp("validate");
    let (code, text) = cli_common::camsim_text(&[
        "validate",
        "--group",
        "optics",
        "--group",
        "shutter",
        "--seeds",
        "1",
        "--out",
        val.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    check_report(&chrome, &val, 5);
}

/// `validate --suite calibration|compare --figures-from JSON` redraws a stored campaign's figures
/// and page without running it (the committed reports: hours of work), and the page loads.
#[test]
fn stored_suite_reports_are_redrawn_and_their_pages_load_in_chromium() {
    let chrome = chromium();
    let repo = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    for (suite, figures) in [("calibration", 16), ("compare", 5)] {
        let json = format!("{repo}/validation/{suite}/{suite}.json");
        let out = tmp(&format!("{suite}-figures-from"));
        let args = [
            "validate",
            "--suite",
            suite,
            "--figures-from",
            &json,
            "--out",
        ];
        let (code, text) = cli_common::camsim_text(&[&args[..], &[out.to_str().unwrap()]].concat());
        assert_eq!(code, 0, "{suite}: {text}");
        let pngs = std::fs::read_dir(out.join("figures"))
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension() == Some("png".as_ref()))
            .count();
        assert_eq!(pngs, figures, "{suite}");
        assert!(
            !out.join(format!("{suite}.json")).exists(),
            "the report is not rewritten"
        );
        // One suite page in the browser is enough: both are `html::suite_report`'s.
        if let (Some(chrome), "compare") = (&chrome, suite) {
            check_report(chrome, &out, figures);
        }
    }
    let missing = tmp("no-such-report.json");
    cli_common::assert_rejects(
        &[
            "validate",
            "--suite",
            "compare",
            "--figures-from",
            missing.to_str().unwrap(),
        ],
        None,
        "--figures-from",
    );
}
