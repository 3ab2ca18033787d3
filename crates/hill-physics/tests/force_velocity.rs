//! The force–velocity laws (docs/force-velocity.md) through the crate's public API:
//! the dissipation inequality (3.24) of law 2 from the rigid and the elastic side, the
//! closed-form inverse, the absence of a pole, the model's steady-state figures, the
//! analytic Jacobians against differences, the pennation geometry, and the thesis law
//! (3.38) bit for bit without pennation.
//!
//! The table of steady-state forces in docs/force-velocity.md is printed by
//! `cargo test -p hill-physics --test force_velocity -- --nocapture`.

use hill_physics::{
    clutch_force, clutch_force_law2, elastic_state, force_length, fv_shape, passive_force,
    rigid_force_partials, rigid_state, rigid_state_at, rigid_tau_partials, tendon_force,
    tendon_length_at_force, ForceVelocityLaw, Geometry, Kernel, Law2, Params, DAMPING_FLOOR,
    FLOOR_BAND, SIN_ALPHA_MAX,
};

const EPS: f64 = f64::EPSILON;

fn law2() -> Params {
    Params {
        law: ForceVelocityLaw::EccentricSaturating,
        ..Params::default()
    }
}

/// Parameter variants of law 2: several k, Fecc, Se, d (all valid).
fn law2_variants() -> Vec<Params> {
    let mut v = Vec::new();
    for k in [0.05, 0.25, 1.0, 4.0] {
        for fecc in [1.05, 1.8, 4.0] {
            for se in [0.3, 1.0, 2.0, 8.0] {
                for d in [0.0, 0.1, 2.0] {
                    let p = Params {
                        k,
                        fecc,
                        se,
                        damping: d,
                        ..law2()
                    };
                    p.validate().unwrap();
                    v.push(p);
                }
            }
        }
    }
    v
}

/// Both addends of (3.24) at speed v with net fibre force tau and clutch force fm,
/// each required >= 0 to rounding: (FD v, FM (v + vmax)).
fn check_dissipation(p: &Params, tau: f64, fm: f64, v: f64, what: &str) {
    let fd = tau - fm;
    let damper = fd * v;
    let clutch = fm * (v + p.vmax);
    let tol = 8.0 * EPS * (tau.abs() + fm.abs()) * (v.abs() + p.vmax);
    assert!(
        damper >= -tol,
        "{what}: FD v = {damper} < 0 (tau {tau}, FM {fm}, v {v}, {p:?})"
    );
    assert!(
        clutch >= -tol,
        "{what}: FM (v + vmax) = {clutch} < 0 (tau {tau}, FM {fm}, v {v}, {p:?})"
    );
}

#[test]
fn dissipation_rigid_side() {
    let mut n = 0;
    for p in law2_variants() {
        let law = Law2::new(&p);
        for a in [0.0, 0.01, 0.3, 1.0] {
            for fl in [1.0, 0.4] {
                let tau0 = p.f0 * fl * a;
                for i in -300..=300 {
                    let v = 0.01 * i as f64 * p.vmax;
                    let (tau, _, _) = law.tau(tau0, v);
                    let fm = clutch_force_law2(&p, tau0, v);
                    check_dissipation(&p, tau, fm, v, "rigid, Law2::tau");
                    n += 1;
                }
            }
        }
    }
    assert!(n > 300_000);
    // the same through the rigid-mode state (FD = FT/cos - FPE - FM), with pennation
    for penn0 in [0.0, 0.3] {
        let p = Params { penn0, ..law2() };
        let geo = Geometry::new(&p);
        for lm in [0.08, 0.1, 0.123, 0.14] {
            for a in [0.0, 0.2, 1.0] {
                for i in -300..=300 {
                    let v = 0.01 * i as f64 * p.vmax;
                    let g = geo.at(lm);
                    let l = p.lts + g.proj;
                    let s = rigid_state_at(&p, p.lts, l, v * g.inv_cos, a);
                    assert!((s.lm - lm).abs() < 1e-14 && (s.lm_dot - v).abs() < 1e-12);
                    check_dissipation(&p, s.fm + s.fd, s.fm, s.lm_dot, "rigid_state_at");
                }
            }
        }
    }
}

