//! camsim's lens systems against Optiland 0.6.3 on stored numbers
//! (`validation/lenses/optiland.json`, written by `validation/lenses/compare_optiland.py`;
//! agreement table: `validation/lenses/results.md`).

use crate::optics::lens_system::{LensRay, LensSystem, at_plane};
use glam::DVec3;
use serde_json::Value;
use std::path::Path;

fn stored() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/lenses/optiland.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn lens(record: &Value) -> LensSystem {
    let name = record["file"].as_str().unwrap();
    LensSystem::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("data/lenses")
            .join(name),
    )
    .unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn v3(v: &Value) -> DVec3 {
    DVec3::new(f(&v[0]), f(&v[1]), f(&v[2]))
}

/// camsim's image-plane intercept of a ray, or `None` if blocked.
fn intercept(lens: &LensSystem, image_z_mm: f64, origin: DVec3, direction: DVec3) -> Option<DVec3> {
    let out = lens
        .trace_to_image(LensRay {
            origin_mm: origin,
            direction,
        })
        .ok()?;
    at_plane(&out, image_z_mm)
}

#[test]
fn first_order_quantities_agree_with_optiland() {
    for record in stored()["lenses"].as_array().unwrap() {
        let c = lens(record).cardinal_points();
        for (ours, key) in [
            (c.efl_mm, "efl_mm"),
            (c.bfd_mm, "bfd_mm"),
            (c.entrance_pupil_z_mm, "entrance_pupil_z_mm"),
            (c.entrance_pupil_diameter_mm, "entrance_pupil_diameter_mm"),
            (c.exit_pupil_z_mm, "exit_pupil_z_mm"),
            (c.exit_pupil_diameter_mm, "exit_pupil_diameter_mm"),
            (c.f_number, "f_number"),
        ] {
            let theirs = f(&record[key]);
            let rel = (ours - theirs).abs() / theirs.abs().max(1.0);
            eprintln!(
                "{} {key}: camsim {ours:.9} optiland {theirs:.9} rel {rel:.1e}",
                record["file"]
            );
            assert!(rel < 1e-9, "{} {key}: {ours} vs {theirs}", record["file"]);
        }
    }
}

#[test]
fn real_ray_intercepts_and_vignetting_agree_ray_by_ray() {
    for record in stored()["lenses"].as_array().unwrap() {
        let lens = lens(record);
        let image_z = lens.rear_vertex_z_mm() + lens.cardinal_points().bfd_mm;
        assert!((image_z - f(&record["image_z_mm"])).abs() < 1e-9);
        let (mut worst, mut passed) = (0.0f64, 0);
        let rays = record["rays"].as_array().unwrap();
        for ray in rays {
            let ours = intercept(&lens, image_z, v3(&ray["origin_mm"]), v3(&ray["direction"]));
            assert_eq!(ours.is_some(), ray["passed"].as_bool().unwrap(), "{ray}");
            if let Some(p) = ours {
                let theirs = &ray["image_mm"];
                worst = worst.max((p.x - f(&theirs[0])).abs().max((p.y - f(&theirs[1])).abs()));
                passed += 1;
            }
        }
        eprintln!(
            "{}: {passed}/{} stored rays pass; worst intercept difference {worst:.2e} mm",
            record["file"],
            rays.len()
        );
        assert!(worst < 1e-8, "{}: {worst} mm", record["file"]);
    }
}

#[test]
fn per_field_transmission_and_image_height_agree() {
    for record in stored()["lenses"].as_array().unwrap() {
        let lens = lens(record);
        let image_z = f(&record["image_z_mm"]);
        let n = record["grid"]["per_axis"].as_u64().unwrap() as usize;
        let ep_z = f(&record["entrance_pupil_z_mm"]);
        let launch_z = f(&stored()["launch_z_mm"]);
        for field in record["per_field"].as_array().unwrap() {
            let theta = f(&field["field_deg"]).to_radians();
            let d = DVec3::new(0.0, theta.sin(), theta.cos());
            let (centre, half) = (
                f(&field["grid_centre_y_mm"]),
                f(&field["grid_half_width_mm"]),
            );
            let (mut count, mut sum_y) = (0u64, 0.0);
            for j in 0..n {
                for i in 0..n {
                    let tick = |k: usize| ((k as f64 + 0.5) / n as f64 * 2.0 - 1.0) * half;
                    let p = DVec3::new(tick(i), centre + tick(j), ep_z);
                    let origin = p - (p.z - launch_z) / d.z * d;
                    if let Some(hit) = intercept(&lens, image_z, origin, d) {
                        count += 1;
                        sum_y += hit.y;
                    }
                }
            }
            assert_eq!(
                count,
                field["passed"].as_u64().unwrap(),
                "{} {field}",
                record["file"]
            );
            if count > 0 {
                let theirs = f(&field["mean_image_y_mm"]);
                assert!(
                    (sum_y / count as f64 - theirs).abs() < 1e-8,
                    "{} {field}",
                    record["file"]
                );
            }
        }
    }
}
