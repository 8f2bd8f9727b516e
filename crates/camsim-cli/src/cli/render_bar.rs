//! The render's progress bar on stderr ([`camsim::render::RenderProgress`] drawn with indicatif).

use camsim::render::RenderProgress;
use std::io::IsTerminal;
use std::sync::{Arc, OnceLock};

/// Renders of fewer samples end within about a second: no bar for them.
const MIN_SAMPLES_FOR_BAR: u64 = 20_000_000;

/// A tile counter on stderr, drawn only when stderr is a terminal and the render is long.
#[derive(Debug, Default)]
pub(super) struct TileBar {
    bar: OnceLock<indicatif::ProgressBar>,
}

impl TileBar {
    /// A bar for [`camsim::render::RenderOptions::progress`], or `None` when `wanted` is false.
    pub(super) fn option(wanted: bool) -> Option<Arc<dyn RenderProgress>> {
        wanted.then(|| Arc::new(Self::default()) as Arc<dyn RenderProgress>)
    }
}

impl RenderProgress for TileBar {
    fn start(&self, tiles: u64, samples: u64) {
        if samples <= MIN_SAMPLES_FOR_BAR || !std::io::stderr().is_terminal() {
            return;
        }
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(tiles),
            indicatif::ProgressDrawTarget::stderr(),
        );
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} tiles {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        let _ = self.bar.set(bar);
    }

    fn tile_done(&self) {
        if let Some(b) = self.bar.get() {
            b.inc(1);
        }
    }

    fn finish(&self) {
        if let Some(b) = self.bar.get() {
            b.finish_and_clear();
        }
    }
}
