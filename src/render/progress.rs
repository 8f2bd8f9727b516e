//! The render's progress bar on stderr: indicatif with the `cli` feature, nothing without it (a
//! library build has no indicatif, and [`RenderOptions::progress`](super::RenderOptions) is then
//! ignored).

/// A tile counter shown on stderr while rendering.
pub(super) struct Progress {
    #[cfg(feature = "cli")]
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    /// A bar over `tiles` tiles, shown only if `wanted` and stderr is a terminal.
    pub(super) fn new(wanted: bool, tiles: u64) -> Self {
        #[cfg(feature = "cli")]
        {
            Self {
                bar: bar(wanted, tiles),
            }
        }
        #[cfg(not(feature = "cli"))]
        {
            let _ = (wanted, tiles);
            Self {}
        }
    }

    /// One more tile done.
    pub(super) fn inc(&self) {
        #[cfg(feature = "cli")]
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    /// Remove the bar.
    pub(super) fn finish(self) {
        #[cfg(feature = "cli")]
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
    }
}

#[cfg(feature = "cli")]
fn bar(wanted: bool, tiles: u64) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !wanted || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(tiles),
        indicatif::ProgressDrawTarget::stderr(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} tiles {elapsed} (eta {eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    Some(bar)
}
