//! The model against published muscle data (docs/validation.md): each test takes the
//! published value and its range from the paper, not from the model, and checks where
//! law 2 (and, for contrast, the thesis' law 1) lands.
//!
//! Walking rows (Achilles force, fascicle excursion) are tested in
//! tools/cosim/tests/experiments.rs on the gait replay.

use hill_physics::{
    rigid_tau_partials, tendon_force, tendon_length_at_force, ForceVelocityLaw, Law2, Params,
};

fn law2() -> Params {
    Params {
        law: ForceVelocityLaw::EccentricSaturating,
        ..Params::default()
    }
}

/// Katz (1939), Thelen (2003, `Flen` = 1.8), Millard et al. (2013, 1.4): a lengthening
/// muscle at full activation saturates at 1.4 ... 1.8 F0. Law 2 with its defaults
/// (Fecc = 1.8, fibre damping 0.1 F0 per vmax) stays within that band plus the damper's
/// 0.1 F0 at s = 1; the thesis' law 1 leaves it before s = 0.2 (its pole at s = k).
#[test]
fn eccentric_plateau_katz_1939() {
    let (p1, p2) = (Params::default(), law2());
    let law = Law2::new(&p2);
    for s in [0.2, 0.5, 1.0] {
        let (tau, _, _) = law.tau(p2.f0, s * p2.vmax);
        let f = tau / p2.f0;
        assert!((1.4..=1.8 + 0.1 * s).contains(&f), "law 2, s {s}: {f} F0");
    }
    // fast stretch: the active part alone (without the damper) stays at or below 1.8
    let s = 5.0;
    let (tau, _, _) = law.tau(p2.f0, s * p2.vmax);
    let active = tau / p2.f0 - p2.damping * s;
    assert!((1.4..=1.8).contains(&active), "law 2 active part {active}");
    let (tau1, _, _) = rigid_tau_partials(&p1, p1.f0, 0.2 * p1.vmax);
    assert!(
        tau1 / p1.f0 > 1.8 + 0.1,
        "law 1 at s = 0.2: {}",
        tau1 / p1.f0
    );
}

/// Least-squares fit of Hill's (1938) hyperbola `(P + a)(v + b) = (P0 + a) b`, written
/// with A = a/P0 and the unloaded speed v0 = b/A as `P/P0 = A (1 + A) v0/(v + A v0) - A`,
/// to forces `f` (P/P0) at shortening speeds `v` (> 0): the best A on a grid of 0.001.
fn hill_a_over_p0(v: &[f64], f: &[f64], v0: f64) -> f64 {
    let cost = |a: f64| -> f64 {
        v.iter()
            .zip(f)
            .map(|(&v, &f)| (a * (1.0 + a) * v0 / (v + a * v0) - a - f).powi(2))
            .sum()
    };
    (1..5000)
        .map(|i| i as f64 * 1e-3)
        .min_by(|x, y| cost(*x).total_cmp(&cost(*y)))
        .unwrap()
}

