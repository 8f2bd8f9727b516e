//! The diagnosis's accuracy and false-naming rate (`papers/diagnosis.md` §5), one command:
//!
//! `nice -n 19 env RAYON_NUM_THREADS=2 cargo run --locked --example diagnosis_accuracy` (dev profile,
//! optimised)
//!
//! writes `validation/diagnosis/results.json` and `results.md`:
//! - twins rendered by camsim's renderer with one camera parameter changed by hand (not through
//!   `changed_camera`): which parameter is named and whether the true value is in its interval;
//! - correct renders (several seeds per scene): how often anything is named at α = 1e-4, and the
//!   per-test p-values' calibration at 0.01 and 0.05;
//! - the stored Mitsuba 3 and Cycles references of `data/` (correct renders by other renderers);
//! - the stored references judged under a changed scene (the twins of `data/`);
//! - the wall and CPU time of a full diagnosis on a 96×64 image at 1024 spp.
//!
//! `-- --seeds N` sets the correct renders per scene (default 40); `-- --section NAME` (`twins`,
//! `stored_twins`, `correct`, `stored`, `speed`) runs one section and prints it without writing;
//! `-- --twin LABEL` diagnoses the twins whose label contains LABEL and prints every row.

use camsim::io::{SampleType, read_exr};
use camsim::ops::{Diagnose, JudgedImage};
use camsim::optics::{FocusSurface, Framing, ThinLens};
use camsim::oracle::diagnose::Diagnosis;
use camsim::render::{RenderOptions, render};
use camsim::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
use camsim::sampling::shutter::{Shutter, ShutterCurve};
use camsim::scene::Scene;
use std::path::Path;
use std::time::Instant;

const SPP: u32 = 1024;
/// Correct renders per scene for the false-naming rate (`--seeds N` changes it).
const CORRECT_SEEDS: u64 = 40;
/// Scenes of the false-naming measurement.
const CORRECT_SCENES: [&str; 5] = [
    "oracle_wide",
    "oracle_squeeze",
    "cycles_pentagon_bokeh",
    "oracle_polygon_near",
    "oracle_motion_trapezoid",
];
/// Scenes whose oracle is slow (moving layers): fit the shutter and the discrete alternatives.
const MOTION_ONLY: [&str; 4] = [
    "shutter_offset_s",
    "shutter_curve",
    "focus_surface",
    "framing",
];

fn scene(name: &str) -> Scene {
    let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::load(Path::new(&path)).expect("scene loads")
}

fn rendered(s: &Scene, seed: u64) -> Vec<[f64; 3]> {
    let img = render(
        s,
        &RenderOptions {
            spp: Some(SPP),
            seed: Some(seed),
            ..RenderOptions::default()
        },
    );
    img.rgb.iter().map(|p| p.map(f64::from)).collect()
}

fn diagnosed(s: &Scene, rgb: &[[f64; 3]], spp: u32, only: &[&str]) -> (Diagnosis, f64) {
    let image = JudgedImage {
        width: s.camera.width_px,
        height: s.camera.height_px,
        rgb,
        sample_types: [SampleType::F32; 3],
        accumulator: None,
    };
    let request = Diagnose {
        only: only.iter().map(|p| (*p).to_string()).collect(),
        ..Diagnose::new(spp)
    };
    let t = Instant::now();
    let d = request.run(s, &image, None).expect("diagnosis runs");
    (d, t.elapsed().as_secs_f64())
}

fn lens_scaled(s: &Scene, k: f64) -> Scene {
    let mut b = s.clone();
    let l = s.camera.lens;
    b.camera.lens = ThinLens::new(
        l.focal_length_m(),
        l.aperture_diameter_m() * k,
        l.focus_distance_m(),
    )
    .expect("valid lens");
    b
}

fn refocused(s: &Scene, k: f64) -> Scene {
    let mut b = s.clone();
    let l = s.camera.lens;
    b.camera.lens = l
        .with_focus_distance(l.focus_distance_m() * k)
        .expect("valid");
    b
}

fn rotated(s: &Scene, delta: f64) -> Scene {
    let mut b = s.clone();
    let mut spec = s.camera.aperture.spec().clone();
    if let ShapeSpec::Polygon { rotation_deg, .. } = &mut spec.shape {
        *rotation_deg += delta;
    }
    b.camera.aperture = Aperture::new(&spec).expect("valid");
    b
}

