//! `pinhole.exr` carries the item's lens CoC, not the pinhole's own 0, so that `post dof` on the
//! sharp frame simulates the item's lens (issue 26: it was 0 everywhere).

use camsim::io::read_exr;
use camsim_lab::dataset::{BuildOptions, BuildProgress, DatasetSpec, build};
use std::path::Path;

struct Quiet;
impl BuildProgress for Quiet {}

/// 4 static items (no motion: the pinhole sees the render's depths), 24×16 px, wide open.
const SPEC: &str = r#"{
  "format_version": 1, "name": "pinhole-coc", "seed": 5, "items": 4,
  "base_scene": {
    "camera": {"resolution_px": [24, 16], "sensor_width_mm": 24, "focal_length_mm": 50,
      "f_number": 1.4, "focus_distance_m": 2},
    "background": [0.02, 0.02, 0.03],
    "render": {"spp": 4}},
  "generator": {"layers": [1, 3], "depth_over_focus": [0.5, 2.0], "size_over_view": [0.2, 0.6],
    "radiance": [0.05, 1], "checker_probability": 0.0, "checker_cell_over_size": [0.15, 0.4]},
  "outputs": {"oracle": false, "pinhole": true, "defocus": false, "preview": false}
}"#;

#[test]
fn the_pinhole_frame_carries_the_items_lens_coc() {
    let dir = std::env::temp_dir().join(format!("camsim_pinhole_coc_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let spec = DatasetSpec::from_json_str(SPEC, Path::new(".")).unwrap();
    assert!(
        build(spec, &dir, &BuildOptions::default(), &Quiet)
            .unwrap()
            .shard_complete()
    );
    let mut largest = 0.0f32;
    for e in std::fs::read_dir(dir.join("items")).unwrap() {
        let item = e.unwrap().path();
        let render = read_exr(&item.join("render.exr")).unwrap();
        let pinhole = read_exr(&item.join("pinhole.exr")).unwrap();
        let (want, got) = (
            render.channel("coc.px").unwrap(),
            pinhole.channel("coc.px").unwrap(),
        );
        assert_eq!(render.channel("Z").unwrap(), pinhole.channel("Z").unwrap());
        for (w, g) in want.iter().zip(got) {
            assert!(
                (w - g).abs() <= 1e-5 * w.abs().max(1.0),
                "{}: {g} vs {w}",
                item.display()
            );
            largest = largest.max(g.abs());
        }
    }
    // At depths 0.5–2 × focus the item's CoC reaches most of a pixel at 24 px wide (0.92 px);
    // the pinhole's own is ~1e-300 px.
    assert!(largest > 0.5, "largest |coc.px| {largest}");
    std::fs::remove_dir_all(&dir).unwrap();
}
