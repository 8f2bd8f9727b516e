//! The diagnosis names the parameter a renderer got wrong: twins rendered by camsim's renderer
//! with one camera parameter changed, and correct renders that must name nothing
//! (`papers/diagnosis.md` §5). Each twin fits the changed parameter and its nearest confounder;
//! `validation/diagnosis/` runs every parameter on every twin.

use camsim::ops::{Diagnose, JudgedImage};
use camsim::optics::{FocusSurface, ThinLens};
use camsim::oracle::diagnose::Diagnosis;
use camsim::render::{RenderOptions, render};
use camsim::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
use camsim::sampling::shutter::{Shutter, ShutterCurve};
use camsim::scene::Scene;

const SPP: u32 = 1024;

fn scene(name: &str) -> Scene {
    let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::load(std::path::Path::new(&path)).expect("test scene loads")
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

/// The diagnosis of `img` (a render of `s` at [`SPP`]) over the parameters `only`.
fn diagnosed(s: &Scene, img: &[[f64; 3]], only: &[&str]) -> Diagnosis {
    let image = JudgedImage {
        width: s.camera.width_px,
        height: s.camera.height_px,
        rgb: img,
        sample_types: [camsim::io::SampleType::F32; 3],
        accumulator: None,
    };
    let request = Diagnose {
        only: only.iter().map(|p| (*p).to_string()).collect(),
        ..Diagnose::new(SPP)
    };
    let t = std::time::Instant::now();
    let d = request.run(s, &image, None).expect("diagnosis runs");
    println!(
        "{:.2} s, {} evaluations: {}",
        t.elapsed().as_secs_f64(),
        d.evaluations,
        d.sentence
    );
    for r in &d.parameters {
        println!(
            "  {:<20} est {:?} ci {:?} alt {:?} Λ {:.2} p {:.3e}",
            r.parameter, r.estimate, r.interval, r.alternative, r.statistic, r.p_value
        );
    }
    d
}

/// Asserts that `parameter` is the one named and that its interval holds `truth` (continuous).
fn names(d: &Diagnosis, parameter: &str, truth: Option<f64>) {
    assert_eq!(d.named, Some(parameter), "{}", d.sentence);
    if let Some(t) = truth {
        let row = d
            .parameters
            .iter()
            .find(|r| r.parameter == parameter)
            .unwrap();
        let [lo, hi] = row.interval.unwrap();
        assert!(lo <= t && t <= hi, "{t} outside [{lo}, {hi}]");
    }
}

fn with_aperture_scale(s: &Scene, k: f64) -> Scene {
    let mut b = s.clone();
    let l = s.camera.lens;
    b.camera.lens = ThinLens::new(
        l.focal_length_m(),
        l.aperture_diameter_m() * k,
        l.focus_distance_m(),
    )
    .unwrap();
    b
}

fn with_rotation(s: &Scene, delta_deg: f64) -> Scene {
    let mut b = s.clone();
    let mut spec = s.camera.aperture.spec().clone();
    if let ShapeSpec::Polygon { rotation_deg, .. } = &mut spec.shape {
        *rotation_deg += delta_deg;
    }
    b.camera.aperture = Aperture::new(&spec).unwrap();
    b
}

#[test]
fn aperture_and_focus_twins_name_their_parameter_and_a_correct_render_names_neither() {
    let s = scene("cycles_pentagon_bokeh");
    let pair = ["aperture_scale", "focus_distance_m"];
    let d = diagnosed(&s, &rendered(&s, 11), &pair);
    assert_eq!(d.named, None, "{}", d.sentence);
    let d = diagnosed(&s, &rendered(&with_aperture_scale(&s, 1.03), 12), &pair);
    names(&d, "aperture_scale", Some(1.03));
    let s1 = s.camera.lens.focus_distance_m();
    let mut f = s.clone();
    f.camera.lens = s.camera.lens.with_focus_distance(1.03 * s1).unwrap();
    let d = diagnosed(&s, &rendered(&f, 15), &pair);
    names(&d, "focus_distance_m", Some(1.03 * s1));
}

#[test]
fn rotation_twins_name_the_rotation_and_the_cycles_offset() {
    let s = scene("cycles_pentagon_bokeh");
    let only = ["blade_rotation_deg"];
    let d = diagnosed(&s, &rendered(&s, 21), &only);
    assert_eq!(d.named, None, "{}", d.sentence);
    let d = diagnosed(&s, &rendered(&with_rotation(&s, 5.0), 13), &only);
    names(&d, "blade_rotation_deg", Some(25.0));
    // π/n for a pentagon: 36°.
    let d = diagnosed(&s, &rendered(&with_rotation(&s, 36.0), 14), &only);
    names(&d, "blade_rotation_deg", Some(56.0));
    assert!(d.sentence.contains("π/n"), "{}", d.sentence);
}

#[test]
fn a_squeeze_on_the_wrong_axis_and_a_box_shutter_are_named() {
    let s = scene("oracle_squeeze");
    let axis = ["squeeze_axis", "framing"];
    let d = diagnosed(&s, &rendered(&s, 31), &axis);
    assert_eq!(d.named, None, "{}", d.sentence);
    let sq = s.camera.aperture.squeeze();
    let mut y = with_aperture_scale(&s, 1.0 / sq);
    y.camera.aperture = Aperture::new(&ApertureSpec {
        shape: ShapeSpec::Circle,
        squeeze: 1.0 / sq,
    })
    .unwrap();
    names(
        &diagnosed(&s, &rendered(&y, 32), &axis),
        "squeeze_axis",
        None,
    );
    let s = scene("oracle_motion_trapezoid");
    let curve = ["shutter_curve"];
    let d = diagnosed(&s, &rendered(&s, 33), &curve);
    assert_eq!(d.named, None, "{}", d.sentence);
    let mut b = s.clone();
    let sh = s.camera.shutter.as_ref().unwrap();
    b.camera.shutter = Some(Shutter::new(sh.open_s(), sh.close_s(), ShutterCurve::Box).unwrap());
    let d = diagnosed(&s, &rendered(&b, 34), &curve);
    names(&d, "shutter_curve", None);
    let row = d.parameters.iter().find(|r| r.named).unwrap();
    assert_eq!(row.alternative.as_deref(), Some("box"));
}

#[test]
fn a_sphere_focus_is_named_as_the_surface_not_as_a_refocused_plane() {
    // On a flat checkerboard at the focus distance a refocused plane nearly mimics the sphere;
    // the fitted plane must not win the ranking (papers/diagnosis.md §3).
    let s = scene("oracle_wide");
    let mut sphere = s.clone();
    sphere.camera.focus_surface = FocusSurface::Sphere;
    let d = diagnosed(
        &s,
        &rendered(&sphere, 508),
        &["focus_distance_m", "focus_surface"],
    );
    names(&d, "focus_surface", None);
}
