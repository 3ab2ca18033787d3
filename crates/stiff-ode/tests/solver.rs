//! Tests of the stiff-ode integrator.

use stiff_ode::*;

/// Nonlinear non-autonomous 2-D problem with known solution
/// Y1 = 1 + 0.5 sin t, Y2 = cos 2t:
/// y1' = y1 y2 + g1(t), y2' = -y1² + g2(t).
struct Nonlin {
    analytic: bool,
}

fn nonlin_exact(t: f64) -> [f64; 2] {
    [1.0 + 0.5 * t.sin(), (2.0 * t).cos()]
}

impl OdeSystem<2> for Nonlin {
    fn rhs(&mut self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let [y1e, y2e] = nonlin_exact(t);
        let d1 = 0.5 * t.cos();
        let d2 = -2.0 * (2.0 * t).sin();
        [
            y[0] * y[1] + (d1 - y1e * y2e),
            -y[0] * y[0] + (d2 + y1e * y1e),
        ]
    }
    fn jacobian(&mut self, t: f64, y: &[f64; 2]) -> ([[f64; 2]; 2], [f64; 2]) {
        if !self.analytic {
            let f0 = self.rhs(t, y);
            return fd_jacobian(self, t, y, &f0);
        }
        let [y1e, y2e] = nonlin_exact(t);
        let dy1e = 0.5 * t.cos();
        let dy2e = -2.0 * (2.0 * t).sin();
        let dd1 = -0.5 * t.sin();
        let dd2 = -4.0 * (2.0 * t).cos();
        (
            [[y[1], y[0]], [-2.0 * y[0], 0.0]],
            [dd1 - (dy1e * y2e + y1e * dy2e), dd2 + 2.0 * y1e * dy1e],
        )
    }
}

/// [`integrate`] from a fresh solver state.
fn integrate_fresh<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    opts: &Options<N>,
    t0: f64,
    t_end: f64,
    y: &mut [f64; N],
) -> Result<Stats, SolverError> {
    integrate(sys, &mut SolverState::default(), opts, t0, t_end, y)
}

