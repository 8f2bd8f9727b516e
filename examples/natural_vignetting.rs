//! The exact natural fall-off of a thin lens's circular aperture beside cos⁴: the table in
//! `papers/vignetting.md` §2.3, and the transmitted fraction of the example barrel
//! (`data/scenes/vignetting_cats_eye.json`) against the field angle (§4.2). Run:
//! `cargo run --example natural_vignetting`.

use camsim::camera::Camera;
use camsim::optics::vignetting::{
    intersection_moments, relative_illumination_cos4, relative_illumination_exact,
};
use camsim::scene::Scene;
use glam::DVec2;

fn main() {
    let angles = [5.0f64, 10.0, 20.0, 30.0, 40.0, 50.0];
    print!("| working f-number | ρ = R/v |");
    for a in angles {
        print!(" {a}°: exact / cos⁴ |");
    }
    println!();
    println!("|---|---|{}", "---|".repeat(angles.len()));
    for n in [1.0f64, 1.4, 2.0, 4.0, 8.0] {
        let rho = 0.5 / n;
        print!("| f/{n} | {rho:.4} |");
        for a in angles {
            let tau = a.to_radians().tan();
            let (e, c) = (
                relative_illumination_exact(tau, rho),
                relative_illumination_cos4(tau),
            );
            print!(" {e:.4} / {c:.4} ({:+.2} %) |", 100.0 * (e / c - 1.0));
        }
        println!();
    }
    cats_eye_table();
}

/// Effective aperture along the sensor diagonal of the example barrel: fraction of the stop and
/// centroid (in units of the stop radius, along the diagonal).
fn cats_eye_table() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenes/vignetting_cats_eye.json"
    );
    let cam = Camera::new(&Scene::load(std::path::Path::new(path)).unwrap().camera);
    let v = cam.desc().vignetting_model.as_ref().unwrap();
    let r = cam.lens().aperture_radius_m();
    let (w, h) = (f64::from(cam.width_px()), f64::from(cam.height_px()));
    println!(
        "\n| diagonal position | field angle | A_eff / A_stop | centroid / R (along the diagonal) |"
    );
    println!("|---|---|---|---|");
    for k in 0..=10 {
        let s = f64::from(k) / 10.0;
        let film = DVec2::new(0.5 * w * (1.0 + s), 0.5 * h * (1.0 - s));
        let p = cam.focus_point_camera(film);
        let m = intersection_moments(&v.effective_aperture(p));
        let dir = p.truncate().normalize_or_zero();
        let c = m.centroid_m().map_or(0.0, |c| c.dot(dir) / r);
        let angle = p.truncate().length().atan2(p.z).to_degrees();
        println!(
            "| {s:.1} | {angle:.2}° | {:.4} | {c:+.4} |",
            m.area_m2 / (std::f64::consts::PI * r * r)
        );
    }
}
