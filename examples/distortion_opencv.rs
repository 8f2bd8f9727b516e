//! camsim's lens distortion against OpenCV's stored numbers (`validation/distortion/`):
//! `cargo run --example distortion_opencv -- validation/distortion/opencv_points.json` prints the
//! agreement table of `validation/distortion/results.md`; `tests/distortion_opencv.rs` asserts
//! the same comparison (this file is its module).

use camsim::camera::Camera;
use camsim::ops::{Projected, project_point};
use camsim::scene::Scene;
use glam::{DVec2, DVec3};
use serde_json::Value;

/// One coefficient set's agreement with OpenCV.
#[derive(Debug)]
pub struct Row {
    /// The set's name.
    pub name: String,
    /// Points both place on the image, and the largest distance between the two positions, px.
    pub forward: (usize, f64),
    /// Points camsim calls outside, and how many of them OpenCV also puts off the image (or
    /// behind the camera).
    pub outside: (usize, usize),
    /// Points OpenCV puts on the image that camsim calls outside.
    pub missing: usize,
    /// Undistorted pixels, and the largest distance between camsim's and OpenCV's, px.
    pub inverse: (usize, f64),
    /// OpenCV's own round-trip error, px.
    pub opencv_roundtrip_px: f64,
}

fn vec2(v: &Value) -> DVec2 {
    DVec2::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

/// Compare camsim with every set of the stored document.
pub fn compare(doc: &Value) -> Vec<Row> {
    doc["sets"]
        .as_array()
        .unwrap()
        .iter()
        .map(compare_set)
        .collect()
}

fn compare_set(set: &Value) -> Row {
    let scene = Scene::from_json_str(&set["scene"].to_string()).unwrap();
    let cam = Camera::new(&scene.camera);
    let (w, h) = (f64::from(cam.width_px()), f64::from(cam.height_px()));
    let on_image = |q: DVec2| (0.0..w).contains(&q.x) && (0.0..h).contains(&q.y);
    let mut row = Row {
        name: set["name"].as_str().unwrap().to_owned(),
        forward: (0, 0.0),
        outside: (0, 0),
        missing: 0,
        inverse: (0, 0.0),
        opencv_roundtrip_px: set["opencv_roundtrip_max_px"].as_f64().unwrap(),
    };
    let points = set["points_m"].as_array().unwrap();
    for (p, cv) in points
        .iter()
        .zip(set["opencv_projected_px"].as_array().unwrap())
    {
        let world = DVec3::new(
            p[0].as_f64().unwrap(),
            p[1].as_f64().unwrap(),
            p[2].as_f64().unwrap(),
        );
        let opencv = (!cv.is_null()).then(|| vec2(cv)).filter(|&q| on_image(q));
        match (project_point(&cam, world), opencv) {
            (Projected::Inside(q), Some(o)) => {
                row.forward.0 += 1;
                row.forward.1 = row.forward.1.max((DVec2::from_array(q) - o).length());
            }
            (Projected::Inside(_), None) => row.outside.0 += 1,
            (Projected::Outside(_), None) => {
                row.outside.0 += 1;
                row.outside.1 += 1;
            }
            (Projected::Outside(_), Some(_)) => row.missing += 1,
        }
    }
    let pix = set["distorted_px"].as_array().unwrap();
    for (d, cv) in pix
        .iter()
        .zip(set["opencv_undistorted_px"].as_array().unwrap())
    {
        let ideal = cam.ideal_film_px(vec2(d)).unwrap();
        row.inverse.0 += 1;
        row.inverse.1 = row.inverse.1.max((ideal - vec2(cv)).length());
    }
    row
}

/// The markdown table.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| set | forward points | forward max \\|Δ\\| px | outside (agree) | inverse pixels | inverse max \\|Δ\\| px | OpenCV round trip px |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {:.2e} | {} ({}) | {} | {:.2e} | {:.2e} |\n",
            r.name,
            r.forward.0,
            r.forward.1,
            r.outside.0,
            r.outside.1,
            r.inverse.0,
            r.inverse.1,
            r.opencv_roundtrip_px
        );
    }
    s
}

#[allow(dead_code)]
fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "validation/distortion/opencv_points.json".into());
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let doc: Value = serde_json::from_str(&text).unwrap();
    print!("{}", table(&compare(&doc)));
}
