//! The set library's run-time layout against the package tool's XML table, and the
//! refusals of a missing or altered muscle table (docs/muscle-set.md).

use std::path::Path;

use fmu_export::Binding;
use MuscleSet::MuscleSet as Set;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The first `n` muscles of Gait10dof18musc as a set table (text) and the set.
fn small_set(n: usize) -> (muscle_set::MuscleSet, String) {
    let osim = root().join("data/opensim/Gait10dof18musc/subject01.osim");
    let mut set = muscle_set::read_file(osim).unwrap();
    set.muscles.truncate(n);
    set.name = "Small".into();
    let text = muscle_set::table::to_string(&set);
    (set, text)
}

#[test]
fn runtime_layout_equals_the_xml_table_and_bad_resources_are_refused() {
    assert_eq!(fmu_build::REPEAT_BASE, fmu_export::repeated::BASE);
    assert_eq!(fmu_build::REPEAT_STRIDE, fmu_export::repeated::STRIDE);
    let (set, text) = small_set(3);
    let token = muscle_set::fmu::token(&text);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(muscle_set::fmu::TABLE_FILE);

    // refused before anything is laid out: no folder, no table, an altered table
    let e = Set::prepare(None, &token).unwrap_err();
    assert!(e.contains("no resource location"), "{e}");
    let e = Set::prepare(Some(dir.path()), &token).unwrap_err();
    assert!(e.contains("cannot read the muscle table"), "{e}");
    std::fs::write(
        &file,
        text.replacen("maxIsometricForce = 2700", "maxIsometricForce = 2600", 1),
    )
    .unwrap();
    assert!(text.contains("maxIsometricForce = 2700"));
    let e = Set::prepare(Some(dir.path()), &token).unwrap_err();
    assert!(
        e.contains("does not belong to this FMU") && e.contains(&token),
        "{e}"
    );

    std::fs::write(&file, &text).unwrap();
    Set::prepare(Some(dir.path()), &token).unwrap();
    // the same table again is fine, another set's token is refused
    Set::prepare(Some(dir.path()), &token).unwrap();
    let e = Set::prepare(Some(dir.path()), "{other}").unwrap_err();
    assert!(e.contains("already serves"), "{e}");

    // the package tool's table: same rows, value references, starts, causalities
    let base = fmu_build::ModelTable::load(
        &root().join("models/muscle-set/modelDescription/MuscleSet.toml"),
    )
    .unwrap();
    let unit = fmu_build::UnitTable::load(&root().join("crates/muscle-unit/unit.toml")).unwrap();
    let names: Vec<String> = set.muscles.iter().map(|m| m.name.clone()).collect();
    let start = |i: usize, v: &str| muscle_set::fmu::start_value(&set.muscles[i], v);
    let xml = fmu_build::repeat(&base, &unit, &names, &start);
    assert!(xml.check().is_empty(), "{:?}", xml.check());
    let info = Set::info();
    assert_eq!(info.variables.len(), xml.variables.len());
    assert_eq!(info.variables.len(), 2 + 3 * unit.table.variables.len());
    for (a, b) in info.variables.iter().zip(&xml.variables) {
        assert_eq!((a.name, a.value_reference), (b.name.as_str(), b.vr));
        assert_eq!(a.start, b.start, "{}", a.name);
        assert_eq!(a.causality, b.causality, "{}", a.name);
        assert_eq!((a.min, a.max), (b.min, b.max), "{}", a.name);
        // found by arithmetic: every row by its value reference
        assert_eq!(
            info.variable(a.value_reference).map(|v| v.name),
            Some(a.name)
        );
    }
    assert!(info.variable(1000 + 999).is_none());
    assert!(info.variable(4 * 1000 + 1).is_none(), "no fourth muscle");
    let states: Vec<(u32, u32)> = xml
        .continuous_states()
        .iter()
        .map(|(s, d)| (s.vr, d.vr))
        .collect();
    assert_eq!(info.continuous_states, states.as_slice());
    for (k, (s, d)) in states.iter().enumerate() {
        assert_eq!(info.state_index(*s), Some(k));
        assert!(info.is_state_derivative(*d) && !info.is_state_derivative(*s));
    }
}

/// Another set's files are refused: its muscle table under this set's token, and an
/// FMU state sealed with its token (this set's own state is accepted).
#[test]
fn another_sets_table_or_state_is_refused() {
    use fmu_export::fmi3 as f3;
    use std::ffi::CString;
    use std::ptr::{null, null_mut};
    const OK: i32 = 0;
    const ERROR: i32 = 3;
    let (_, text) = small_set(3);
    let (_, other) = small_set(2);
    let (token, other_token) = (
        muscle_set::fmu::token(&text),
        muscle_set::fmu::token(&other),
    );
    assert_ne!(token, other_token);

    let foreign_dir = tempfile::tempdir().unwrap();
    std::fs::write(foreign_dir.path().join(muscle_set::fmu::TABLE_FILE), &other).unwrap();
    let e = Set::prepare(Some(foreign_dir.path()), &token).unwrap_err();
    assert!(e.contains("does not belong to this FMU"), "{e}");

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(muscle_set::fmu::TABLE_FILE), &text).unwrap();
    let (c_token, path) = (
        CString::new(token.clone()).unwrap(),
        CString::new(dir.path().display().to_string()).unwrap(),
    );
    // SAFETY: valid strings; no callbacks (NULL logger and intermediate update).
    let c = unsafe {
        f3::fmi3InstantiateCoSimulation::<Set>(
            c"a".as_ptr(),
            c_token.as_ptr(),
            path.as_ptr(),
            false,
            false,
            false,
            false,
            null(),
            0,
            null_mut(),
            None,
            null_mut(),
        )
    };
    assert!(!c.is_null());
    let mut s = null_mut();
    let mut size = 0usize;
    // SAFETY: a live instance; out-pointers to locals.
    unsafe {
        assert_eq!(f3::fmi3GetFMUState::<Set>(c, &mut s), OK);
        assert_eq!(f3::fmi3SerializedFMUStateSize::<Set>(c, s, &mut size), OK);
    }
    let mut own = vec![0u8; size];
    // SAFETY: room for `size` bytes.
    let st = unsafe { f3::fmi3SerializeFMUState::<Set>(c, s, own.as_mut_ptr(), size) };
    assert_eq!(st, OK);
    // the same payload, sealed as the other set's library would seal it
    let payload = fmu_export::state::open(&token, &own).unwrap();
    let foreign = fmu_export::state::seal(&other_token, payload);
    let deserialize = |bytes: &[u8]| {
        let mut t = null_mut();
        // SAFETY: bytes valid for their length; t a fresh slot.
        let st =
            unsafe { f3::fmi3DeserializeFMUState::<Set>(c, bytes.as_ptr(), bytes.len(), &mut t) };
        (st, t)
    };
    let (st, t) = deserialize(&foreign);
    assert_eq!(st, ERROR, "another set's state accepted");
    assert!(t.is_null());
    let (st, mut t) = deserialize(&own);
    assert_eq!(st, OK, "own state refused");
    // SAFETY: states of this instance; the instance freed last.
    unsafe {
        assert_eq!(f3::fmi3FreeFMUState::<Set>(c, &mut t), OK);
        assert_eq!(f3::fmi3FreeFMUState::<Set>(c, &mut s), OK);
        f3::fmi3FreeInstance::<Set>(c);
    }
}
