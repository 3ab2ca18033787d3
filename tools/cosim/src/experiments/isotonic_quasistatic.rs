//! The isotonic contraction as the thesis ran it (section 4.3.2, Fig. 5.3 and 5.4):
//! quasi-static and massless, FT = W held exactly, LM from LMopt, a = 1 from 1 s to 2.2 s,
//! 4 s; on deactivation the weight stretches the passive muscle until FPE = W.
//!
//! A massless weight is the algebraic constraint FT(t) = W on the muscle alone. The master
//! enforces it at every communication point: from the saved FMU state at t it steps with
//! `totalLength = L(t)` and `totalLengthRate = r`, reads FT(t + h), and solves
//! FT(t + h; r) = W for r by the secant method (the first slope from the tendon stiffness),
//! restoring the state before every retry. So L is continuous and piecewise linear, and
//! FT = W at every communication point to the solver's tolerance.

use super::isotonic::{activation_input, cols, force_panel, length_panel, Muscle};
use super::{argmax, argmin, at, col, figure, instance, over_time, panel, parameter, Context};
use harness::import::Instance;
use harness::plot::Series;
use harness::{Error, Result, Table};

/// The recorded variables of the muscle (CSV columns `muscle.<name>`).
const OUTPUTS: [&str; 8] = [
    "totalLength",
    "muscleLength",
    "tendonLength",
    "tendonForce",
    "activeForce",
    "passiveForce",
    "dampingForce",
    "muscleVelocity",
];

/// Solver settings: |FT(t + h) - W| below `TOL_N` newtons, at most `MAX_ITER` steps.
const TOL_N: f64 = 1e-9;
const MAX_ITER: usize = 30;

/// The fixed data of the run: the weight, the communication step, the stop time and
/// the activation onset.
struct Setup {
    w: f64,
    h: f64,
    stop: f64,
    t_on: f64,
}

/// The secant solver's tallies: steps taken in all, the most in one communication
/// step, the largest residual |FT - W| left.
#[derive(Default)]
struct Tally {
    iters_total: usize,
    iters_max: usize,
    res_max: f64,
}

pub fn run(cx: &mut Context) -> Result<()> {
    let system = cx.system()?;
    let m = Muscle::of(&system, "muscle")?;
    let w = parameter(&system, "muscle", "initialTendonForce")?;
    let (h, stop) = (system.file.step, system.file.stop_time);
    let (act, ac) = activation_input(&system, "isotonic-quasistatic")?;
    let a_at = |t: f64| act.value(ac, t + 1e-9 * h);
    // Activation onset: the first table time with a > 0.
    let t_on = (0..act.time.len())
        .find(|&i| act.columns[ac][i] > 0.0)
        .map(|i| act.time[i])
        .ok_or_else(|| Error::Config("the activation never switches on".into()))?;
    let s = Setup { w, h, stop, t_on };

    // The prepared state: LM = LMopt, LT = LT(W), L = LMopt + LT(W).
    let lt_w = m.lt_of_ft(w);
    let l0 = m.lmopt + lt_w;
    let mut mu = instance(
        &system,
        "muscle",
        "muscle",
        &[("totalLength", format!("{l0:?}"))],
    )?;
    mu.enter_initialization_mode(system.file.tolerance, t_on, Some(stop))?;
    mu.set("activation", a_at(t_on))?;
    mu.exit_initialization_mode()?;

    let mut table = prepared_rows(&mut mu, &s, a_at(t_on))?;
    let tally = hold_the_weight(&mut mu, &m, &s, &a_at, l0, &mut table)?;
    mu.terminate()?;
    cx.write_csv(&table, "isotonic-quasistatic.csv")?;
    quasistatic_figure(cx, &s, &table)?;
    quasistatic_summary(cx, &m, &s, lt_w, &tally, &table)
}

/// One row of the table: the activation, the outputs, the solver's steps and residual.
fn sample(mu: &mut Instance, a: f64, it: f64, res: f64) -> Result<Vec<f64>> {
    let mut row = vec![a];
    for n in OUTPUTS {
        row.push(mu.get(n)?);
    }
    row.push(it);
    row.push(res);
    Ok(row)
}

/// The table with its rows up to the onset: the thesis' preparation (muscle brought to
/// LMopt, tendon at LT(W)), held, not integrated: a = 0, no muscle force or speed.
fn prepared_rows(mu: &mut Instance, s: &Setup, a_on: f64) -> Result<Table> {
    let mut names = vec!["muscle.activation".to_string()];
    names.extend(OUTPUTS.iter().map(|n| format!("muscle.{n}")));
    names.push("solver.iterations".into());
    names.push("solver.residual".into());
    let mut table = Table::new(names);
    let res0 = mu.get("tendonForce")? - s.w;
    let first = sample(mu, a_on, 0.0, res0)?;
    let n_prep = (s.t_on / s.h).round() as usize;
    for k in 0..n_prep {
        let mut row = first.clone();
        row[0] = 0.0;
        for j in [5, 7, 8] {
            row[j] = 0.0; // activeForce, dampingForce, muscleVelocity
        }
        table.push(k as f64 * s.h, &row);
    }
    table.push(s.t_on, &first);
    Ok(table)
}