fn squeeze_on_y(s: &Scene) -> Scene {
    let sq = s.camera.aperture.squeeze();
    let mut b = lens_scaled(s, 1.0 / sq);
    let mut spec: ApertureSpec = s.camera.aperture.spec().clone();
    spec.squeeze = 1.0 / sq;
    b.camera.aperture = Aperture::new(&spec).expect("valid");
    b
}

fn curve(s: &Scene, c: ShutterCurve) -> Scene {
    let mut b = s.clone();
    let sh = s.camera.shutter.as_ref().expect("a shutter");
    b.camera.shutter = Some(Shutter::new(sh.open_s(), sh.close_s(), c).expect("valid"));
    b
}

fn shifted(s: &Scene, share: f64) -> Scene {
    let mut b = s.clone();
    let sh = s.camera.shutter.as_ref().expect("a shutter");
    b.camera.shutter = Some(sh.shifted(share * sh.duration_s()).expect("valid"));
    b
}

/// A twin: its label, the scene, the changed scene, the parameter that was changed, and its true
/// value (continuous).
struct Twin {
    label: &'static str,
    scene: &'static str,
    changed: Scene,
    parameter: &'static str,
    truth: Option<f64>,
}

fn twins() -> Vec<Twin> {
    let pent = scene("cycles_pentagon_bokeh");
    let sq = scene("oracle_squeeze");
    let wide = scene("oracle_wide");
    let trap = scene("oracle_motion_trapezoid");
    let boxm = scene("oracle_motion_box");
    let s1 = pent.camera.lens.focus_distance_m();
    let mut plane_to_sphere = wide.clone();
    plane_to_sphere.camera.focus_surface = FocusSurface::Sphere;
    let mut focal = pent.clone();
    focal.camera.framing = Framing::FocalLength;
    let triangle = camsim::sampling::shutter::Triangle::new(0.5).expect("valid");
    let d_box = boxm
        .camera
        .shutter
        .as_ref()
        .map_or(0.0, Shutter::duration_s);
    vec![
        Twin {
            label: "aperture +3 %",
            scene: "cycles_pentagon_bokeh",
            changed: lens_scaled(&pent, 1.03),
            parameter: "aperture_scale",
            truth: Some(1.03),
        },
        Twin {
            label: "aperture +2 %",
            scene: "cycles_pentagon_bokeh",
            changed: lens_scaled(&pent, 1.02),
            parameter: "aperture_scale",
            truth: Some(1.02),
        },
        Twin {
            label: "diameter as radius (×2)",
            scene: "cycles_pentagon_bokeh",
            changed: lens_scaled(&pent, 2.0),
            parameter: "aperture_scale",
            truth: Some(2.0),
        },
        Twin {
            label: "focus +3 %",
            scene: "cycles_pentagon_bokeh",
            changed: refocused(&pent, 1.03),
            parameter: "focus_distance_m",
            truth: Some(1.03 * s1),
        },
        Twin {
            label: "rotation +5°",
            scene: "cycles_pentagon_bokeh",
            changed: rotated(&pent, 5.0),
            parameter: "blade_rotation_deg",
            truth: Some(25.0),
        },
        Twin {
            label: "rotation +π/n (36°)",
            scene: "cycles_pentagon_bokeh",
            changed: rotated(&pent, 36.0),
            parameter: "blade_rotation_deg",
            truth: Some(56.0),
        },
        Twin {
            label: "focal-length framing",
            scene: "cycles_pentagon_bokeh",
            changed: focal,
            parameter: "framing",
            truth: None,
        },
        Twin {
            label: "squeeze on y",
            scene: "oracle_squeeze",
            changed: squeeze_on_y(&sq),
            parameter: "squeeze_axis",
            truth: None,
        },
        Twin {
            label: "sphere focus",
            scene: "oracle_wide",
            changed: plane_to_sphere,
            parameter: "focus_surface",
            truth: None,
        },
        Twin {
            label: "box instead of trapezoid",
            scene: "oracle_motion_trapezoid",
            changed: curve(&trap, ShutterCurve::Box),
            parameter: "shutter_curve",
            truth: None,
        },
        Twin {
            label: "triangle instead of box",
            scene: "oracle_motion_box",
            changed: curve(&boxm, ShutterCurve::Triangle(triangle)),
            parameter: "shutter_curve",
            truth: None,
        },
        Twin {
            label: "shutter shifted by d/2",
            scene: "oracle_motion_box",
            changed: shifted(&boxm, 0.5),
            parameter: "shutter_offset_s",
            truth: Some(0.5 * d_box),
        },
    ]
}