#[test]
fn dissipation_elastic_side() {
    for p in law2_variants() {
        let law = Law2::new(&p);
        for a in [0.0, 0.01, 0.3, 1.0] {
            let tau0 = p.f0 * a;
            for i in -200..=200 {
                // net fibre force from -10 F0 to 10 F0, and huge either way
                let x = 0.05 * i as f64;
                for tau in [x * p.f0, x.signum() * 1e6 * p.f0] {
                    let (v, _, _) = law.velocity(tau, tau0);
                    assert!(v.is_finite());
                    let fm = clutch_force_law2(&p, tau0, v);
                    check_dissipation(&p, tau, fm, v, "elastic, Law2::velocity");
                }
            }
        }
    }
    // through the Kernel's elastic state, with pennation and into the fibre's floor band
    for penn0 in [0.0, 0.3] {
        let p = Params { penn0, ..law2() };
        let k = Kernel::new(&p);
        let geo = *k.geometry();
        let mut lms: Vec<f64> = (0..=40).map(|i| 0.05 + 0.0025 * i as f64).collect();
        lms.extend((0..=10).map(|i| geo.lm_min + 0.1 * i as f64 * geo.band));
        for &lm in &lms {
            for j in -10..=30 {
                let ft = 0.1 * j as f64 * p.f0;
                let l = geo.at(lm).proj + tendon_length_at_force(&p, ft.max(0.0)) - 0.001;
                for a in [0.0, 0.05, 0.5, 1.0] {
                    let s = k.elastic_state(&p, lm, l, 0.0, a);
                    check_dissipation(&p, s.fm + s.fd, s.fm, s.lm_dot, "Kernel::elastic_state");
                }
            }
        }
    }
}

#[test]
fn inverse_consistency() {
    for p in law2_variants() {
        let law = Law2::new(&p);
        for a in [0.0, 1e-3, 0.03, 0.5, 1.0] {
            let tau0 = p.f0 * a;
            for i in -300..=300 {
                let v = 0.01 * i as f64 * p.vmax;
                let (tau, dtau_dv, dtau_dtau0) = law.tau(tau0, v);
                let (v1, dv_dtau, dv_dtau0) = law.velocity(tau, tau0);
                // the inverse's error is the force's rounding over the slope
                let tol = 16.0 * EPS * (tau.abs() + tau0) / dtau_dv + 4.0 * EPS * v.abs();
                assert!(
                    (v1 - v).abs() <= tol,
                    "velocity(tau({v})) = {v1}, tau0 {tau0}, {p:?}"
                );
                // the two Jacobians are each other's inverse (same branch)
                assert!((dv_dtau * dtau_dv - 1.0).abs() < 1e-9, "{v} {p:?}");
                assert!(
                    (dv_dtau0 + dtau_dtau0 / dtau_dv).abs() < 1e-9 * (1.0 + dv_dtau0.abs()),
                    "{v} {p:?}"
                );
            }
        }
    }
}

#[test]
fn no_pole() {
    for p in law2_variants() {
        let law = Law2::new(&p);
        let c = law.c;
        let c_hand = p.damping.max(DAMPING_FLOOR) * p.f0 / p.vmax;
        assert!((c - c_hand).abs() <= 2.0 * EPS * c_hand);
        for a in [0.0, 0.03, 1.0] {
            let tau0 = p.f0 * a;
            // lengthening: bounded by the plateau and the damper, up to 1e6 vmax
            for i in 1..=120 {
                let v = p.vmax * 10f64.powf(-6.0 + 0.1 * i as f64);
                let (tau, dtau, _) = law.tau(tau0, v);
                assert!(tau.is_finite() && dtau.is_finite() && dtau >= c);
                assert!(
                    tau <= p.fecc * tau0 + c * v.abs() + 4.0 * EPS * tau.abs() && tau >= tau0,
                    "tau({v}) = {tau} beyond Fecc tau0 + c v, {p:?}"
                );
                let (g, dg) = fv_shape(&p, v);
                assert!(g <= p.fecc && dg >= 0.0);
                // shortening: g in (-k, 1]
                let (g, dg) = fv_shape(&p, -v);
                assert!(g <= 1.0 && g >= -p.k && dg >= 0.0, "g({}) = {g}", -v);
            }
            // the elastic inverse: finite with a slope <= 1/c for every force magnitude
            for e in -3..=100 {
                for sign in [-1.0, 1.0] {
                    let tau = sign * p.f0 * 10f64.powi(e);
                    let (v, dv_dtau, dv_dtau0) = law.velocity(tau, tau0);
                    assert!(
                        v.is_finite() && dv_dtau.is_finite() && dv_dtau0.is_finite(),
                        "velocity({tau}, {tau0}) = {v}"
                    );
                    assert!(dv_dtau > 0.0 && dv_dtau <= (1.0 + 1e-12) / c);
                    assert_eq!(v > 0.0, tau > tau0, "sign of v at tau {tau}, tau0 {tau0}");
                }
            }
        }
    }
}

