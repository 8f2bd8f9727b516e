//! Where the stored artefacts live: a checkout of the camsim repository, holding `data/scenes/`,
//! `data/mitsuba/` and `validation/`. It is found at run time, never from the compile-time source
//! path, so that a binary or library built in one place reads the tree it is run in (or the
//! folder `--data-root` names).

use std::path::{Path, PathBuf};

/// Whether `dir` is the root of a camsim checkout: it holds the stored scenes and the validation
/// folder (both, so that a renderer's own `data/` folder is not taken for ours).
#[must_use]
pub fn is_checkout(dir: &Path) -> bool {
    dir.join("data/scenes").is_dir() && dir.join("validation").is_dir()
}

/// The nearest camsim checkout at or above `start`, if any.
#[must_use]
pub fn checkout_from(start: &Path) -> Option<PathBuf> {
    start
        .ancestors()
        .find(|d| is_checkout(d))
        .map(Path::to_path_buf)
}

/// The checkout the running program is in: the working directory's nearest one, else the running
/// executable's (`target/release/camsim` of a checkout, or a test binary under `target/`). `None`
/// for an installed binary run outside a checkout: then the caller must be told the data root.
#[must_use]
pub fn find_checkout() -> Option<PathBuf> {
    let cwd = std::env::current_dir().ok();
    let exe = std::env::current_exe().ok();
    cwd.iter()
        .chain(exe.iter())
        .find_map(|start| checkout_from(start))
}

/// The default data root of the validation suite and the studies: [`find_checkout`], else the
/// working directory (whose missing files are then reported by path when read).
#[must_use]
pub fn default_data_root() -> PathBuf {
    find_checkout().unwrap_or_else(|| PathBuf::from("."))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_checkout_above_a_nested_folder_and_nothing_outside() {
        let root = std::env::temp_dir().join(format!("camsim_checkout_{}", std::process::id()));
        let nested = root.join("a/b");
        std::fs::create_dir_all(&nested).unwrap();
        assert_eq!(checkout_from(&nested), None, "no checkout yet");
        std::fs::create_dir_all(root.join("data/scenes")).unwrap();
        assert_eq!(
            checkout_from(&nested),
            None,
            "data/ alone is not a checkout"
        );
        std::fs::create_dir_all(root.join("validation")).unwrap();
        assert_eq!(checkout_from(&nested), Some(root.clone()));
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn this_crate_is_inside_a_checkout() {
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        let root = checkout_from(here).expect("crates/camsim-lab is in the repository");
        assert!(here.starts_with(&root) && here != root);
    }
}
