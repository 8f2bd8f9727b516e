//! camsim: a physically-based camera simulation research crate.
//!
//! The circle of confusion of a 50 mm lens at f/2 focused at 2 m, for a point 4 m away:
//! `c = A·f·(S2−S1)/(S2·(S1−f))` with `A = f/N = 25 mm` (signed: `+` behind the focal plane).
//!
//! ```
//! use camsim::optics::ThinLens;
//!
//! let lens = ThinLens::from_f_number(0.050, 2.0, 2.0)?;
//! let coc_m = lens.signed_coc_m(4.0);
//! assert!((coc_m - 0.025 * 0.050 * 2.0 / (4.0 * 1.95)).abs() < 1e-15);
//! println!("CoC {:.4} mm on the sensor", coc_m * 1e3); // 0.3205 mm
//! # Ok::<(), camsim::optics::ThinLensError>(())
//! ```
//!
//! The folders read like the architecture:
//! - [`optics`]: thin-lens formulas (image distance, circle of confusion, depth of field, framing).
//! - [`sampling`]: aperture shapes and samplers, shutter time distributions, Poisson-disk sets, seeded RNGs.
//! - [`geometry`]: exact planar areas and clipping used by the χ² harness and the oracle.
//! - [`stats`]: the χ² and KS harnesses, Šidák correction, two-level tests.
//! - [`camera`], [`scene`], [`mod@render`]: the reference renderer.
//! - [`oracle`]: exact expected images for layered scenes.
//! - [`io`], [`export`]: EXR/PNG/JSON output and exporters to Mitsuba 3, pbrt-v4 and Cycles.
//!
//! The applications are their own crates in this workspace and are not dependencies of this one:
//! `camsim-lab` (`crates/camsim-lab`: the validation suite, datasets, the shader studies),
//! `camsim-cli` (`crates/camsim-cli`: the `camsim` binary, clap and progress bars) and the Python
//! extension (`python/`).
//!
//! What a renderer needs is re-exported here, so `use camsim::{Scene, render, check_image}` is
//! enough to render a scene, or to judge another renderer's image of it against the exact oracle
//! (`examples/judge_my_renderer.rs` does the latter through this library alone).

#![warn(missing_docs)]

pub mod camera;
pub mod export;
pub mod geometry;
pub mod image;
pub mod io;
pub(crate) mod lanes;
pub mod ops;
pub mod optics;
pub mod oracle;
mod param;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod stats;
mod tagged;

pub use image::Image;
pub use ops::{CheckImage, JudgedImage};
pub use optics::{ThinLens, ThinLensError};
pub use oracle::convert::layered_from_scene;
pub use oracle::image::{ExpectedImage, integrate_image};
pub use oracle::judge::{Verdict, check_image};
pub use oracle::pair::{PairVerdict, RenderPair};
pub use render::{RenderOptions, render};
pub use sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
pub use sampling::shutter::{RollingShutter, Shutter, ShutterCurve};
pub use scene::Scene;