fn max_abs_err<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn measured_orders(method: Method) -> Vec<f64> {
    let mut errs = Vec::new();
    for &n in &[10u64, 20, 40, 80] {
        let mut y = nonlin_exact(0.0);
        integrate_fixed(&mut Nonlin { analytic: true }, method, 0.0, 1.0, n, &mut y).unwrap();
        errs.push(max_abs_err(&y, &nonlin_exact(1.0)));
    }
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// The global error of fixed steps falls as h^order (the coarsest step left out).
#[test]
fn convergence_orders() {
    for (method, q) in [(Method::Rodas4, 4.0), (Method::Rodas3, 3.0)] {
        let p = measured_orders(method);
        eprintln!("{method:?} orders {p:?}");
        for o in &p[1..] {
            assert!((o - q).abs() < 0.3, "{method:?}: {p:?}");
        }
    }
}

/// The embedded estimate of one step is O(h^err_order).
#[test]
fn error_estimator_order() {
    for (method, q) in [(Method::Rodas4, 4.0), (Method::Rodas3, 3.0)] {
        let y0 = nonlin_exact(0.3);
        let e = |h: f64| {
            let (_, err) =
                local_error_estimate(&mut Nonlin { analytic: true }, method, 0.3, h, &y0).unwrap();
            err[0].hypot(err[1])
        };
        let p = (e(0.02) / e(0.01)).log2();
        eprintln!("{method:?} estimator order {p}");
        assert!((p - q).abs() < 0.35, "{method:?}: {p}");
    }
}

/// Prothero–Robinson y' = λ(y - cos t) - sin t, y(0) = 1, solution cos t.
struct Pr {
    lambda: f64,
}
impl OdeSystem<1> for Pr {
    const JACOBIAN_RHS_EVALS: u64 = 0;
    fn rhs(&mut self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        [self.lambda * (y[0] - t.cos()) - t.sin()]
    }
    fn jacobian(&mut self, t: f64, _y: &[f64; 1]) -> ([[f64; 1]; 1], [f64; 1]) {
        ([[self.lambda]], [self.lambda * t.sin() - t.cos()])
    }
}

#[test]
fn l_stability_prothero_robinson() {
    for method in [Method::Rodas4, Method::Rodas3] {
        // fixed, very large steps: h λ = -1e5
        let mut y = [1.0];
        integrate_fixed(&mut Pr { lambda: -1e6 }, method, 0.0, 1.0, 10, &mut y).unwrap();
        let e = (y[0] - 1f64.cos()).abs();
        eprintln!("{method:?} PR fixed h=0.1 err {e:e}");
        let bound = if method == Method::Rodas4 { 1e-9 } else { 1e-7 };
        assert!(e < bound, "{method:?}: {e}");
        // perturbed initial value: the stiff component (size 1) must be damped
        // by |R(-1e5)| in one step
        let mut y = [2.0];
        integrate_fixed(&mut Pr { lambda: -1e6 }, method, 0.0, 0.1, 1, &mut y).unwrap();
        let e = (y[0] - 0.1f64.cos()).abs();
        assert!(e < 1e-3, "{method:?}: {e}");
        // adaptive
        let mut y = [1.0];
        let mut st = SolverState::default();
        let opts = Options::<1> {
            method,
            ..Options::new(1e-8, 1e-10)
        };
        let s = integrate(&mut Pr { lambda: -1e6 }, &mut st, &opts, 0.0, 1.0, &mut y).unwrap();
        let e = (y[0] - 1f64.cos()).abs();
        eprintln!("{method:?} PR adaptive err {e:e} {s:?}");
        assert!(e < 1e-8, "{method:?}: {e}");
        assert!(s.steps < 200, "{s:?}");
    }
}

/// Dahlquist y' = λ y with one huge step: L-stability, R(-∞) = 0.
struct Dahlquist(f64);
impl OdeSystem<1> for Dahlquist {
    fn rhs(&mut self, _t: f64, y: &[f64; 1]) -> [f64; 1] {
        [self.0 * y[0]]
    }
}

#[test]
fn l_stability_dahlquist() {
    for method in [Method::Rodas4, Method::Rodas3] {
        for hl in [-1e3, -1e6, -1e12] {
            let mut y = [1.0];
            integrate_fixed(&mut Dahlquist(hl), method, 0.0, 1.0, 1, &mut y).unwrap();
            assert!(y[0].abs() < 10.0 / -hl, "{method:?} hλ={hl}: R = {}", y[0]);
        }
    }
}

/// y' = λ (y - g(t)), g = A sin ωt + B, closed-form solution.
struct Relax {
    lambda: f64,
    a: f64,
    w: f64,
    b: f64,
}
impl Relax {
    fn exact(&self, t: f64, y0: f64) -> f64 {
        let l2 = self.lambda * self.lambda;
        let ca = l2 * self.a / (l2 + self.w * self.w);
        let cb = ca * self.w / self.lambda;
        let yp = |t: f64| self.b + ca * (self.w * t).sin() + cb * (self.w * t).cos();
        yp(t) + (y0 - yp(0.0)) * (self.lambda * t).exp()
    }
}
impl OdeSystem<1> for Relax {
    fn rhs(&mut self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        [self.lambda * (y[0] - (self.a * (self.w * t).sin() + self.b))]
    }
}

#[test]
fn tolerance_proportionality_relax() {
    let mut sys = Relax {
        lambda: -800.0,
        a: 0.01,
        w: 2.0 * std::f64::consts::PI * 5.0,
        b: 0.1,
    };
    for method in [Method::Rodas4, Method::Rodas3] {
        for k in 4..=10 {
            let rtol = 10f64.powi(-k);
            let opts = Options::<1> {
                method,
                ..Options::new(rtol, rtol * 1e-3)
            };
            let mut st = SolverState::default();
            let mut y = [0.12];
            let mut max_rel = 0.0f64;
            let mut stats = Stats::default();
            for i in 0..200 {
                let (t0, t1) = (i as f64 * 1e-3, (i + 1) as f64 * 1e-3);
                let s = integrate(&mut sys, &mut st, &opts, t0, t1, &mut y).unwrap();
                stats.add(&s);
                let ex = sys.exact(t1, 0.12);
                max_rel = max_rel.max(((y[0] - ex) / ex).abs());
            }
            eprintln!(
                "{method:?} rtol {rtol:e}: max rel err {max_rel:e}, rhs/step {}",
                stats.rhs_evals as f64 / 200.0
            );
            assert!(max_rel < 20.0 * rtol, "{method:?} rtol {rtol}: {max_rel}");
        }
    }
}

#[test]
fn tolerance_dahlquist_800() {
    let mut sys = Dahlquist(-800.0);
    for k in 4..=10 {
        let rtol = 10f64.powi(-k);
        // pure relative control: atol tiny
        let opts = Options::<1>::new(rtol, 1e-300);
        let mut st = SolverState::default();
        let mut y = [1.0];
        let s = integrate(&mut sys, &mut st, &opts, 0.0, 0.01, &mut y).unwrap();
        let ex = (-8.0f64).exp();
        let rel = ((y[0] - ex) / ex).abs();
        eprintln!("Dahlquist -800 rtol {rtol:e}: rel err {rel:e} {s:?}");
        assert!(rel < 20.0 * rtol, "rtol {rtol}: {rel}");
    }
}

/// Van der Pol, μ = 1000 (unscaled): y1' = y2, y2' = μ (1 - y1²) y2 - y1.
struct Vdp {
    mu: f64,
}
impl OdeSystem<2> for Vdp {
    const JACOBIAN_RHS_EVALS: u64 = 0;
    fn rhs(&mut self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
        [y[1], self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0]]
    }
    fn jacobian(&mut self, _t: f64, y: &[f64; 2]) -> ([[f64; 2]; 2], [f64; 2]) {
        (
            [
                [0.0, 1.0],
                [
                    -2.0 * self.mu * y[0] * y[1] - 1.0,
                    self.mu * (1.0 - y[0] * y[0]),
                ],
            ],
            [0.0, 0.0],
        )
    }
}