fn only_for(s: &Scene) -> &'static [&'static str] {
    if camsim::oracle::convert::layered_from_scene(s).is_ok_and(|l| l.has_motion()) {
        &MOTION_ONLY
    } else {
        &[]
    }
}

/// Write what is measured so far (each section as it completes), atomically.
fn write_partial(root: &Path, md: &str, json: &serde_json::Value) {
    let out = root.join("validation/diagnosis");
    std::fs::create_dir_all(&out).expect("output directory");
    let text = serde_json::to_string_pretty(json).expect("json");
    camsim::io::write_bytes_atomic(&out.join("results.json"), text.as_bytes()).expect("write json");
    camsim::io::write_bytes_atomic(&out.join("results.md"), md.as_bytes()).expect("write md");
}

fn row_json(d: &Diagnosis, seconds: f64) -> serde_json::Value {
    serde_json::json!({ "seconds": seconds, "diagnosis": d })
}

fn big_pentagon() -> Scene {
    let mut big = scene("cycles_pentagon_bokeh");
    big.camera.width_px = 96;
    big.camera.height_px = 64;
    big.camera.sensor_width_m *= 1.5;
    big
}

fn print_diagnosis(label: &str, d: &Diagnosis, secs: f64, cpu: f64) {
    println!(
        "{label}: {secs:.2} s wall, {cpu:.2} s cpu, {} evaluations, {} tests: {:?} {}",
        d.evaluations, d.tests, d.named, d.sentence
    );
    for r in &d.parameters {
        println!(
            "  {:<20} est {:?} ci {:?} alt {:?} Λ {:.3} p {:.4e}",
            r.parameter, r.estimate, r.interval, r.alternative, r.statistic, r.p_value
        );
    }
}

/// CPU seconds of this process (all threads).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let tail = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = tail
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    // utime, stime are fields 14 and 15 (1-based), i.e. 11 and 12 after the ")" (state is not numeric).
    f.get(10)
        .zip(f.get(11))
        .map_or(0.0, |(u, s)| (u + s) / 100.0)
}

/// A stored reference judged under a changed scene (the power twins of
/// `papers/cycles-conventions.md` and `tests/mitsuba_oracle.rs`): the diagnosis must name the
/// parameter that was changed, and its interval must hold the reference's true value.
struct StoredTwin {
    label: &'static str,
    reference: &'static str,
    scene: &'static str,
    changed: fn(&Scene) -> Scene,
    parameter: &'static str,
    truth: Option<f64>,
    /// The parameters tried (empty: as for the scene); the moving Cycles scene's circle aperture
    /// takes the oracle's quadrature path, ~10 s per trial camera here, so it tries the curves.
    only: &'static [&'static str],
}

fn framing_swapped(s: &Scene) -> Scene {
    let mut b = s.clone();
    b.camera.framing = match s.camera.framing {
        Framing::Physical => Framing::FocalLength,
        Framing::FocalLength => Framing::Physical,
    };
    b
}

