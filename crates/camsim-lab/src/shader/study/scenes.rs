//! The layered study scenes (`data/scenes/shader_*.json`), each with exact answers.

use camsim::oracle::{convert::layered_from_scene, layered::LayeredScene};
use camsim::scene::Scene;
use std::path::{Path, PathBuf};

/// The depth-of-field scenes: a sharp foreground edge over a blurred background, a blurred
/// foreground occluder over a sharp background, and bright highlights.
pub const DOF_SCENES: [&str; 3] = ["depth_edge", "occluder", "highlights"];
/// The motion scenes: a moving edge over a static background, a moving occluder.
pub const MOTION_SCENES: [&str; 2] = ["moving_edge", "moving_occluder"];

/// A study scene: the validated scene and its layered form.
#[derive(Debug, Clone)]
pub struct StudyScene {
    /// Short name (`depth_edge`, ...).
    pub name: String,
    /// The validated scene.
    pub scene: Scene,
    /// Its layered form (the oracle's).
    pub layered: LayeredScene,
}

/// Path of study scene `name` under `data_dir` (the repository's `data/`).
#[must_use]
pub fn scene_path(data_dir: &Path, name: &str) -> PathBuf {
    data_dir.join("scenes").join(format!("shader_{name}.json"))
}

/// Load study scene `name`; `downscale` > 1 divides the resolution (the same field of view, so
/// blur sizes in pixels shrink by the same factor: the reduced versions the tests run).
pub fn load(data_dir: &Path, name: &str, downscale: u32) -> Result<StudyScene, String> {
    let path = scene_path(data_dir, name);
    let mut scene = Scene::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let d = downscale.max(1);
    scene.camera.width_px /= d;
    scene.camera.height_px /= d;
    let layered = layered_from_scene(&scene).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(StudyScene {
        name: name.to_owned(),
        scene,
        layered,
    })
}

/// The `data/` folder of the checkout found at run time (for tests and the default CLI).
#[must_use]
pub fn default_data_dir() -> PathBuf {
    crate::checkout::default_data_root().join("data")
}
