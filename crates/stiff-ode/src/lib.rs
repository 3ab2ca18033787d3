//! Allocation-free, plain-data, L-stable adaptive Rosenbrock integrator for
//! small stiff ODE systems `y' = f(t, y)`, `y ∈ R^N` (N a const generic).
//!
//! * Methods: [`Method::Rodas4`] (Hairer–Wanner RODAS, 6 stages, order 4(3),
//!   stiffly accurate, L-stable; the default) and [`Method::Rodas3`]
//!   (Sandu et al. 1997, 4 stages, order 3(2), stiffly accurate, L-stable).
//! * Non-autonomous problems are handled with `df/dt` in the stages.
//! * Error control: Hairer's weighted RMS norm with `sk_i = atol_i +
//!   rtol·max(|y_i|, |y_new_i|)`, step-size controller of `rodas.f`
//!   (safety factor, bounded ratio, Gustafsson predictive control), step
//!   rejection, last step clamped so that `t_end` is hit exactly.
//! * No heap allocation anywhere: all work arrays are `[f64; N]` /
//!   `[[f64; N]; N]` on the stack.
//! * Integrator memory between calls is the plain-data [`SolverState`]
//!   (three `f64` words, see [`SolverState::to_words`]); the integration is
//!   a deterministic function of `(system, state, options, t0, t_end, y)`, so
//!   restoring a saved state reproduces the continuation bit for bit.
//!
//! ```
//! use stiff_ode::{integrate, OdeSystem, Options, SolverState};
//!
//! struct Relax; // y' = -800 (y - g(t))
//! impl OdeSystem<1> for Relax {
//!     fn rhs(&mut self, t: f64, y: &[f64; 1]) -> [f64; 1] {
//!         [-800.0 * (y[0] - (0.1 + 0.01 * t.sin()))]
//!     }
//! }
//!
//! let opts = Options::<1>::new(1e-6, 1e-9);
//! let mut state = SolverState::default(); // part of the FMU state
//! let mut y = [0.1];
//! for k in 0..10 {
//!     let (t0, t1) = (k as f64 * 1e-3, (k + 1) as f64 * 1e-3); // doStep
//!     let stats = integrate(&mut Relax, &mut state, &opts, t0, t1, &mut y).unwrap();
//!     if k > 0 {
//!         assert!(stats.rhs_evals <= 10); // first call also finds h0
//!     }
//! }
//! let words = state.to_words(); // serialise
//! assert_eq!(SolverState::from_words(words), state);
//! ```
//!
//! See `docs/solver.md` in the workspace for the design rationale and
//! measured work–precision figures.
#![forbid(unsafe_code)]

use core::fmt;

use ::lanes::Real;

pub mod lanes;
mod lu;
mod tableau;

pub use lu::Lu;
pub use tableau::{Method, Tableau, MAX_STAGES};

/// A system of ODEs `y' = f(t, y)` with `N` states.
pub trait OdeSystem<const N: usize> {
    /// Number of calls to [`OdeSystem::rhs`] made by one call to
    /// [`OdeSystem::jacobian`]; only used for [`Stats::rhs_evals`].
    ///
    /// The default, `N + 2`, is what the default finite-difference
    /// `jacobian` costs (`f(t, y)`, one column per state, one for `df/dt`).
    /// Set it to `0` when overriding `jacobian` with an analytic one.
    const JACOBIAN_RHS_EVALS: u64 = N as u64 + 2;

    /// Right-hand side `f(t, y)`.
    fn rhs(&mut self, t: f64, y: &[f64; N]) -> [f64; N];

    /// Jacobian `df/dy` (row-major: `jac[i][j] = df_i/dy_j`) and `df/dt`.
    ///
    /// Default: forward finite differences via [`OdeSystem::rhs`]
    /// (see [`fd_jacobian`]); it costs [`OdeSystem::JACOBIAN_RHS_EVALS`]
    /// `= N + 2` RHS evaluations, which the integrator counts in
    /// [`Stats::rhs_evals`]. The `df/dt` difference is taken forward in time
    /// (`t + δ`), i.e. inside a communication step that starts at `t`.
    fn jacobian(&mut self, t: f64, y: &[f64; N]) -> ([[f64; N]; N], [f64; N]) {
        let f0 = self.rhs(t, y);
        fd_jacobian(self, t, y, &f0)
    }