fn stored_twins() -> Vec<StoredTwin> {
    vec![
        StoredTwin {
            label: "Cycles pentagon judged with rotation + π/n",
            reference: "data/cycles/cycles_pentagon_bokeh.exr",
            scene: "cycles_pentagon_bokeh",
            changed: |s| rotated(s, 36.0),
            parameter: "blade_rotation_deg",
            truth: Some(20.0),
            only: &[],
        },
        StoredTwin {
            label: "Cycles anamorphic judged with the squeeze on y",
            reference: "data/cycles/cycles_anamorphic.exr",
            scene: "cycles_anamorphic",
            changed: squeeze_on_y,
            parameter: "squeeze_axis",
            truth: None,
            only: &[],
        },
        StoredTwin {
            label: "Cycles hexagon (physical) judged as focal_length",
            reference: "data/cycles/cycles_hexagon_physical.exr",
            scene: "cycles_hexagon_physical",
            changed: framing_swapped,
            parameter: "framing",
            truth: None,
            only: &[],
        },
        StoredTwin {
            label: "Cycles hexagon (focal_length) judged as physical",
            reference: "data/cycles/cycles_hexagon_focal.exr",
            scene: "cycles_hexagon_focal",
            changed: framing_swapped,
            parameter: "framing",
            truth: None,
            only: &[],
        },
        StoredTwin {
            label: "Cycles triangle shutter judged as a box",
            reference: "data/cycles/cycles_motion_triangle.exr",
            scene: "cycles_motion_triangle",
            changed: |s| curve(s, ShutterCurve::Box),
            parameter: "shutter_curve",
            truth: None,
            only: &["shutter_curve"],
        },
        StoredTwin {
            label: "Mitsuba DoF layers judged with the aperture × 1.05",
            reference: "data/mitsuba/mitsuba_dof_layers.exr",
            scene: "mitsuba_dof_layers",
            changed: |s| lens_scaled(s, 1.05),
            parameter: "aperture_scale",
            truth: Some(1.0 / 1.05),
            only: &[],
        },
    ]
}

/// Whether `v` lies in `[lo, hi]`, modulo `period` when given.
fn covers(lo: f64, hi: f64, v: f64, period: Option<f64>) -> bool {
    match period {
        Some(p) => {
            let shift = ((lo - v) / p).ceil() * p;
            v + shift <= hi
        }
        None => lo <= v && v <= hi,
    }
}

/// Whether the true value `truth` lies in the interval of `parameter` (`None`: no truth).
fn truth_in_interval(
    d: &Diagnosis,
    s: &Scene,
    parameter: &str,
    truth: Option<f64>,
) -> Option<bool> {
    let v = truth?;
    let row = d.parameters.iter().find(|r| r.parameter == parameter)?;
    let [lo, hi] = row.interval?;
    // A polygonal iris's rotation is defined modulo one blade step.
    let period = match s.camera.aperture.spec().shape {
        ShapeSpec::Polygon { blades, .. } | ShapeSpec::Rounded { blades, .. }
            if parameter == "blade_rotation_deg" =>
        {
            Some(360.0 / f64::from(blades))
        }
        _ => None,
    };
    Some(covers(lo, hi, v, period))
}

fn yes_no(inside: Option<bool>) -> String {
    inside.map_or(
        "–".into(),
        |c| if c { "yes".into() } else { "**no**".into() },
    )
}

/// The image of a stored reference, the scene's size, or why not.
fn stored_rgb(root: &Path, reference: &str) -> Vec<[f64; 3]> {
    let exr = read_exr(&root.join(reference)).expect("stored exr");
    exr.rgb(["R", "G", "B"]).expect("rgb")
}

/// The stored references' sample count (their manifests).
fn stored_spp(root: &Path, reference: &str) -> u32 {
    let dir = Path::new(reference).parent().expect("a directory");
    let text = std::fs::read_to_string(root.join(dir).join("manifest.json")).expect("manifest");
    let m: serde_json::Value = serde_json::from_str(&text).expect("manifest json");
    m["spp"].as_u64().map_or(4096, |n| n as u32)
}

/// Upper end of the two-sided 95 % Clopper–Pearson interval of `k` events in `n` trials.
fn upper_95(k: usize, n: usize) -> f64 {
    use statrs::distribution::{Beta, ContinuousCDF};
    if k >= n {
        return 1.0;
    }
    Beta::new(k as f64 + 1.0, (n - k) as f64).map_or(1.0, |b| b.inverse_cdf(0.975))
}

fn loadavg() -> String {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    load.split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ")
}

fn revision(root: &Path) -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .current_dir(root)
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|r| !r.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// What the run has measured so far: Markdown and JSON, rewritten after every section.
struct Report<'a> {
    root: &'a Path,
    /// Write the files (off when one section is run alone, to look at it).
    write: bool,
    md: String,
    json: serde_json::Map<String, serde_json::Value>,
}

impl Report<'_> {
    fn push(&mut self, key: &str, value: serde_json::Value) {
        self.json.insert(key.into(), value);
        if !self.write {
            return;
        }
        write_partial(
            self.root,
            &self.md,
            &serde_json::Value::Object(self.json.clone()),
        );
    }
}