/// tau/F0 of law 2 at fL = 1, activation a, s = v/vmax, by hand from the formulas of
/// docs/force-velocity.md (FV-1..FV-3), not from the crate.
fn law2_by_hand(p: &Params, a: f64, s: f64) -> f64 {
    let (k, fecc, se, d) = (p.k, p.fecc, p.se, p.damping.max(1e-3));
    let q = a; // tau0 / F0
    let g = if s <= 0.0 {
        (k + k * s) / (k - s)
    } else {
        let be = k * (fecc - 1.0) / (se * (1.0 + k)); // beta_e / vmax
        (be + fecc * s) / (be + s)
    };
    q * g + d * s
}

/// tau/F0 of the thesis law (3.38) solved for tau at fL = 1: k (q + s)/(k - s).
fn law1_by_hand(p: &Params, a: f64, s: f64) -> f64 {
    p.k * (a + s) / (p.k - s)
}

#[test]
fn model_figures_and_thesis_pole() {
    let p = law2();
    let law = Law2::new(&p);
    let kern = Kernel::new(&p);
    let lm = p.mu; // fL = 1, FPE = 0
    assert_eq!(force_length(&p, lm), 1.0);
    assert_eq!(passive_force(&p, lm), 0.0);
    for (s, fig) in [(0.1, 1.45), (0.2, 1.59), (0.5, 1.74), (1.0, 1.84)] {
        let hand = law2_by_hand(&p, 1.0, s);
        assert!(
            (hand - fig).abs() < 0.005,
            "s {s}: {hand} F0, the model says {fig}"
        );
        let (tau, _, _) = law.tau(p.f0, s * p.vmax);
        assert!(
            (tau / p.f0 - hand).abs() < 1e-12,
            "s {s}: {} vs {hand}",
            tau / p.f0
        );
        let (tau_r, _, _) = rigid_tau_partials(&p, p.f0, s * p.vmax);
        assert_eq!(tau_r, tau);
        // rigid-mode state: FT = FPE + tau with FPE = 0
        let ft = rigid_state(&p, p.lts + lm, s * p.vmax, 1.0).ft;
        assert!((ft / p.f0 - hand).abs() < 1e-12);
        // elastic mode: that tendon force makes the fibre lengthen at s vmax
        let l = lm + tendon_length_at_force(&p, hand * p.f0);
        let v = kern.velocity(lm, l, 1.0);
        assert!(
            (v / p.vmax - s).abs() < 1e-9,
            "s {s}: elastic gives {}",
            v / p.vmax
        );
    }
    // and the shortening branch: Hill's curve with alpha = k tau0 has g(-vmax) = 0, so
    // s = -1 at tau = -d F0 (the damper's share)
    // at every activation
    let tau = -p.damping * p.f0;
    for a in [0.0, 0.03, 0.5, 1.0] {
        let v = law.velocity(tau, a * p.f0).0;
        assert!((v + p.vmax).abs() < 1e-12 * p.vmax, "a {a}: {v}");
    }

    // the thesis law is unchanged: 1.83 F0 at s = 0.1, 6.0 at 0.2, the pole at s = k
    // continued linearly beyond 0.9 k (docs/regularisation.md): 149.75 F0 at 0.5
    let p1 = Params::default();
    assert_eq!(p1.law, ForceVelocityLaw::Thesis);
    for (s, fig) in [(0.1, 1.8333333333333333), (0.2, 6.0), (0.5, 149.75)] {
        let (tau, _, _) = rigid_tau_partials(&p1, p1.f0, s * p1.vmax);
        assert!(
            (tau / p1.f0 - fig).abs() < 1e-9,
            "law 1, s {s}: {}",
            tau / p1.f0
        );
        if s < 0.9 * p1.k {
            assert!((law1_by_hand(&p1, 1.0, s) - fig).abs() < 1e-12);
        }
    }
    // the pole sits at v = k vmax whatever the activation: at a = 0.03, s = 0.2 a
    // relaxed fibre resists with more than F0
    assert!(law1_by_hand(&p1, 0.03, 0.2) > 1.1);
    let (tau, _, _) = rigid_tau_partials(&p1, 0.03 * p1.f0, 0.2 * p1.vmax);
    assert!((tau / p1.f0 - 1.15).abs() < 1e-12);
}

