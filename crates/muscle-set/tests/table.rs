//! The TOML muscle table: round trip, defaults, refused keys and values.

use muscle_set::{table, ErrorKind, MuscleSet};

const SUBJECT01: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/opensim/Gait10dof18musc/subject01.osim"
);

fn parse(text: &str) -> Result<MuscleSet, muscle_set::Error> {
    table::parse(text, "arm.toml", "arm")
}

/// The set without the (informative) mapping reports, which a table does not carry.
fn values(set: &MuscleSet) -> MuscleSet {
    let mut s = set.clone();
    for m in &mut s.muscles {
        m.mapping = Default::default();
    }
    s
}

#[test]
fn round_trip_of_the_gait_model_is_exact() {
    let set = muscle_set::read_file(SUBJECT01).unwrap();
    let text = table::to_string(&set);
    let back = table::parse(&text, "gait.toml", "unused").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(
        values(&back),
        values(&set),
        "bit-identical parameters, names, classes"
    );
    assert_eq!(
        back.muscles[0].params.law,
        muscle_set::ForceVelocityLaw::EccentricSaturating
    );
    // And through a file, with the table's own name taking precedence.
    let dir = std::env::temp_dir().join(format!("muscle-set-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("gait.toml");
    table::write_file(&set, &path).unwrap();
    let back = muscle_set::read_file(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(values(&back), values(&set));
    assert_eq!(back.name, "walk_subject01");
}

#[test]
fn round_trip_of_awkward_values() {
    let mut set = parse(
        "[[muscle]]\nname = \"a \\\"quoted\\\" name\"\nmaxIsometricForce = 1e-3\n\
         optimalMuscleLength = 0.1\ntendonSlackLength = 9.999999999999998\n",
    )
    .unwrap();
    set.muscles[0].params.c1 = 0.0;
    set.muscles[0].params.sigma = 1e-5;
    set.muscles[0].params.f0 = 1e7;
    set.muscles[0].activation_time_constant = 0.1 + 0.2;
    let back = parse(&table::to_string(&set)).unwrap();
    assert_eq!(values(&back), values(&set));
    assert_eq!(back.muscles[0].name, "a \"quoted\" name");
}

#[test]
fn minimal_table_takes_the_documented_defaults() {
    let set = parse(
        "# the brachialis\n\
         [[muscle]]\n\
         name = \"brachialis\"\n\
         maxIsometricForce = 289\n\
         optimalMuscleLength = 0.123\n\
         tendonSlackLength = 0.01845\n",
    )
    .unwrap();
    assert_eq!(set.name, "arm", "the default name");
    let m = &set.muscles[0];
    let d = hill_physics::Params::default();
    let p = &m.params;
    assert_eq!(
        (p.f0, p.lm_opt, p.lts, p.eps0, p.jt, p.k),
        (d.f0, d.lm_opt, d.lts, d.eps0, d.jt, d.k)
    );
    assert!((p.vmax - d.vmax).abs() < 1e-15);
    assert!((p.sigma - d.sigma).abs() < 1e-15);
    assert!((p.c1 - d.c1).abs() < 1e-12);
    assert_eq!((p.mu, p.c2), (d.mu, d.c2));
    assert_eq!(
        (m.activation_time_constant, m.deactivation_time_constant),
        (0.010, 0.040)
    );
    assert_eq!((p.penn0, p.law), (0.0, d.law), "no pennation, law 1");
    assert_eq!((p.fecc, p.se, p.damping), (d.fecc, d.se, d.damping));
    assert_eq!(m.source_class, "table");
}

#[test]
fn unknown_keys_are_refused_by_name_and_line() {
    let e = parse(
        "[[muscle]]\n\
         name = \"m\"\n\
         maxIsometricForce = 100\n\
         optimalMuscleLength = 0.1\n\
         tendonSlackLength = 0.2\n\
         maxIsometricForse = 100\n",
    )
    .unwrap_err();
    assert_eq!(e.kind, ErrorKind::UnknownKey("maxIsometricForse".into()));
    assert_eq!(e.line, Some(6), "{e}");
    assert!(
        e.to_string()
            .starts_with("arm.toml:6: unknown key `maxIsometricForse`"),
        "{e}"
    );

    // At the top level too.
    let e = parse("muscles = []\n").unwrap_err();
    assert_eq!(e.kind, ErrorKind::UnknownKey("muscles".into()));
}

#[test]
fn missing_and_bad_values_are_refused_with_muscle_and_line() {
    let e = parse("[[muscle]]\nname = \"m\"\nmaxIsometricForce = 100\ntendonSlackLength = 0.2\n")
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::Missing("optimalMuscleLength".into()));
    assert_eq!((e.line, e.muscle.as_deref()), (Some(2), Some("m")));
    assert_eq!(
        e.to_string(),
        "arm.toml:2: table \"m\": missing required property <optimalMuscleLength>"
    );

    let e = parse(
        "[[muscle]]\nname = \"m\"\nmaxIsometricForce = -100\n\
         optimalMuscleLength = 0.1\ntendonSlackLength = 0.2\n",
    )
    .unwrap_err();
    assert_eq!(
        (e.kind.clone(), e.line),
        (
            ErrorKind::NotPositive {
                property: "maxIsometricForce".into(),
                value: -100.0
            },
            Some(3)
        )
    );

    // Outside HillMuscle's range, a negative C1, a duplicate, a string for a number.
    let base = "maxIsometricForce = 100\noptimalMuscleLength = 0.1\ntendonSlackLength = 0.2\n";
    for (extra, want) in [
        ("hillCurvature = 1000.0\n", "hillCurvature"),
        ("passiveC1 = -1.0\n", "passiveC1"),
        (
            "tendonStrainAtMaxForce = \"0.05\"\n",
            "tendonStrainAtMaxForce",
        ),
    ] {
        let e = parse(&format!("[[muscle]]\nname = \"m\"\n{base}{extra}")).unwrap_err();
        assert!(e.to_string().contains(want), "{e}");
        assert!(e.line.is_some(), "{e}");
    }
    let e = parse(&format!(
        "[[muscle]]\nname = \"m\"\n{base}\n[[muscle]]\nname = \"m\"\n{base}"
    ))
    .unwrap_err();
    // Line 8: the `name` of the second [[muscle]] (line 7).
    assert_eq!((e.kind, e.line), (ErrorKind::DuplicateName, Some(8)));

    // Not TOML; no muscles.
    let e = parse("[[muscle]\n").unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Toml(_)), "{e}");
    assert_eq!(e.line, Some(1));
    assert_eq!(
        parse("name = \"x\"\n").unwrap_err().kind,
        ErrorKind::NoMuscles
    );
}

