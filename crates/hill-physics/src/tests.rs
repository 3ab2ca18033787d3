//! Unit tests of the constitutive laws. Reference values are computed by hand
//! (closed-form expressions written out here, and literals evaluated
//! independently), not by calling the code under test.

use crate::*;

const F0: f64 = 289.0;
const LMOPT: f64 = 0.123;
const LTS: f64 = 0.01845;
const EPS0: f64 = 0.053;
const LT0: f64 = LTS * (1.0 + EPS0);
const ALPHA: f64 = 0.25 * 289.0;
const BETA: f64 = 0.25 * 1.23;
const VMAX: f64 = 1.23;

fn p() -> Params {
    Params::default()
}

fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= abs + rel * a.abs().max(b.abs())
}

#[track_caller]
fn assert_close(a: f64, b: f64, rel: f64, abs: f64) {
    assert!(close(a, b, rel, abs), "{a} vs {b} (rel {rel}, abs {abs})");
}

/// Central finite difference with step h.
fn fd(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

/// `slope` is df/dx at x: within 1e-6 (relative) or 1e-9 of the central difference.
fn assert_slope(f: impl Fn(f64) -> f64, slope: f64, x: f64, h: f64) {
    assert_close(slope, fd(f, x, h), 1e-6, 1e-9);
}

// ---------------------------------------------------------------- params

#[test]
fn default_params_are_the_brachialis() {
    let p = p();
    assert_eq!(p.f0, 289.0);
    assert_eq!(p.lm_opt, 0.123);
    assert_eq!(p.lts, 0.01845);
    assert_eq!(p.eps0, 0.053);
    assert_eq!(p.jt, 3.0);
    assert_eq!(p.vmax, 1.23);
    assert_eq!(p.k, 0.25);
    assert_eq!(p.mu, 0.123);
    assert_eq!(p.sigma, 0.025125);
    assert_eq!(p.c1, 2.01937);
    assert_eq!(p.c2, 0.531673);
    assert!(p.validate().is_ok());
    // sigma = 0.5 LMopt / sqrt(2 ln 20) to the printed digits
    assert_close(p.sigma, 0.5 * 0.123 / (2.0 * 20f64.ln()).sqrt(), 1e-5, 0.0);
    // vmax = (6 * 0.6 + 16 * 0.4) LMopt
    assert_close(p.vmax, (6.0 * 0.6 + 16.0 * 0.4) * 0.123, 1e-12, 0.0);
    assert_close(p.lts, 0.15 * 0.123, 1e-12, 0.0);
    assert_close(p.lt0(), 0.01845 * 1.053, 1e-15, 0.0);
    assert_close(p.alpha(), 72.25, 1e-15, 0.0);
    assert_close(p.beta(), 0.3075, 1e-15, 0.0);
}

#[test]
fn check_param_refuses_bad_values() {
    for name in PARAM_NAMES {
        let ok = if name == "eccentricForceMax" {
            1.5
        } else {
            1.0
        };
        assert!(check_param(name, ok).is_ok(), "{name}");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0] {
            let e = check_param(name, bad).unwrap_err();
            assert_eq!(e.name, name);
            assert!(!e.reason.is_empty());
        }
        let zero = check_param(name, 0.0);
        if matches!(
            name,
            "passiveC1" | "passiveC2" | "fiberDamping" | "pennationAngleAtOptimal"
        ) {
            assert!(zero.is_ok());
        } else {
            assert_eq!(zero.unwrap_err().name, name);
        }
    }
    let e = check_param("noSuchParameter", 1.0).unwrap_err();
    assert_eq!(e.name, "unknown");
    let msg = check_param("maxIsometricForce", -3.0)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("maxIsometricForce") && msg.contains("-3"),
        "{msg}"
    );
}

#[test]
fn validate_refuses_each_field() {
    let names = PARAM_NAMES;
    for (i, name) in names.iter().enumerate() {
        let mut v = p().values();
        v[i] = match *name {
            "passiveC1" | "passiveC2" | "fiberDamping" | "pennationAngleAtOptimal" => -1.0,
            "eccentricForceMax" => 1.0,
            _ => 0.0,
        };
        let q = Params {
            f0: v[0],
            lm_opt: v[1],
            lts: v[2],
            eps0: v[3],
            jt: v[4],
            vmax: v[5],
            k: v[6],
            mu: v[7],
            sigma: v[8],
            c1: v[9],
            c2: v[10],
            fecc: v[11],
            se: v[12],
            damping: v[13],
            penn0: v[14],
            law: ForceVelocityLaw::Thesis,
        };
        assert_eq!(q.validate().unwrap_err().name, *name);
    }
    // LT0 == LTs in floating point
    let q = Params { eps0: 1e-20, ..p() };
    assert_eq!(q.validate().unwrap_err().name, "tendonStrainAtMaxForce");
    let q = Params {
        c1: 0.0,
        c2: 0.0,
        ..p()
    };
    assert!(q.validate().is_ok());
}

// ---------------------------------------------------------------- tendon (4.5), (4.6)

