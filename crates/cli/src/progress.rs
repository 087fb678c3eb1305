//! Progress bars and spinners for long operations, drawn on stderr only when stderr is a terminal.
//!
//! Piped or redirected stderr (scripts, CI, tests) never sees a bar: the one-line messages and the
//! results stay clean. Every command that may run for more than about a second shows one.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar (known total) or spinner (unknown total); hidden when stderr is not a terminal.
/// Cleared from the screen when finished or dropped.
#[derive(Debug)]
pub(crate) struct Progress {
    bar: ProgressBar,
}

/// Whether progress output is drawn at all (stderr is an interactive terminal).
pub(crate) fn visible() -> bool {
    std::io::stderr().is_terminal()
}

fn draw_target() -> ProgressDrawTarget {
    if visible() { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() }
}

impl Progress {
    /// A bar over `total` steps, labelled e.g. "planning" or "lift tests".
    pub(crate) fn new(total: u64, label: &str) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), draw_target());
        let style =
            ProgressStyle::with_template("{prefix:>12} [{bar:30}] {pos}/{len} ({elapsed}, eta {eta})")
                .expect("static template is valid")
                .progress_chars("=> ");
        bar.set_style(style);
        bar.set_prefix(label.to_string());
        Self { bar }
    }

    /// A spinner for an operation without a step count (e.g. estimating normals of a large cloud).
    pub(crate) fn spinner(label: &str) -> Self {
        let bar = ProgressBar::with_draw_target(None, draw_target());
        let style =
            ProgressStyle::with_template("{spinner} {prefix} ({elapsed})").expect("static template is valid");
        bar.set_style(style);
        bar.set_prefix(label.to_string());
        if visible() {
            bar.enable_steady_tick(Duration::from_millis(120));
        }
        Self { bar }
    }

    /// Advances by `n` steps.
    pub(crate) fn inc(&self, n: u64) {
        self.bar.inc(n);
    }

    /// Changes the label shown before the bar.
    pub(crate) fn set_label(&self, label: &str) {
        self.bar.set_prefix(label.to_string());
    }

    /// Removes the bar from the screen.
    pub(crate) fn finish(self) {
        self.bar.finish_and_clear();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if !self.bar.is_finished() {
            self.bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_count_steps_even_when_hidden() {
        let p = Progress::new(10, "test");
        p.inc(3);
        p.inc(4);
        assert_eq!(p.bar.position(), 7);
        assert_eq!(p.bar.length(), Some(10));
        p.finish();
    }

    #[test]
    fn hidden_when_stderr_is_not_a_terminal() {
        // Under `cargo test` stderr is captured (not a terminal) unless run with --nocapture in a tty.
        if !visible() {
            assert!(Progress::spinner("x").bar.is_hidden());
        }
    }
}
