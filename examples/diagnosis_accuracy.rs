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
//! - the wall time of a full diagnosis on a 96×64 image at 1024 spp.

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
/// Correct renders per scene for the false-naming rate.
const CORRECT_SEEDS: u64 = 3;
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
    if camsim::oracle::layered_from_scene(s).is_ok_and(|l| l.has_motion()) {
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

/// A full diagnosis of a 96×64 render of `cycles_pentagon_bokeh` (sensor widened to keep the
/// pixel pitch): the diagnosis and its wall time.
fn speed_run() -> (Diagnosis, f64) {
    let big = big_pentagon();
    let img = rendered(&big, 77);
    diagnosed(&big, &img, SPP, &[])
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
    let f: Vec<f64> = tail.split_whitespace().filter_map(|x| x.parse().ok()).collect();
    // utime, stime are fields 14 and 15 (1-based), i.e. 11 and 12 after the ")" (state is not numeric).
    f.get(10).zip(f.get(11)).map_or(0.0, |(u, s)| (u + s) / 100.0)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--twin") {
        let want = args.get(i + 1).cloned().unwrap_or_default();
        for (k, t) in twins().iter().enumerate().filter(|(_, t)| t.label.contains(want.as_str())) {
            let s = scene(t.scene);
            let img = rendered(&t.changed, 500 + k as u64);
            let c0 = cpu_seconds();
            let (d, secs) = diagnosed(&s, &img, SPP, only_for(&s));
            print_diagnosis(t.label, &d, secs, cpu_seconds() - c0);
        }
        return;
    }
    if std::env::args().any(|a| a == "--speed-only") {
        let big = big_pentagon();
        let mut sphere = big.clone();
        sphere.camera.focus_surface = FocusSurface::Sphere;
        let f1 = big.camera.lens.focus_distance_m();
        let _ = f1;
        for (label, changed) in [
            ("correct", big.clone()),
            ("aperture +3 %", lens_scaled(&big, 1.03)),
            ("aperture x2", lens_scaled(&big, 2.0)),
            ("focus +3 %", refocused(&big, 1.03)),
            ("rotation +5", rotated(&big, 5.0)),
            ("sphere", sphere),
        ] {
            let img = rendered(&changed, 77);
            let c0 = cpu_seconds();
            let (d, secs) = diagnosed(&big, &img, SPP, &[]);
            print_diagnosis(&format!("96x64 {label}"), &d, secs, cpu_seconds() - c0);
        }
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut md = String::from(
        "# Diagnosis accuracy and false naming\n\n`nice -n 19 env RAYON_NUM_THREADS=2 cargo run --example diagnosis_accuracy` (papers/diagnosis.md §5). camsim renders at 1024 spp, independent sampler; α = 1e-4 family-wise (Šidák over each diagnosis's tests). Moving scenes fit only the shutter parameters and the discrete alternatives (their oracle is ~100× slower per trial).\n\n",
    );
    let mut json_twins = Vec::new();
    md.push_str("## Twins (one parameter changed by hand)\n\n| twin | scene | changed | named | sentence | truth in interval | tests | s |\n|---|---|---|---|---|---|---|---|\n");
    let (mut right, mut covered, mut n_truth) = (0, 0, 0);
    let all = twins();
    for (i, t) in all.iter().enumerate() {
        let s = scene(t.scene);
        let img = rendered(&t.changed, 500 + i as u64);
        let (d, secs) = diagnosed(&s, &img, SPP, only_for(&s));
        let ok = d.named == Some(t.parameter);
        right += usize::from(ok);
        let inside = t.truth.map(|v| {
            let row = d.parameters.iter().find(|r| r.parameter == t.parameter);
            let [lo, hi] = row.and_then(|r| r.interval).unwrap_or([f64::NAN; 2]);
            let period = row
                .filter(|r| r.parameter == "blade_rotation_deg")
                .map(|_| 72.0);
            match period {
                Some(p) => {
                    let shift = ((lo - v) / p).ceil() * p;
                    v + shift <= hi
                }
                None => lo <= v && v <= hi,
            }
        });
        if let Some(c) = inside {
            n_truth += 1;
            covered += usize::from(c);
        }
        println!(
            "{}: named {:?} ({secs:.1} s): {}",
            t.label, d.named, d.sentence
        );
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {secs:.1} |\n",
            t.label,
            t.scene,
            t.parameter,
            d.named.unwrap_or("nothing"),
            d.sentence,
            inside.map_or("–".into(), |c| if c {
                "yes".into()
            } else {
                "**no**".to_string()
            }),
            d.tests
        ));
        let mut j = row_json(&d, secs);
        j["twin"] = t.label.into();
        j["scene"] = t.scene.into();
        j["changed"] = t.parameter.into();
        j["truth"] = t.truth.into();
        j["truth_in_interval"] = inside.into();
        json_twins.push(j);
        write_partial(
            root,
            &md,
            &serde_json::json!({ "spp": SPP, "twins": json_twins }),
        );
    }
    md.push_str(&format!(
        "\nNamed the changed parameter: {right} of {}; true value in the interval: {covered} of {n_truth}.\n\n",
        all.len()
    ));
    // Correct renders.
    md.push_str("## Correct renders\n\n| scene | renders | named anything | p < 0.05 | p < 0.01 | p-values | s per diagnosis |\n|---|---|---|---|---|---|---|\n");
    let mut json_correct = Vec::new();
    let (mut total, mut named_any, mut p05, mut p01, mut pn) = (0, 0, 0, 0, 0);
    for name in [
        "cycles_pentagon_bokeh",
        "oracle_squeeze",
        "oracle_polygon_near",
        "oracle_motion_trapezoid",
    ] {
        let s = scene(name);
        let (mut a, mut b, mut c, mut n, mut secs) = (0, 0, 0, 0, 0.0);
        for seed in 0..CORRECT_SEEDS {
            let img = rendered(&s, 9000 + seed);
            let (d, t) = diagnosed(&s, &img, SPP, only_for(&s));
            secs += t;
            a += usize::from(d.named.is_some());
            for r in &d.parameters {
                n += 1;
                b += usize::from(r.p_value < 0.05);
                c += usize::from(r.p_value < 0.01);
            }
            let mut j = row_json(&d, t);
            j["scene"] = name.into();
            j["seed"] = (9000 + seed).into();
            json_correct.push(j);
        }
        write_partial(
            root,
            &md,
            &serde_json::json!({ "spp": SPP, "twins": json_twins, "correct": json_correct }),
        );
        println!("{name}: {a} of {CORRECT_SEEDS} named anything; {b}/{n} p < 0.05");
        md.push_str(&format!(
            "| {name} | {CORRECT_SEEDS} | {a} | {b} of {n} | {c} of {n} | {n} | {:.1} |\n",
            secs / CORRECT_SEEDS as f64
        ));
        total += CORRECT_SEEDS as usize;
        named_any += a;
        p05 += b;
        p01 += c;
        pn += n;
    }
    md.push_str(&format!(
        "| all | {total} | {named_any} | {p05} of {pn} ({:.3}) | {p01} of {pn} ({:.3}) | | |\n\n",
        p05 as f64 / pn as f64,
        p01 as f64 / pn as f64
    ));
    // Stored references by other renderers.
    md.push_str("## Stored references of other renderers (correct renders, 4096 spp)\n\n| reference | named | sentence | s |\n|---|---|---|---|\n");
    let mut json_stored = Vec::new();
    for (dir, names) in [
        ("mitsuba", vec!["mitsuba_dof_layers", "mitsuba_conventions"]),
        (
            "cycles",
            vec![
                "cycles_pentagon_bokeh",
                "cycles_hexagon_physical",
                "cycles_anamorphic",
            ],
        ),
    ] {
        for name in names {
            let s = scene(name);
            let exr = read_exr(&root.join(format!("data/{dir}/{name}.exr"))).expect("stored exr");
            let rgb = exr.rgb(["R", "G", "B"]).expect("rgb");
            let (d, t) = diagnosed(&s, &rgb, 4096, only_for(&s));
            println!("{name}: {:?}: {}", d.named, d.sentence);
            md.push_str(&format!(
                "| data/{dir}/{name}.exr | {} | {} | {t:.1} |\n",
                d.named.unwrap_or("nothing"),
                d.sentence
            ));
            let mut j = row_json(&d, t);
            j["reference"] = format!("data/{dir}/{name}.exr").into();
            json_stored.push(j);
            let partial = serde_json::json!({ "spp": SPP, "twins": json_twins, "correct": json_correct, "stored": json_stored });
            write_partial(root, &md, &partial);
        }
    }
    // Speed on 96×64.
    let (d, secs) = speed_run();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    md.push_str(&format!(
        "\n## Speed\n\nA full diagnosis ({} tests, {} oracle evaluations) of a 96×64 render of `cycles_pentagon_bokeh` (sensor widened to keep the pixel pitch) at 1024 spp: **{secs:.1} s** wall, RAYON_NUM_THREADS={}, load average {}.\n",
        d.tests,
        d.evaluations,
        std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "default".into()),
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    ));
    let json = serde_json::json!({
        "spp": SPP,
        "twins": json_twins,
        "correct": json_correct,
        "stored": json_stored,
        "speed_96x64": { "seconds": secs, "evaluations": d.evaluations, "tests": d.tests, "loadavg": load.trim() },
    });
    write_partial(root, &md, &json);
    println!("wrote {}", root.join("validation/diagnosis").display());
}