/// The shortening branch's active force (damper taken off) over P0 = F0 a at fL = 1, at
/// speeds s vmax for s in (-0.95, 0): (shortening speeds, P/P0, unloaded speed).
fn shortening_branch(p: &Params, a: f64) -> (Vec<f64>, Vec<f64>, f64) {
    let law = Law2::new(p);
    let tau = |s: f64| -> f64 {
        let t = if p.law == ForceVelocityLaw::Thesis {
            rigid_tau_partials(p, a * p.f0, s * p.vmax).0
        } else {
            law.tau(a * p.f0, s * p.vmax).0
        };
        let damper = if p.law == ForceVelocityLaw::Thesis {
            0.0
        } else {
            p.damping * s * p.f0
        };
        (t - damper) / (a * p.f0)
    };
    // the unloaded speed: the zero of the active force (bisection over s in (-1, 0))
    let (mut lo, mut hi) = (-1.0, 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tau(mid) > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    let v0 = -lo * p.vmax;
    let ss: Vec<f64> = (1..20).map(|i| -0.05 * i as f64 * v0 / p.vmax).collect();
    let v = ss.iter().map(|s| -s * p.vmax).collect();
    let f = ss.iter().map(|&s| tau(s)).collect();
    (v, f, v0)
}

/// Hill (1938): a/P0 ≈ 0.25 (frog sartorius; 0.15–0.4 across muscles). Law 2 keeps the
/// hyperbola's shape at every activation (alpha = k tau0): a/P0 = 0.25 at a = 1, 0.5 and
/// 0.1 and an unloaded speed of vmax; law 1 has it only at a = 1 (its viscous part does
/// not scale with activation: a/P0 = k/a and v0 = a vmax).
#[test]
fn hill_constant_hill_1938() {
    for a in [1.0, 0.5, 0.1] {
        let (v, f, v0) = shortening_branch(&law2(), a);
        let fit = hill_a_over_p0(&v, &f, v0);
        assert!((0.2..=0.3).contains(&fit), "law 2, a {a}: a/P0 = {fit}");
        assert!(
            (v0 / law2().vmax - 1.0).abs() < 1e-9,
            "law 2, a {a}: v0 {v0}"
        );
    }
    let p1 = Params::default();
    let (v, f, v0) = shortening_branch(&p1, 1.0);
    assert!((0.2..=0.3).contains(&hill_a_over_p0(&v, &f, v0)));
    let (v, f, v0) = shortening_branch(&p1, 0.1);
    let fit = hill_a_over_p0(&v, &f, v0);
    assert!(
        (fit - 2.5).abs() < 0.01,
        "law 1 at a = 0.1: a/P0 = {fit} (k/a = 2.5)"
    );
    assert!(
        (v0 / p1.vmax - 0.1).abs() < 1e-6,
        "law 1 at a = 0.1: v0 {v0}"
    );
}

/// Strain of the tendon (4.5)-(4.6) at force ft, found from the law's forward form (a
/// bisection on tendon_force), in % of LTs.
fn strain_pct_at(p: &Params, ft: f64) -> f64 {
    let (mut lo, mut hi) = (p.lts, p.lts * 1.5);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tendon_force(p, mid) < ft {
            lo = mid
        } else {
            hi = mid
        }
    }
    100.0 * (0.5 * (lo + hi) - p.lts) / p.lts
}

/// Maganaris & Paul (2002), human gastrocnemius tendon in vivo: 0.8 % strain at 87.5 N
/// and 4.9 % at 875 N. With Gait10dof18musc's gastrocnemius (F0 2500 N, eps0 0.049,
/// JT 3: OpenSim's tendon strain at F0) the exponential tendon (4.6) gives 0.84 % at
/// 87.5 N, inside, but 3.33 % at 875 N: stiffer than the tendon in vivo at a third of
/// F0 (the law reaches eps0 only at F0; the in-vivo tendon is more compliant at mid
/// forces). Zajac (1989): 3.3 % at F0; the law gives eps0 exactly, 4.9 % here and 5.3 %
/// for the thesis' brachialis (Table 4.1): both parameter values, used as given.
#[test]
fn tendon_strain_maganaris_paul_2002_and_zajac_1989() {
    let gastroc = Params {
        f0: 2500.0,
        lm_opt: 0.0601,
        lts: 0.3906,
        eps0: 0.049,
        jt: 3.0,
        ..law2()
    };
    gastroc.validate().unwrap();
    let low = strain_pct_at(&gastroc, 87.5);
    assert!((0.6..=1.0).contains(&low), "87.5 N: {low} %");
    let high = strain_pct_at(&gastroc, 875.0);
    assert!(
        high < 4.9 - 1.0,
        "875 N: {high} % (documented: stiffer than in vivo)"
    );
    // by hand: (4.6) solved for the strain, eps0 ln(1 + FT (e^JT - 1)/F0)/JT
    let hand = 100.0 * 0.049 * (1.0 + 875.0 * 3f64.exp_m1() / 2500.0).ln() / 3.0;
    assert!((high - hand).abs() < 1e-9, "875 N: {high} % vs {hand} %");
    // the inverse used by the initialisation agrees with the forward law
    let lt = tendon_length_at_force(&gastroc, 875.0);
    assert!((100.0 * (lt - gastroc.lts) / gastroc.lts - high).abs() < 1e-9);
    // strain at F0 is eps0 by (4.5)
    for p in [gastroc, Params::default()] {
        let at_f0 = strain_pct_at(&p, p.f0);
        assert!((at_f0 - 100.0 * p.eps0).abs() < 1e-9, "{at_f0} %");
    }
}
