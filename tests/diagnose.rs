//! The diagnosis names the parameter a renderer got wrong: twins rendered by camsim's renderer
//! with one camera parameter changed, and correct renders that must name nothing
//! (`papers/diagnosis.md` §5).

use camsim::ops::{Diagnose, JudgedImage};
use camsim::optics::ThinLens;
use camsim::oracle::diagnose::Diagnosis;
use camsim::render::{RenderOptions, render};
use camsim::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
use camsim::sampling::shutter::{Shutter, ShutterCurve};
use camsim::scene::Scene;

fn scene(name: &str) -> Scene {
    let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::load(std::path::Path::new(&path)).expect("test scene loads")
}

fn rendered(s: &Scene, spp: u32, seed: u64) -> Vec<[f64; 3]> {
    let img = render(
        s,
        &RenderOptions {
            spp: Some(spp),
            seed: Some(seed),
            ..RenderOptions::default()
        },
    );
    img.rgb.iter().map(|p| p.map(f64::from)).collect()
}

fn diagnosed(s: &Scene, img: &[[f64; 3]], spp: u32) -> Diagnosis {
    diagnosed_only(s, img, spp, &[])
}

fn diagnosed_only(s: &Scene, img: &[[f64; 3]], spp: u32, only: &[&str]) -> Diagnosis {
    let image = JudgedImage {
        width: s.camera.width_px,
        height: s.camera.height_px,
        rgb: img,
        sample_types: [camsim::io::SampleType::F32; 3],
        accumulator: None,
    };
    let t = std::time::Instant::now();
    let request = Diagnose {
        only: only.iter().map(|p| (*p).to_string()).collect(),
        ..Diagnose::new(spp)
    };
    let d = request.run(s, &image, None).expect("diagnosis runs");
    println!(
        "{:.2} s, {} evaluations: {}",
        t.elapsed().as_secs_f64(),
        d.evaluations,
        d.sentence
    );
    for r in &d.parameters {
        println!(
            "  {:<20} est {:?} ci {:?} alt {:?} Λ {:.2} p {:.3e} {}",
            r.parameter, r.estimate, r.interval, r.alternative, r.statistic, r.p_value, r.named
        );
    }
    d
}

/// Asserts that `parameter` is the one named and that its interval holds `truth` (continuous).
fn names(d: &Diagnosis, parameter: &str, truth: Option<f64>) {
    assert_eq!(d.named, Some(parameter), "{}", d.sentence);
    if let Some(t) = truth {
        let row = d.parameters.iter().find(|r| r.parameter == parameter).unwrap();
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
fn a_correct_render_names_nothing_and_twins_name_their_parameter() {
    let s = scene("cycles_pentagon_bokeh");
    let spp = 1024;
    let d = diagnosed(&s, &rendered(&s, spp, 11), spp);
    assert_eq!(d.named, None, "{}", d.sentence);
    let d = diagnosed(&s, &rendered(&with_aperture_scale(&s, 1.03), spp, 12), spp);
    names(&d, "aperture_scale", Some(1.03));
    let d = diagnosed(&s, &rendered(&with_rotation(&s, 5.0), spp, 13), spp);
    names(&d, "blade_rotation_deg", Some(25.0));
    let d = diagnosed(&s, &rendered(&with_rotation(&s, 36.0), spp, 14), spp);
    names(&d, "blade_rotation_deg", None);
    assert!(d.sentence.contains("π/n"), "{}", d.sentence);
    let mut f = s.clone();
    f.camera.lens = s
        .camera
        .lens
        .with_focus_distance(1.03 * s.camera.lens.focus_distance_m())
        .unwrap();
    let d = diagnosed(&s, &rendered(&f, spp, 15), spp);
    names(&d, "focus_distance_m", Some(1.03 * s.camera.lens.focus_distance_m()));
}

#[test]
fn a_squeeze_on_the_wrong_axis_and_a_box_shutter_are_named() {
    let s = scene("oracle_squeeze");
    let spp = 1024;
    let d = diagnosed(&s, &rendered(&s, spp, 21), spp);
    assert_eq!(d.named, None, "{}", d.sentence);
    let mut y = s.clone();
    let sq = s.camera.aperture.squeeze();
    y.camera.aperture = Aperture::new(&ApertureSpec {
        shape: ShapeSpec::Circle,
        squeeze: 1.0 / sq,
    })
    .unwrap();
    y = with_aperture_scale(&y, 1.0 / sq);
    let d = diagnosed(&s, &rendered(&y, spp, 22), spp);
    names(&d, "squeeze_axis", None);
    let s = scene("oracle_motion_trapezoid");
    let shutter = ["shutter_curve", "shutter_offset_s"];
    let d = diagnosed_only(&s, &rendered(&s, spp, 23), spp, &shutter);
    assert_eq!(d.named, None, "{}", d.sentence);
    let mut b = s.clone();
    let sh = s.camera.shutter.as_ref().unwrap();
    b.camera.shutter = Some(Shutter::new(sh.open_s(), sh.close_s(), ShutterCurve::Box).unwrap());
    let d = diagnosed_only(&s, &rendered(&b, spp, 24), spp, &shutter);
    names(&d, "shutter_curve", None);
}