fn twin_section(r: &mut Report<'_>) {
    r.md.push_str("## Twins rendered by camsim (one parameter changed by hand, 1024 spp)\n\n| twin | scene | changed | named | sentence | truth in interval | tests | s wall | s CPU |\n|---|---|---|---|---|---|---|---|---|\n");
    let (mut right, mut covered, mut n_truth, mut rows) = (0, 0, 0, Vec::new());
    let all = twins();
    for (i, t) in all.iter().enumerate() {
        let s = scene(t.scene);
        let img = rendered(&t.changed, 500 + i as u64);
        let c0 = cpu_seconds();
        let (d, secs) = diagnosed(&s, &img, SPP, only_for(&s));
        let cpu = cpu_seconds() - c0;
        right += usize::from(d.named == Some(t.parameter));
        let inside = truth_in_interval(&d, &s, t.parameter, t.truth);
        if let Some(c) = inside {
            n_truth += 1;
            covered += usize::from(c);
        }
        print_diagnosis(t.label, &d, secs, cpu);
        r.md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {secs:.1} | {cpu:.1} |\n",
            t.label,
            t.scene,
            t.parameter,
            d.named.unwrap_or("nothing"),
            d.sentence,
            yes_no(inside),
            d.tests
        ));
        let mut j = row_json(&d, secs);
        j["cpu_seconds"] = cpu.into();
        j["twin"] = t.label.into();
        j["scene"] = t.scene.into();
        j["changed"] = t.parameter.into();
        j["truth"] = t.truth.into();
        j["truth_in_interval"] = inside.into();
        rows.push(j);
        r.push("twins", rows.clone().into());
    }
    r.md.push_str(&format!(
        "\nNamed the changed parameter: {right} of {}; true value in the interval: {covered} of {n_truth}.\n\n",
        all.len()
    ));
    r.push("twins", rows.into());
}

fn stored_twin_section(r: &mut Report<'_>) {
    r.md.push_str("## Stored references of other renderers judged under a changed scene (the twins of `data/`)\n\nThe reference is a correct render of the scene; the diagnosis is told the changed scene, so it must name the changed parameter with the reference's true value in the interval. (The other twins of `papers/cycles-conventions.md`, radiance × 1.02, velocity × 1.1, a reversed rolling shutter, change no camera parameter the diagnosis fits.)\n\n| twin | reference | changed | named | sentence | truth in interval | s wall |\n|---|---|---|---|---|---|---|\n");
    let (mut right, mut rows) = (0, Vec::new());
    let all = stored_twins();
    for t in &all {
        let s = (t.changed)(&scene(t.scene));
        let rgb = stored_rgb(r.root, t.reference);
        let only = if t.only.is_empty() {
            only_for(&s)
        } else {
            t.only
        };
        let (d, secs) = diagnosed(&s, &rgb, stored_spp(r.root, t.reference), only);
        right += usize::from(d.named == Some(t.parameter));
        let inside = truth_in_interval(&d, &s, t.parameter, t.truth);
        print_diagnosis(t.label, &d, secs, 0.0);
        r.md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {secs:.1} |\n",
            t.label,
            t.reference,
            t.parameter,
            d.named.unwrap_or("nothing"),
            d.sentence,
            yes_no(inside)
        ));
        let mut j = row_json(&d, secs);
        j["twin"] = t.label.into();
        j["reference"] = t.reference.into();
        j["changed"] = t.parameter.into();
        j["truth"] = t.truth.into();
        j["truth_in_interval"] = inside.into();
        rows.push(j);
        r.push("stored_twins", rows.clone().into());
    }
    r.md.push_str(&format!(
        "\nNamed the changed parameter: {right} of {}.\n\n",
        all.len()
    ));
}

