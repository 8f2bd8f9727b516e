//! camsim's distortion against OpenCV's stored numbers (`validation/distortion/opencv_points.json`,
//! made by `validation/distortion/compare_opencv.py`; no Python here): forward (`projectPoints`)
//! and inverse (`undistortPoints`) agree to 1e-6 px on every set.

#[path = "../examples/distortion_opencv.rs"]
mod peer;

#[test]
fn camsim_matches_opencv_projection_and_undistortion_to_a_micropixel() {
    let text = include_str!("../validation/distortion/opencv_points.json");
    let doc: serde_json::Value = serde_json::from_str(text).unwrap();
    let rows = peer::compare(&doc);
    assert!(rows.len() >= 5, "at least five coefficient sets");
    for r in &rows {
        assert!(r.forward.0 >= 50 && r.inverse.0 >= 40, "{r:?}");
        assert!(r.forward.1 <= 1e-6, "forward {r:?}");
        assert!(r.inverse.1 <= 1e-6, "inverse {r:?}");
        assert_eq!(r.outside.0, r.outside.1, "outside {r:?}");
        assert_eq!(
            r.missing, 0,
            "camsim calls outside what OpenCV images: {r:?}"
        );
    }
    assert!(rows.iter().any(|r| r.name.starts_with("fisheye")));
    assert!(rows.iter().any(|r| r.outside.0 > 0));
}
