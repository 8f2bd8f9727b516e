//! The work each AFL++ target does on one input: the same steps a camsim command takes before it
//! computes anything. An `Err` is a clean rejection; only a panic or a hang is a finding.

use std::path::{Path, PathBuf};

#[path = "../../../tests/fuzz_common/lens_steps.rs"]
mod lens_steps;

/// Parse and validate a scene file, then convert it to the oracle's layered class.
pub fn scene(bytes: &[u8]) {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return;
    };
    if let Ok(scene) = camsim::scene::Scene::from_json_str(text) {
        let _ = camsim::oracle::layered_from_scene(&scene);
    }
}

/// Read an EXR file and look up its colour channels, as every reading command does.
pub fn exr(bytes: &[u8], scratch: &Path) {
    if std::fs::write(scratch, bytes).is_err() {
        return;
    }
    if let Ok(img) = camsim::io::read_exr(scratch) {
        let _ = img.rgb(["R", "G", "B"]);
    }
}

/// Parse a dataset spec and plan its first and last items, as `dataset plan|build` does first.
pub fn dataset_spec(bytes: &[u8], dir: &Path) {
    use camsim_lab::dataset::plan::Planner;
    use camsim_lab::dataset::spec::DatasetSpec;
    let Ok(text) = std::str::from_utf8(bytes) else {
        return;
    };
    let Ok(spec) = DatasetSpec::from_json_str(text, dir) else {
        return;
    };
    let Ok(planner) = Planner::new(spec) else {
        return;
    };
    let n = planner.item_count();
    for i in [0, n.saturating_sub(1)] {
        let _ = planner.plan(i);
    }
}

/// Parse a pbrt-v4 lens file and compute what `lens info` and a render's set-up compute from it.
pub fn lens(bytes: &[u8]) {
    if let Ok(text) = std::str::from_utf8(bytes) {
        let _ = lens_steps::read_lens_as_a_command_does(text);
    }
}

/// A per-process scratch file for the EXR target (the reader takes a path), in RAM when possible.
pub fn scratch_file(tag: &str) -> PathBuf {
    let dir = Path::new("/dev/shm");
    let dir = if dir.is_dir() {
        dir.to_path_buf()
    } else {
        std::env::temp_dir()
    };
    dir.join(format!("camsim-afl-{tag}-{}", std::process::id()))
}
