//! Output and input of images: OpenEXR (f32, lossless), sRGB PNG previews, JSON sidecars, all
//! written atomically (temp file in the same directory, then rename).
//!
//! - [`write_exr`] / [`read_exr`]: camsim's channel set (below) and any other renderer's EXR
//!   (Mitsuba `hdrfilm` float32 RGB, pbrt, Cycles), read as f32 planes by channel name.
//! - [`write_exr_channels`]: any named f32 channels with an [`ExrHeader`] (the oracle's images,
//!   z-score and error diagnostics); [`write_exr`] is camsim's render layout on top of it.
//! - [`write_png_preview`]: 8-bit sRGB (IEC 61966-2-1 transfer), so linear 0.5 → 188.
//! - [`write_heat_png`]: a diverging blue–white–red map of signed values (z-scores).
//! - [`write_png8`]: the one PNG encoder under both, for grey or RGB plots.
//! - [`write_sidecar`]: scene hash, seed, spp, sampler, crate version, git revision, at
//!   [`sidecar_path`] (`PATH.exr.json`, which cannot be a scene named after the render).
//! - [`overwritten_input`]: the guard every command runs before writing (no output over an input).
//! - [`set_replace_policy`]: whether an output may replace an existing file camsim did not write.
//! - [`write_atomic`] / [`write_bytes_atomic`]: the temp-then-fsync-then-rename primitive every
//!   file camsim writes goes through.
//! - [`sha256_hex`] / [`sha256_file`]: content hashes (sidecar scene hash, manifests).
//!
//! # EXR channels written by camsim
//! | channel | meaning |
//! |---|---|
//! | `R`, `G`, `B` | mean radiance of the pixel (box filter), linear Rec. 709 |
//! | `R.var`, `G.var`, `B.var` | variance of that mean (`s²/spp`, unbiased `s²`; +inf if spp = 1) |
//! | `Z` | camera-space axial depth (along the optical axis) of the chief ray's first hit through the pixel centre at shutter mid-time, metres; +inf on a miss |
//! | `distance.T` | distance along that chief ray, metres; +inf on a miss |
//! | `forward.u`, `forward.v` | screen motion of that hit point over the whole open shutter, px; +u right, +v down; 0 on a miss or without shutter |
//! | `coc.px` | signed circle-of-confusion diameter at `Z`, px, + behind focus; the limit at infinity on a miss |
//! | `coc.R.px`, `coc.G.px`, `coc.B.px` | with `camera.chromatic` only: the same for each channel's lens and lateral magnification |
//!
//! Header: `focus` (m), `aperture` (f-number), `expTime` (s), `software` ("camsim x.y.z"), and
//! text attributes `camsim/<channel>` stating each channel's convention, plus `camsim/seed`,
//! `camsim/spp`, `camsim/sampler`.

mod atomic;
mod digest;
mod exr_io;
mod outputs;
mod paths;
pub(crate) mod png_io;
mod provenance;
mod sidecar;
mod stale_temps;

pub use atomic::{create_dir_all, write_atomic, write_bytes_atomic};
pub(crate) use digest::SCENE_HASH_NAME;
pub use digest::{sha256_file, sha256_hex};
#[cfg(test)]
pub(crate) use exr_io::RENDER_ACCUMULATOR_NAME;
pub use exr_io::{
    ACCUMULATOR_ATTRIBUTE, CHANNEL_CONVENTIONS, ExrHeader, ExrImage, SampleType, read_exr,
    write_exr, write_exr_channels, write_exr_channels_as,
};
pub use outputs::{RenderOutputs, write_render_outputs};
pub use paths::overwritten_input;
pub use png_io::{PngColor, linear_to_srgb8, write_heat_png, write_png_preview, write_png8};
pub use provenance::{ReplacePolicy, set_replace_policy};
pub use sidecar::{Sidecar, git_revision, scene_sha256, sidecar_path, write_sidecar};

use thiserror::Error;

/// Why an image file could not be written or read.
#[derive(Debug, Error)]
pub enum IoError {
    /// The OS refused.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The file's format is wrong or unsupported.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// An output would replace a file camsim did not write ([`ReplacePolicy::OnlyCamsimFiles`]).
    #[error(
        "{path} exists and is {what}: camsim replaces only files it wrote; remove it, choose another path, or pass --force"
    )]
    WouldReplace {
        /// The existing file.
        path: String,
        /// What the existing file is.
        what: String,
    },
}

#[cfg(test)]
mod digest_tests;