#[test]
fn van_der_pol_mu1000() {
    // No closed form: reference is a tight-tolerance run of the same
    // integrator. Interval covers two relaxation jumps.
    let t_end = 3000.0;
    let y0 = [2.0, 0.0];
    let mut yref = y0;
    let opts = Options::<2>::new(1e-12, 1e-12);
    integrate_fresh(&mut Vdp { mu: 1000.0 }, &opts, 0.0, t_end, &mut yref).unwrap();
    for k in [4, 6, 8] {
        let rtol = 10f64.powi(-k);
        let mut y = y0;
        let opts = Options::<2>::new(rtol, rtol);
        let s = integrate_fresh(&mut Vdp { mu: 1000.0 }, &opts, 0.0, t_end, &mut y).unwrap();
        let e = ((y[0] - yref[0]) / yref[0]).abs();
        eprintln!("VdP rtol {rtol:e}: rel err y1 {e:e} {s:?}");
        assert!(e < 100.0 * rtol, "rtol {rtol}: {e}");
    }
}

/// Wraps a system and counts the real calls of `rhs`.
struct Counting<S> {
    inner: S,
    calls: u64,
}
impl<const N: usize, S: OdeSystem<N>> OdeSystem<N> for Counting<S> {
    fn rhs(&mut self, t: f64, y: &[f64; N]) -> [f64; N] {
        self.calls += 1;
        self.inner.rhs(t, y)
    }
}

#[test]
fn stats_counting() {
    let mut sys = Counting {
        inner: Relax {
            lambda: -800.0,
            a: 0.01,
            w: 30.0,
            b: 0.1,
        },
        calls: 0,
    };
    let mut st = SolverState::default();
    let mut y = [0.2];
    let opts = Options::<1>::new(1e-8, 1e-10);
    let s = integrate(&mut sys, &mut st, &opts, 0.0, 0.05, &mut y).unwrap();
    assert_eq!(s.rhs_evals, sys.calls, "{s:?}");
    assert_eq!(s.jac_evals, s.steps);
    assert_eq!(s.lu_decomps, s.steps + s.rejected);
    // initial-step probe + per accepted step (f at its start + FD Jacobian
    // 1 + N + 1) + 5 stage evaluations per attempt
    assert_eq!(s.rhs_evals, 1 + 4 * s.steps + 5 * s.lu_decomps);
    assert!(
        s.rejected >= 1,
        "the transient should provoke a rejection: {s:?}"
    );

    // second call: no initial-step probe; analytic Jacobian counts 0
    let mut pr = Counting {
        inner: Pr { lambda: -1e3 },
        calls: 0,
    };
    let mut st = SolverState {
        h_next: 1e-3,
        ..SolverState::default()
    };
    let mut y = [1.0];
    let s = integrate(&mut pr, &mut st, &opts, 0.0, 0.01, &mut y).unwrap();
    // Counting<Pr> uses the FD default jacobian (Counting does not forward it)
    assert_eq!(s.rhs_evals, pr.calls);
    let mut pr = Pr { lambda: -1e3 };
    let mut y = [1.0];
    let mut st = SolverState {
        h_next: 1e-3,
        ..SolverState::default()
    };
    let s = integrate(&mut pr, &mut st, &opts, 0.0, 0.01, &mut y).unwrap();
    assert_eq!(s.rhs_evals, s.steps + 5 * s.lu_decomps);
}

