//! A progress bar with ETA on stderr for long commands: drawn only when stderr is a terminal and
//! `--quiet` is not given, so pipes and logs stay clean. (The library reports progress through
//! callbacks; only this crate draws.)

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A bar over `len` steps, or nothing.
#[derive(Debug)]
pub(super) struct Bar(Option<ProgressBar>);

impl Bar {
    /// A bar labelled `what` (`rows`, `items`) when stderr is a terminal and not `quiet`.
    pub(super) fn new(len: u64, what: &str, quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Self(None);
        }
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
        let template =
            format!("{{bar:40}} {{pos}}/{{len}} {what} {{elapsed}} (eta {{eta}}) {{msg}}");
        bar.set_style(
            ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        Self(Some(bar))
    }

    /// One more step done; `msg` names it.
    pub(super) fn step(&self, msg: &str) {
        if let Some(b) = &self.0 {
            b.set_message(msg.to_owned());
            b.inc(1);
        }
    }

    /// One more step done, unnamed (cheap enough to call per pixel from worker threads).
    pub(super) fn advance(&self) {
        if let Some(b) = &self.0 {
            b.inc(1);
        }
    }

    /// A line above the bar (or on stderr when there is none).
    pub(super) fn println(&self, line: &str) {
        match &self.0 {
            Some(b) => b.println(line),
            None => eprintln!("{line}"),
        }
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

/// An elapsed-time spinner for work whose length is not known in advance (the oracle's
/// tolerance tightening, the CoC fit), naming the stage it is in; drawn as [`Bar`] is.
#[derive(Debug)]
pub(super) struct Spinner(Option<ProgressBar>);

impl Spinner {
    /// A spinner showing `stage` when stderr is a terminal and not `quiet`.
    pub(super) fn new(stage: &str, quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Self(None);
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_message(stage.to_owned());
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        Self(Some(bar))
    }

    /// The next stage.
    pub(super) fn stage(&self, stage: &str) {
        if let Some(b) = &self.0 {
            b.set_message(stage.to_owned());
        }
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}