/// From the onset to the stop time: every communication step solved for the rate r
/// with FT(t + h; r) = W (secant, state restored before every retry), one row each.
fn hold_the_weight(
    mu: &mut Instance,
    m: &Muscle,
    s: &Setup,
    a_at: &dyn Fn(f64) -> f64,
    l0: f64,
    table: &mut Table,
) -> Result<Tally> {
    let (w, h, stop, t_on) = (s.w, s.h, s.stop, s.t_on);
    // The stiffness dFT/dLT at FT = W (4.6): the first secant slope is k_T h.
    let d = m.lts * m.eps0;
    let k_t = m.jt / d * (w + m.f0 / (m.jt.exp() - 1.0));
    let mut l = l0;
    let mut r = mu.get("muscleVelocity")?;
    let mut tally = Tally::default();
    let mut k = 0u64;
    let mut t = t_on;
    while t < stop - 1e-9 * h {
        let hh = h.min(stop - t);
        let a = a_at(t);
        mu.save_state()?;
        let trial = Trial { a, l, t, hh, w };
        let (best_r, best_g, n) = trial.solve(mu, r, k_t)?;
        r = best_r;
        l += r * hh;
        k += 1;
        t = if stop - (t_on + k as f64 * h) < 1e-9 * h {
            stop
        } else {
            t_on + k as f64 * h
        };
        tally.iters_total += n;
        tally.iters_max = tally.iters_max.max(n);
        tally.res_max = tally.res_max.max(best_g.abs());
        let row = sample(mu, a, n as f64, best_g)?;
        table.push(t, &row);
    }
    Ok(tally)
}

/// One communication step from the saved state: activation `a`, L(t) = `l`, at `t`
/// by `hh`, against the weight `w`.
struct Trial {
    a: f64,
    l: f64,
    t: f64,
    hh: f64,
    w: f64,
}

impl Trial {
    /// Steps with totalLengthRate = `rate` (after restoring the saved state on a
    /// `retry`); FT(t + h) - W.
    fn step(&self, mu: &mut Instance, rate: f64, retry: bool) -> Result<f64> {
        if retry {
            mu.restore_state()?;
        }
        mu.set("activation", self.a)?;
        mu.set("totalLength", self.l)?;
        mu.set("totalLengthRate", rate)?;
        let s = mu.do_step(self.t, self.hh, false)?;
        if s.discarded {
            return Err(Error::Config(format!(
                "isotonic-quasistatic: the muscle discarded the step at t = {}",
                self.t
            )));
        }
        Ok(mu.get("tendonForce")? - self.w)
    }

    /// The secant on r from `r` (the last step's rate), the first slope k_T h; the
    /// instance is left at the best rate found. (best r, its residual, steps taken).
    fn solve(&self, mu: &mut Instance, r: f64, k_t: f64) -> Result<(f64, f64, usize)> {
        let (mut r0, mut g0) = (r, self.step(mu, r, false)?);
        let (mut best_r, mut best_g, mut last) = (r0, g0, r0);
        let mut n = 1;
        let mut r1 = r0 - g0 / (k_t * self.hh);
        while best_g.abs() > TOL_N && n < MAX_ITER {
            let g1 = self.step(mu, r1, true)?;
            n += 1;
            last = r1;
            if g1.abs() < best_g.abs() {
                (best_r, best_g) = (r1, g1);
            }
            if g1.abs() <= TOL_N || g1 == g0 {
                break;
            }
            let r2 = r1 - g1 * (r1 - r0) / (g1 - g0);
            (r0, g0, r1) = (r1, g1, r2);
        }
        // The last step taken must be the best one.
        if last != best_r {
            best_g = self.step(mu, best_r, true)?;
            n += 1;
        }
        Ok((best_r, best_g, n))
    }
}

/// `isotonic-quasistatic.png` (thesis Fig. 5.3, 5.4).
fn quasistatic_figure(cx: &mut Context, s: &Setup, table: &Table) -> Result<()> {
    let (w, t_on, h) = (s.w, s.t_on, s.h);
    let fig = figure(
        &format!(
            "isotonic-quasistatic: massless W = {w} N, FT = W held by the master, a = 1 in \
             [{t_on}, 2.2) s, h = {} ms",
            h * 1e3
        ),
        1,
        vec![
            length_panel(table, "muscle.totalLength")?,
            force_panel(table)?,
            panel(
                "activation; FT - W at the communication points [mN]",
                "time [s]",
                "a [1], FT - W [mN]",
                vec![
                    over_time(table, "muscle.activation", "a")?,
                    Series::new(
                        "1000 (FT - W)",
                        table.time.clone(),
                        col(table, "muscle.tendonForce")?
                            .iter()
                            .map(|f| 1e3 * (f - w))
                            .collect(),
                    ),
                ],
            ),
        ],
    );
    cx.save(&fig, "isotonic-quasistatic.png")
}