fn correct_section(r: &mut Report<'_>, seeds: u64) {
    r.md.push_str(&format!("## Correct renders: false naming at α = 1e-4\n\n{seeds} seeds per scene (seeds 9000…), camsim's renderer at 1024 spp, the scenes at their stored size. \"named anything\" is the family-wise false-naming count (expected α × renders); the p-value columns check each test's calibration (a calibrated or conservative test has at most 5 % and 1 % below those levels).\n\n| scene | size | tests per diagnosis | renders | named anything | p < 0.05 | p < 0.01 | smallest p | s wall per diagnosis |\n|---|---|---|---|---|---|---|---|---|\n"));
    let (mut total, mut named_any, mut p05, mut p01, mut pn) = (0, 0, 0, 0, 0);
    let mut rows = Vec::new();
    for name in CORRECT_SCENES {
        let s = scene(name);
        let (mut a, mut b, mut c, mut n, mut secs, mut tests) = (0, 0, 0, 0, 0.0, 0);
        let mut smallest = 1.0f64;
        for seed in 0..seeds {
            let img = rendered(&s, 9000 + seed);
            let (d, t) = diagnosed(&s, &img, SPP, only_for(&s));
            secs += t;
            tests = d.tests;
            a += usize::from(d.named.is_some());
            for row in &d.parameters {
                n += 1;
                b += usize::from(row.p_value < 0.05);
                c += usize::from(row.p_value < 0.01);
                smallest = smallest.min(row.p_value);
            }
            let p: Vec<_> = d.parameters.iter().map(|x| serde_json::json!({ "parameter": x.parameter, "alternative": x.alternative, "p_value": x.p_value, "estimate": x.estimate })).collect();
            rows.push(serde_json::json!({ "scene": name, "seed": 9000 + seed, "seconds": t, "named": d.named, "tests": d.tests, "p_values": p }));
        }
        println!("{name}: {a} of {seeds} named anything; {b}/{n} p < 0.05, {c}/{n} p < 0.01");
        r.md.push_str(&format!(
            "| {name} | {}×{} | {tests} | {seeds} | {a} | {b} of {n} | {c} of {n} | {smallest:.2e} | {:.1} |\n",
            s.camera.width_px,
            s.camera.height_px,
            secs / seeds as f64
        ));
        total += seeds as usize;
        named_any += a;
        p05 += b;
        p01 += c;
        pn += n;
        r.push("correct", rows.clone().into());
    }
    r.md.push_str(&format!(
        "| all | | | {total} | {named_any} (rate ≤ {:.3}, 95 % Clopper–Pearson) | {p05} of {pn} ({:.3}) | {p01} of {pn} ({:.3}) | | |\n\n",
        upper_95(named_any, total),
        p05 as f64 / pn as f64,
        p01 as f64 / pn as f64
    ));
    r.push(
        "correct_summary",
        serde_json::json!({ "renders": total, "named_anything": named_any, "rate_upper_95": upper_95(named_any, total), "p_below_0.05": p05, "p_below_0.01": p01, "p_values": pn }),
    );
}

fn stored_section(r: &mut Report<'_>) {
    r.md.push_str("## Stored references of other renderers (correct renders, 4096 spp, QMC samplers)\n\nThe static references (the moving Cycles ones take the oracle's quadrature path, minutes per diagnosis here).\n\n| reference | named | sentence | s wall |\n|---|---|---|---|\n");
    let mut rows = Vec::new();
    for (dir, names) in [
        (
            "mitsuba",
            vec![
                "mitsuba_dof_layers",
                "mitsuba_checker",
                "mitsuba_conventions",
            ],
        ),
        (
            "cycles",
            vec![
                "cycles_pentagon_bokeh",
                "cycles_hexagon_physical",
                "cycles_hexagon_focal",
                "cycles_anamorphic",
            ],
        ),
    ] {
        for name in names {
            let s = scene(name);
            let reference = format!("data/{dir}/{name}.exr");
            if let Err(e) = camsim::oracle::convert::layered_from_scene(&s) {
                r.md.push_str(&format!(
                    "| {reference} | – | outside the oracle's class: {e} | |\n"
                ));
                continue;
            }
            let rgb = stored_rgb(r.root, &reference);
            let (d, t) = diagnosed(&s, &rgb, stored_spp(r.root, &reference), only_for(&s));
            println!("{name}: {:?}: {}", d.named, d.sentence);
            r.md.push_str(&format!(
                "| {reference} | {} | {} | {t:.1} |\n",
                d.named.unwrap_or("nothing"),
                d.sentence
            ));
            let mut j = row_json(&d, t);
            j["reference"] = reference.into();
            rows.push(j);
            r.push("stored", rows.clone().into());
        }
    }
    r.md.push('\n');
}

