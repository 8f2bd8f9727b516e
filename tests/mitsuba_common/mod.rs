//! Helpers shared by the Mitsuba validation tests: reading stored EXRs and scene files.
#![allow(dead_code)]

use camsim::export::ExportScene;
use camsim::io::ExrImage;
use std::path::{Path, PathBuf};

/// Path relative to the repository root: the nearest folder above the compiling crate that holds
/// `data/` (the root package itself, or the workspace above `crates/camsim-lab`).
pub fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|d| d.join("data/scenes").is_dir())
        .expect("the tests run inside a camsim checkout")
        .join(rel)
}

/// A stored EXR read by camsim's own reader ([`camsim::io::read_exr`]); missing channels panic
/// with the channels the file has.
pub struct Image(pub ExrImage);

impl std::ops::Deref for Image {
    type Target = ExrImage;
    fn deref(&self) -> &ExrImage {
        &self.0
    }
}

impl Image {
    pub fn channel(&self, name: &str) -> &[f32] {
        self.0.channel(name).unwrap_or_else(|e| panic!("{e}"))
    }
    pub fn at(&self, name: &str, col: usize, row: usize) -> f64 {
        f64::from(self.channel(name)[row * self.width + col])
    }
}

/// Read every channel of a stored EXR (as Mitsuba's hdrfilm / Bitmap writes it).
pub fn read_exr(path: &Path) -> Image {
    Image(
        camsim::io::read_exr(path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display())),
    )
}

/// Scale a scene JSON's aperture diameter by `scale`, through whichever of `f_number` and
/// `aperture_diameter_mm` the camera gives.
pub fn widen_aperture(json: &mut serde_json::Value, scale: f64) {
    let cam = &mut json["camera"];
    if let Some(n) = cam.get("f_number").and_then(serde_json::Value::as_f64) {
        cam["f_number"] = (n / scale).into();
    } else {
        let d = cam["aperture_diameter_mm"].as_f64().unwrap();
        cam["aperture_diameter_mm"] = (d * scale).into();
    }
}

pub fn load_scene(rel: &str) -> ExportScene {
    let text = std::fs::read_to_string(repo_path(rel)).unwrap();
    ExportScene::from_json_str(&text).unwrap()
}