#[test]
fn tendon_analytic_values() {
    let p = p();
    // LT = LT0: FT = F0
    assert_close(tendon_force(&p, LT0), F0, 1e-12, 0.0);
    // half the strain at F0: F0 (e^1.5 - 1)/(e^3 - 1)
    let lt = LTS + 0.5 * (LT0 - LTS);
    let hand = F0 * ((1.5f64).exp() - 1.0) / ((3.0f64).exp() - 1.0);
    assert_close(tendon_force(&p, lt), hand, 1e-12, 0.0);
    assert_close(tendon_force(&p, lt), 52.72097638003698, 1e-12, 0.0);
    // twice the strain: F0 (e^6 - 1)/(e^3 - 1) = 6093.72 N
    assert_close(
        tendon_force(&p, LTS + 2.0 * (LT0 - LTS)),
        6093.720170801235,
        1e-12,
        0.0,
    );
    // stiffness at LT0: F0 JT e^3 / ((e^3 - 1)(LT0 - LTs))
    let k_hand = F0 * 3.0 * 3f64.exp() / ((3f64.exp() - 1.0) * (LT0 - LTS));
    assert_close(tendon_stiffness(&p, LT0), k_hand, 1e-12, 0.0);
    // slack
    assert_eq!(tendon_force(&p, LTS), 0.0);
    assert_eq!(tendon_force(&p, 0.5 * LTS), 0.0);
    assert_eq!(tendon_force(&p, -1.0), 0.0);
    assert_eq!(tendon_stiffness(&p, 0.5 * LTS), 0.0);
    // at exactly LT = LTs: the taut-side slope F0 JT/((e^JT - 1)(LT0 - LTs)) = 4.64e4 N/m
    let k0 = F0 * 3.0 / ((3f64.exp() - 1.0) * (LT0 - LTS));
    assert_close(tendon_stiffness(&p, LTS), k0, 1e-12, 0.0);
    assert_close(k0, 4.6456e4, 1e-4, 0.0);
}

#[test]
fn tendon_stiffness_matches_finite_differences() {
    for &jt in &[3.0, 0.01, 50.0] {
        let p = Params { jt, ..p() };
        let xc = tendon_cap_strain(&p);
        for &x in &[0.01, 0.3, 1.0, 2.0, 3.0, 0.7 * xc, 1.5 * xc, 10.0 * xc] {
            if (x - xc).abs() < 1e-3 {
                continue; // C1 but not C2 at the cap: the difference quotient averages
            }
            let lt = LTS + x * (LT0 - LTS);
            let h = 1e-6 * (LT0 - LTS);
            assert_slope(|l| tendon_force(&p, l), tendon_stiffness(&p, lt), lt, h);
        }
    }
}

#[test]
fn tendon_cap_is_c1_and_exact_below() {
    let p = p();
    let xc = tendon_cap_strain(&p);
    assert_close(xc, 10.0 / 3.0, 1e-15, 0.0);
    let lc = LTS + xc * (LT0 - LTS);
    // exact law just below the cap
    let hand = F0 * (10f64.exp() - 1.0) / (3f64.exp() - 1.0);
    assert_close(tendon_force(&p, lc), hand, 1e-12, 0.0);
    assert_close(hand / F0, 1154.0, 1e-3, 0.0);
    // value and slope continuous across the cap
    let d = 1e-9 * (LT0 - LTS);
    assert_close(
        tendon_force(&p, lc + d),
        tendon_force(&p, lc - d),
        1e-7,
        0.0,
    );
    assert_close(
        tendon_stiffness(&p, lc + d),
        tendon_stiffness(&p, lc - d),
        1e-7,
        0.0,
    );
    // linear beyond
    let s = tendon_stiffness(&p, lc);
    assert_close(tendon_force(&p, lc + 0.01), hand + s * 0.01, 1e-12, 0.0);
    // huge JT: no overflow, F0 at LT0
    let q = Params { jt: 2000.0, ..p };
    assert_close(tendon_force(&q, LT0), F0, 1e-12, 0.0);
    assert!(tendon_force(&q, 1.0).is_finite());
}

// ---------------------------------------------------------------- passive (4.9)

fn fpe_hand(lam: f64) -> f64 {
    let s = lam * lam - 1.0;
    2.0 * 2.01937 * lam / LMOPT * s * (0.531673 * s * s).exp()
}

#[test]
fn passive_analytic_values() {
    let p = p();
    assert_close(
        passive_force(&p, 1.2 * LMOPT),
        19.21664024812598,
        1e-12,
        0.0,
    );
    assert_close(
        passive_force(&p, 1.5 * LMOPT),
        141.29521255189053,
        1e-12,
        0.0,
    );
    assert_close(passive_force(&p, 1.37 * LMOPT), fpe_hand(1.37), 1e-12, 0.0);
    assert_eq!(passive_force(&p, LMOPT), 0.0);
    assert_eq!(passive_force(&p, 0.8 * LMOPT), 0.0);
    assert_eq!(passive_force(&p, 0.0), 0.0);
    // lambda <= -1 has lambda^2 >= 1 but is below optimal length: 0
    assert_eq!(passive_force(&p, -1.5 * LMOPT), 0.0);
    assert_eq!(passive_stiffness(&p, -1.5 * LMOPT), 0.0);
    // right slope at lambda = 1: 2 C1/LMopt * 2 / LMopt
    assert_close(
        passive_stiffness(&p, LMOPT),
        4.0 * 2.01937 / (LMOPT * LMOPT),
        1e-12,
        0.0,
    );
    // energy (4.7) at lambda = 1.3
    let s: f64 = 1.3 * 1.3 - 1.0;
    let psi = 2.01937 / (2.0 * 0.531673) * ((0.531673 * s * s).exp() - 1.0);
    assert_close(passive_energy(&p, 1.3 * LMOPT), psi, 1e-12, 0.0);
}

