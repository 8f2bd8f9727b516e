//! The analytic image oracle: exact expected pixels, and their one-sample variance, for layered
//! fronto-parallel scenes (`papers/layered-oracle.md`).
//!
//! - [`layered`]: the scene class and the exact lens-space radiance integral at one film point.
//! - exact aperture ∩ rectangle areas: the aperture's own closed forms
//!   ([`crate::sampling::aperture::ApertureShape::area_in_rect`]) on [`crate::geometry::Rect`]s, and
//!   [`crate::geometry::subtract_rect_into`] for occlusion.
//! - [`crate::stats::quadrature`]: adaptive Gauss–Kronrod, nested over film and time.
//! - [`image`]: per-pixel integration into an [`ExpectedImage`].
//! - [`montecarlo`]: a brute-force tracer of the same model, for cross-checks and power tests.
//! - [`mod@judge`]: an image against exact expectations; [`pair`]: two renders against each other.

pub mod convert;
pub mod image;
pub mod judge;
pub mod layered;
pub mod montecarlo;
pub mod pair;
pub mod profiles;

pub use convert::{NotLayered, layered_from_scene};
pub use image::{ExpectedImage, integrate_image};
pub use judge::{CocFit, Verdict, check_image, fit_coc_scale, judge};
pub use layered::{Layer, LayerEmission, LayeredCamera, LayeredScene, TimeDensity};
pub use pair::{PairVerdict, RenderPair};
