//! Exporters from camsim scene files to Mitsuba 3, pbrt-v4 and Blender/Cycles.
//!
//! - [`input`]: the scene file as the exporters read it (validated, JSON paths in errors).
//! - `camera`: the renderer-independent camera mapping (frame, angle of view, lens radius).
//! - [`mitsuba`]: Mitsuba 3 `load_dict` Python module or XML; conventions in [`conventions`].
//! - [`pbrt`], [`cycles`]: pbrt-v4 scene text and Cycles camera parameters.
//!
//! Derivations and what each test verifies: `papers/mitsuba-conventions.md`.

mod camera;
pub mod conventions;
pub mod cycles;
mod cycles_shutter;
pub mod input;
pub mod mitsuba;
pub mod pbrt;

pub use input::ExportScene;

/// Exporter version, recorded in every exported file and in the reference manifest.
/// Bump it whenever an exported value changes for the same scene.
pub const EXPORTER_VERSION: &str = "1";

/// The Cycles exporter's own version (recorded in its output and in `data/cycles/manifest.json`):
/// 2 writes the compensating shutter-table curve and widened frame (`cycles_shutter`).
pub(crate) const CYCLES_EXPORTER_VERSION: &str = "2";

/// Why a scene could not be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// A field is missing, has the wrong type or is out of range.
    #[error("{path}: {message}")]
    Field {
        /// JSON path of the field.
        path: String,
        /// What is wrong, with the allowed range.
        message: String,
    },
    /// The target renderer cannot express this; camsim refuses rather than approximate.
    #[error("{path}: {what} cannot be exported to this renderer")]
    Unsupported {
        /// JSON path of what cannot be expressed.
        path: String,
        /// What it is, and why the target cannot express it.
        what: String,
    },
}

#[cfg(test)]
mod mitsuba_tests;

#[cfg(test)]
mod mitsuba_conventions_tests;
