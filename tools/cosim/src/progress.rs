//! The progress bar on stderr (`indicatif`): shown only when enabled, stderr is a
//! terminal and the run has lasted longer than a second; redrawn at most ten times a
//! second; cleared when the run ends. Quiet (no output at all) otherwise.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Resolution of the bar: simulated time is mapped onto `0..=STEPS`.
const STEPS: u64 = 10_000;

/// Progress state.
pub struct Progress {
    started: Instant,
    enabled: bool,
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar that draws only if `enabled` and stderr is a terminal.
    pub fn new(enabled: bool) -> Progress {
        Progress {
            started: Instant::now(),
            enabled: enabled && std::io::stderr().is_terminal(),
            bar: None,
        }
    }

    /// Whether the bar can draw at all (enabled and stderr a terminal).
    pub fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// Reports simulated time `t` in `[start, stop]`.
    pub fn update(&mut self, t: f64, start: f64, stop: f64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() {
            if self.started.elapsed() < Duration::from_secs(1) {
                return;
            }
            self.bar = Some(new_bar(self.started));
        }
        let Some(bar) = &self.bar else { return };
        let frac = if stop > start {
            ((t - start) / (stop - start)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        bar.set_position((frac * STEPS as f64).round() as u64);
        bar.set_message(format!("t = {t:.4} s"));
    }

    /// Clears the bar line.
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

fn new_bar(started: Instant) -> ProgressBar {
    let style = ProgressStyle::with_template(
        "[{bar:40}] {percent:>3}%  {msg}  elapsed {elapsed}  eta {eta}",
    )
    .expect("valid progress template")
    .progress_chars("#>-");
    let bar = ProgressBar::with_draw_target(Some(STEPS), ProgressDrawTarget::stderr_with_hz(10))
        .with_style(style)
        .with_elapsed(started.elapsed());
    bar.tick();
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disabled_bar_stays_quiet() {
        let mut p = Progress::new(false);
        assert!(!p.is_enabled());
        p.update(0.5, 0.0, 1.0);
        assert!(p.bar.is_none());
        p.finish();
    }
}