    /// `f(t, y)` together with the Jacobian `(df/dy, df/dt)` at the same point, as
    /// [`OdeSystem::rhs`] and [`OdeSystem::jacobian`] would return them. The
    /// integrator needs both at every accepted point; a system whose Jacobian shares
    /// work with its RHS (an analytic Jacobian from the same intermediate values)
    /// overrides this to evaluate once. Counted as one RHS evaluation plus one
    /// Jacobian (plus [`OdeSystem::JACOBIAN_RHS_EVALS`]), as the two calls.
    ///
    /// Default: `rhs` then `jacobian`.
    fn rhs_and_jacobian(&mut self, t: f64, y: &[f64; N]) -> ([f64; N], [[f64; N]; N], [f64; N]) {
        let f = self.rhs(t, y);
        let (j, ft) = self.jacobian(t, y);
        (f, j, ft)
    }

    /// A switching function of (y, f(t, y)) whose sign change marks a point where `f`
    /// is not smooth (a piecewise law changing branch): a step that crosses one well
    /// inside is redone up to the crossing ([`kink_inside`]). Default: no switch.
    #[inline(always)]
    fn switch(&self, _y: &[f64; N], _f: &[f64; N]) -> f64 {
        1.0
    }
}

/// A crossing this close to either end of a step, as a fraction of the step, is taken
/// as it is; one farther inside makes the step end at the crossing (docs/solver.md,
/// "Kinks"). At least 1 - 1 / [`LAST_STEP_STRETCH`]: the step redone up to a crossing
/// is then never stretched back over it.
pub const KINK_EDGE: f64 = 0.1;
const _: () = assert!(KINK_EDGE * LAST_STEP_STRETCH >= LAST_STEP_STRETCH - 1.0);

/// Whether a switching function going from `s0` at a step's start to `s1` at its end
/// changes sign more than [`KINK_EDGE`] from either end (a mask per lane), and the
/// crossing's fraction of the step by linear interpolation, `s0 / (s0 - s1)`. The same
/// operations for `f64` and lanes, so a lane decides as the scalar integrator does.
#[inline(always)]
pub fn kink_inside<R: Real>(s0: R, s1: R) -> (R::Mask, R) {
    let theta = s0 / (s0 - s1);
    let crossed = (s0 * s1).lt(R::splat(0.0));
    let inside = R::and(
        theta.gt(R::splat(KINK_EDGE)),
        theta.lt(R::splat(1.0 - KINK_EDGE)),
    );
    (R::and(crossed, inside), theta)
}

/// Forward finite-difference Jacobian `df/dy` and `df/dt` of `sys` at
/// `(t, y)`, given `f0 = f(t, y)`. Makes `N + 1` calls to `rhs`.
///
/// Increments follow Hairer's `rodas.f`: `δ_j = sqrt(ε·max(1e-5, |y_j|))`,
/// `δ_t = sqrt(ε·max(1, |t|))` (time is assumed to be in units where 1 is
/// a natural scale, e.g. seconds; Hairer's `1e-5` floor gives `δ_t ≈ 5e-11`
/// near `t = 0`, whose round-off error is ~1e-5 relative), rounded so that `y_j + δ_j - y_j == δ_j`
/// exactly.
pub fn fd_jacobian<const N: usize, S: OdeSystem<N> + ?Sized>(
    sys: &mut S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
) -> ([[f64; N]; N], [f64; N]) {
    let mut jac = [[0.0; N]; N];
    let mut yp = *y;
    for j in 0..N {
        let d = (f64::EPSILON * y[j].abs().max(1e-5)).sqrt();
        let yj = y[j] + d;
        let d = yj - y[j];
        yp[j] = yj;
        let f1 = sys.rhs(t, &yp);
        yp[j] = y[j];
        for i in 0..N {
            jac[i][j] = (f1[i] - f0[i]) / d;
        }
    }
    let d = (f64::EPSILON * t.abs().max(1.0)).sqrt();
    let tp = t + d;
    let d = tp - t;
    let f1 = sys.rhs(tp, y);
    let mut dfdt = [0.0; N];
    for i in 0..N {
        dfdt[i] = (f1[i] - f0[i]) / d;
    }
    (jac, dfdt)
}

