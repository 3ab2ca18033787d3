//! A set instance knows its interface (the units are rebuilt from the table's start rows
//! after instantiation, so the interface must be told after them), and inputs a hair
//! outside their range are taken as the bound (pathsim's graph probe, docs/external-masters.md).

use std::path::Path;

use fmu_export::repeated::vr;
use fmu_export::{Binding, Direct};
use muscle_unit::table::vr as local;
use MuscleSet::MuscleSet as Set;

fn prepared() {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let mut set =
        muscle_set::read_file(root.join("data/opensim/Gait10dof18musc/subject01.osim")).unwrap();
    set.muscles.truncate(2);
    set.name = "Two".into();
    let text = muscle_set::table::to_string(&set);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(muscle_set::fmu::TABLE_FILE), &text).unwrap();
    Set::prepare(Some(dir.path()), &muscle_set::fmu::token(&text)).unwrap();
}

fn initialised(me: bool) -> Direct<Set> {
    let mut d = if me {
        Direct::<Set>::new_model_exchange()
    } else {
        Direct::<Set>::new()
    };
    d.exit_initialization().unwrap();
    d
}

#[test]
fn model_exchange_units_accept_what_co_simulation_refuses_and_probes_are_tolerated() {
    prepared();
    let l = vr(1, local::TOTAL_LENGTH);
    // CS: a path shorter than the shortest fibre's projection is refused (docs/model.md §6);
    // ME: the importer owns the state, the set does not refuse (as the single HillMuscle)
    let e = initialised(false).set_f64(l, 0.01).unwrap_err();
    assert!(e.contains("shorter than the unit can follow"), "{e}");
    let mut me = initialised(true);
    me.set_f64(l, 0.01).unwrap();
    assert_eq!(me.get_f64(l), 0.01);

    // inputs within 1e-6 of a bound are the bound; further out they are refused
    let a = vr(0, local::ACTIVATION);
    let mut cs = initialised(false);
    cs.set_f64(a, -1e-8).unwrap();
    assert_eq!(cs.get_f64(a), 0.0);
    cs.set_f64(a, 1.0 + 1e-8).unwrap();
    assert_eq!(cs.get_f64(a), 1.0);
    let e = cs.set_f64(a, -1e-5).unwrap_err();
    assert!(e.contains("below min 0"), "{e}");
    assert_eq!(cs.get_f64(a), 1.0, "a refused call changes nothing");
}
