//! Model-level tests: the HangingLoad driven through the `Model` trait, no FMI.

use super::*;

/// The model driven through the export layer's checks, as an importer drives it.
type HangingLoad = fmu_export::Direct<super::HangingLoad>;
use physics::SupportMode;

const XS: f64 = 0.14145;

fn load_with(set: &[(u32, f64)], support: SupportMode) -> HangingLoad {
    let mut m = HangingLoad::new();
    m.set_int(vr::SUPPORT, support as i64).unwrap();
    for &(r, v) in set {
        m.set_f64(r, v).unwrap();
    }
    m.set_f64(vr::RELATIVE_TOLERANCE, 1e-10).unwrap();
    m.exit_initialization().unwrap();
    m
}

#[test]
fn defaults() {
    let mut m = HangingLoad::new();
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), XS);
    assert!((m.get_f64(vr::MASS) - 100.0 / 9.81).abs() < 1e-14);
    assert_eq!(m.get_int(vr::SUPPORT), 2);
    assert!(m.get_bool(vr::ON_SUPPORT));
    assert_eq!(m.get_f64(vr::SUPPORT_FORCE), 100.0);
}

#[test]
fn free_fall_without_tendon_force() {
    let mut m = load_with(&[], SupportMode::None);
    m.steps(0.0, 0.5, 50).unwrap();
    let g = 9.81;
    let t: f64 = 0.5;
    assert!((m.get_f64(vr::TOTAL_LENGTH) - (XS + 0.5 * g * t * t)).abs() < 1e-10);
    assert!((m.get_f64(vr::TOTAL_LENGTH_RATE) - g * t).abs() < 1e-10);
    assert!((m.get_f64(vr::ACCELERATION) - g).abs() < 1e-12);
    // Energy: the work of gravity W dx equals the kinetic energy gained.
    let (x, v) = (
        m.get_f64(vr::TOTAL_LENGTH),
        m.get_f64(vr::TOTAL_LENGTH_RATE),
    );
    let mass = m.get_f64(vr::MASS);
    assert!((0.5 * mass * v * v - 100.0 * (x - XS)).abs() < 1e-8);
}

#[test]
fn damped_fall_reaches_terminal_velocity() {
    let mut m = load_with(&[(vr::DAMPING, 200.0)], SupportMode::None);
    m.set_f64(vr::TENDON_FORCE, 60.0).unwrap();
    m.steps(0.0, 2.0, 40).unwrap();
    assert!((m.get_f64(vr::TOTAL_LENGTH_RATE) - 40.0 / 200.0).abs() < 1e-8);
}

#[test]
fn static_equilibrium_when_tendon_carries_the_weight() {
    let mut m = load_with(&[(vr::INITIAL_LENGTH, 0.13)], SupportMode::None);
    m.set_f64(vr::TENDON_FORCE, 100.0).unwrap();
    m.steps(0.0, 1.0, 10).unwrap();
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), 0.13);
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH_RATE), 0.0);
}

#[test]
fn rests_on_support_until_tendon_force_exceeds_weight() {
    let mut m = load_with(&[], SupportMode::Rigid);
    for ft in [0.0, 50.0, 100.0] {
        m.set_f64(vr::TENDON_FORCE, ft).unwrap();
        let t = m.time();
        m.steps(t, t + 0.5, 5).unwrap();
        assert_eq!(m.get_f64(vr::TOTAL_LENGTH), XS);
        assert_eq!(m.get_f64(vr::TOTAL_LENGTH_RATE), 0.0);
        assert_eq!(m.get_f64(vr::SUPPORT_FORCE), 100.0 - ft);
        assert_eq!(m.get_f64(vr::ACCELERATION), 0.0);
    }
    // FT = 150 N lifts it with (W - FT) / m = -50 / m.
    m.set_f64(vr::TENDON_FORCE, 150.0).unwrap();
    let a = -50.0 / m.get_f64(vr::MASS);
    assert!((m.get_f64(vr::ACCELERATION) - a).abs() < 1e-14);
    let t0 = m.time();
    m.steps(t0, t0 + 0.1, 10).unwrap();
    assert!(!m.get_bool(vr::ON_SUPPORT));
    assert!((m.get_f64(vr::TOTAL_LENGTH) - (XS + 0.5 * a * 0.01)).abs() < 1e-12);
}

