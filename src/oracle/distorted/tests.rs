//! The distorted closed form against an independent midpoint rule through the renderer's own
//! inverse, its bound against a twin with `k1` a few per cent off, and the Krawczyk enclosure
//! against sampled points.

use super::*;
use crate::camera::Camera;
use crate::oracle::sphere_cells::midpoint_reference_mapped;
use serde_json::{Value, json};

/// `oracle_wide` (16 × 12 px, 20 mm on 36 mm, f/2, focus 1 m) with the checker at `depth_m`
/// and barrel distortion `k1 = −0.1, k2 = 0.01, p1 = 0.001, p2 = −0.0005`.
pub(crate) fn distorted_json(depth_m: f64) -> Value {
    let path = format!(
        "{}/data/scenes/oracle_wide.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut j: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    j["camera"]["resolution_px"] = json!([16, 12]);
    j["camera"]["distortion"] =
        json!({"type": "brown_conrady", "k1": -0.1, "k2": 0.01, "p1": 0.001, "p2": -0.0005});
    j["objects"][0]["center_m"] = json!([0.03, -0.02, depth_m]);
    j
}

fn scene_of(j: &Value) -> Scene {
    Scene::from_json_str(&j.to_string()).unwrap()
}

/// Independent reference: the exact lens-space outcome areas at the renderer's ideal points
/// (`Camera::ideal_film_px`) of the centres of an `m × m` grid of film points of pixel `(x, y)`.
fn midpoint_reference(scene: &Scene, s: &LayeredScene, px: [u32; 2], m: u32) -> Vec<f64> {
    let cam = Camera::new(&scene.camera);
    midpoint_reference_mapped(s, px, m, |film| cam.ideal_film_px(film).unwrap())
}

/// Midpoint grids of the reference: coarse for every pixel, fine where the coarse one puts an
/// entry outside its bound (thin slivers the coarse grid resolves poorly).
const COARSE: u32 = 100;
const FINE: u32 = 600;

/// Per pixel of `form` (maybe a twin) against the reference of `scene`: the worst `|Δp|/bound`
/// (fine reference where it was taken), the pixels with an entry outside its bound at the fine
/// reference (counting stops at `stop_after`), the largest bound, the loose-bound pixels.
fn worst(form: &DistortedScene, scene: &Scene, stop_after: usize) -> (f64, usize, f64, usize) {
    let img = form.integrate_observed(1e-5, &|_, _| {});
    let (mut worst, mut outside, mut largest) = (0.0_f64, 0, 0.0_f64);
    for y in 0..img.height {
        for x in 0..img.width {
            let law = img.pixel_law(img.index(x, y));
            if law.ids.len() == 1 {
                continue;
            }
            let ratio = |r: &[f64]| {
                let entries = law.ids.iter().zip(law.probabilities).zip(law.errors);
                entries
                    .map(|((&id, p), e)| ((p - r[id as usize]).abs() / e, *e))
                    .fold((0.0_f64, 0.0_f64), |(w, l), (q, e)| (w.max(q), l.max(e)))
            };
            let (mut w, l) = ratio(&midpoint_reference(scene, &form.scene, [x, y], COARSE));
            if w > 1.0 {
                w = ratio(&midpoint_reference(scene, &form.scene, [x, y], FINE)).0;
                outside += usize::from(w > 1.0);
            }
            worst = worst.max(w);
            largest = largest.max(l);
            if outside >= stop_after {
                return (worst, outside, largest, img.loose_bound_pixels());
            }
        }
    }
    (worst, outside, largest, img.loose_bound_pixels())
}

/// `d` with its model's `k1` replaced (a twin).
fn with_k1(d: &DistortedScene, k1: f64) -> DistortedScene {
    let spec = match *d.film.model.spec() {
        DistortionSpec::BrownConrady { .. } => {
            let (mut k, p) = d.film.model.spec().brown_conrady().unwrap();
            k[0] = k1;
            DistortionSpec::brown_conrady_from(k, p)
        }
        DistortionSpec::Fisheye { k2, k3, k4, .. } => DistortionSpec::Fisheye { k1, k2, k3, k4 },
    };
    d.with_model(spec, 1.0)
}

#[test]
fn the_renderers_ideal_point_is_the_oracles() {
    let j = distorted_json(0.3);
    let scene = scene_of(&j);
    let d = DistortedScene::from_scene(&scene).unwrap();
    let cam = Camera::new(&scene.camera);
    for p in [
        DVec2::new(0.3, 0.2),
        DVec2::new(8.0, 6.0),
        DVec2::new(15.7, 11.9),
    ] {
        assert_eq!(d.ideal_film_px(p), cam.ideal_film_px(p).ok());
    }
}

/// Every film point of a cell maps inside the Krawczyk box, and within the proven remainder of
/// the full affine model (sampled on a grid; the remainder is `O(h²)`).
/// Both with the polynomial model and with a rational one (`k3–k6` too).
#[test]
fn the_krawczyk_box_and_remainder_hold_on_sampled_points() {
    let rational = json!({"type": "brown_conrady", "k1": -0.1, "k2": 0.01, "k3": 0.002,
        "k4": -0.05, "k5": 0.01, "k6": 0.001, "p1": 0.001, "p2": -0.0005});
    for spec in [None, Some(rational)] {
        let mut j = distorted_json(0.3);
        if let Some(spec) = spec {
            j["camera"]["distortion"] = spec;
        }
        krawczyk_holds(&scene_of(&j), [0.5, 0.125, 1.0 / 32.0]);
    }
}

/// The box and remainder at the image corner on cells of half-sides `halves` (each a quarter of
/// the last: the remainder falls at least tenfold each time).
fn krawczyk_holds(scene: &Scene, halves: [f64; 3]) {
    let d = DistortedScene::from_scene(scene).unwrap();
    let cam = Camera::new(&scene.camera);
    let mut remainders = Vec::new();
    for half in halves {
        let centre = DVec2::new(0.5 + half, 0.5 + half);
        let m = d.film.cell_map(centre, DVec2::splat(half)).unwrap();
        for i in 0..=10 {
            for j in 0..=10 {
                let x = centre + DVec2::new(f64::from(i) - 5.0, f64::from(j) - 5.0) * (half / 5.0);
                let u = cam.ideal_film_px(x).unwrap();
                let off = u - m.ideal_px;
                assert!(off.abs().max_element() < m.half_box_px, "{off:?}");
                let r = (off - m.inverse * (x - centre)).abs();
                assert!(
                    r.x <= m.remainder_px[0] && r.y <= m.remainder_px[1],
                    "{r:?} {m:?}"
                );
            }
        }
        eprintln!(
            "half {half}: kappa {:.3}, box {:.3} px",
            m.kappa, m.half_box_px
        );
        remainders.push(m.remainder_px[0].max(m.remainder_px[1]));
    }
    eprintln!("remainders at half-sides {halves:?}: {remainders:?}");
    // Quadratic: 16× smaller per halving twice.
    assert!(remainders[1] < remainders[0] / 10.0 && remainders[2] < remainders[1] / 10.0);
}

/// Measured (2026-12-24), 16 × 12 px, the checker at 0.3 m: worst `|Δp|/bound` 0.886 (the
/// pixels the m = 100 grid put outside, rechecked at m = 600 and at m = 1500, agree to ≤ 0.02 of
/// their bound); largest bound 5.5·10⁻³, 138 loose-bound pixels. Twin, the oracle's `k1` 1 % too
/// strong: a pixel outside at m = 600 (3.0 of its bound).
#[test]
fn distorted_closed_form_is_within_its_bound_and_a_wrong_k1_is_not() {
    let j = distorted_json(0.3);
    let scene = scene_of(&j);
    let d = DistortedScene::from_scene(&scene).unwrap();
    let (w, outside, largest, loose) = worst(&d, &scene, usize::MAX);
    eprintln!("correct: worst |Δp|/bound {w:.3}, largest bound {largest:.2e}, {loose} loose");
    assert_eq!(outside, 0, "{w}");
    let twin = with_k1(&d, -0.1 * 1.01);
    let (w, outside, _, _) = worst(&twin, &scene, 1);
    eprintln!("k1 1 % too strong: worst |Δp|/bound {w:.3}, {outside} entries outside");
    assert!(outside > 0, "{w}");
}

#[test]
fn out_of_class_distorted_scenes_are_refused_by_their_json_path() {
    let refuse = |edit: &dyn Fn(&mut Value)| {
        let mut j = distorted_json(0.3);
        edit(&mut j);
        DistortedScene::from_scene(&scene_of(&j))
            .unwrap_err()
            .to_string()
    };
    let e = refuse(&|j| j["camera"]["focus_surface"] = json!("sphere"));
    assert!(e.starts_with("camera.focus_surface:"), "{e}");
    let e = refuse(&|j| {
        j["objects"][0]["velocity_m_per_s"] = json!([0.1, 0.0, 0.0]);
        j["camera"]["shutter"] = json!({"open_s": 0.0, "close_s": 0.01});
    });
    assert!(
        e.contains("objects[0]") && e.contains("velocity_m_per_s"),
        "{e}"
    );
    // Barrel distortion so strong that the film's corners lie beyond the fold's image.
    let e = refuse(&|j| j["camera"]["distortion"] = json!({"type": "brown_conrady", "k1": -0.3}));
    assert!(e.starts_with("camera.distortion: pixel (0, 0)"), "{e}");
}

/// A fisheye whose film corners lie beyond its fold (`k1 = −0.3`: dθ_d/dθ = 0 at θ = 1.054,
/// θ_d ≤ 0.703 there; the corners are at θ_d = 0.88) or beyond θ = 90° (a 10 mm lens: corners
/// at θ_d = 2.14, θ_d(90°) = 1.28) is refused at pixel (0, 0), which the renderer leaves dark.
#[test]
fn fisheye_film_beyond_the_fold_or_ninety_degrees_is_refused() {
    for edit in [
        json!({"distortion": {"type": "fisheye", "k1": -0.3}}),
        json!({"focal_length_mm": 10.0}),
    ] {
        let mut j = fisheye_json([16, 12]);
        for (key, value) in edit.as_object().unwrap() {
            j["camera"][key] = value.clone();
        }
        let scene = scene_of(&j);
        assert!(
            Camera::new(&scene.camera)
                .ideal_film_px(DVec2::splat(0.5))
                .is_err()
        );
        let e = DistortedScene::from_scene(&scene).unwrap_err().to_string();
        assert!(e.starts_with("camera.distortion: pixel (0, 0)"), "{e}");
        assert!(e.contains("90°"), "{e}");
    }
}

/// `data/scenes/oracle_fisheye.json` (equidistant fisheye `k1 = −0.1, k2 = 0.01`, 24 mm on
/// 36 mm, corners at θ ≈ 55°) at `resolution_px`.
pub(crate) fn fisheye_json(resolution_px: [u32; 2]) -> Value {
    let path = format!(
        "{}/data/scenes/oracle_fisheye.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut j: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    j["camera"]["resolution_px"] = json!(resolution_px);
    j
}

/// The Krawczyk box and remainder of the fisheye, at the corner (θ ≈ 53°) and on the axis
/// (where `a'` is summed from its series).
#[test]
fn the_fisheye_krawczyk_box_and_remainder_hold_on_sampled_points() {
    let scene = scene_of(&fisheye_json([16, 12]));
    krawczyk_holds(&scene, [0.125, 1.0 / 32.0, 1.0 / 128.0]);
    let d = DistortedScene::from_scene(&scene).unwrap();
    let cam = Camera::new(&scene.camera);
    let centre = DVec2::new(8.0, 6.0);
    let m = d.film.cell_map(centre, DVec2::splat(0.5)).unwrap();
    for i in 0..=10 {
        for j in 0..=10 {
            let x = centre + DVec2::new(f64::from(i) - 5.0, f64::from(j) - 5.0) * 0.1;
            let r = (cam.ideal_film_px(x).unwrap() - m.ideal_px - m.inverse * (x - centre)).abs();
            assert!(
                r.x <= m.remainder_px[0] && r.y <= m.remainder_px[1],
                "{r:?} {m:?}"
            );
        }
    }
}

/// Measured (2026-12-24), 16 × 12 px (40 pixels start from quarters): worst `|Δp|/bound`
/// 0.663, largest bound 3.0·10⁻², 151 loose-bound pixels. Twins each put an entry outside its
/// bound: `k1` 1 % too strong (1.03 of its bound: near the threshold), 2 % (1.27), 5 % (1.29);
/// the focal length in pixels 0.2 % too long (1.17), 0.5 % (2.2), 1 % (1.29) (the first
/// entry found outside). The test runs the `k1` 1 % and focal 0.2 % twins.
#[test]
fn fisheye_closed_form_is_within_its_bound_and_its_twins_are_not() {
    let scene = scene_of(&fisheye_json([16, 12]));
    let d = DistortedScene::from_scene(&scene).unwrap();
    let split = d.whole_px.iter().filter(|p| p.0.len() > 1).count();
    let (w, outside, largest, loose) = worst(&d, &scene, usize::MAX);
    eprintln!(
        "fisheye: worst |Δp|/bound {w:.3}, largest bound {largest:.2e}, {loose} loose, {split} split"
    );
    assert_eq!(outside, 0, "{w}");
    assert!(split > 0, "some pixels start from quarters");
    let DistortionSpec::Fisheye { k1, k2, k3, k4 } = *d.film.model.spec() else {
        unreachable!()
    };
    let twin = with_k1(&d, k1 * 1.01);
    let (w, outside, _, _) = worst(&twin, &scene, 1);
    eprintln!("k1 1 % too strong: worst |Δp|/bound {w:.3}");
    assert!(outside > 0, "{w}");
    let twin = d.with_model(DistortionSpec::Fisheye { k1, k2, k3, k4 }, 1.002);
    let (w, outside, _, _) = worst(&twin, &scene, 1);
    eprintln!("focal 0.2 % too long: worst |Δp|/bound {w:.3}");
    assert!(outside > 0, "{w}");
}
