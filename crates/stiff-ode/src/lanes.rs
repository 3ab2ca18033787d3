//! One RODAS step for [`LANES`](lanes::LANES) one-dimensional systems at once
//! (docs/batched.md): the first attempt [`integrate`] makes when its carried step
//! covers the whole interval, computed with the same operations in the same order for
//! each lane, so a lane's result is bit for bit the scalar one. Where a lane's attempt
//! fails (error test, singular or non-finite stage) or the scalar integrator would not
//! try the whole interval at once, the caller integrates that lane with [`integrate`]
//! from the unchanged start.

use lanes::Real;

use crate::{Controller, Options, SolverState, Stats};

/// `y' = f(t, y)` for one scalar state per lane.
pub trait LaneSystem<R: Real> {
    /// As [`crate::OdeSystem::JACOBIAN_RHS_EVALS`].
    const JACOBIAN_RHS_EVALS: u64 = 0;
    fn rhs(&mut self, t: f64, y: R) -> R;
    /// (f, df/dy, df/dt).
    fn rhs_and_jacobian(&mut self, t: f64, y: R) -> (R, R, R);
    /// As [`crate::OdeSystem::switch`].
    #[inline(always)]
    fn switch(&self, _y: R, _f: R) -> R {
        R::splat(1.0)
    }
}

/// Whether [`integrate`](crate::integrate) from `state` over `[t0, t_end]` (t_end > t0)
/// starts with one attempt over the whole interval: a carried step that covers it.
#[inline]
pub fn whole_step_first(state: &SolverState, opts: &Options<1>, t0: f64, t_end: f64) -> bool {
    let h_max = opts.step_limit();
    let habs = state.h_next.min(h_max);
    state.h_next > 0.0
        && state.h_next.is_finite()
        && opts.max_steps > 0
        && t0.is_finite()
        && t_end > t0
        && t_end.is_finite()
        && habs * opts.last_step_stretch() >= (t_end - t0).abs()
        && (t_end - t0).abs() <= h_max
}

/// The attempt of every lane: the new state, the error norm, and whether the attempt
/// was accepted (finite stages, non-singular matrix, error norm ≤ 1, no kink crossed
/// well inside, [`crate::kink_inside`]).
pub struct Attempt<R: Real> {
    pub y_new: R,
    pub err: R,
    pub ok: R::Mask,
}

