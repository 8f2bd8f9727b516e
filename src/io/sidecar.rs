//! The JSON sidecar written beside each image.

use super::IoError;
use super::atomic::write_bytes_atomic;
use crate::image::Image;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What produced an image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sidecar {
    /// SHA-256 (hex) of the scene's canonical compact JSON ([`scene_sha256`]).
    pub scene_sha256: String,
    /// Seed.
    pub seed: u64,
    /// Samples per pixel.
    pub spp: u32,
    /// Sampler name.
    pub sampler: String,
    /// Image width, px (JSON `width_px`; sidecars before scene format 2 wrote `width`).
    #[serde(alias = "width")]
    pub width_px: u32,
    /// Image height, px (JSON `height_px`; formerly `height`).
    #[serde(alias = "height")]
    pub height_px: u32,
    /// camsim version (`CARGO_PKG_VERSION`).
    pub crate_version: String,
    /// Git revision of the source tree, if known.
    pub git_revision: Option<String>,
    /// Wall-clock render time, seconds.
    pub render_time_s: f64,
}

/// SHA-256 (hex) of the scene file (a [`SceneFile`](crate::scene::SceneFile)) serialized as
/// compact JSON (field order fixed by the types, so formatting and key order of the original file
/// do not matter). Generic so that `io` needs nothing from the floors above it.
///
/// # Panics
/// If `file` does not serialize to JSON; a `SceneFile` always does.
#[must_use]
pub fn scene_sha256(file: &impl Serialize) -> String {
    let text = serde_json::to_string(file).expect("scene files always serialize");
    super::sha256_hex(text.as_bytes())
}

/// The git revision (`git rev-parse HEAD`) the crate was built from, fixed at compile time by
/// `build.rs` (or `CAMSIM_GIT_REVISION` set for the build); `None` for a build outside git.
#[must_use]
pub fn git_revision() -> Option<String> {
    option_env!("CAMSIM_GIT_REVISION")
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
}

impl Sidecar {
    /// The sidecar of `image` rendered from `file` (a [`SceneFile`](crate::scene::SceneFile);
    /// [`scene_sha256`]).
    #[must_use]
    pub fn new(file: &impl Serialize, image: &Image) -> Self {
        Self {
            scene_sha256: scene_sha256(file),
            seed: image.meta.seed,
            spp: image.meta.spp,
            sampler: image.meta.sampler.name().to_owned(),
            width_px: image.width,
            height_px: image.height,
            crate_version: env!("CARGO_PKG_VERSION").to_owned(),
            git_revision: git_revision(),
            render_time_s: image.meta.render_time_s,
        }
    }
}

/// Where the sidecar of the EXR `exr` goes: `PATH.exr.json`. Sidecars up to camsim 0.1.0 were
/// `PATH.json`, which is the scene's own name when a user renders `scene.json` to `scene.exr`,
/// so the render overwrote its scene. (No camsim command reads sidecars back.)
#[must_use]
pub fn sidecar_path(exr: &Path) -> PathBuf {
    let mut name = exr.as_os_str().to_owned();
    name.push(".json");
    PathBuf::from(name)
}

/// Write the sidecar as pretty JSON, atomically.
pub fn write_sidecar(path: &Path, sidecar: &Sidecar) -> Result<(), IoError> {
    let mut text = serde_json::to_string_pretty(sidecar).expect("sidecars always serialize");
    text.push('\n');
    write_bytes_atomic(path, text.as_bytes())
}
