//! Unit tests of the model: the table against the physics' ranges and clamps.

use super::*;

/// The declared min/max of modelDescription.xml (from the variable table) are the
/// physics' supported ranges, so the generic range check and `check_param` agree.
#[test]
fn table_ranges_equal_the_physics_parameter_ranges() {
    for (name, (lo, hi)) in hill_physics::PARAM_NAMES
        .iter()
        .zip(hill_physics::PARAM_RANGES)
    {
        let var = MODEL_INFO
            .variables
            .iter()
            .find(|v| v.name == *name)
            .unwrap_or_else(|| panic!("parameter {name} missing from the variable table"));
        assert_eq!((var.min, var.max), (Some(lo), Some(hi)), "{name}");
    }
}

/// Beyond the physics clamps the outputs would use the clamped value, so
/// L = LM + LT would no longer hold for the value read back: the declared ranges of
/// the inputs end there, and a set beyond them is refused.
#[test]
fn input_ranges_end_at_the_physics_clamps() {
    let l = MODEL_INFO.variable(vr::TOTAL_LENGTH).unwrap();
    assert_eq!(l.max, Some(hill_physics::LENGTH_LIMIT));
    let r = MODEL_INFO.variable(vr::TOTAL_LENGTH_RATE).unwrap();
    let v = hill_physics::VELOCITY_LIMIT;
    assert_eq!((r.min, r.max), (Some(-v), Some(v)));
    let mut m = fmu_export::Direct::<HillMuscle>::new();
    assert!(m.set_f64(vr::TOTAL_LENGTH, 1.1e30).is_err());
    assert!(m.set_f64(vr::TOTAL_LENGTH_RATE, -1.1e30).is_err());
    assert!(m.set_input_derivative(vr::TOTAL_LENGTH, 1, 1.1e30).is_err());
    assert_eq!(m.get_f64(vr::TOTAL_LENGTH), 0.14145, "unchanged");
}