/// One attempt from `t0` to `t_end` for all lanes (`atol` per lane, `opts.rtol`,
/// `opts.method` shared), the same operations as [`integrate`](crate::integrate)'s
/// first attempt for N = 1 (`ros_step`, `error_norm`). Allocates nothing.
#[inline(always)]
pub fn attempt<R: Real, S: LaneSystem<R>>(
    sys: &mut S,
    opts: &Options<1>,
    atol: R,
    t0: f64,
    t_end: f64,
    y: R,
) -> Attempt<R> {
    let tab = opts.method.coefficients();
    let zero = R::splat(0.0);
    let finite = |x: R| x.is_finite();
    let (f0, jac, dfdt) = sys.rhs_and_jacobian(t0, y);
    let mut ok = R::and(R::and(finite(f0), finite(jac)), finite(dfdt));
    let h = (t_end - t0).abs();
    // W = I/(h gamma) - J, 1 x 1: its LU is the pivot and its inverse
    let inv_hg = 1.0 / (h * tab.gamma);
    let w = -jac + R::splat(inv_hg);
    let best = w.abs();
    ok = R::and(ok, R::and(R::not(best.eq(zero)), finite(best)));
    let inv_diag = R::splat(1.0) / w;
    let inv_h = 1.0 / h;
    let mut u = [zero; crate::MAX_STAGES];
    let mut fi = f0;
    // a loop, not unrolled by hand: with the stages unrolled (six inlined evaluations
    // of the laws per instruction set and law) muscle-unit took 3x as long to compile
    for i in 0..tab.stages {
        if i > 0 && tab.new_f[i] {
            let mut yi = y;
            for (j, uj) in u.iter().enumerate().take(i) {
                let a = tab.a[i][j];
                if a != 0.0 {
                    yi = yi + R::splat(a) * *uj;
                }
            }
            let ti = if tab.alpha[i] == 1.0 {
                t_end
            } else {
                t0 + tab.alpha[i] * h
            };
            fi = sys.rhs(ti, yi);
            ok = R::and(ok, finite(fi));
        }
        let mut r = fi;
        let hd = h * tab.d[i];
        if hd != 0.0 {
            r = r + R::splat(hd) * dfdt;
        }
        for (j, uj) in u.iter().enumerate().take(i) {
            let c = tab.c[i][j] * inv_h;
            if c != 0.0 {
                r = r + R::splat(c) * *uj;
            }
        }
        u[i] = r * inv_diag;
        ok = R::and(ok, finite(u[i]));
    }
    let mut y_new = y;
    let mut err = zero;
    for (i, ui) in u.iter().enumerate().take(tab.stages) {
        if tab.m[i] != 0.0 {
            y_new = y_new + R::splat(tab.m[i]) * *ui;
        }
        if tab.e[i] != 0.0 {
            err = err + R::splat(tab.e[i]) * *ui;
        }
    }
    ok = R::and(ok, finite(y_new));
    // Hairer's weighted RMS norm for N = 1
    let sk = (atol + R::splat(opts.rtol) * y.abs().max_of(y_new.abs()))
        .max_of(R::splat(f64::MIN_POSITIVE));
    let q = err / sk;
    let norm = ((zero + q * q) / R::splat(1.0)).sqrt();
    ok = R::and(ok, R::and(finite(norm), norm.le(R::splat(1.0))));
    if tab.ends_at_end() {
        // a lane crossing a kink well inside is left to the scalar integrator, which
        // redoes the step up to the crossing (crate::kink_inside)
        let (kink, _) = crate::kink_inside(sys.switch(y, f0), sys.switch(y_new, fi));
        ok = R::and(ok, R::not(kink));
    }
    Attempt {
        y_new,
        err: norm,
        ok,
    }
}

/// The solver state and work counters after an accepted whole-interval attempt with
/// error norm `err` (what [`integrate`](crate::integrate) records for it), for a system
/// whose Jacobian costs `jacobian_rhs_evals` RHS evaluations. Inlined: the caller's
/// options are constants there, so the controller's constants fold.
#[inline]
pub fn accept(
    state: &SolverState,
    opts: &Options<1>,
    (t0, t_end): (f64, f64),
    err: f64,
    jacobian_rhs_evals: u64,
) -> (SolverState, Stats) {
    let tab = opts.method.coefficients();
    let h_max = opts.step_limit();
    let ctl = Controller::new(opts, tab, h_max);
    let h_used = (t_end - t0).abs();
    let h_wanted = state.h_next.min(h_max);
    let mut st = *state;
    let ep = ctl.root(err);
    let (h_new, h_opt) = ctl.accepted(&mut st, err, ep, ctl.fac(ep), h_used, false);
    st.h_next = ctl.next_after_last(h_new, h_wanted, h_opt);
    (st, accepted_stats(opts, jacobian_rhs_evals))
}

/// The work counters [`accept`] records for an accepted whole-interval attempt.
#[inline]
pub fn accepted_stats(opts: &Options<1>, jacobian_rhs_evals: u64) -> Stats {
    let tab = opts.method.coefficients();
    let new_f = tab.new_f[1..tab.stages].iter().filter(|&&n| n).count() as u64;
    Stats {
        steps: 1,
        rejected: 0,
        rhs_evals: 1 + jacobian_rhs_evals + new_f,
        jac_evals: 1,
        lu_decomps: 1,
    }
}

/// The solver memory of every lane (as [`SolverState`], one lane each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneState<R: Real> {
    pub h_next: R,
    pub h_acc: R,
    pub err_acc: R,
}