/// Work counters of one [`integrate`] call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts (error test failed or a stage was non-finite).
    pub rejected: u64,
    /// Calls of `rhs`, including those made inside `jacobian`
    /// (accounted as [`OdeSystem::JACOBIAN_RHS_EVALS`] per Jacobian).
    pub rhs_evals: u64,
    /// Calls of `jacobian` (one per accepted starting point).
    pub jac_evals: u64,
    /// LU decompositions of `I/(hγ) - J` (one per step attempt).
    pub lu_decomps: u64,
}

impl Stats {
    /// Number of `u64` words in the serialised image.
    pub const WORDS: usize = 5;

    /// Serialise as `[steps, rejected, rhs_evals, jac_evals, lu_decomps]`.
    pub fn to_words(&self) -> [u64; Self::WORDS] {
        [
            self.steps,
            self.rejected,
            self.rhs_evals,
            self.jac_evals,
            self.lu_decomps,
        ]
    }

    /// Inverse of [`Stats::to_words`].
    pub fn from_words(w: [u64; Self::WORDS]) -> Self {
        Stats {
            steps: w[0],
            rejected: w[1],
            rhs_evals: w[2],
            jac_evals: w[3],
            lu_decomps: w[4],
        }
    }

    /// Component-wise sum (to accumulate over many calls), saturating: the totals
    /// may come from a deserialised (untrusted) FMU state.
    pub fn add(&mut self, o: &Stats) {
        self.steps = self.steps.saturating_add(o.steps);
        self.rejected = self.rejected.saturating_add(o.rejected);
        self.rhs_evals = self.rhs_evals.saturating_add(o.rhs_evals);
        self.jac_evals = self.jac_evals.saturating_add(o.jac_evals);
        self.lu_decomps = self.lu_decomps.saturating_add(o.lu_decomps);
    }
}

/// Integration options.
///
/// Tolerances: the local error estimate `e` is accepted when
/// `sqrt(1/N · Σ (e_i / sk_i)²) ≤ 1`, `sk_i = atol[i] + rtol·max(|y_i|, |y_new_i|)`.
/// `atol` is per component (use [`Options::new`] for a scalar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options<const N: usize> {
    /// Relative tolerance (tested range 1e-4 … 1e-12).
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: [f64; N],
    /// Minimum step size magnitude; a step-size reduction below
    /// `max(h_min, 16·ε·|t|)` fails with [`SolverError::StepTooSmall`]
    /// (or [`SolverError::NonFinite`] if the reductions were caused by
    /// non-finite stage values). The clamped final step may be smaller.
    pub h_min: f64,
    /// Maximum step size magnitude (`f64::INFINITY`: unlimited).
    pub h_max: f64,
    /// Maximum number of step attempts (accepted + rejected) per call.
    pub max_steps: u64,
    /// Safety factor of the controller (Hairer: 0.9).
    pub safety: f64,
    /// Smallest allowed ratio `h_new / h` (Hairer's `rodas.f`: 0.2).
    pub fac_min: f64,
    /// Largest allowed ratio `h_new / h` (Hairer's `rodas.f`: 6).
    pub fac_max: f64,
    /// Rosenbrock method.
    pub method: Method,
}

/// A call's step that reaches `t_end` within this factor is stretched to end there, so
/// that a step size a little short of the communication step does not leave a sliver
/// to integrate (docs/solver.md, "The last step"). Capped by 1 / safety, see
/// [`Options::last_step_stretch`].
pub const LAST_STEP_STRETCH: f64 = 1.1;

impl<const N: usize> Options<N> {
    /// The factor by which a step may be stretched to end the call:
    /// [`LAST_STEP_STRETCH`], at most 1 / safety. A rejected step shrinks by more than
    /// 1 / safety (its error norm exceeds 1), so the retry is never stretched back to the
    /// attempt that failed.
    #[inline]
    pub fn last_step_stretch(&self) -> f64 {
        LAST_STEP_STRETCH.min(1.0 / self.safety)
    }