fn speed_section(r: &mut Report<'_>) {
    r.md.push_str(&format!(
        "## Speed on a 96×64 image\n\nA full diagnosis (every parameter that applies) of 96×64 renders of `cycles_pentagon_bokeh` (sensor widened to keep the pixel pitch) at 1024 spp, RAYON_NUM_THREADS={}, under `nice -n 19`, load average {} at the start of this section. Wall time is what the load left this process; CPU time is what the diagnosis costs.\n\n| image | tests | oracle integrations | named | s wall | s CPU |\n|---|---|---|---|---|---|\n",
        std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "default".into()),
        loadavg()
    ));
    let big = big_pentagon();
    let mut rows = Vec::new();
    for (label, changed) in [
        ("correct", big.clone()),
        ("aperture × 2", lens_scaled(&big, 2.0)),
        ("focus +3 %", refocused(&big, 1.03)),
    ] {
        let img = rendered(&changed, 77);
        let c0 = cpu_seconds();
        let (d, secs) = diagnosed(&big, &img, SPP, &[]);
        let cpu = cpu_seconds() - c0;
        print_diagnosis(&format!("96x64 {label}"), &d, secs, cpu);
        r.md.push_str(&format!(
            "| {label} | {} | {} | {} | {secs:.1} | {cpu:.1} |\n",
            d.tests,
            d.evaluations,
            d.named.unwrap_or("nothing")
        ));
        rows.push(serde_json::json!({ "image": label, "seconds": secs, "cpu_seconds": cpu, "evaluations": d.evaluations, "tests": d.tests, "named": d.named }));
    }
    r.md.push('\n');
    r.push("speed_96x64", rows.into());
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--twin") {
        let want = args.get(i + 1).cloned().unwrap_or_default();
        for (k, t) in twins()
            .iter()
            .enumerate()
            .filter(|(_, t)| t.label.contains(want.as_str()))
        {
            let s = scene(t.scene);
            let img = rendered(&t.changed, 500 + k as u64);
            let c0 = cpu_seconds();
            let (d, secs) = diagnosed(&s, &img, SPP, only_for(&s));
            print_diagnosis(t.label, &d, secs, cpu_seconds() - c0);
        }
        return;
    }
    let seeds = args
        .iter()
        .position(|a| a == "--seeds")
        .and_then(|i| args.get(i + 1))
        .and_then(|n| n.parse().ok())
        .unwrap_or(CORRECT_SEEDS);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let start_load = loadavg();
    let rev = revision(root);
    let mut r = Report {
        root,
        write: true,
        md: format!(
            "# Diagnosis accuracy and false naming\n\n`nice -n 19 env RAYON_NUM_THREADS=2 cargo run --locked --example diagnosis_accuracy` (papers/diagnosis.md §5), revision {rev}, load average {start_load} at the start (2 cores shared by several engineers). camsim renders with the independent sampler; α = 1e-4 family-wise (Šidák over each diagnosis's tests). Moving scenes fit only the shutter parameters and the discrete alternatives (`focus_surface`, `framing`): their oracle costs ~40 ms per trial camera.\n\n"
        ),
        json: serde_json::Map::new(),
    };
    r.json.insert("revision".into(), rev.into());
    r.json.insert("spp".into(), SPP.into());
    r.json.insert("loadavg_start".into(), start_load.into());
    if let Some(i) = args.iter().position(|a| a == "--section") {
        r.write = false;
        match args.get(i + 1).map(String::as_str) {
            Some("twins") => twin_section(&mut r),
            Some("stored_twins") => stored_twin_section(&mut r),
            Some("correct") => correct_section(&mut r, seeds),
            Some("stored") => stored_section(&mut r),
            _ => speed_section(&mut r),
        }
        println!("{}", r.md);
        return;
    }
    twin_section(&mut r);
    stored_twin_section(&mut r);
    stored_section(&mut r);
    speed_section(&mut r);
    correct_section(&mut r, seeds);
    let end = loadavg();
    r.md.push_str(&format!("Load average at the end: {end}.\n"));
    r.push("loadavg_end", end.into());
    println!("wrote {}", root.join("validation/diagnosis").display());
}