#[test]
fn passive_derivatives_match_finite_differences() {
    for &c2 in &[0.531673, 0.0, 5.0] {
        let p = Params { c2, ..p() };
        let lc = passive_cap_stretch(&p);
        for &lam in &[1.05, 1.3, 1.6, 2.0, 0.9 * lc, 1.2 * lc, 5.0 * lc] {
            let lm = lam * LMOPT;
            let h = 1e-7 * LMOPT;
            assert_slope(|x| passive_force(&p, x), passive_stiffness(&p, lm), lm, h);
            // FPE = dPsi/dLM (4.9)
            assert_slope(|x| passive_energy(&p, x), passive_force(&p, lm), lm, h);
        }
    }
}

#[test]
fn passive_cap_is_c1_and_exact_below() {
    let p = p();
    let lc = passive_cap_stretch(&p);
    let hand = (1.0 + (10.0f64 / 0.531673).sqrt()).sqrt();
    assert_close(lc, hand, 1e-15, 0.0);
    assert_close(lc, 2.31017, 1e-5, 0.0);
    assert_close(passive_force(&p, lc * LMOPT), fpe_hand(lc), 1e-12, 0.0);
    let d = 1e-10;
    let (a, b) = (lc * LMOPT - d, lc * LMOPT + d);
    assert_close(passive_force(&p, a), passive_force(&p, b), 1e-7, 0.0);
    assert_close(
        passive_stiffness(&p, a),
        passive_stiffness(&p, b),
        1e-6,
        0.0,
    );
    // C2 = 0: cap at PASSIVE_LAMBDA_MAX
    let q = Params { c2: 0.0, ..p };
    assert_eq!(passive_cap_stretch(&q), PASSIVE_LAMBDA_MAX);
}

// ---------------------------------------------------------------- force-length (3.7)

#[test]
fn force_length_analytic_values() {
    let p = p();
    assert_eq!(force_length(&p, 0.123), 1.0);
    assert_close(
        force_length(&p, 0.123 + 0.025125),
        (-0.5f64).exp(),
        1e-14,
        0.0,
    );
    assert_close(
        force_length(&p, 0.123 - 0.025125),
        0.6065306597126334,
        1e-14,
        0.0,
    );
    // 5 % at 0.5 LMopt and 1.5 LMopt (Eq. 4.3, 4.4; sigma rounded to 5 digits)
    assert_close(force_length(&p, 0.5 * LMOPT), 0.05, 1e-4, 0.0);
    assert_close(force_length(&p, 1.5 * LMOPT), 0.05, 1e-4, 0.0);
    assert_eq!(force_length_slope(&p, 0.123), 0.0);
    // slope at mu + sigma: -1/sigma e^-1/2
    assert_close(
        force_length_slope(&p, 0.123 + 0.025125),
        -(-0.5f64).exp() / 0.025125,
        1e-12,
        0.0,
    );
    for &lm in &[0.05, 0.1, 0.13, 0.2] {
        assert_eq!(
            force_length_and_slope(&p, lm),
            (force_length(&p, lm), force_length_slope(&p, lm))
        );
        assert_slope(
            |x| force_length(&p, x),
            force_length_slope(&p, lm),
            lm,
            1e-7,
        );
    }
}

// ---------------------------------------------------------------- evolution (3.38)

#[test]
fn evolution_analytic_values() {
    let p = p();
    // LM = LMopt (fL = 1, FPE = 0), LT = LT0 (FT = F0), a = 0.5:
    // v = beta (F0 - F0/2)/(F0 + alpha) = 0.3075 * 144.5 / 361.25 = 0.123
    let v = muscle_velocity(&p, LMOPT, LMOPT + LT0, 0.5);
    assert_close(v, 0.3075 * 144.5 / 361.25, 1e-12, 0.0);
    assert_close(v, 0.123, 1e-12, 0.0);
    // a = 1: tau = tau0, isometric equilibrium
    assert!(muscle_velocity(&p, LMOPT, LMOPT + LT0, 1.0).abs() < 1e-12);
    // slack tendon, LMopt, a = 1: Hill's maximum shortening speed -vmax
    let v = muscle_velocity(&p, LMOPT, LMOPT + 0.5 * LTS, 1.0);
    assert_close(v, -VMAX, 1e-12, 0.0);
    // isotonic-like: FT = 52.72 N at half strain, a = 1, LM = LMopt:
    let ft = 52.72097638003698;
    let v = muscle_velocity(&p, LMOPT, LMOPT + LTS + 0.5 * (LT0 - LTS), 1.0);
    assert_close(v, BETA * (ft - F0) / (ft + ALPHA), 1e-12, 0.0);
    // passive muscle, slack tendon, lambda = 1.2: tau = -19.2166 N > -0.9 alpha (exact)
    let fpe = 19.21664024812598;
    let v = muscle_velocity(&p, 1.2 * LMOPT, 1.2 * LMOPT + 0.9 * LTS, 0.0);
    assert_close(v, BETA * (-fpe) / (-fpe + ALPHA), 1e-12, 0.0);
}

