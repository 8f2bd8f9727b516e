//! Helpers shared by the Mitsuba validation tests: reading stored EXRs and scene files.
#![allow(dead_code)]

use camsim::export::ExportScene;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Path relative to the crate root.
pub fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A float image: `width × height`, channels by name, rows top to bottom.
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub channels: HashMap<String, Vec<f32>>,
}

impl Image {
    pub fn channel(&self, name: &str) -> &[f32] {
        self.channels
            .get(name)
            .unwrap_or_else(|| panic!("channel {name} missing; have {:?}", self.channels.keys()))
    }
    pub fn at(&self, name: &str, col: usize, row: usize) -> f64 {
        f64::from(self.channel(name)[row * self.width + col])
    }
}

/// Read every channel of a single-layer EXR (as Mitsuba's hdrfilm / Bitmap writes it).
pub fn read_exr(path: &Path) -> Image {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let layer = image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let v: Vec<f32> = c.sample_data.values_as_f32().collect();
            (c.name.to_string(), v)
        })
        .collect();
    self::Image {
        width,
        height,
        channels,
    }
}

pub fn load_scene(rel: &str) -> ExportScene {
    let text = std::fs::read_to_string(repo_path(rel)).unwrap();
    ExportScene::from_json_str(&text).unwrap()
}
