//! Progress of a render, told to whoever asked ([`RenderOptions::progress`](super::RenderOptions)):
//! the library draws nothing itself (the `camsim` binary shows a bar on stderr).

/// Told as a render's tiles finish, from the render's worker threads.
pub trait RenderProgress: Send + Sync + std::fmt::Debug {
    /// The sample loop starts: `tiles` tiles of `samples` samples in all (pixels × spp), so an
    /// observer can stay silent for a render that ends within a second.
    fn start(&self, tiles: u64, samples: u64);
    /// One more tile done.
    fn tile_done(&self);
    /// Every tile done.
    fn finish(&self);
}
