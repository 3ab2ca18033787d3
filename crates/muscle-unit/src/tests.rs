//! The unit on its own: the activation law against its closed forms, and mode none
//! equal to the model without activation dynamics.

use super::*;

#[test]
fn activation_rate_matches_the_law_and_its_derivative() {
    let p = ActivationParams {
        mode: ActivationDynamics::FirstOrder,
        tau_act: 0.01,
        tau_deact: 0.04,
    };
    // activation: (u - a) / (tau_act (0.5 + 1.5 a))
    let (f, _) = activation_rate(&p, 0.2, 1.0);
    assert!((f - 0.8 / (0.01 * 0.8)).abs() < 1e-12);
    // deactivation: (u - a) (0.5 + 1.5 a) / tau_deact
    let (f, _) = activation_rate(&p, 0.6, 0.1);
    assert!((f - (-0.5 * 1.4 / 0.04)).abs() < 1e-12);
    // continuous at u = a, zero there
    assert_eq!(activation_rate(&p, 0.3, 0.3).0, 0.0);
    // the partials against central differences, both branches
    for (a, u) in [(0.2, 1.0), (0.6, 0.1), (0.9, 0.95), (0.05, 0.0)] {
        let h = 1e-7;
        let fd = (activation_rate(&p, a + h, u).0 - activation_rate(&p, a - h, u).0) / (2.0 * h);
        let an = activation_rate(&p, a, u).1;
        assert!(
            (fd - an).abs() < 1e-5 * an.abs().max(1.0),
            "a {a}, u {u}: {fd} vs {an}"
        );
    }
}

fn unit(tendon: Tendon, mode: ActivationDynamics) -> Unit {
    let mut u = Unit {
        tendon,
        l: 0.14145,
        activation: ActivationParams {
            mode,
            ..Default::default()
        },
        ..Default::default()
    };
    u.refresh();
    u
}

#[test]
fn activation_state_approaches_the_excitation() {
    let mut m = unit(Tendon::Rigid, ActivationDynamics::FirstOrder);
    m.rate_given = true;
    m.initialize().unwrap();
    assert_eq!(m.act, 0.0, "a = u at the start");
    m.u = 1.0;
    let h = 1e-3;
    for k in 0..200 {
        m.step(k as f64 * h, h, 1e-10).unwrap();
    }
    // u = 1 from a = 0: dt = tau_act (0.5 + 1.5 a) / (1 - a) da, so the time to reach
    // a is t(a) = tau_act (-1.5 a - 2 ln(1 - a)): it must be the 0.2 s simulated.
    let a = m.act;
    let t_of_a = 0.01 * (-1.5 * a - 2.0 * (1.0 - a).ln());
    assert!((t_of_a - 0.2).abs() < 1e-5, "a = {a}: t(a) = {t_of_a}");
    m.u = 0.0;
    let a0 = m.act;
    m.step(0.2, 1e-4, 1e-12).unwrap();
    // u = 0: dt = -tau_deact da / (a (0.5 + 1.5 a)), so the time from a0 to a is
    // 2 tau_deact [ln(a0 / (0.5 + 1.5 a0)) - ln(a / (0.5 + 1.5 a))]: the 0.1 ms step.
    let a = m.act;
    let g = |x: f64| (x / (0.5 + 1.5 * x)).ln();
    let t = 2.0 * 0.04 * (g(a0) - g(a));
    assert!((t - 1e-4).abs() < 1e-10, "a0 {a0} -> a {a}: t = {t}");
}

#[test]
fn elastic_with_activation_dynamics_follows_the_excitation() {
    let mut m = unit(Tendon::Elastic, ActivationDynamics::FirstOrder);
    m.initialize().unwrap();
    m.u = 1.0;
    let h = 1e-3;
    for k in 0..300 {
        m.step(k as f64 * h, h, 1e-8).unwrap();
    }
    m.update_outputs();
    let a = m.out_activation;
    assert!(
        (0.01 * (-1.5 * a - 2.0 * (1.0 - a).ln()) - 0.3).abs() < 1e-3,
        "a = {a}"
    );
    // isometric (L held), fully active: the force is the one of activation input 1
    let mut r = unit(Tendon::Elastic, ActivationDynamics::None);
    r.a_input = 1.0;
    r.initialize().unwrap();
    for k in 0..300 {
        r.step(k as f64 * h, h, 1e-8).unwrap();
    }
    r.update_outputs();
    assert!(
        (m.out.ft - r.out.ft).abs() < 1e-3,
        "{} vs {}",
        m.out.ft,
        r.out.ft
    );
}

#[test]
fn initialisation_from_a_tendon_force() {
    let mut m = unit(Tendon::Elastic, ActivationDynamics::None);
    m.init = Initialization::TendonForce;
    m.initial_ft = 100.0;
    m.a_input = 0.5;
    m.initialize().unwrap();
    m.update_outputs();
    assert!((m.out.ft - 100.0).abs() < 1e-9, "{}", m.out.ft);
    assert!((m.out.lm + m.out.lt - m.l).abs() < 1e-15);
    // zero force: the tendon at its slack length
    let mut z = unit(Tendon::Elastic, ActivationDynamics::None);
    z.init = Initialization::TendonForce;
    z.initialize().unwrap();
    assert_eq!(z.lm, z.l - z.params.lts);
    // more than the tendon can carry with LM > 0: refused, unit unchanged
    let mut big = unit(Tendon::Elastic, ActivationDynamics::None);
    big.init = Initialization::TendonForce;
    // F0 stretches the tendon to LT0 = 19.43 mm, longer than L = 19 mm
    big.l = 0.019;
    big.initial_ft = big.params.f0;
    let before = big.clone();
    let e = big.initialize().unwrap_err();
    assert!(matches!(e, InitError::TendonForce { .. }), "{e:?}");
    assert!(e.to_string().contains("initialTendonForce"), "{e}");
    assert!(!big.initialized && big.lm == before.lm);
}

#[test]
fn rigid_tendon_at_its_initial_loaded_length() {
    let mut m = unit(Tendon::Rigid, ActivationDynamics::None);
    m.rigid_length = RigidTendonLength::InitialLoaded;
    m.a_input = 1.0;
    m.rate_given = true;
    m.initialize().unwrap();
    // the loaded tendon of the static equilibrium at full activation is longer than LTs
    let lt = m.lt_rigid;
    assert!(lt > m.params.lts + 1e-4, "{lt}");
    assert_eq!(lt, m.l - equilibrium_muscle_length(&m.params, m.l, 1.0));
    m.l_dot = -0.01;
    for k in 0..100 {
        m.step(k as f64 * 1e-3, 1e-3, 1e-8).unwrap();
    }
    m.update_outputs();
    assert_eq!(m.out.lt, lt, "held");
    assert_eq!(m.out.lm, m.l - lt);
    // the classical convention is still the default
    let mut s = unit(Tendon::Rigid, ActivationDynamics::None);
    s.initialize().unwrap();
    s.update_outputs();
    assert_eq!(s.out.lt, s.params.lts);
}