#[test]
fn steady_state_force_table() {
    let ss = [-1.0, -0.75, -0.5, -0.25, -0.1, 0.0, 0.1, 0.2, 0.5, 1.0];
    let p1 = Params::default();
    let p2 = law2();
    let law = Law2::new(&p2);
    println!("tau/F0 at fL = 1, defaults (k = 0.25, Fecc = 1.8, Se = 2, d = 0.1)");
    println!("| s = v/vmax | law 1, a = 1 | law 2, a = 1 | law 1, a = 0.03 | law 2, a = 0.03 |");
    println!("|---:|---:|---:|---:|---:|");
    for &s in &ss {
        let mut row = format!("| {s} ");
        for a in [1.0, 0.03] {
            let tau0 = p1.f0 * a;
            let (t1, _, _) = rigid_tau_partials(&p1, tau0, s * p1.vmax);
            let (t2, _, _) = law.tau(tau0, s * p2.vmax);
            let (t1, t2) = (t1 / p1.f0, t2 / p2.f0);
            // law 1: the exact (3.38) up to 0.9 k, its continuation beyond
            if s <= 0.9 * p1.k {
                assert!((t1 - law1_by_hand(&p1, a, s)).abs() < 1e-12);
            }
            assert!((t2 - law2_by_hand(&p2, a, s)).abs() < 1e-12, "s {s}, a {a}");
            row += &format!("| {t1:.4} | {t2:.4} ");
        }
        // column order: law 1 a=1, law 2 a=1, law 1 a=0.03, law 2 a=0.03
        println!("{row}|");
    }
    // s = -1 at a = 1: both laws give tau = 0 (law 2 plus the damper's -d F0)
    assert!(law1_by_hand(&p1, 1.0, -1.0).abs() < 1e-15);
    assert!((law2_by_hand(&p2, 1.0, -1.0) + 0.1).abs() < 1e-15);
}

/// The default parameters with both laws, without and with pennation (alpha0 = 0.3).
fn law_and_pennation_params() -> Vec<Params> {
    let laws = [
        ForceVelocityLaw::Thesis,
        ForceVelocityLaw::EccentricSaturating,
    ];
    laws.iter()
        .flat_map(|&law| {
            [0.0, 0.3].map(|penn0| Params {
                law,
                penn0,
                ..Params::default()
            })
        })
        .collect()
}

