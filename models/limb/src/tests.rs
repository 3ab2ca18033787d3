//! Model-level tests: the Limb driven through the `Model` trait, no FMI.

use super::*;

/// The model driven through the export layer's checks, as an importer drives it.
type Limb = fmu_export::Direct<super::Limb>;

fn limb_with(set: &[(u32, f64)], mode: MotionMode) -> Limb {
    let mut m = Limb::new();
    m.set_int(vr::MOTION_MODE, mode as i64).unwrap();
    for &(r, v) in set {
        m.set_f64(r, v).unwrap();
    }
    m.exit_initialization().unwrap();
    m
}

#[test]
fn defaults_give_hillmuscle_start_length() {
    let mut m = Limb::new();
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), 0.14145);
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH_RATE), 0.0);
    let i = m.get_f64(vr::MOMENT_OF_INERTIA);
    assert!((i - (0.0236 + 1.65 * 0.174 * 0.174)).abs() < 1e-15);
    // Hanging at full extension with no muscle force is an equilibrium.
    m.exit_initialization().unwrap();
    m.steps(0.0, 1.0, 100).unwrap();
    assert_eq!(m.get_f64(vr::ELBOW_ANGLE), 0.0);
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), 0.14145);
}

/// A dynamic limb released at rest from 1 rad with joint damping `damping`, the lower
/// joint limit out of the swing's reach, and the `extra` values; with its parameters.
fn released(damping: f64, extra: &[(u32, f64)]) -> (Limb, LimbParams) {
    let mut set = vec![
        (vr::JOINT_DAMPING, damping),
        (vr::INITIAL_ANGLE, 1.0),
        (vr::MIN_ANGLE, -3.0),
    ];
    set.extend_from_slice(extra);
    let m = limb_with(&set, MotionMode::Dynamic);
    let p = *m.model().params();
    (m, p)
}

#[test]
fn pendulum_conserves_energy_without_damping() {
    let (mut m, p) = released(
        0.0,
        &[
            (vr::MAX_ANGLE, 3.0),
            (vr::HAND_LOAD_MASS, 2.0),
            (vr::RELATIVE_TOLERANCE, 1e-10),
        ],
    );
    let e0 = p.energy(1.0, 0.0);
    let mut min_theta = f64::INFINITY;
    for k in 0..400 {
        m.do_step(k as f64 * 0.005, 0.005).unwrap();
        let (th, om) = (
            m.get_f64(vr::ELBOW_ANGLE),
            m.get_f64(vr::ELBOW_ANGULAR_VELOCITY),
        );
        min_theta = min_theta.min(th);
        let e = p.energy(th, om);
        assert!((e - e0).abs() < 1e-7 * e0.abs(), "E = {e}, E0 = {e0}");
        // L and its rate follow the angle exactly.
        assert_eq!(m.get_f64(vr::TOTAL_LENGTH), p.length(th));
        assert_eq!(m.get_f64(vr::TOTAL_LENGTH_RATE), -p.moment_arm * om);
    }
    // Swings through to the symmetric angle.
    assert!((min_theta + 1.0).abs() < 1e-3, "{min_theta}");
}

#[test]
fn damping_dissipates_energy() {
    let (mut m, p) = released(0.2, &[]);
    let mut e_prev = p.energy(1.0, 0.0);
    for k in 0..200 {
        m.do_step(k as f64 * 0.01, 0.01).unwrap();
        let e = p.energy(
            m.get_f64(vr::ELBOW_ANGLE),
            m.get_f64(vr::ELBOW_ANGULAR_VELOCITY),
        );
        assert!(e <= e_prev + 1e-9, "energy rose: {e_prev} -> {e}");
        e_prev = e;
    }
}

#[test]
fn static_equilibrium_torque_balance() {
    let theta: f64 = 0.8;
    let p = *Limb::new().model().params();
    let ft = p.mass_moment() * p.gravity * theta.sin() / p.moment_arm;
    let mut m = limb_with(&[(vr::INITIAL_ANGLE, theta)], MotionMode::Dynamic);
    m.set_f64(vr::TENDON_FORCE, ft).unwrap();
    assert!(m.get_f64(vr::ELBOW_ANGULAR_ACCELERATION).abs() < 1e-12);
    assert!((m.get_f64(vr::MUSCLE_TORQUE) + m.get_f64(vr::GRAVITY_TORQUE)).abs() < 1e-12);
    assert!((m.get_f64(vr::REQUIRED_TENDON_FORCE) - ft).abs() < 1e-9);
    m.steps(0.0, 2.0, 50).unwrap();
    assert!((m.get_f64(vr::ELBOW_ANGLE) - theta).abs() < 1e-9);
    // A slightly larger force flexes the elbow, a smaller one lets it extend.
    let mut up = m.clone();
    up.set_f64(vr::TENDON_FORCE, ft * 1.05).unwrap();
    up.steps(2.0, 2.1, 10).unwrap();
    assert!(up.get_f64(vr::ELBOW_ANGLE) > theta + 1e-4);
    assert!(up.get_f64(vr::TOTAL_LENGTH_RATE) < 0.0);
    let mut down = m.clone();
    down.set_f64(vr::TENDON_FORCE, ft * 0.95).unwrap();
    down.steps(2.0, 2.1, 10).unwrap();
    assert!(down.get_f64(vr::ELBOW_ANGLE) < theta - 1e-4);
}

