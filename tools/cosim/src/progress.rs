//! The progress bar on stderr (`indicatif`): shown only when enabled, stderr is a
//! terminal and the run has lasted longer than a second; as wide as the terminal,
//! redrawn at most ten times a second, cleared when the run ends. Quiet (no output at
//! all) otherwise.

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
    last_update: Option<Instant>,
}

impl Progress {
    /// A bar that draws only if `enabled` and stderr is a terminal.
    pub fn new(enabled: bool) -> Progress {
        Progress {
            started: Instant::now(),
            enabled: enabled && std::io::stderr().is_terminal(),
            bar: None,
            last_update: None,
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
        if self.bar.is_none() && self.started.elapsed() < Duration::from_secs(1) {
            return;
        }
        // The bar redraws at most ten times a second; the message need not change more
        // often than that either.
        if self
            .last_update
            .is_some_and(|u| u.elapsed() < Duration::from_millis(50))
        {
            return;
        }
        self.last_update = Some(Instant::now());
        let frac = if stop > start {
            ((t - start) / (stop - start)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        // The remaining time from the mean rate so far (indicatif's own estimate needs
        // a while to settle and shows 0 s meanwhile).
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta = if frac > 0.0 {
            elapsed * (1.0 - frac) / frac
        } else {
            0.0
        };
        let msg = format!("t = {t:.4} s  eta {eta:.1} s");
        let pos = (frac * STEPS as f64).round() as u64;
        match &self.bar {
            Some(bar) => {
                bar.set_position(pos);
                bar.set_message(msg);
            }
            None => self.bar = Some(new_bar(self.started, pos, msg)),
        }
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

fn new_bar(started: Instant, pos: u64, msg: String) -> ProgressBar {
    let style =
        ProgressStyle::with_template("[{wide_bar}] {percent:>3}%  {msg}  elapsed {elapsed}")
            .expect("valid progress template")
            .progress_chars("#>-");
    let bar = ProgressBar::with_draw_target(Some(STEPS), ProgressDrawTarget::stderr_with_hz(10))
        .with_style(style)
        .with_elapsed(started.elapsed())
        .with_position(pos)
        .with_message(msg);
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