    /// The largest step size in force: `h_max`, or unlimited when it is not > 0.
    pub fn step_limit(&self) -> f64 {
        if self.h_max > 0.0 {
            self.h_max
        } else {
            f64::INFINITY
        }
    }

    /// Options with the given relative tolerance and a scalar absolute
    /// tolerance applied to every component; everything else default.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Options {
            rtol,
            atol: [atol; N],
            h_min: 1e-15,
            h_max: f64::INFINITY,
            max_steps: 100_000,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 6.0,
            method: Method::Rodas4,
        }
    }
}

impl<const N: usize> Default for Options<N> {
    /// `rtol = 1e-6`, `atol = 1e-9`, `h_min = 1e-15`, no `h_max`,
    /// 100 000 steps, safety 0.9, ratio in [0.2, 6], RODAS4.
    fn default() -> Self {
        Options::new(1e-6, 1e-9)
    }
}

/// Plain-data integrator memory carried between [`integrate`] calls.
///
/// All fields are public `f64`; [`SolverState::to_words`] /
/// [`SolverState::from_words`] give a fixed-size word image for FMU state
/// serialisation. `SolverState::default()` (all zero) means "fresh start":
/// the initial step is then chosen by Hairer's heuristic.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolverState {
    /// Step size magnitude to try first in the next call (0: choose).
    pub h_next: f64,
    /// Magnitude of the last accepted step (0: none yet), for the
    /// Gustafsson predictive controller.
    pub h_acc: f64,
    /// Error norm of the last accepted step (clamped to ≥ 1e-2).
    pub err_acc: f64,
}

impl SolverState {
    /// Number of `f64` words in the serialised image.
    pub const WORDS: usize = 3;

    /// Fresh state (same as `Default`).
    pub const fn new() -> Self {
        SolverState {
            h_next: 0.0,
            h_acc: 0.0,
            err_acc: 0.0,
        }
    }

    /// Serialise as `[h_next, h_acc, err_acc]`.
    pub fn to_words(&self) -> [f64; Self::WORDS] {
        [self.h_next, self.h_acc, self.err_acc]
    }

    /// Inverse of [`SolverState::to_words`] (bit-exact round trip).
    pub fn from_words(w: [f64; Self::WORDS]) -> Self {
        SolverState {
            h_next: w[0],
            h_acc: w[1],
            err_acc: w[2],
        }
    }
}

/// The integrator of a model that integrates inside a step: its state and its work
/// counters (of the last step and in total), saved as one piece by the FMU layer.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Integration {
    pub solver: SolverState,
    pub last: Stats,
    pub total: Stats,
}

impl Integration {
    /// Records a completed step.
    pub fn record(&mut self, solver: SolverState, stats: Stats) {
        self.solver = solver;
        self.last = stats;
        self.total.add(&stats);
    }
}

/// Integration failure. In every case `y` and the [`SolverState`] passed to
/// [`integrate`] are left unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolverError {
    /// The step size had to be reduced below the minimum at time `t`.
    StepTooSmall { t: f64, h: f64 },
    /// `rhs`/`jacobian` returned a non-finite value at an accepted point
    /// `t` (or the inputs `t0`, `t_end`, `y` were not finite), or non-finite
    /// stage values persisted down to the minimum step size.
    NonFinite { t: f64 },
    /// `Options::max_steps` step attempts were made without reaching `t_end`.
    MaxSteps { t: f64 },
    /// `I/(hγ) - J` stayed singular after 5 step-size halvings at `t`.
    SingularMatrix { t: f64 },
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            SolverError::StepTooSmall { t, h } => {
                write!(f, "step size too small at t = {t:e} (h = {h:e})")
            }
            SolverError::NonFinite { t } => write!(f, "non-finite value at t = {t:e}"),
            SolverError::MaxSteps { t } => {
                write!(f, "maximum number of steps reached at t = {t:e}")
            }
            SolverError::SingularMatrix { t } => {
                write!(f, "singular iteration matrix at t = {t:e}")
            }
        }
    }
}

impl std::error::Error for SolverError {}