#[test]
fn reproducible_and_restorable() {
    let opts = Options::<2>::new(1e-7, 1e-9);
    let run = |st: &mut SolverState, y: &mut [f64; 2], t0: f64, t1: f64| {
        integrate(&mut Nonlin { analytic: false }, st, &opts, t0, t1, y).unwrap()
    };
    // continuous run over 20 communication steps
    let mut st_a = SolverState::default();
    let mut y_a = nonlin_exact(0.0);
    let mut saved = None;
    for k in 0..20 {
        if k == 10 {
            saved = Some((st_a.to_words(), y_a));
        }
        run(&mut st_a, &mut y_a, k as f64 * 0.05, (k + 1) as f64 * 0.05);
    }
    // restore at step 10 from the serialised words and continue
    let (words, y_saved) = saved.unwrap();
    let mut st_b = SolverState::from_words(words);
    let mut y_b = y_saved;
    for k in 10..20 {
        run(&mut st_b, &mut y_b, k as f64 * 0.05, (k + 1) as f64 * 0.05);
    }
    assert_eq!(y_a[0].to_bits(), y_b[0].to_bits());
    assert_eq!(y_a[1].to_bits(), y_b[1].to_bits());
    assert_eq!(
        st_a.to_words().map(f64::to_bits),
        st_b.to_words().map(f64::to_bits)
    );
    // same call twice -> identical result and stats
    let mut s1 = SolverState::default();
    let mut s2 = SolverState::default();
    let (mut y1, mut y2) = (nonlin_exact(0.0), nonlin_exact(0.0));
    let a = run(&mut s1, &mut y1, 0.0, 1.0);
    let b = run(&mut s2, &mut y2, 0.0, 1.0);
    assert_eq!(a, b);
    assert_eq!(y1.map(f64::to_bits), y2.map(f64::to_bits));
    assert_eq!(SolverState::from_words(s1.to_words()), s1);
}

struct NanAfter(f64);
impl OdeSystem<1> for NanAfter {
    fn rhs(&mut self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        if t > self.0 {
            [f64::NAN]
        } else {
            [-y[0]]
        }
    }
}

#[test]
fn nan_is_an_error_and_y_unchanged() {
    let opts = Options::<1>::default();
    for t_bad in [-1.0, 0.5] {
        let mut y = [1.0];
        let mut st = SolverState {
            h_next: 0.01,
            ..SolverState::default()
        };
        let st0 = st;
        let r = integrate(&mut NanAfter(t_bad), &mut st, &opts, 0.0, 1.0, &mut y);
        assert!(matches!(r, Err(SolverError::NonFinite { .. })), "{r:?}");
        assert_eq!(y, [1.0]);
        assert_eq!(st, st0);
        eprintln!("{}", r.unwrap_err());
    }
    // non-finite input
    let mut y = [f64::NAN];
    let r = integrate_fresh(&mut Dahlquist(-1.0), &opts, 0.0, 1.0, &mut y);
    assert!(matches!(r, Err(SolverError::NonFinite { .. })));
    assert!(y[0].is_nan());
}

#[test]
fn fd_jacobian_matches_analytic() {
    for &t in &[0.0, 0.7, 3.0] {
        let y = [1.3, -0.4];
        let (ja, fa) = Nonlin { analytic: true }.jacobian(t, &y);
        let (jf, ff) = Nonlin { analytic: false }.jacobian(t, &y);
        for i in 0..2 {
            for j in 0..2 {
                assert!((ja[i][j] - jf[i][j]).abs() < 1e-6 * (1.0 + ja[i][j].abs()));
            }
            assert!(
                (fa[i] - ff[i]).abs() < 1e-6 * (1.0 + fa[i].abs()),
                "{fa:?} {ff:?}"
            );
        }
    }
}

