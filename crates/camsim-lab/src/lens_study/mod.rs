//! The stored lens studies the validation suite's `lens` group judges the renderer against, and
//! the code that regenerates them (`examples/lens_illumination.rs`, `examples/lens_psf.rs` of this
//! crate): exact relative-illumination curves, exact footprints of a small source, and the
//! thin-lens limit of a real singlet (`papers/real-lens-systems.md` §4a, §5, §12). The exact
//! integrals themselves are the library's (`camsim::optics::lens_system`).

pub mod illumination;
pub mod psf;
pub mod thin_limit;
