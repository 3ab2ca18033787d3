//! Model Exchange: the importer's integrator owns LM and may probe a state whose fibre
//! projection lies beyond the path (LM cos(alpha) > L). No output with status OK has a
//! negative length there: the tendon is reported slack at length 0 (docs/model.md §6).

use fmu_export::Direct;
use HillMuscle::{vr, HillMuscle as Muscle};

#[test]
fn a_trial_state_beyond_the_path_reports_a_slack_tendon_not_a_negative_length() {
    for tendon in [1, 2] {
        let mut m = Direct::<Muscle>::new_model_exchange();
        m.set_int(vr::TENDON_MODEL, tendon).unwrap();
        m.exit_initialization().unwrap();
        m.enter_continuous_time_mode().unwrap();
        let l = m.get_f64(vr::TOTAL_LENGTH);
        let mut x = [0.0; 2];
        m.get_continuous_states(&mut x).unwrap();
        assert!(m.get_f64(vr::TENDON_LENGTH) > 0.0);
        x[0] = 1.2 * l; // LM (no pennation: its projection) beyond L
        m.set_continuous_states(&x).unwrap();
        assert_eq!(m.get_f64(vr::MUSCLE_LENGTH), 1.2 * l);
        assert_eq!(m.get_f64(vr::TENDON_LENGTH), 0.0, "tendon model {tendon}");
        assert!(m.get_f64(vr::TENDON_FORCE).is_finite());
        if tendon == 1 {
            // the elastic tendon below its slack length carries nothing
            assert_eq!(m.get_f64(vr::TENDON_FORCE), 0.0);
        }
    }
}
