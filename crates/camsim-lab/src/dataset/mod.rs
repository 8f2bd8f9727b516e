//! Reference datasets: a declarative JSON spec, resumable and shardable builds, manifests with
//! checksums, verification and merging (`docs/datasets.md`).
//!
//! - [`spec`]: the versioned spec ([`DatasetSpec`]): a base scene, parameter sweeps and seeded
//!   random draws, the random layered-scene [`generator`], and which outputs each item gets.
//! - [`plan`]: item index → the item's parameters and scene ([`ItemPlan`]). An item is a pure
//!   function of (spec, index): its random draws and render seed come from keyed PCG streams
//!   (`sampling::rng`), never from the order or the thread that builds it.
//! - [`outputs`]: the files of one item (render EXR with every AOV, oracle EXR, pinhole EXR,
//!   disparity and signed defocus EXR, PNG preview, the item's scene).
//! - [`manifest`]: per-item entries (`item.json`, the commit marker of a finished item) and the
//!   dataset manifest assembled from them; sha256, size and channel conventions of every file.
//! - [`mod@build`], [`mod@verify`], [`mod@merge`]: `camsim dataset build | verify | merge`.
//!
//! # Layout of a dataset folder
//! ```text
//! DIR/dataset.json               the resolved spec and its sha256 (the folder's identity)
//! DIR/manifest.json              every finished item, sorted by index; failed items
//! DIR/items/000042/item.json     the item's manifest entry, written last (commit marker)
//! DIR/items/000042/render.exr    … and the item's other files
//! ```

pub mod build;
pub mod generator;
pub mod manifest;
pub mod merge;
pub mod outputs;
pub mod params;
pub mod plan;
pub mod spec;
pub mod verify;

pub use build::{BuildOptions, BuildProgress, BuildReport, Fault, FaultAction, Shard, build};
pub use manifest::{FileEntry, ItemEntry, Manifest};
pub use merge::{MergeReport, merge};
pub use plan::{ItemPlan, Planner};
pub use spec::{
    DatasetSpec, GeneratorSpec, MAX_CHECKED_ITEMS, MAX_SHARD_CAMERA_SAMPLES, OutputsSpec,
};
pub use verify::{Problem, VerifyOptions, VerifyReport, verify, verify_with_progress};

use thiserror::Error;

/// Why a dataset command could not run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DatasetError {
    /// The spec is invalid. `path` is the JSON path in the spec (`sweep["camera.f_number"][2]`).
    #[error("{}: {message}", if path.is_empty() { "(spec)" } else { path.as_str() })]
    Spec {
        /// JSON path of the problem in the spec file.
        path: String,
        /// What is wrong, with the allowed range.
        message: String,
    },
    /// The output or input folder cannot be used (holds another dataset, is not a dataset, ...).
    #[error("{dir}: {message}")]
    Folder {
        /// The folder.
        dir: String,
        /// Why it is refused.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The OS or format error.
        message: String,
    },
}

impl DatasetError {
    /// JSON path of a spec error (empty for other errors).
    #[must_use]
    pub fn path(&self) -> &str {
        match self {
            DatasetError::Spec { path, .. } => path,
            _ => "",
        }
    }

    /// Whether the error is bad input (a bad spec or an unusable folder) rather than a runtime failure.
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, DatasetError::Io { .. })
    }

    pub(crate) fn spec(path: impl Into<String>, message: impl Into<String>) -> Self {
        DatasetError::Spec {
            path: path.into(),
            message: message.into(),
        }
    }

    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        DatasetError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }

    pub(crate) fn folder(dir: &std::path::Path, message: impl Into<String>) -> Self {
        DatasetError::Folder {
            dir: dir.display().to_string(),
            message: message.into(),
        }
    }
}