#[inline]
fn all_finite<const N: usize>(v: &[f64; N]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Result of one Rosenbrock step attempt.
enum StepOutcome<const N: usize> {
    /// New solution and error estimate.
    /// `f_end`: the last stage's RHS, at the step's end if [`Tableau::ends_at_end`].
    Done {
        y_new: [f64; N],
        err: [f64; N],
        f_end: [f64; N],
    },
    /// `I/(hγ) - J` singular.
    Singular,
    /// A stage RHS or a stage increment was not finite.
    NonFinite,
}

/// One Rosenbrock step of signed size `h` from `(t, y)` with `f0 = f(t, y)`,
/// Jacobian `jac` and `dfdt`. `t_next` is the exact end time of the step
/// (used for stages with `α_i = 1`).
#[allow(clippy::too_many_arguments)]
fn ros_step<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    tab: &Tableau,
    t: f64,
    t_next: f64,
    h: f64,
    y: &[f64; N],
    f0: &[f64; N],
    jac: &[[f64; N]; N],
    dfdt: &[f64; N],
    stats: &mut Stats,
) -> StepOutcome<N> {
    let s = tab.stages;
    // W = I/(hγ) - J
    let inv_hg = 1.0 / (h * tab.gamma);
    let mut w = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            w[i][j] = -jac[i][j];
        }
        w[i][i] += inv_hg;
    }
    stats.lu_decomps += 1;
    let lu = match Lu::factor(w) {
        Some(lu) => lu,
        None => return StepOutcome::Singular,
    };
    let inv_h = 1.0 / h;
    let mut u = [[0.0; N]; MAX_STAGES];
    let mut fi = *f0;
    for i in 0..s {
        if i > 0 && tab.new_f[i] {
            let mut yi = *y;
            for (j, uj) in u.iter().enumerate().take(i) {
                let a = tab.a[i][j];
                if a != 0.0 {
                    for k in 0..N {
                        yi[k] += a * uj[k];
                    }
                }
            }
            let ti = if tab.alpha[i] == 1.0 {
                t_next
            } else {
                t + tab.alpha[i] * h
            };
            fi = sys.rhs(ti, &yi);
            stats.rhs_evals += 1;
            if !all_finite(&fi) {
                return StepOutcome::NonFinite;
            }
        }
        let mut r = fi;
        let hd = h * tab.d[i];
        if hd != 0.0 {
            for k in 0..N {
                r[k] += hd * dfdt[k];
            }
        }
        for (j, uj) in u.iter().enumerate().take(i) {
            let c = tab.c[i][j] * inv_h;
            if c != 0.0 {
                for k in 0..N {
                    r[k] += c * uj[k];
                }
            }
        }
        u[i] = lu.solve(&r);
        if !all_finite(&u[i]) {
            return StepOutcome::NonFinite;
        }
    }
    let mut y_new = *y;
    let mut err = [0.0; N];
    for (i, ui) in u.iter().enumerate().take(s) {
        let m = tab.m[i];
        let e = tab.e[i];
        for k in 0..N {
            if m != 0.0 {
                y_new[k] += m * ui[k];
            }
            if e != 0.0 {
                err[k] += e * ui[k];
            }
        }
    }
    if !all_finite(&y_new) {
        return StepOutcome::NonFinite;
    }
    StepOutcome::Done {
        y_new,
        err,
        f_end: fi,
    }
}

/// Hairer's weighted RMS error norm.
fn error_norm<const N: usize>(
    opts: &Options<N>,
    y: &[f64; N],
    y_new: &[f64; N],
    err: &[f64; N],
) -> f64 {
    if N == 0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..N {
        let sk = (opts.atol[i] + opts.rtol * y[i].abs().max(y_new[i].abs())).max(f64::MIN_POSITIVE);
        let q = err[i] / sk;
        sum += q * q;
    }
    (sum / N as f64).sqrt()
}