#[test]
fn extension_limit_stops_the_forearm() {
    // Released at 60 deg with no muscle force it swings to the extension limit and
    // comes to rest there (not far beyond it).
    let mut m = limb_with(&[(vr::INITIAL_ANGLE, 1.0)], MotionMode::Dynamic);
    let mut min_theta = f64::INFINITY;
    for k in 0..300 {
        m.do_step(k as f64 * 0.01, 0.01).unwrap();
        min_theta = min_theta.min(m.get_f64(vr::ELBOW_ANGLE));
    }
    assert!(min_theta > -0.1, "{min_theta}");
    assert!(m.get_f64(vr::ELBOW_ANGLE).abs() < 1e-3);
    assert!(m.get_f64(vr::ELBOW_ANGULAR_VELOCITY).abs() < 1e-2);
}

#[test]
fn input_derivative_ramps_the_force() {
    let p = *Limb::new().model().params();
    let mut a = limb_with(&[], MotionMode::Dynamic);
    let var = vr::TENDON_FORCE;
    a.set_input_derivative(var, 1, 100.0).unwrap();
    assert!(a.set_input_derivative(var, 2, 1.0).is_err());
    a.do_step(0.0, 0.1).unwrap();
    assert!((a.get_f64(vr::TENDON_FORCE) - 10.0).abs() < 1e-12);
    // Small-angle check: the ramp torque r FT(t) = r 100 t acting on the hanging
    // forearm flexes it.
    assert!(a.get_f64(vr::ELBOW_ANGLE) > 0.0);
    assert!(p.moment_arm > 0.0);
}

#[test]
fn prescribed_profile_endpoints_and_smoothness() {
    let theta_s = 0.2;
    let theta_e = 1.8;
    let (ts, big_t) = (0.25, 1.0);
    let mut m = limb_with(
        &[
            (vr::INITIAL_ANGLE, theta_s),
            (vr::FINAL_ANGLE, theta_e),
            (vr::MOTION_START_TIME, ts),
            (vr::MOTION_DURATION, big_t),
        ],
        MotionMode::Prescribed,
    );
    let p = *m.model().params();
    // Before the start: at rest at the start angle, whatever the tendon force.
    m.set_f64(vr::TENDON_FORCE, 250.0).unwrap();
    assert_eq!(m.get_f64(vr::ELBOW_ANGLE), theta_s);
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), p.length(theta_s));
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH_RATE), 0.0);
    // Endpoints, symmetry, peak velocity 1.875 (theta_e - theta_s) / T at mid-motion.
    let (th, om, al) = p.prescribed(ts);
    assert_eq!((th, om, al), (theta_s, 0.0, 0.0));
    let (th, om, al) = p.prescribed(ts + big_t);
    assert_eq!((th, om, al), (theta_e, 0.0, 0.0));
    let (th, om, al) = p.prescribed(ts + 0.5 * big_t);
    assert!((th - 0.5 * (theta_s + theta_e)).abs() < 1e-14);
    assert!((om - 1.875 * (theta_e - theta_s) / big_t).abs() < 1e-12);
    assert!(al.abs() < 1e-12);
    // Velocity and acceleration are the exact derivatives (central differences) and
    // continuous at both ends (C2).
    let d = 1e-6;
    for k in 0..=100 {
        let t = ts - 0.1 + 1.2 * k as f64 / 100.0;
        let (_, om, al) = p.prescribed(t);
        let (thp, omp, _) = p.prescribed(t + d);
        let (thm, omm, _) = p.prescribed(t - d);
        assert!((om - (thp - thm) / (2.0 * d)).abs() < 1e-7, "t = {t}");
        assert!((al - (omp - omm) / (2.0 * d)).abs() < 1e-5, "t = {t}");
    }
    for edge in [ts, ts + big_t] {
        let (_, om_l, al_l) = p.prescribed(edge - 1e-9);
        let (_, om_r, al_r) = p.prescribed(edge + 1e-9);
        assert!(om_l.abs() < 1e-12 && om_r.abs() < 1e-12);
        assert!(al_l.abs() < 1e-6 && al_r.abs() < 1e-6);
    }
    // Through the Model: L(t) and its rate are the exact images of the profile.
    m.steps(0.0, 0.75, 75).unwrap();
    let (th, om, al) = p.prescribed(0.75);
    assert!((m.get_f64(vr::ELBOW_ANGLE) - th).abs() < 1e-15);
    assert!((m.get_f64(vr::TOTAL_LENGTH) - p.length(th)).abs() < 1e-15);
    assert!((m.get_f64(vr::TOTAL_LENGTH_RATE) + p.moment_arm * om).abs() < 1e-15);
    let var = vr::TOTAL_LENGTH_RATE;
    assert!((m.get_output_derivative(var, 1).unwrap() + p.moment_arm * al).abs() < 1e-15);
    m.steps(0.75, 2.0, 10).unwrap();
    assert_eq!(m.get_f64(vr::ELBOW_ANGLE), theta_e);
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), p.length(theta_e));
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH_RATE), 0.0);
}