#[test]
fn compressive_regularisation() {
    let p = p();
    let dc = 0.1 * ALPHA;
    // D is exact above d_c, C1 at d_c, positive and decreasing like 1/|d| below
    assert_eq!(regularised_denominator(&p, 2.0 * dc), (2.0 * dc, 1.0));
    let (a, sa) = regularised_denominator(&p, dc * (1.0 - 1e-9));
    assert_close(a, dc, 1e-8, 0.0);
    assert_close(sa, 1.0, 1e-8, 0.0);
    let (b, _) = regularised_denominator(&p, -ALPHA);
    assert_close(b, dc * dc / (2.0 * dc + ALPHA), 1e-15, 0.0);
    let (c, _) = regularised_denominator(&p, -1e30);
    assert!(c > 0.0 && c.is_finite());
    // lambda = 1.5, slack tendon: FPE = 141.3 N > alpha: pole region of the thesis law
    let lm = 1.5 * LMOPT;
    let l = lm + 0.5 * LTS;
    let v = muscle_velocity(&p, lm, l, 0.0);
    let tau = -141.29521255189053;
    let d = tau + ALPHA;
    let hand = BETA * tau * (2.0 * dc - d) / (dc * dc);
    assert_close(v, hand, 1e-12, 0.0);
    assert!(v < -VMAX);
    let r = elastic_regions(&p, lm, l, 0.0);
    assert!(r.compressive && r.tendon_slack && r.clutch_off && r.any_departure());
    let s = elastic_state(&p, lm, l, 0.0, 0.0);
    assert!(s.fd * s.lm_dot > 0.0);
    // continuity of dLM/dt and its LM-derivative across d = d_c (tau = -0.9 alpha),
    // located along LM with a slack tendon (lambda = 1.384 for the defaults)
    let (mut lo, mut hi) = (LMOPT, 1.5 * LMOPT);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if passive_force(&p, mid) < 0.9 * ALPHA {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert_close(lo / LMOPT, 1.38416, 1e-5, 0.0);
    let l = lo + 0.5 * LTS;
    let (m1, m2) = (lo - 1e-9, lo + 1e-9);
    let (v1, v2) = (
        muscle_velocity(&p, m1, l, 0.0),
        muscle_velocity(&p, m2, l, 0.0),
    );
    assert_close(v1, -9.0 * BETA, 1e-5, 0.0);
    let (d1, _) = muscle_velocity_partials(&p, m1, l, 0.0);
    let (d2, _) = muscle_velocity_partials(&p, m2, l, 0.0);
    // no jump: the difference is the slope times the 2e-9 m gap
    assert!((v2 - v1 - d1 * (m2 - m1)).abs() <= 1e-3 * (d1 * (m2 - m1)).abs());
    assert_close(d1, d2, 1e-5, 0.0);
    assert!(!elastic_regions(&p, m1, l, 0.0).compressive);
    assert!(elastic_regions(&p, m2, l, 0.0).compressive);
}

fn sample_states() -> Vec<(f64, f64, f64)> {
    let mut v = Vec::new();
    for &lm in &[0.06, 0.1, 0.123, 0.14, 0.16, 0.185, 0.2, 0.25] {
        for &lt in &[
            0.5 * LTS,
            0.999 * LTS,
            1.001 * LTS,
            LTS + 0.3 * (LT0 - LTS),
            LT0,
            1.02 * LT0,
            1.3 * LTS,
        ] {
            for &a in &[0.0, 0.01, 0.3, 1.0] {
                v.push((lm, lm + lt, a));
            }
        }
    }
    v
}

#[test]
fn velocity_partials_match_finite_differences() {
    let p = p();
    let mut checked = 0;
    for (lm, l, a) in sample_states() {
        let lt = l - lm;
        let h = 1e-8;
        // stay away from the kinks of the thesis law (LT = LTs, LM = LMopt)
        if (lt - LTS).abs() < 10.0 * h || (lm - LMOPT).abs() < 10.0 * h {
            continue;
        }
        let (dlm, dl) = muscle_velocity_partials(&p, lm, l, a);
        let n_lm = fd(|x| muscle_velocity(&p, x, l, a), lm, h);
        let n_l = fd(|x| muscle_velocity(&p, lm, x, a), l, h);
        let scale = dlm.abs().max(dl.abs()).max(1.0);
        assert!(
            close(dlm, n_lm, 1e-5, 1e-7 * scale),
            "dLM at {lm} {l} {a}: {dlm} vs {n_lm}"
        );
        assert!(
            close(dl, n_l, 1e-5, 1e-7 * scale),
            "dL at {lm} {l} {a}: {dl} vs {n_l}"
        );
        checked += 1;
    }
    assert!(checked > 150);
}

#[test]
fn force_balance_and_geometry() {
    let p = p();
    for (lm, l, a) in sample_states() {
        for &ld in &[-0.5, 0.0, 0.3] {
            let s = elastic_state(&p, lm, l, ld, a);
            let scale = s.ft.abs() + s.fpe.abs() + s.fm.abs() + s.fd.abs();
            assert!((s.ft - (s.fm + s.fpe + s.fd)).abs() <= 1e-12 * scale.max(1.0));
            assert!((s.lm + s.lt - l).abs() <= 1e-15);
            assert_eq!(s.lm, lm);
            assert_close(s.lt_dot, ld - s.lm_dot, 1e-14, 1e-15);
            assert_eq!(s.lm_dot, muscle_velocity(&p, lm, l, a));
            assert_eq!(s.ft, tendon_force(&p, l - lm));
            assert_eq!(s.fpe, passive_force(&p, lm));
        }
    }
}

#[test]
fn dissipation_inequality() {
    let p = p();
    let mut checked = 0;
    for (lm, l, a) in sample_states() {
        let e = Evolution::new(&p, lm, l, a);
        let s = elastic_state(&p, lm, l, 0.0, a);
        // (3.24): FM (dLM/dt + vmax) >= 0 always
        assert!(s.fm * (s.lm_dot + VMAX) >= 0.0);
        if e.tau >= ALPHA * (e.fl * a - 1.0) {
            assert!(s.fd * s.lm_dot >= -1e-12, "FD v < 0 at {lm} {l} {a}");
            checked += 1;
        }
    }
    assert!(checked > 150);
    // also in the regularised region (tau < -0.9 alpha): clutch off, FD = tau
    let s = elastic_state(&p, 1.6 * LMOPT, 1.6 * LMOPT + 0.5 * LTS, 0.0, 1.0);
    assert_eq!(s.fm, 0.0);
    assert!(s.fd * s.lm_dot > 0.0);
}

#[test]
fn clutch_and_damper_closed_form() {
    let p = p();
    // LM = LMopt, LT = LT0, a = 0.5 -> v = 0.123, kappa = F0/vmax * 0.5
    let s = elastic_state(&p, LMOPT, LMOPT + LT0, 0.0, 0.5);
    let kappa = F0 / VMAX * 0.5;
    assert_close(s.fm, kappa * (0.123 + VMAX), 1e-12, 0.0);
    // FD = zeta v, zeta = (tau + alpha)/beta - kappa
    let zeta = (F0 + ALPHA) / BETA - kappa;
    assert_close(s.fd, zeta * 0.123, 1e-9, 0.0);
    assert_close(s.ft, F0, 1e-12, 0.0);
}

// ---------------------------------------------------------------- rigid mode

#[test]
fn rigid_mode_closed_form() {
    let p = p();
    let l = LMOPT + LTS; // fL = 1, FPE = 0
    for &(v, a) in &[
        (0.0, 1.0),
        (-0.3, 1.0),
        (0.1, 0.5),
        (-2.0, 1.0),
        (0.2, 0.0),
        (-0.1, 0.0),
    ] {
        let s = rigid_state(&p, l, v, a);
        let tau0 = F0 * a;
        let tau = (BETA * tau0 + ALPHA * v) / (BETA - v);
        assert_close(s.ft, tau.max(0.0), 1e-12, 1e-12);
        assert_eq!(s.lt, LTS);
        assert_close(s.lm, LMOPT, 1e-15, 0.0);
        assert_eq!(s.lm_dot, v);
        assert_eq!(s.lt_dot, 0.0);
        let fm = if v >= -VMAX {
            F0 / VMAX * a * (v + VMAX)
        } else {
            0.0
        };
        assert_close(s.fm, fm, 1e-12, 1e-12);
        assert!((s.ft - (s.fm + s.fpe + s.fd)).abs() < 1e-10);
        // consistency with (3.38): a tendon force tau gives back dLM/dt = v (if taut-free of clipping)
        if tau > 0.0 && tau < 5.0 * F0 {
            let v_back = BETA * (tau - tau0) / (tau + ALPHA);
            assert_close(v_back, v, 1e-10, 1e-12);
        }
    }
    // isometric: FT = tau0 + FPE at lambda = 1.2, a = 0.7
    let lm = 1.2 * LMOPT;
    let fl = (-(lm - 0.123f64).powi(2) / (2.0 * 0.025125f64.powi(2))).exp();
    let s = rigid_state(&p, lm + LTS, 0.0, 0.7);
    assert_close(s.ft, 19.21664024812598 + F0 * fl * 0.7, 1e-12, 0.0);
    // fast shortening: tau -> -alpha, FT clipped at 0
    let s = rigid_state(&p, l, -1e6, 1.0);
    assert_eq!(s.ft, 0.0);
    assert_eq!(s.fm, 0.0);
}

#[test]
fn rigid_pole_regularisation() {
    let p = p();
    let l = LMOPT + LTS;
    let vc = 0.9 * BETA;
    // tau(v_c) = 10 tau0 + 9 alpha = 12.25 F0 at a = 1, fL = 1
    let s = rigid_state(&p, l, vc, 1.0);
    assert_close(s.ft, 10.0 * F0 + 9.0 * ALPHA, 1e-12, 0.0);
    assert_close(s.ft, 12.25 * F0, 1e-12, 0.0);
    // slope tau'(v_c) = beta (alpha + tau0)/(0.1 beta)^2 = 100 (alpha + F0)/beta
    let slope = 100.0 * (ALPHA + F0) / BETA;
    for &v in &[BETA, 2.0 * BETA, 10.0] {
        let s = rigid_state(&p, l, v, 1.0);
        assert_close(s.ft, 12.25 * F0 + slope * (v - vc), 1e-12, 0.0);
    }
    let (t1, s1) = rigid_tau(&p, F0, vc - 1e-9);
    let (t2, s2) = rigid_tau(&p, F0, vc + 1e-9);
    assert_close(t1, t2, 1e-6, 0.0);
    assert_close(s1, s2, 1e-6, 0.0);
    assert!(rigid_regions(&p, l, BETA, 1.0).rigid_pole);
    assert!(!rigid_regions(&p, l, 0.0, 1.0).any_departure());
    // dtau/dv against finite differences
    for &v in &[-3.0, -0.5, 0.0, 0.2, 0.5] {
        let num = fd(|x| rigid_tau(&p, 100.0, x).0, v, 1e-7);
        assert_close(rigid_tau(&p, 100.0, v).1, num, 1e-6, 1e-6);
    }
}

// ---------------------------------------------------------------- equilibrium

#[test]
fn equilibrium_residual_is_tiny() {
    for p in [
        p(),
        Params {
            lts: 0.5 * LMOPT,
            ..p()
        },
        Params { c1: 0.0, ..p() },
    ] {
        for &l in &[0.1, 0.13, 0.14145, 0.16, 0.185, 0.2, 0.25, 0.3] {
            for &a in &[0.0, 0.05, 0.5, 1.0] {
                let lm = equilibrium_muscle_length(&p, l, a);
                assert!(lm.is_finite());
                assert!(lm <= l - p.lts + 1e-15);
                let v = muscle_velocity(&p, lm, l, a);
                assert!(v.abs() < 1e-9, "p {p:?} l {l} a {a}: lm {lm} v {v}");
            }
        }
    }
}

#[test]
fn equilibrium_conventions() {
    let p = p();
    // inactive, L - LTs <= LMopt: tendon just taut
    for &l in &[0.05, 0.1, LMOPT + LTS] {
        assert_eq!(equilibrium_muscle_length(&p, l, 0.0), l - LTS);
    }
    // inactive, L - LTs > LMopt: FT(L - LM) = FPE(LM), unique, LMopt < LM < L - LTs
    let l = 1.3 * LMOPT + LTS;
    let lm = equilibrium_muscle_length(&p, l, 0.0);
    assert!(lm > LMOPT && lm < l - LTS);
    assert_close(tendon_force(&p, l - lm), passive_force(&p, lm), 1e-9, 1e-9);
    // C1 = 0, inactive, stretched: tendon just taut as well
    let q = Params { c1: 0.0, ..p };
    assert_eq!(equilibrium_muscle_length(&q, l, 0.0), l - LTS);
    // fully active at L = LMopt + LT0: LM = LMopt (tau = tau0 = F0)
    let lm = equilibrium_muscle_length(&p, LMOPT + LT0, 1.0);
    assert_close(lm, LMOPT, 1e-9, 0.0);
    // active, slack at rest: the muscle takes up the slack (LM < L - LTs), FT = tau0
    let l = 0.8 * LMOPT + LTS;
    let lm = equilibrium_muscle_length(&p, l, 1.0);
    assert!(lm < l - LTS);
    assert_close(
        tendon_force(&p, l - lm),
        F0 * force_length(&p, lm),
        1e-9,
        0.0,
    );
    // thesis isometric twitch set-up: LTs = 0.5 LMopt, L = LMopt + LTs, a = 0
    let t = Params {
        lts: 0.5 * LMOPT,
        ..p
    };
    assert_eq!(equilibrium_muscle_length(&t, 1.5 * LMOPT, 0.0), LMOPT);
    // default start value totalLength = 0.14145 = LMopt + LTs
    assert_close(
        equilibrium_muscle_length(&p, 0.14145, 0.0),
        LMOPT,
        1e-12,
        0.0,
    );
}

#[test]
fn equilibrium_degenerate_lengths() {
    let p = p();
    // L <= LTs: LM <= 0 returned, finite; inactive -> L - LTs
    assert_eq!(equilibrium_muscle_length(&p, 0.01, 0.0), 0.01 - LTS);
    let lm = equilibrium_muscle_length(&p, 0.01, 1.0);
    assert!(lm <= 0.01 - LTS && lm.is_finite());
    assert!(muscle_velocity(&p, lm, 0.01, 1.0).abs() < 1e-9);
    for &l in &[-1e300, -1.0, 0.0, 1e-3, 2.0, 1e3, 1e300] {
        for &a in &[0.0, 0.5, 1.0, -3.0, 7.0] {
            let lm = equilibrium_muscle_length(&p, l, a);
            assert!(lm.is_finite(), "{l} {a}");
        }
    }
    // stretched far beyond physiology: still an equilibrium
    let lm = equilibrium_muscle_length(&p, 0.4, 1.0);
    assert!(muscle_velocity(&p, lm, 0.4, 1.0).abs() < 1e-9);
}

#[test]
fn equilibrium_picks_the_largest_root() {
    // a very compliant, long tendon and a long muscle: h is not monotone on the
    // descending limb and has three roots; the largest one is returned (the
    // equilibrium reached by activating the relaxed, just-taut muscle)
    let p = Params {
        eps0: 1.0,
        lts: 0.1,
        c1: 0.0,
        ..p()
    };
    for &l in &[0.312, 0.32, 0.328] {
        let hi = l - p.lts;
        let n = 4000;
        let mut roots = Vec::new();
        let mut prev = equilibrium_residual(&p, 0.0, l, 1.0).0;
        for i in 1..=n {
            let x = hi * i as f64 / n as f64;
            let h = equilibrium_residual(&p, x, l, 1.0).0;
            if (h >= 0.0) != (prev >= 0.0) {
                roots.push(x);
            }
            prev = h;
        }
        assert_eq!(roots.len(), 3, "{l}: {roots:?}");
        let lm = equilibrium_muscle_length(&p, l, 1.0);
        assert!(muscle_velocity(&p, lm, l, 1.0).abs() < 1e-9);
        assert!(
            (lm - roots[2]).abs() <= hi / n as f64,
            "{l}: {lm} vs {roots:?}"
        );
        // stable from above: the muscle shortens towards it
        assert!(muscle_velocity(&p, lm + 1e-4, l, 1.0) < 0.0);
    }
}

// ---------------------------------------------------------------- robustness

#[test]
fn no_nan_over_extreme_grid() {
    let vals = [
        -1e300, -1e30, -1e6, -1.0, -1e-3, 0.0, 1e-12, 1e-3, 0.01845, 0.05, 0.123, 0.14145, 0.2,
        0.5, 1.0, 10.0, 1e6, 1e30, 1e300,
    ];
    let acts = [0.0, 1e-9, 0.5, 1.0, -1.0, 2.0];
    let ps = [
        p(),
        Params { c2: 0.0, ..p() },
        Params { c1: 0.0, ..p() },
        Params { jt: 800.0, ..p() },
    ];
    let mut n = 0;
    for p in &ps {
        for &lm in &vals {
            for &l in &vals {
                for &a in &acts {
                    let v = muscle_velocity(p, lm, l, a);
                    let (d1, d2) = muscle_velocity_partials(p, lm, l, a);
                    assert!(
                        v.is_finite() && d1.is_finite() && d2.is_finite(),
                        "{lm} {l} {a}: {v} {d1} {d2}"
                    );
                    for &ld in &[-1e300, -1.0, 0.0, 0.27675, 0.3075, 1.0, 1e300] {
                        let s = elastic_state(p, lm, l, ld, a);
                        let r = rigid_state(p, l, ld, a);
                        for x in [s.lm, s.lt, s.lm_dot, s.lt_dot, s.ft, s.fm, s.fpe, s.fd] {
                            assert!(x.is_finite(), "elastic {lm} {l} {ld} {a}: {s:?}");
                        }
                        for x in [r.lm, r.lt, r.lm_dot, r.lt_dot, r.ft, r.fm, r.fpe, r.fd] {
                            assert!(x.is_finite(), "rigid {l} {ld} {a}: {r:?}");
                        }
                        assert!(r.ft >= 0.0);
                        n += 1;
                    }
                }
            }
            for f in [
                tendon_force,
                tendon_stiffness,
                passive_force,
                passive_stiffness,
                passive_energy,
                force_length,
                force_length_slope,
            ] {
                assert!(f(p, lm).is_finite());
            }
        }
    }
    assert!(n > 10_000);
}

#[test]
fn tendon_length_at_force_inverts_the_tendon_law() {
    let p = Params::default();
    for g in [0.0, 1e-6, 0.01, 0.3, 1.0, 5.0, 500.0, 2000.0] {
        let ft = g * p.f0;
        let lt = tendon_length_at_force(&p, ft);
        let back = tendon_force(&p, lt);
        assert!(
            (back - ft).abs() <= 1e-9 * ft.max(1.0),
            "FT {ft}: LT {lt} gives {back}"
        );
    }
    assert_eq!(tendon_length_at_force(&p, 0.0), p.lts);
    // F0 at LT0 (4.5)
    assert!((tendon_length_at_force(&p, p.f0) - p.lt0()).abs() < 1e-15);
}

/// The dissipation of the clutch model (docs/clutch-law.md): (3.24) with (3.25), (3.30)
/// is D = ζ v² + FM (v + vmax) = v τ + vmax FM >= 0, τ from the evolution law (3.38),
/// τ = (β τ0 + α v)/(β − v). Normalised with s = v/vmax, q = fL φ (τ0 = q F0):
/// D/(F0 vmax) = s k (q + s)/(k − s) + FM/F0 for s in [−1, k).
fn dissipation(k: f64, q: f64, s: f64, cubic: bool) -> f64 {
    let tau = k * (q + s) / (k - s);
    let fm = if cubic {
        q * (1.0 + s).powi(3)
    } else {
        q * (1.0 + s)
    };
    s * tau + fm
}

#[test]
fn linear_clutch_dissipates_cubic_clutch_does_not_everywhere() {
    let grid = |k: f64| {
        (0..=100).flat_map(move |i| {
            (0..=2000).map(move |j| {
                let q = i as f64 / 100.0;
                let s = -1.0 + (k * 0.999 + 1.0) * j as f64 / 2000.0;
                (q, s)
            })
        })
    };
    // (3.26): D >= 0 everywhere the evolution law reaches, for any Hill curvature
    for k in [0.1, 0.25, 0.5, 1.0] {
        let min = grid(k)
            .map(|(q, s)| dissipation(k, q, s, false))
            .fold(f64::INFINITY, f64::min);
        assert!(min >= -1e-15, "k {k}: {min}");
    }
    // (3.27) with the evolution law (3.38): D < 0 in fast shortening of a strongly
    // activated muscle at the thesis' k = 0.25 (worst at q = 1, s = -0.76) ...
    let k = 0.25;
    let (mut worst, mut at) = (f64::INFINITY, (0.0, 0.0));
    for (q, s) in grid(k) {
        let d = dissipation(k, q, s, true);
        if d < worst {
            (worst, at) = (d, (q, s));
        }
    }
    assert!(worst < -0.031 && worst > -0.032, "{worst}");
    assert!(
        (at.0 - 1.0).abs() < 1e-12 && (at.1 + 0.76).abs() < 0.01,
        "{at:?}"
    );
    // ... but not for q = fL phi <= 0.8, nor while lengthening or isometric (s >= 0)
    for (q, s) in grid(k) {
        if q <= 0.8 || s >= 0.0 {
            assert!(dissipation(k, q, s, true) >= 0.0, "q {q}, s {s}");
        }
    }
}

#[test]
fn cubic_clutch_force_is_scaled_as_the_linear_one() {
    let p = Params::default();
    let (fl, a) = (0.8, 0.6);
    // the isometric maximum is the same F0 fL phi (3.29)
    let lin0 = clutch_force(&p, fl, a, 0.0);
    assert!((clutch_force_cubic(&p, fl, a, 0.0) - lin0).abs() < 1e-12 * lin0);
    assert_eq!(clutch_force_cubic(&p, fl, a, -p.vmax), 0.0);
    assert_eq!(clutch_force_cubic(&p, fl, a, -1.5 * p.vmax), 0.0);
    for v in [-0.9, -0.3, 0.2, 0.5] {
        let r = 1.0 + v / p.vmax;
        let want = p.f0 * fl * a * r * r * r;
        assert!((clutch_force_cubic(&p, fl, a, v) - want).abs() < 1e-12 * want);
    }
}

/// zeta vmax / F0 of (3.30) in the steady state of (3.38): (tau + alpha)/beta minus the
/// clutch's slope term, kappa (3 vmax^2 + 3 vmax v + v^2) for the cubic law (3.27) with
/// kappa_hat = F0/vmax^3, kappa for the linear law (3.26). q = fL a, s = v/vmax.
fn zeta(k: f64, q: f64, s: f64, cubic: bool) -> f64 {
    let clutch = if cubic {
        q * (3.0 + 3.0 * s + s * s)
    } else {
        q
    };
    (q + k) / (k - s) - clutch
}

/// The smallest q = fL a at which zeta <= 0 somewhere on s in [-1, 0] (None: never).
fn zeta_threshold(k: f64, cubic: bool) -> Option<f64> {
    let fails =
        |q: f64| (0..=20_000).any(|i| zeta(k, q, -1.0 + i as f64 / 20_000.0, cubic) < -1e-12);
    if !fails(1.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if fails(m) {
            hi = m;
        } else {
            lo = m;
        }
    }
    Some(hi)
}

#[test]
fn thesis_condition_zeta_positive_fails_for_the_cubic_clutch_above_q_0_77() {
    // linear clutch: zeta > 0 for every q in [0, 1) and every shortening speed
    for k in [0.1, 0.25, 0.5, 1.0] {
        assert_eq!(zeta_threshold(k, false), None, "linear, k = {k}");
    }
    // cubic clutch at the thesis' k = 0.25: zeta <= 0 from q = fL a = 0.766 (issue: 0.77)
    let q = zeta_threshold(0.25, true).expect("cubic zeta fails somewhere");
    assert!((q - 0.766).abs() < 1e-3, "threshold q = {q}");
    // below it zeta > 0 everywhere, above it not (e.g. q = 1, s = -0.5: 1.6667 - 1.75 < 0)
    assert!(zeta(0.25, 1.0, -0.5, true) < 0.0);
    assert!((0..=1000).all(|i| zeta(0.25, 0.7, -i as f64 / 1000.0, true) > 0.0));
}