/// Initial step size heuristic (Hairer–Nørsett–Wanner, `HINIT` of
/// `dopri5.f`), one extra RHS evaluation. Returns a magnitude.
#[allow(clippy::too_many_arguments)]
fn initial_step<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    opts: &Options<N>,
    order: f64,
    t: f64,
    dir: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h_max: f64,
    stats: &mut Stats,
) -> f64 {
    let mut dnf = 0.0;
    let mut dny = 0.0;
    let mut sk = [0.0; N];
    for i in 0..N {
        sk[i] = (opts.atol[i] + opts.rtol * y[i].abs()).max(f64::MIN_POSITIVE);
        dnf += (f0[i] / sk[i]) * (f0[i] / sk[i]);
        dny += (y[i] / sk[i]) * (y[i] / sk[i]);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    let mut y1 = *y;
    for i in 0..N {
        y1[i] += dir * h * f0[i];
    }
    let f1 = sys.rhs(t + dir * h, &y1);
    stats.rhs_evals += 1;
    if !all_finite(&f1) {
        return h;
    }
    let mut der2 = 0.0;
    for i in 0..N {
        let q = (f1[i] - f0[i]) / sk[i];
        der2 += q * q;
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / order)
    };
    (100.0 * h).min(h1).min(h_max)
}

/// Integrate `y` from `t0` to `t_end` (either direction) in place.
///
/// `state` carries the step size between calls (use
/// `SolverState::default()` for a fresh start) and is updated on success.
/// Returns the work counters of this call. `t_end == t0` is a no-op.
///
/// On error, `y` and `state` are left unchanged (the caller may restore its
/// own model state and retry, e.g. with a smaller communication step).
///
/// Each accepted starting point costs one `rhs` (`f(t, y)`) and one
/// `jacobian`; each step attempt one LU decomposition and
/// `Tableau::new_f`-many further `rhs` (RODAS4: 5, RODAS3: 2). `f` is never
/// evaluated at `t_end` itself except as a stage point of the last step.
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    state: &mut SolverState,
    opts: &Options<N>,
    t0: f64,
    t_end: f64,
    y: &mut [f64; N],
) -> Result<Stats, SolverError> {
    let mut stats = Stats::default();
    if !t0.is_finite() || !t_end.is_finite() || !all_finite(y) {
        return Err(SolverError::NonFinite { t: t0 });
    }
    if t_end == t0 {
        return Ok(stats);
    }
    let tab = opts.method.coefficients();
    let dir = if t_end > t0 { 1.0 } else { -1.0 };
    let h_max = opts.step_limit();
    let ctl = Controller::new(opts, tab, h_max);
    let root = |x: f64| ctl.root(x);

    let mut st = *state;
    let mut t = t0;
    let mut yc = *y;

    // f, df/dy and df/dt at every accepted point, from one call
    let (mut f0, mut jac, mut dfdt) = sys.rhs_and_jacobian(t, &yc);
    stats.rhs_evals += 1;
    if !all_finite(&f0) {
        return Err(SolverError::NonFinite { t });
    }
    let mut need_jac = true;
    let mut habs = if st.h_next > 0.0 && st.h_next.is_finite() {
        st.h_next
    } else {
        initial_step(sys, opts, tab.order, t, dir, &yc, &f0, h_max, &mut stats)
    };
    habs = habs.min(h_max);
    let mut reject = false;
    let mut singular_count = 0u32;
    let mut attempts = 0u64;

    loop {
        if attempts >= opts.max_steps {
            return Err(SolverError::MaxSteps { t });
        }
        if need_jac {
            // (already evaluated with f0 by rhs_and_jacobian)
            stats.jac_evals += 1;
            stats.rhs_evals += S::JACOBIAN_RHS_EVALS;
            if !jac.iter().all(all_finite) || !all_finite(&dfdt) {
                return Err(SolverError::NonFinite { t });
            }
            need_jac = false;
        }
        let h_min = opts.h_min.max(16.0 * f64::EPSILON * t.abs());
        let h_wanted = habs;
        let remaining = (t_end - t).abs();
        let last = habs * opts.last_step_stretch() >= remaining && remaining <= h_max;
        let h_used = if last { remaining } else { habs };
        let h = dir * h_used;
        let t_next = if last { t_end } else { t + h };

        attempts += 1;
        let outcome = ros_step(sys, tab, t, t_next, h, &yc, &f0, &jac, &dfdt, &mut stats);
        // (y_new, its error norm) of a step with a finite outcome and error, else None
        let done = match outcome {
            StepOutcome::Done { y_new, err, f_end } => {
                singular_count = 0;
                let e = error_norm(opts, &yc, &y_new, &err);
                e.is_finite().then_some((y_new, e, f_end))
            }
            StepOutcome::Singular => {
                singular_count += 1;
                if singular_count > 5 {
                    return Err(SolverError::SingularMatrix { t });
                }
                habs = shrunk(h_used, 0.5, h_min, SolverError::SingularMatrix { t })?;
                reject = true;
                continue;
            }
            StepOutcome::NonFinite => None,
        };
        let Some((y_new, err, f_end)) = done else {
            stats.rejected += 1;
            habs = shrunk(h_used, opts.fac_min, h_min, SolverError::NonFinite { t })?;
            reject = true;
            continue;
        };
        let ep = root(err);
        let fac = ctl.fac(ep);
        if err <= 1.0 {
            if let Some(h_kink) = kink_retry(sys, tab, (&yc, &f0), (&y_new, &f_end), h_used, h_min)
            {
                stats.rejected += 1;
                reject = true;
                habs = h_kink;
                continue;
            }
        }
        if err <= 1.0 {
            // accepted
            stats.steps += 1;
            let (h_new, h_opt) = ctl.accepted(&mut st, err, ep, fac, h_used, reject);
            reject = false;
            t = t_next;
            yc = y_new;
            if last {
                st.h_next = ctl.next_after_last(h_new, h_wanted, h_opt);
                break;
            }
            habs = h_new;
            (f0, jac, dfdt) = sys.rhs_and_jacobian(t, &yc);
            stats.rhs_evals += 1;
            if !all_finite(&f0) {
                return Err(SolverError::NonFinite { t });
            }
            need_jac = true;
        } else {
            stats.rejected += 1;
            reject = true;
            habs = h_used / fac;
            if habs < h_min {
                return Err(SolverError::StepTooSmall { t, h: habs });
            }
        }
    }
    *y = yc;
    *state = st;
    Ok(stats)
}