#[test]
fn landing_is_located_inside_the_step_and_inelastic() {
    // Up with FT = 150 N for 0.1 s, then FT = 50 N: by symmetry it is back on the
    // support at t = 0.2 + 0.1 sqrt(2) s (up 0.1 s, stopping 0.1 s, back down from
    // twice the height in sqrt(2) 0.1 s), and stays there (FT < W).
    let mut m = load_with(&[], SupportMode::Rigid);
    let mass = m.get_f64(vr::MASS);
    m.set_f64(vr::TENDON_FORCE, 150.0).unwrap();
    m.steps(0.0, 0.1, 1).unwrap();
    m.set_f64(vr::TENDON_FORCE, 50.0).unwrap();
    let mut mid = m.clone();
    mid.do_step(0.1, 0.15).unwrap();
    // At t = 0.25 s: still in the air, mirror image of t = 0.15 s about the
    // turning point at 0.2 s: x = xs - a (0.1^2 / 2 + 0.1 * 0.05 - 0.05^2 / 2).
    let a: f64 = 50.0 / mass;
    let x_025 = XS - a * (0.005 + 0.005 - 0.00125);
    assert!((mid.get_f64(vr::TOTAL_LENGTH) - x_025).abs() < 1e-12);
    assert!((mid.get_f64(vr::TOTAL_LENGTH_RATE) - a * 0.05).abs() < 1e-10);
    // One big step across the landing.
    m.do_step(0.1, 0.4).unwrap();
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), XS);
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH_RATE), 0.0);
    assert!(m.get_bool(vr::ON_SUPPORT));
    assert_eq!(m.get_f64(vr::SUPPORT_FORCE), 50.0);
    // The landing time itself: step to just before and just after it.
    let t_land = 0.2 + 0.1 * 2f64.sqrt();
    let mut a1 = mid.clone();
    a1.do_step(0.25, t_land - 0.25 - 1e-6).unwrap();
    assert!(!a1.get_bool(vr::ON_SUPPORT));
    let mut a2 = mid;
    a2.do_step(0.25, t_land - 0.25 + 1e-6).unwrap();
    assert!(a2.get_bool(vr::ON_SUPPORT));
}

#[test]
fn lift_off_time_from_a_ramped_force_is_exact() {
    // FT(t) = 1000 t: lift-off at 0.1 s, then x = xs - 1000 (t - 0.1)^3 / (6 m).
    let mut m = load_with(&[], SupportMode::Rigid);
    let var = vr::TENDON_FORCE;
    m.set_input_derivative(var, 1, 1000.0).unwrap();
    m.do_step(0.0, 0.09).unwrap();
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), XS);
    m.do_step(0.09, 0.11).unwrap();
    let mass = m.get_f64(vr::MASS);
    let tau: f64 = 0.1;
    let x = XS - 1000.0 * tau.powi(3) / (6.0 * mass);
    assert!(
        (m.get_f64(vr::TOTAL_LENGTH) - x).abs() < 1e-10,
        "{}",
        m.get_f64(vr::TOTAL_LENGTH) - x
    );
    assert!((m.get_f64(vr::TENDON_FORCE) - 200.0).abs() < 1e-9);
}

#[test]
fn hanging_below_support_falls_onto_it() {
    let mut m = load_with(&[(vr::INITIAL_LENGTH, 0.13)], SupportMode::Rigid);
    m.steps(0.0, 1.0, 10).unwrap();
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), XS);
    assert!(m.get_bool(vr::ON_SUPPORT));
}

#[test]
fn state_save_load_round_trip_is_bit_identical() {
    let mut a = load_with(&[(vr::DAMPING, 5.0)], SupportMode::Rigid);
    a.set_f64(vr::TENDON_FORCE, 130.0).unwrap();
    a.steps(0.0, 0.2, 20).unwrap();
    a.set_f64(vr::TENDON_FORCE, 90.0).unwrap();
    let buf = a.serialize();
    let mut b = HangingLoad::deserialize(&buf).unwrap();
    for m in [&mut a, &mut b] {
        m.steps(0.2, 1.0, 40).unwrap();
    }
    assert_eq!(a.float64_bits(), b.float64_bits());
    assert!(HangingLoad::deserialize(&buf[..buf.len() - 1]).is_err());
}

#[test]
fn invalid_start_is_refused() {
    let mut m = HangingLoad::new();
    m.set_f64(vr::INITIAL_LENGTH, 0.15).unwrap();
    let e = m.exit_initialization().unwrap_err();
    assert!(e.contains("supportLength"), "{}", e);
    let mut m = HangingLoad::new();
    m.set_f64(vr::INITIAL_VELOCITY, 0.1).unwrap();
    assert!(m.exit_initialization().is_err());
    let m = HangingLoad::new();
    assert!(m.check_f64(vr::WEIGHT, 0.0).is_err());
}
