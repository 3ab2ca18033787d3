//! The hanging-load mechanics, pure (no FMI).
//!
//! `x` is the musculotendon length = position of the weight, positive downwards
//! (lengthening). Free flight: `m x'' = W - FT(t) - c x'`, `m = W / g`. With the
//! rigid support at `x_s`: `x <= x_s`; resting (`x = x_s`, `x' = 0`) while
//! `FT <= W` (support force `N = W - FT >= 0`); lift-off the moment `FT > W`;
//! inelastic landing (`x' = 0`) when a descending weight reaches `x_s`.

use stiff_ode::{integrate, OdeSystem, Options, SolverState, Stats};

/// `support` parameter: the enumeration `Support` generated from the variable table.
pub use crate::Support as SupportMode;

/// Parameters (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoadParams {
    pub support: SupportMode,
    pub weight: f64,
    pub gravity: f64,
    pub damping: f64,
    pub initial_length: f64,
    pub initial_velocity: f64,
    pub support_length: f64,
}

/// The state of the weight.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    pub x: f64,
    pub v: f64,
    /// Resting on the support (then `x = support_length`, `v = 0`).
    pub resting: bool,
}

/// What happened during one [`LoadParams::advance`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutcome {
    pub stats: Stats,
    /// Time of the last lift-off from the support within the step.
    pub lift_off: Option<f64>,
    /// Time of the last landing on the support within the step.
    pub landing: Option<f64>,
}

/// Free flight over one segment, y = [x, v], with `FT(t) = ft0 + ft_dot (t - t0)`.
struct FreeOde<'a> {
    p: &'a LoadParams,
    t0: f64,
    ft0: f64,
    ft_dot: f64,
}

impl OdeSystem<2> for FreeOde<'_> {
    const JACOBIAN_RHS_EVALS: u64 = 0;

    fn rhs(&mut self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let ft = self.ft0 + self.ft_dot * (t - self.t0);
        [
            y[1],
            (self.p.weight - ft - self.p.damping * y[1]) / self.p.mass(),
        ]
    }

    fn jacobian(&mut self, _t: f64, _y: &[f64; 2]) -> ([[f64; 2]; 2], [f64; 2]) {
        let m = self.p.mass();
        (
            [[0.0, 1.0], [0.0, -self.p.damping / m]],
            [0.0, -self.ft_dot / m],
        )
    }
}

/// At most this many lift-offs + landings within one communication step.
const MAX_EVENTS: usize = 64;

impl LoadParams {
    /// `m = W / g`.
    pub fn mass(&self) -> f64 {
        self.weight / self.gravity
    }

    pub fn has_support(&self) -> bool {
        self.support == SupportMode::Rigid
    }

    /// The state at the start: resting if it starts on the support at rest.
    pub fn initial_motion(&self) -> Motion {
        Motion {
            x: self.initial_length,
            v: self.initial_velocity,
            resting: self.has_support()
                && self.initial_length == self.support_length
                && self.initial_velocity == 0.0,
        }
    }

    /// `x''` with the tendon force `ft` (0 while resting and `ft <= W`).
    pub fn acceleration(&self, s: &Motion, ft: f64) -> f64 {
        if s.resting && ft <= self.weight {
            0.0
        } else {
            (self.weight - ft - self.damping * s.v) / self.mass()
        }
    }

    /// Upward force of the support on the weight.
    pub fn support_force(&self, s: &Motion, ft: f64) -> f64 {
        if s.resting {
            (self.weight - ft).max(0.0)
        } else {
            0.0
        }
    }

    /// Cross-parameter validity, checked when initialisation ends.
    pub fn validate(&self) -> Result<(), String> {
        if self.weight <= 0.0 || self.gravity <= 0.0 {
            return Err(format!(
                "weight = {} and gravity = {} must be > 0",
                self.weight, self.gravity
            ));
        }
        if self.has_support() {
            if self.initial_length > self.support_length {
                return Err(format!(
                    "initialLength = {} exceeds supportLength = {} (the weight would start inside the support)",
                    self.initial_length, self.support_length
                ));
            }
            if self.initial_length == self.support_length && self.initial_velocity > 0.0 {
                return Err(format!(
                    "initialVelocity = {} > 0 on the support (it would move into it)",
                    self.initial_velocity
                ));
            }
        }
        Ok(())
    }

    /// Advances `motion` from `t` to `t + h` under `FT(tau) = ft0 + ft_dot (tau - t)`,
    /// with every lift-off and landing inside the step resolved. On `Err`,
    /// `motion` and `solver` may be partly advanced: the caller passes copies.
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
        &self,
        motion: &mut Motion,
        solver: &mut SolverState,
        rtol: f64,
        t: f64,
        h: f64,
        ft0: f64,
        ft_dot: f64,
    ) -> Result<StepOutcome, String> {
        let ft_at = |tau: f64| ft0 + ft_dot * (tau - t);
        let opts = Options::new(rtol, rtol * 0.1);
        let mut sys = FreeOde {
            p: self,
            t0: t,
            ft0,
            ft_dot,
        };
        let tb = t + h;
        let mut ta = t;
        let mut out = StepOutcome::default();
        for _ in 0..MAX_EVENTS {
            if ta >= tb {
                return Ok(out);
            }
            if motion.resting {
                let fa = ft_at(ta);
                if fa > self.weight {
                    motion.resting = false;
                    out.lift_off = Some(ta);
                    *solver = SolverState::default();
                    continue;
                }
                if ft_dot > 0.0 {
                    let tl = ta + (self.weight - fa) / ft_dot;
                    if tl < tb {
                        ta = tl.max(ta);
                        motion.resting = false;
                        out.lift_off = Some(ta);
                        *solver = SolverState::default();
                        continue;
                    }
                }
                return Ok(out);
            }
            // Free flight from ta.
            let y0 = [motion.x, motion.v];
            let s0 = *solver;
            let mut eval =
                |tau: f64, stats: &mut Stats| -> Result<([f64; 2], SolverState), String> {
                    let mut y = y0;
                    let mut s = s0;
                    let st = integrate(&mut sys, &mut s, &opts, ta, tau, &mut y)
                        .map_err(|e| e.to_string())?;
                    stats.add(&st);
                    Ok((y, s))
                };
            let (y, s_end) = eval(tb, &mut out.stats)?;
            let mut crossing = None;
            if self.has_support() {
                let xs = self.support_length;
                if y[0] > xs {
                    crossing = Some(tb);
                } else if y0[1] > 0.0 && y[1] < 0.0 {
                    // Turned back inside the step: did the lowest point pass the support?
                    let (mut lo, mut hi) = (ta, tb);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if mid <= lo || mid >= hi {
                            break;
                        }
                        if eval(mid, &mut out.stats)?.0[1] > 0.0 {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    if eval(hi, &mut out.stats)?.0[0] > xs {
                        crossing = Some(hi);
                    }
                }
                if let Some(mut hi) = crossing {
                    // Landing time: x(lo) <= xs < x(hi).
                    let mut lo = ta;
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if mid <= lo || mid >= hi {
                            break;
                        }
                        if eval(mid, &mut out.stats)?.0[0] > xs {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    ta = hi;
                    *motion = Motion {
                        x: xs,
                        v: 0.0,
                        resting: true,
                    };
                    *solver = SolverState::default();
                    out.landing = Some(hi);
                    continue;
                }
            }
            motion.x = y[0];
            motion.v = y[1];
            *solver = s_end;
            return Ok(out);
        }
        Err(format!(
            "more than {MAX_EVENTS} lift-offs/landings within one step"
        ))
    }
}