/// The step-size controller of `rodas.f` (safety factor, bounded ratio, Gustafsson
/// predictive control), shared by [`integrate`] and the lane attempt ([`lanes`]).
#[derive(Clone, Copy)]
pub(crate) struct Controller {
    fac_lo: f64,
    fac_hi: f64,
    safe: f64,
    expo: f64,
    quartic: bool,
    h_max: f64,
}

impl Controller {
    pub(crate) fn new<const N: usize>(opts: &Options<N>, tab: &Tableau, h_max: f64) -> Self {
        Controller {
            fac_lo: 1.0 / opts.fac_max, // bounds of h_old / h_new
            fac_hi: 1.0 / opts.fac_min,
            safe: opts.safety,
            expo: 1.0 / tab.err_order,
            // x^(1/q); for RODAS4 (q = 4) by two square roots, cheaper than powf
            quartic: tab.err_order == 4.0,
            h_max,
        }
    }

    #[inline]
    pub(crate) fn root(&self, x: f64) -> f64 {
        if self.quartic {
            x.sqrt().sqrt()
        } else {
            x.powf(self.expo)
        }
    }

    /// Records an accepted step of size `h_used` with error norm `err` (`ep` its root,
    /// `fac` the clamped ratio) in `st`; returns the next step size and the optimal one
    /// (`h_used / fac_raw`, +inf if err == 0).
    #[inline]
    pub(crate) fn accepted(
        &self,
        st: &mut SolverState,
        err: f64,
        ep: f64,
        mut fac: f64,
        h_used: f64,
        reject: bool,
    ) -> (f64, f64) {
        let mut fac_raw = ep / self.safe;
        if st.h_acc > 0.0 && st.err_acc > 0.0 {
            let gus = (st.h_acc / h_used) * self.root(err * err / st.err_acc) / self.safe;
            fac_raw = fac_raw.max(gus);
            fac = fac.max(gus.clamp(self.fac_lo, self.fac_hi));
        }
        st.h_acc = h_used;
        st.err_acc = err.max(1e-2);
        let mut h_new = (h_used / fac).min(self.h_max);
        if reject {
            h_new = h_new.min(h_used);
        }
        (h_new, h_used / fac_raw)
    }