#[test]
fn edge_intervals() {
    let opts = Options::<1>::new(1e-8, 1e-12);
    // t_end == t0: no-op
    let mut y = [1.0];
    let mut st = SolverState::default();
    let s = integrate(&mut Dahlquist(-800.0), &mut st, &opts, 0.3, 0.3, &mut y).unwrap();
    assert_eq!(s, Stats::default());
    assert_eq!(y, [1.0]);
    assert_eq!(st, SolverState::default());
    // tiny interval
    let mut y = [1.0];
    let t1 = 1.0 + 1e-9;
    let s = integrate(&mut Dahlquist(-800.0), &mut st, &opts, 1.0, t1, &mut y).unwrap();
    assert!(s.steps <= 2, "{s:?}");
    assert!(
        (y[0] - (-800.0 * (t1 - 1.0f64)).exp()).abs() < 1e-15,
        "{y:?} {s:?}"
    );
    // huge interval, very stiff
    let mut y = [1.0];
    let mut st = SolverState::default();
    let s = integrate(&mut Pr { lambda: -1e6 }, &mut st, &opts, 0.0, 1.0, &mut y).unwrap();
    assert!((y[0] - 1f64.cos()).abs() < 1e-8);
    assert!(s.steps < 500, "{s:?}");
    let mut y = [1.0];
    let mut st = SolverState::default();
    let s = integrate(&mut Dahlquist(-1e6), &mut st, &opts, 0.0, 1.0, &mut y).unwrap();
    assert!(y[0].abs() < 1e-10, "{y:?}");
    // accuracy-driven through the transient (~28 time constants down to atol)
    assert!(s.steps < 500, "{s:?}");
    // afterwards stiffness does not restrict the step: a further second is cheap
    let s = integrate(&mut Dahlquist(-1e6), &mut st, &opts, 1.0, 2.0, &mut y).unwrap();
    assert!(s.steps <= 3, "{s:?}");
    assert!(y[0].abs() < 1e-10, "{y:?}");
    // backward integration
    let mut y = [(-1.0f64).exp()];
    let s = integrate_fresh(&mut Dahlquist(-1.0), &opts, 1.0, 0.0, &mut y).unwrap();
    assert!((y[0] - 1.0).abs() < 1e-7, "{y:?} {s:?}");
}

#[test]
fn max_steps_and_step_too_small() {
    let opts = Options::<1> {
        max_steps: 3,
        ..Options::new(1e-10, 1e-12)
    };
    let mut y = [1.0];
    let r = integrate_fresh(&mut Dahlquist(-800.0), &opts, 0.0, 1.0, &mut y);
    assert!(matches!(r, Err(SolverError::MaxSteps { .. })));
    assert_eq!(y, [1.0]);
    let opts = Options::<1> {
        h_min: 1e-3,
        ..Options::new(1e-10, 1e-12)
    };
    let r = integrate(
        &mut Dahlquist(-800.0),
        &mut SolverState {
            h_next: 2e-3,
            ..Default::default()
        },
        &opts,
        0.0,
        1.0,
        &mut y,
    );
    assert!(matches!(r, Err(SolverError::StepTooSmall { .. })), "{r:?}");
}

#[test]
fn lu_solves_with_pivoting() {
    let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
    let lu = Lu::factor(a).unwrap();
    let x = lu.solve(&[3.0, 2.0, 4.0]);
    for (xi, e) in x.iter().zip([1.0, 1.0, 1.0]) {
        assert!((xi - e).abs() < 1e-14);
    }
    assert!(Lu::factor([[1.0, 2.0], [2.0, 4.0]]).is_none());
}

/// y' = phi(LAMBDA (c(t) - y)), phi(x) = x for x <= 0 and x + 500 x^2 for x > 0:
/// continuous in slope, not in curvature, at x = 0 (as law 2 of the force–velocity
/// relation at v = 0). c(t) = Y(t) + phi^-1(Y'(t)) / LAMBDA makes Y(t) = 0.1 sin 3t
/// the solution, so the kink is crossed where Y' = 0 (t = pi/6). phi keeps the sign of
/// x, so the switching function is f itself when `switch` is on.
struct Kinked {
    switch: bool,
}

