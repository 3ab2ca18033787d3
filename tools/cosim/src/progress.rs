//! A small progress bar on stderr: shown only when stderr is a terminal and the run has
//! lasted longer than a second; redrawn at most ten times a second.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// Progress state.
pub struct Progress {
    started: Instant,
    last_draw: Option<Instant>,
    enabled: bool,
    drawn: bool,
}

impl Progress {
    /// A bar that draws only if `enabled` and stderr is a terminal.
    pub fn new(enabled: bool) -> Progress {
        Progress {
            started: Instant::now(),
            last_draw: None,
            enabled: enabled && std::io::stderr().is_terminal(),
            drawn: false,
        }
    }

    /// Reports simulated time `t` in `[start, stop]`.
    pub fn update(&mut self, t: f64, start: f64, stop: f64) {
        if !self.enabled || self.started.elapsed() < Duration::from_secs(1) {
            return;
        }
        if self
            .last_draw
            .is_some_and(|d| d.elapsed() < Duration::from_millis(100))
        {
            return;
        }
        self.last_draw = Some(Instant::now());
        let frac = ((t - start) / (stop - start)).clamp(0.0, 1.0);
        let width = 40;
        let filled = (frac * width as f64).round() as usize;
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta = if frac > 0.0 {
            elapsed * (1.0 - frac) / frac
        } else {
            0.0
        };
        let _ = write!(
            std::io::stderr(),
            "\r[{}{}] {:5.1}%  t = {t:.4} s  elapsed {elapsed:.1} s  eta {eta:.1} s ",
            "#".repeat(filled),
            "-".repeat(width - filled),
            frac * 100.0
        );
        self.drawn = true;
    }

    /// Clears the bar line.
    pub fn finish(&mut self) {
        if self.drawn {
            let _ = write!(std::io::stderr(), "\r{}\r", " ".repeat(100));
            self.drawn = false;
        }
    }
}