#[test]
fn law_2_keys_are_read_and_checked() {
    let base = "[[muscle]]\nname = \"m\"\nmaxIsometricForce = 100\n\
                optimalMuscleLength = 0.1\ntendonSlackLength = 0.2\n";
    let set = parse(&format!(
        "{base}forceVelocityLaw = 2\neccentricForceMax = 1.5\neccentricShapeFactor = 1.2\n\
         fiberDamping = 0.0\npennationAngleAtOptimal = 0.1\n"
    ))
    .unwrap();
    let p = &set.muscles[0].params;
    assert_eq!(p.law, muscle_set::ForceVelocityLaw::EccentricSaturating);
    assert_eq!((p.fecc, p.se, p.damping, p.penn0), (1.5, 1.2, 0.0, 0.1));
    let e = parse(&format!("{base}forceVelocityLaw = 3\n")).unwrap_err();
    assert!(e.to_string().contains("forceVelocityLaw = 3"), "{e}");
    assert_eq!(e.line, Some(6));
    let e = parse(&format!("{base}eccentricForceMax = 1.0\n")).unwrap_err();
    assert!(e.to_string().contains("eccentricForceMax"), "{e}");
}

#[test]
fn the_units_other_variables_are_start_values_of_the_table() {
    let text = "name = \"pair\"\n\
        [[muscle]]\nname = \"a\"\nmaxIsometricForce = 300.0\noptimalMuscleLength = 0.1\n\
        tendonSlackLength = 0.2\ntendonModel = 2\nactivationDynamics = 2\nexcitation = 1.0\n\
        [[muscle]]\nname = \"b\"\nmaxIsometricForce = 300.0\noptimalMuscleLength = 0.1\n\
        tendonSlackLength = 0.2\nactivation = 0.5\ntotalLength = 0.31\n";
    let set = muscle_set::table::parse(text, "pair.toml", "pair").unwrap();
    let a = &set.muscles[0];
    let b = &set.muscles[1];
    let start = muscle_set::fmu::start_value;
    assert_eq!(start(a, "tendonModel"), Some(2.0));
    assert_eq!(start(a, "activationDynamics"), Some(2.0));
    assert_eq!(start(a, "excitation"), Some(1.0));
    assert_eq!(
        start(b, "tendonModel"),
        None,
        "not given: the unit's own default"
    );
    assert_eq!(start(b, "activation"), Some(0.5));
    assert_eq!(start(b, "totalLength"), Some(0.31));
    assert_eq!(
        start(a, "totalLength"),
        Some(0.1 + 0.2),
        "default: LMopt + LTs"
    );
    // written back with the Enumerations as integers, read back the same
    let out = muscle_set::table::to_string(&set);
    assert!(out.contains("tendonModel = 2\n"), "{out}");
    let back = muscle_set::table::parse(&out, "back.toml", "pair").unwrap();
    assert_eq!(back.muscles[0].starts, a.starts);
    assert_eq!(back.muscles[1].starts, b.starts);
    // a misspelt key is refused by name
    let e = muscle_set::table::parse(&text.replace("tendonModel", "tendonModle"), "t.toml", "t")
        .unwrap_err();
    assert_eq!(e.to_string(), "t.toml:7: unknown key `tendonModle`");
}