/// Central difference of f at x with step h.
fn diff(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

fn close(an: f64, fd: f64, scale: f64) -> bool {
    (an - fd).abs() <= 2e-5 * (an.abs().max(fd.abs()) + scale)
}

#[test]
fn kernel_jacobian_against_differences() {
    let mut n = 0;
    for p in law_and_pennation_params() {
        let k = Kernel::new(&p);
        let geo = *k.geometry();
        for lm in [0.07, 0.09, 0.11, 0.135, 0.16] {
            assert!(lm > geo.lm_min + geo.band);
            for ftf in [0.2, 0.6, 1.0, 1.4] {
                let l = geo.at(lm).proj + tendon_length_at_force(&p, ftf * p.f0);
                for a in [0.2, 0.7, 0.95] {
                    let (v, d_lm, d_l) = k.velocity_and_partials(lm, l, a);
                    assert_eq!(v, k.velocity(lm, l, a));
                    if v.abs() < 1e-3 * p.vmax {
                        continue; // law 2's slope jumps at v = 0 (ratio Se)
                    }
                    let d_a = k.velocity_partial_activation(lm, l, a);
                    let h = 1e-7;
                    let f_lm = diff(|x| k.velocity(x, l, a), lm, h);
                    let f_l = diff(|x| k.velocity(lm, x, a), l, h);
                    let f_a = diff(|x| k.velocity(lm, l, x), a, 1e-6);
                    let sc = p.vmax / p.lm_opt;
                    assert!(
                        close(d_lm, f_lm, sc),
                        "dLM {d_lm} {f_lm} {lm} {l} {a} {p:?}"
                    );
                    assert!(close(d_l, f_l, sc), "dL {d_l} {f_l} {lm} {l} {a} {p:?}");
                    assert!(close(d_a, f_a, p.vmax), "da {d_a} {f_a} {lm} {l} {a} {p:?}");
                    n += 1;
                }
            }
        }
    }
    assert!(n > 200, "{n} points checked");
}

#[test]
fn kernel_jacobian_in_the_floor_band() {
    // the fibre's floor: lm_dot = w(LM) v, w linear over the band above lm_min
    for penn0 in [0.0, 0.3] {
        let p = Params { penn0, ..law2() };
        let k = Kernel::new(&p);
        let geo = *k.geometry();
        let lm = geo.lm_min + 0.4 * geo.band;
        // fL = 0.05 there: a tendon force of 0.01 F0 lets the fibre shorten
        let l = geo.at(lm).proj + tendon_length_at_force(&p, 0.01 * p.f0);
        let e = k.evolution(lm, l, 1.0);
        assert!(e.v_law < 0.0);
        assert!((e.lm_dot - 0.4 * e.v_law).abs() < 1e-12 * p.vmax, "{e:?}");
        let (_, d_lm, d_l) = k.velocity_and_partials(lm, l, 1.0);
        let h = 1e-8;
        let f_lm = diff(|x| k.velocity(x, l, 1.0), lm, h);
        let f_l = diff(|x| k.velocity(lm, x, 1.0), l, h);
        let sc = p.vmax / p.lm_opt;
        assert!(close(d_lm, f_lm, sc), "{d_lm} {f_lm}");
        assert!(close(d_l, f_l, sc), "{d_l} {f_l}");
        let d_a = k.velocity_partial_activation(lm, l, 0.9);
        let f_a = diff(|x| k.velocity(lm, l, x), 0.9, 1e-6);
        assert!(close(d_a, f_a, p.vmax), "{d_a} {f_a}");
    }
}

#[test]
fn rigid_force_partials_against_differences() {
    let mut n = 0;
    for p in law_and_pennation_params() {
        let geo = Geometry::new(&p);
        // FT of the rigid state whose fibre has length lm and speed v
        let ft = |lm: f64, v: f64, a: f64| {
            let g = geo.at(lm);
            rigid_state_at(&p, p.lts, p.lts + g.proj, v * g.inv_cos, a).ft
        };
        for lm in [0.07, 0.09, 0.11, 0.135, 0.16] {
            for s in [-1.5, -0.6, -0.2, -0.03, 0.05, 0.15, 0.4, 1.0] {
                let v = s * p.vmax;
                for a in [0.2, 0.7, 0.95] {
                    let (d_lm, d_v, d_a) = rigid_force_partials(&p, lm, v, a);
                    let f_lm = diff(|x| ft(x, v, a), lm, 1e-7);
                    let f_v = diff(|x| ft(lm, x, a), v, 1e-7);
                    let f_a = diff(|x| ft(lm, v, x), a, 1e-6);
                    if ft(lm, v, a) < 1e-3 * p.f0 {
                        assert_eq!((d_lm, d_v, d_a), (0.0, 0.0, 0.0));
                        continue;
                    }
                    let sc = p.f0 / p.lm_opt;
                    assert!(
                        close(d_lm, f_lm, sc),
                        "dLM {d_lm} {f_lm} {lm} {v} {a} {p:?}"
                    );
                    assert!(
                        close(d_v, f_v, p.f0 / p.vmax),
                        "dv {d_v} {f_v} {lm} {v} {a}"
                    );
                    assert!(close(d_a, f_a, p.f0), "da {d_a} {f_a} {lm} {v} {a} {p:?}");
                    n += 1;
                }
            }
        }
    }
    assert!(n > 150, "{n} points checked");
}

#[test]
fn pennation_geometry() {
    let p = Params {
        penn0: 0.3,
        ..law2()
    };
    let geo = Geometry::new(&p);
    let h = p.lm_opt * 0.3f64.sin();
    assert!((geo.h - h).abs() < 1e-16);
    assert!((geo.angle(p.lm_opt) - 0.3).abs() < 1e-15);
    assert_eq!(geo.band, FLOOR_BAND * p.lm_opt);
    let k = Kernel::new(&p);
    for lm in [0.07, 0.1, 0.123, 0.15, 0.2] {
        for ftf in [0.0, 0.5, 1.2] {
            let l = 0.02 + lm * 0.98 + ftf * 1e-3;
            for a in [0.0, 0.5, 1.0] {
                for s in [
                    elastic_state(&p, lm, l, 0.05, a),
                    k.elastic_state(&p, lm, l, 0.05, a),
                ] {
                    let alpha = s.penn;
                    // constant thickness
                    assert!((lm * alpha.sin() - h).abs() < 1e-15, "{s:?}");
                    assert!((s.lt - (l - lm * alpha.cos())).abs() < 1e-15, "{s:?}");
                    assert!((s.ft - tendon_force(&p, s.lt)).abs() < 1e-9 * p.f0);
                    // FT along the tendon, FM + FPE + FD along the fibre
                    let along = s.ft / alpha.cos();
                    assert!(
                        (along - (s.fm + s.fpe + s.fd)).abs() < 1e-12 * (p.f0 + along),
                        "{s:?}"
                    );
                    // the fibre's speed projects on the tendon: dLT/dt = dL/dt - d(LM cos)/dt
                    let dproj = geo.at(lm).dproj;
                    assert!((s.lt_dot - (0.05 - dproj * s.lm_dot)).abs() < 1e-12);
                }
            }
        }
    }
    // the rigid state: LM cos(alpha) = L - LT, FT = (FPE + tau) cos(alpha)
    for (lm, s, a) in [(0.1, 0.2, 1.0), (0.14, -0.3, 0.6)] {
        let g = geo.at(lm);
        let st = rigid_state_at(&p, p.lts, p.lts + g.proj, s * p.vmax * g.inv_cos, a);
        let (tau, _, _) = Law2::new(&p).tau(p.f0 * force_length(&p, lm) * a, s * p.vmax);
        assert!((st.lm - lm).abs() < 1e-15 && (st.lm_dot - s * p.vmax).abs() < 1e-12);
        assert!((st.ft - (passive_force(&p, lm) + tau) * st.penn.cos()).abs() < 1e-9 * p.f0);
        assert!((st.ft / st.penn.cos() - (st.fm + st.fpe + st.fd)).abs() < 1e-9 * p.f0);
    }
}

#[test]
fn minimum_fiber_length() {
    let gauss = (2.0 * 20f64.ln()).sqrt(); // fL = 0.05 at mu -/+ gauss sigma
                                           // defaults: the Gaussian's 5 % point
    let p = Params::default();
    let lmin = p.mu - p.sigma * gauss;
    assert!((p.min_fiber_length() - lmin).abs() < 1e-15);
    assert!((force_length(&p, lmin) - 0.05).abs() < 1e-12);
    assert!((lmin - 0.06150).abs() < 1e-5, "{lmin}");
    // alpha0 = 0.3: the Gaussian still decides, alpha frozen at 36.2 deg below it
    let p3 = Params {
        penn0: 0.3,
        ..Params::default()
    };
    assert_eq!(p3.min_fiber_length(), p.min_fiber_length());
    let a3 = Geometry::new(&p3).angle(0.5 * lmin).to_degrees();
    assert!((a3 - 36.2306).abs() < 1e-4, "{a3}");
    // strong pennation: the angle reaches acos(0.1) first
    let pp = Params {
        penn0: 1.4,
        ..Params::default()
    };
    let lp = pp.lm_opt * 1.4f64.sin() / SIN_ALPHA_MAX;
    assert!(lp > lmin);
    assert!((pp.min_fiber_length() - lp).abs() < 1e-15);
    let geo = Geometry::new(&pp);
    assert_eq!(geo.lm_min, pp.min_fiber_length());
    assert!((geo.angle(lp) - 0.1f64.acos()).abs() < 1e-7);
    // frozen below: the angle, and cos(alpha) in the projection
    assert_eq!(geo.angle(0.5 * lp), geo.angle(lp));
    let (g0, g1) = (geo.at(lp), geo.at(0.5 * lp));
    assert!((g1.cos - g0.cos).abs() < 1e-15 && (g1.proj - 0.5 * lp * g0.cos).abs() < 1e-16);
    // a wide Gaussian: 0.01 LMopt
    let pw = Params {
        mu: 0.05,
        sigma: 0.05,
        ..Params::default()
    };
    assert_eq!(pw.min_fiber_length(), 0.01 * pw.lm_opt);
    // the floor: a shortening fibre is slowed to rest over the band, lengthening is not
    let p2 = law2();
    let k = Kernel::new(&p2);
    let g = *k.geometry();
    for (x, w) in [
        (-0.5, 0.0),
        (0.0, 0.0),
        (0.25, 0.25),
        (0.75, 0.75),
        (1.0, 1.0),
        (2.0, 1.0),
    ] {
        let lm = g.lm_min + x * g.band;
        let short = k.evolution(lm, lm + p2.lts + 0.0002, 1.0);
        assert!(short.v_law < 0.0);
        assert!(
            (short.lm_dot - w * short.v_law).abs() < 1e-12,
            "{x}: {short:?}"
        );
        let long = k.evolution(lm, lm + p2.lts + 0.002, 0.0);
        assert!(
            long.v_law > 0.0 && long.lm_dot == long.v_law,
            "{x}: {long:?}"
        );
    }
}

#[test]
fn thesis_law_bit_identical_without_pennation() {
    let p = Params::default();
    assert_eq!((p.law, p.penn0), (ForceVelocityLaw::Thesis, 0.0));
    let k = Kernel::new(&p);
    let (alpha, beta) = (p.k * p.f0, p.k * p.vmax);
    let mut n = 0;
    for (lm, lt, a) in [
        (0.123, 0.0192, 1.0),
        (0.1, 0.01935, 0.5),
        (0.14, 0.0193, 0.3),
        (0.09, 0.01845, 1.0),
        (0.16, 0.0188, 0.0),
        (0.08, 0.0195, 0.8),
    ] {
        let l = lm + lt;
        let e = k.evolution(lm, l, a);
        // the element laws the Kernel used are the crate's (to rounding)
        assert!((e.ft - tendon_force(&p, l - lm)).abs() <= 1e-12 * p.f0);
        assert!((e.fpe - passive_force(&p, lm)).abs() <= 1e-12 * p.f0);
        assert!((e.fl - force_length(&p, lm)).abs() <= 1e-15);
        // (3.34), (3.35), (3.38) by hand on the same element values
        let tau = e.ft - e.fpe;
        let tau0 = p.f0 * e.fl * a;
        assert!(tau + alpha >= 0.1 * alpha, "regularised at {lm} {lt}");
        let v = beta * (tau - tau0) / (tau + alpha);
        assert_eq!(e.lm_dot.to_bits(), v.to_bits(), "{lm} {lt} {a}: {e:?}");
        assert_eq!(k.velocity(lm, l, a).to_bits(), v.to_bits());
        // (3.26) and (3.13)
        let s = k.elastic_state(&p, lm, l, 0.0, a);
        let fm = if v >= -p.vmax {
            p.f0 / p.vmax * e.fl * a * (v + p.vmax)
        } else {
            0.0
        };
        assert_eq!(s.fm.to_bits(), fm.to_bits());
        assert_eq!(s.fm.to_bits(), clutch_force(&p, e.fl, a, v).to_bits());
        assert_eq!(s.fd.to_bits(), (e.ft - e.fpe - fm).to_bits());
        assert_eq!(s.lt.to_bits(), (l - lm).to_bits());
        assert_eq!(s.penn, 0.0);
        // the partials of (3.38): dv/dtau = beta (tau0 + alpha)/(tau + alpha)^2
        let (_, d_lm, d_l) = k.velocity_and_partials(lm, l, a);
        let dv_dtau = beta / (tau + alpha) - beta * (tau - tau0) / ((tau + alpha) * (tau + alpha));
        assert_eq!(d_l.to_bits(), (dv_dtau * e.kt).to_bits());
        let dv_dtau0 = -beta / (tau + alpha);
        let d = dv_dtau * (-e.kt - e.kpe) + dv_dtau0 * p.f0 * a * e.fl_slope;
        assert_eq!(d_lm.to_bits(), d.to_bits());
        n += 1;
    }
    // rigid mode: tau = (beta tau0 + alpha v)/(beta - v), FT = FPE + tau
    for (lm, v, a) in [(0.123, 0.0, 1.0), (0.1, -0.5, 0.7), (0.14, 0.2, 0.4)] {
        let s = rigid_state(&p, p.lts + lm, v, a);
        assert!((s.lm - lm).abs() < 1e-15 && s.lm_dot == v);
        let tau0 = p.f0 * force_length(&p, s.lm) * a;
        let tau = (beta * tau0 + alpha * v) / (beta - v);
        assert_eq!(
            s.ft.to_bits(),
            (passive_force(&p, s.lm) + tau).max(0.0).to_bits()
        );
        n += 1;
    }
    assert_eq!(n, 9);
}