    /// The step size carried to the next call after the last (clamped) step: its
    /// (possibly tiny) size does not throttle the next call if its error allows more;
    /// finite even when 6 h overflowed (the state is serialised as-is).
    #[inline]
    pub(crate) fn next_after_last(&self, h_new: f64, h_wanted: f64, h_opt: f64) -> f64 {
        h_new.max(h_wanted.min(h_opt)).min(self.h_max).min(f64::MAX)
    }

    /// The clamped ratio of an error norm's root.
    #[inline]
    pub(crate) fn fac(&self, ep: f64) -> f64 {
        (ep / self.safe).clamp(self.fac_lo, self.fac_hi)
    }
}

/// The step size to redo an attempt with that passed the error test but crosses a kink
/// of `sys` well inside ([`kink_inside`]): the step up to the crossing, unless that is
/// below `h_min`. The error estimate assumes a smooth f, so such a step ends there.
fn kink_retry<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    tab: &Tableau,
    (y, f0): (&[f64; N], &[f64; N]),
    (y_new, f_end): (&[f64; N], &[f64; N]),
    h_used: f64,
    h_min: f64,
) -> Option<f64> {
    if !tab.ends_at_end() {
        return None;
    }
    let (kink, theta) = kink_inside(sys.switch(y, f0), sys.switch(y_new, f_end));
    (kink && h_used * theta >= h_min).then_some(h_used * theta)
}

/// A rejected attempt's next step size, `h_used * factor`, or `fail` below `h_min`.
fn shrunk(h_used: f64, factor: f64, h_min: f64, fail: SolverError) -> Result<f64, SolverError> {
    let h = h_used * factor;
    if h < h_min {
        Err(fail)
    } else {
        Ok(h)
    }
}

/// Fixed-step integration with `n` equal steps (no error control), for
/// order and stability studies. `y` is left unchanged on error.
pub fn integrate_fixed<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    method: Method,
    t0: f64,
    t_end: f64,
    n: u64,
    y: &mut [f64; N],
) -> Result<Stats, SolverError> {
    let tab = method.tableau();
    let mut stats = Stats::default();
    let mut yc = *y;
    let h = (t_end - t0) / n as f64;
    for k in 0..n {
        let t = t0 + k as f64 * h;
        let t_next = if k + 1 == n {
            t_end
        } else {
            t0 + (k + 1) as f64 * h
        };
        let f0 = sys.rhs(t, &yc);
        stats.rhs_evals += 1;
        let (jac, dfdt) = sys.jacobian(t, &yc);
        stats.jac_evals += 1;
        stats.rhs_evals += S::JACOBIAN_RHS_EVALS;
        if !all_finite(&f0) {
            return Err(SolverError::NonFinite { t });
        }
        match ros_step(
            sys,
            &tab,
            t,
            t_next,
            t_next - t,
            &yc,
            &f0,
            &jac,
            &dfdt,
            &mut stats,
        ) {
            StepOutcome::Done { y_new, .. } => yc = y_new,
            StepOutcome::Singular => return Err(SolverError::SingularMatrix { t }),
            StepOutcome::NonFinite => return Err(SolverError::NonFinite { t }),
        }
        stats.steps += 1;
    }
    *y = yc;
    Ok(stats)
}

/// Local error estimate of a single step of size `h` from `(t, y)`
/// (the embedded difference `Σ e_i u_i`), for tests of the estimator order.
pub fn local_error_estimate<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    method: Method,
    t: f64,
    h: f64,
    y: &[f64; N],
) -> Option<([f64; N], [f64; N])> {
    let tab = method.tableau();
    let mut stats = Stats::default();
    let f0 = sys.rhs(t, y);
    let (jac, dfdt) = sys.jacobian(t, y);
    match ros_step(sys, &tab, t, t + h, h, y, &f0, &jac, &dfdt, &mut stats) {
        StepOutcome::Done { y_new, err, .. } => Some((y_new, err)),
        _ => None,
    }
}
