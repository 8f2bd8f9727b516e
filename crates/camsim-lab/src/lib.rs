//! camsim's applications, as a library on top of [`camsim`]: what the `camsim` command line runs
//! and what a renderer that only needs the oracle and the samplers does not depend on.
//! - [`validate`]: the built-in statistical validation suite (`camsim validate`) and its stored
//!   references.
//! - [`dataset`]: reference datasets: specs, resumable sharded builds, manifests, verify, merge.
//! - [`shader`]: the seed's real-time techniques (GPU hashes, film grain, gather and accumulation
//!   DoF, velocity-buffer and TAA motion blur) and their error studies against exact answers.
//! - [`lens_study`]: the stored lens studies the validation suite judges the renderer against.
//! - [`checkout`]: where the stored artefacts (`data/`, `validation/`) are found at run time.

#![warn(missing_docs)]

pub mod checkout;
pub mod dataset;
pub mod figure;
pub mod html;
pub mod lens_study;
pub mod poisson;
pub mod shader;
pub mod validate;