const LAMBDA: f64 = 1.0;

fn phi(x: f64) -> f64 {
    if x <= 0.0 {
        x
    } else {
        x + 500.0 * x * x
    }
}

fn phi_inv(w: f64) -> f64 {
    if w <= 0.0 {
        w
    } else {
        2.0 * w / (1.0 + (1.0 + 2000.0 * w).sqrt())
    }
}

fn kinked_exact(t: f64) -> f64 {
    0.1 * (3.0 * t).sin()
}

impl OdeSystem<1> for Kinked {
    fn rhs(&mut self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        let c = kinked_exact(t) + phi_inv(0.3 * (3.0 * t).cos()) / LAMBDA;
        [phi(LAMBDA * (c - y[0]))]
    }
    fn switch(&self, _y: &[f64; 1], f: &[f64; 1]) -> f64 {
        if self.switch {
            f[0]
        } else {
            1.0
        }
    }
}

/// A step across a kink well inside is redone up to the kink (`kink_inside`): the
/// error stays near the tolerance; without the switch the error estimate, which
/// assumes a smooth f, lets a larger error through at the crossing.
#[test]
fn kink_ends_a_step() {
    let opts = Options::<1>::new(0.0, 1e-7);
    let mut errs = [0.0f64; 2];
    for (i, switch) in [true, false].into_iter().enumerate() {
        let mut state = SolverState::default();
        let mut y = [kinked_exact(0.0)];
        for k in 0..100 {
            let (t0, t1) = (0.01 * k as f64, 0.01 * (k + 1) as f64);
            integrate(&mut Kinked { switch }, &mut state, &opts, t0, t1, &mut y).unwrap();
            errs[i] = errs[i].max((y[0] - kinked_exact(t1)).abs());
        }
    }
    println!(
        "max error with the switch {:e}, without {:e}",
        errs[0], errs[1]
    );
    assert!(errs[0] <= 2e-7, "{errs:?}");
    assert!(errs[1] > 2.0 * errs[0], "{errs:?}");
}

/// `kink_inside`: a sign change counts only well inside the step.
#[test]
fn kink_inside_only_well_inside() {
    assert!(kink_inside(1.0, -1.0).0); // at 0.5
    assert!(!kink_inside(1.0, 1.0).0); // no sign change
    assert!(!kink_inside(1.0, -0.01).0); // at 0.99: near the end
    assert!(!kink_inside(0.01, -1.0).0); // at 0.0099: near the start
    assert!(!kink_inside(0.0, -1.0).0); // starts on the kink
    let (k, theta) = kink_inside(-3.0, 1.0);
    assert!(k && (theta - 0.75).abs() < 1e-15);
}

/// A carried step within LAST_STEP_STRETCH of the interval ends the call in one step
/// (no sliver left to integrate), within the error test; `h_max` is never exceeded for it.
#[test]
fn last_step_is_stretched_within_bounds() {
    let run = |h_next: f64, h_max: f64| {
        let mut sys = Relax {
            lambda: -50.0,
            a: 0.1,
            w: 3.0,
            b: 1.0,
        };
        let mut opts = Options::<1>::new(0.0, 1e-3);
        opts.h_max = h_max;
        let mut state = SolverState {
            h_next,
            ..Default::default()
        };
        let mut y = [1.0];
        integrate(&mut sys, &mut state, &opts, 0.0, 1e-2, &mut y).unwrap()
    };
    // 0.95 of the interval: stretched, one attempt
    let s = run(0.95e-2, 0.0);
    assert_eq!((s.steps, s.rejected), (1, 0), "{s:?}");
    // 0.85 of the interval: beyond the stretch, two steps
    let s = run(0.85e-2, 0.0);
    assert_eq!(s.steps, 2, "{s:?}");
    // within the stretch but h_max below the interval: not stretched past h_max
    let s = run(0.95e-2, 0.95e-2);
    assert_eq!(s.steps, 2, "{s:?}");
    assert_eq!(
        Options::<1>::new(0.0, 1.0).last_step_stretch(),
        LAST_STEP_STRETCH
    );
    let cautious = Options::<1> {
        safety: 0.95,
        ..Options::new(0.0, 1.0)
    };
    assert_eq!(cautious.last_step_stretch(), 1.0 / 0.95);
}
