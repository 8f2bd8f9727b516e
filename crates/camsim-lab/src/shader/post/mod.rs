//! Post-process camera effects on a sharp frame with depth (and velocity): depth of field by
//! gathering ([`dof`]), velocity-buffer motion blur ([`motion`]), and the buffers and tile
//! reductions they share ([`frame`], [`tiles`], [`kernel`]).

pub mod dof;
pub mod frame;
pub mod kernel;
pub mod motion;
pub mod tiles;

pub use dof::{DofMethod, DofSettings, coc_px_from_depth, depth_of_field};
pub use frame::Frame;
pub use kernel::KernelKind;
pub use motion::{MotionMethod, MotionSettings, motion_blur};