/// [`accept`]'s solver state for every lane at once, the same operations lane by lane
/// (`Controller::accepted`, `next_after_last`), so lane i is bit for bit
/// `accept(lane i, ..).0` (tested below); the work counters are `accept`'s, the same for
/// every lane. `None` if the method's error order is not 4 (its root is then `powf`,
/// which is not written over lanes). Every lane must be an accepted attempt (finite
/// error norm ≤ 1): a lane that is not may be anything.
#[inline(always)]
pub fn accept_lanes<R: Real>(
    state: &LaneState<R>,
    opts: &Options<1>,
    (t0, t_end): (f64, f64),
    err: R,
) -> Option<LaneState<R>> {
    let tab = opts.method.coefficients();
    let h_max = opts.step_limit();
    let ctl = Controller::new(opts, tab, h_max);
    if !ctl.quartic {
        return None;
    }
    let root = |x: R| x.sqrt().sqrt();
    let (zero, safe, h_max_r) = (R::splat(0.0), R::splat(ctl.safe), R::splat(h_max));
    let h_used = (t_end - t0).abs();
    let h_used_r = R::splat(h_used);
    let h_wanted = state.h_next.min_of(h_max_r);
    // Controller::fac, Controller::accepted (reject = false)
    let ep = root(err);
    let mut fac = lanes::clamp(ep / safe, ctl.fac_lo, ctl.fac_hi);
    let mut fac_raw = ep / safe;
    let gustafsson = R::and(state.h_acc.gt(zero), state.err_acc.gt(zero));
    let gus = (state.h_acc / h_used_r) * root(err * err / state.err_acc) / safe;
    fac_raw = R::select(gustafsson, fac_raw.max_of(gus), fac_raw);
    let gus_fac = fac.max_of(lanes::clamp(gus, ctl.fac_lo, ctl.fac_hi));
    fac = R::select(gustafsson, gus_fac, fac);
    let h_new = (h_used_r / fac).min_of(h_max_r);
    let h_opt = h_used_r / fac_raw;
    // Controller::next_after_last
    let h_next = h_new
        .max_of(h_wanted.min_of(h_opt))
        .min_of(h_max_r)
        .min_of(R::splat(f64::MAX));
    Some(LaneState {
        h_next,
        h_acc: h_used_r,
        err_acc: err.max_of(R::splat(1e-2)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use lanes::{Lanes, LANES};

    /// Lane i of `accept_lanes` is `accept` of lane i, bit for bit: fresh and carried
    /// memories, error norms from 0 to 1, with and without `h_max`.
    #[test]
    fn accept_lanes_is_accept_per_lane() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..4000 {
            let mut opts = Options::<1>::new(1e-6, 1e-9);
            if case % 3 == 0 {
                opts.h_max = 2e-3 * rnd();
            }
            let (t0, t_end) = (rnd(), rnd() + 1.0);
            let states: [SolverState; LANES] = std::array::from_fn(|i| SolverState {
                h_next: 10.0 * rnd(),
                h_acc: if (case + i) % 4 == 0 { 0.0 } else { rnd() },
                err_acc: if (case + i) % 5 == 0 { 0.0 } else { rnd() },
            });
            let errs: [f64; LANES] = std::array::from_fn(|i| match (case + i) % 7 {
                0 => 0.0,
                1 => 1.0,
                _ => rnd(),
            });
            let lane = LaneState {
                h_next: Lanes::from_fn(|i| states[i].h_next),
                h_acc: Lanes::from_fn(|i| states[i].h_acc),
                err_acc: Lanes::from_fn(|i| states[i].err_acc),
            };
            let r = accept_lanes(&lane, &opts, (t0, t_end), Lanes::from_fn(|i| errs[i])).unwrap();
            for i in 0..LANES {
                let (s, _) = accept(&states[i], &opts, (t0, t_end), errs[i], 0);
                let got = [r.h_next.lane(i), r.h_acc.lane(i), r.err_acc.lane(i)];
                let want = [s.h_next, s.h_acc, s.err_acc];
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{case} {i}");
            }
        }
        let rodas3 = Options::<1> {
            method: crate::Method::Rodas3,
            ..Options::new(1e-6, 1e-9)
        };
        let s = LaneState {
            h_next: 1.0,
            h_acc: 0.0,
            err_acc: 0.0,
        };
        assert!(accept_lanes(&s, &rodas3, (0.0, 1.0), 0.5).is_none());
    }
}