#[test]
fn default_prescribed_curl_shortens_from_hillmuscle_start() {
    let mut m = limb_with(&[], MotionMode::Prescribed);
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), 0.14145);
    m.steps(0.0, 1.0, 100).unwrap();
    let l_end = 0.14145 - 0.025 * std::f64::consts::FRAC_PI_2;
    assert!((m.get_f64(vr::TOTAL_LENGTH) - l_end).abs() < 1e-15);
}

#[test]
fn state_save_load_round_trip_is_bit_identical() {
    let mut a = limb_with(
        &[(vr::INITIAL_ANGLE, 0.5), (vr::HAND_LOAD_MASS, 1.0)],
        MotionMode::Dynamic,
    );
    a.set_f64(vr::TENDON_FORCE, 150.0).unwrap();
    a.steps(0.0, 0.2, 20).unwrap();
    let buf = a.serialize();
    let mut b = Limb::deserialize(&buf).unwrap();
    for m in [&mut a, &mut b] {
        m.steps(0.2, 0.5, 30).unwrap();
    }
    assert_eq!(a.float64_bits(), b.float64_bits());
    assert_eq!(a.model().integration, b.model().integration);
    // A truncated state is refused.
    assert!(Limb::deserialize(&buf[..buf.len() - 3]).is_err());
}

#[test]
fn invalid_parameters_are_refused() {
    let m = Limb::new();
    assert!(m.check_f64(vr::MOMENT_ARM, 0.0).is_err());
    let mut m = Limb::new();
    m.set_f64(vr::MIN_ANGLE, 1.0).unwrap();
    m.set_f64(vr::MAX_ANGLE, 0.5).unwrap();
    let e = m.exit_initialization().unwrap_err();
    assert!(e.contains("minAngle"), "{}", e);
    let mut m = Limb::new();
    m.set_f64(vr::MOMENT_ARM, 0.1).unwrap();
    let e = m.exit_initialization().unwrap_err();
    assert!(e.contains("musculotendon length"), "{}", e);
}

/// Fuzz finding (docs/robustness.md): forearmComDistance = 1e300 was accepted and the
/// outputs were NaN after OK steps. Parameters and the input are limited in magnitude.
#[test]
fn parameters_and_inputs_have_magnitude_limits() {
    let m = Limb::new();
    for (r, v) in [
        (vr::FOREARM_COM_DISTANCE, 1e300),
        (vr::FOREARM_COM_DISTANCE, 1.1e6),
        (vr::TENDON_FORCE, -1e300),
        (vr::LIMIT_STIFFNESS, 1e7),
        (vr::FOREARM_MASS, 1e-300),
        (vr::MOMENT_ARM, 1e-9),
    ] {
        assert!(m.check_f64(r, v).is_err(), "vr {r} = {v:e} accepted");
    }
    // at the limits every output stays finite
    for (r, v) in [
        (vr::FOREARM_COM_DISTANCE, 1e6),
        (vr::FOREARM_MASS, 1e-6),
        (vr::TENDON_FORCE, 1e6),
        (vr::LIMIT_STIFFNESS, 1e6),
    ] {
        let mut m = limb_with(&[(r, v)], MotionMode::Dynamic);
        m.steps(0.0, 0.01, 10).unwrap();
        for var in MODEL_INFO.variables {
            if var.var_type == fmu_export::VarType::Float64 {
                let x = m.get_f64(var.value_reference);
                assert!(x.is_finite(), "vr {r} = {v:e}: {} = {x}", var.name);
            }
        }
    }
}

#[test]
fn a_state_with_a_parameter_beyond_the_limits_is_refused() {
    // The first payload value after the layer's header (phase u8, time f64, model
    // version u32) is the first physical parameter, forearmMass; 1e300 passes the
    // finite check but not the magnitude limits a set call applies.
    const ENVELOPE: usize = 4 + 4 + 8 + 8;
    const LAYER: usize = 1 + 8 + 4;
    let m = Limb::new();
    let mut bytes = m.serialize();
    assert!(Limb::deserialize(&bytes).is_ok());
    let at = ENVELOPE + LAYER;
    bytes[at..at + 8].copy_from_slice(&1e300f64.to_bits().to_le_bytes());
    let n = bytes.len() - 4;
    let crc = fmu_export::state::crc32(&bytes[..n]);
    bytes[n..].copy_from_slice(&crc.to_le_bytes());
    let e = Limb::deserialize(&bytes).err().unwrap_or_default();
    assert!(
        e.contains("forearmMass") && e.contains("is above max 1000000"),
        "{e}"
    );
}