/// The summary: FT = W, the onset, the hold, the end state against FPE(LM) = W.
fn quasistatic_summary(
    cx: &mut Context,
    m: &Muscle,
    s: &Setup,
    lt_w: f64,
    tally: &Tally,
    table: &Table,
) -> Result<()> {
    let (w, t_on, h) = (s.w, s.t_on, s.h);
    let [lm, ft, fm, ll] = cols(
        table,
        [
            "muscle.muscleLength",
            "muscle.tendonForce",
            "muscle.activeForce",
            "muscle.totalLength",
        ],
    )?;
    let i_on = at(table, t_on);
    let steps = table.time.len() - i_on - 1;
    let dev = ft.iter().map(|f| (f - w).abs()).fold(0.0, f64::max);
    cx.say(format!(
        "massless load W = {w} N: FT = W held at every communication point by the secant on \
         L(t + h) with FMU-state rollback: max |FT - W| = {dev:.2e} N over {} rows (solver \
         residual max {:.2e} N), {:.2} steps per communication step on average \
         (max {}), h = {} ms",
        table.time.len(),
        tally.res_max,
        tally.iters_total as f64 / steps as f64,
        tally.iters_max,
        h * 1e3
    ));
    let (fm_qs, v_qs) = m.quasi_static_fm(w, m.lmopt);
    cx.say(format!(
        "start (t = {t_on} s): LM = {:.6} m (LMopt {}), LT = LT(W) = {:.6} m, L = {:.6} m; \
         onset FM = {:.2} N, dLM/dt = {:.4} m/s (quasi-static formula: {fm_qs:.2} N, \
         {v_qs:.4} m/s)",
        lm[i_on],
        m.lmopt,
        lt_w,
        ll[i_on],
        fm[i_on],
        col(table, "muscle.muscleVelocity")?[i_on]
    ));
    let lm_hold_eq = m.mu - m.sigma * (2.0 * (m.f0 / w).ln()).sqrt();
    let i_off = at(table, 2.2);
    cx.say(format!(
        "end of activation (t = {:.3} s): LM = {:.6} m, FM = {:.3} N; equilibrium of the \
         hold F0 fL(LM) = W: LM = {lm_hold_eq:.6} m; LM min {:.6} m",
        table.time[i_off],
        lm[i_off],
        fm[i_off],
        argmin(lm).1
    ));
    end_state_summary(cx, m, w, i_off, table)
}

/// The end state against FPE(LM) = W solved independently from the passive law (4.9),
/// and how long after the deactivation (row `i_off`) LM settles there.
fn end_state_summary(
    cx: &mut Context,
    m: &Muscle,
    w: f64,
    i_off: usize,
    table: &Table,
) -> Result<()> {
    let [lm, ft, fm, fpe, ll] = cols(
        table,
        [
            "muscle.muscleLength",
            "muscle.tendonForce",
            "muscle.activeForce",
            "muscle.passiveForce",
            "muscle.totalLength",
        ],
    )?;
    let n = lm.len() - 1;
    let lm_eq = m.fpe_inverse(w);
    let settle = (i_off..=n)
        .find(|&i| (i..=n).all(|j| (lm[j] - lm_eq).abs() < 1e-4))
        .map(|i| table.time[i] - table.time[i_off]);
    cx.say(format!(
        "end state (t = {:.3} s): LM = {:.6} m (lambda = {:.4}), L = {:.6} m; FPE(LM) = W from \
         the passive law (4.9) with the FMU's parameters, solved independently: LM = \
         {lm_eq:.6} m; difference {:+.3e} m ({:+.2e} of it); FPE(LM_FMU) by (4.9) = {:.4} N, \
         the FMU's passiveForce {:.4} N, FT {:.6} N, FM {:.2e} N; within 0.1 mm of it {} \
         after the deactivation; FPE max {:.2} N",
        table.time[n],
        lm[n],
        lm[n] / m.lmopt,
        ll[n],
        lm[n] - lm_eq,
        (lm[n] - lm_eq) / lm_eq,
        m.fpe(lm[n]),
        fpe[n],
        ft[n],
        fm[n],
        match settle {
            Some(s) => format!("{s:.3} s"),
            None => "never".into(),
        },
        argmax(fpe).1
    ));
    Ok(())
}
