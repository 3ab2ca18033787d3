//! The OpenSim reader on the committed Gait10dof18musc model and on small inline
//! models for every error path.

// The literals are copied digit for digit from subject01.osim, which writes 17
// significant digits (e.g. 0.25144401436465003).
#![allow(clippy::excessive_precision)]

use muscle_set::{osim, ErrorKind, MuscleSet, MuscleSpec};

const SUBJECT01: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/opensim/Gait10dof18musc/subject01.osim"
);

fn subject01() -> MuscleSet {
    muscle_set::read_file(SUBJECT01).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn subject01_has_the_18_muscles_in_file_order() {
    let set = subject01();
    // The `name` attributes of the 18 Millard2012EquilibriumMuscle elements of
    // <ForceSet><objects>, in file order (lines 1502 ... 3209).
    let expected = [
        "hamstrings_r",
        "bifemsh_r",
        "glut_max_r",
        "iliopsoas_r",
        "rect_fem_r",
        "vasti_r",
        "gastroc_r",
        "soleus_r",
        "tib_ant_r",
        "hamstrings_l",
        "bifemsh_l",
        "glut_max_l",
        "iliopsoas_l",
        "rect_fem_l",
        "vasti_l",
        "gastroc_l",
        "soleus_l",
        "tib_ant_l",
    ];
    let names: Vec<&str> = set.muscles.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, expected);
    assert_eq!(set.name, "walk_subject01");
    assert!(set
        .muscles
        .iter()
        .all(|m| m.source_class == "Millard2012EquilibriumMuscle"));
    set.validate().unwrap();
}

#[test]
fn subject01_soleus_r_has_the_file_values() {
    let set = subject01();
    let m = set.get("soleus_r").unwrap();
    let p = &m.params;
    // subject01.osim lines 2268-2282 (read by hand):
    //   <max_isometric_force>5137</max_isometric_force>
    //   <optimal_fiber_length>0.05028880287293</optimal_fiber_length>
    //   <tendon_slack_length>0.25144401436465003</tendon_slack_length>
    //   <pennation_angle_at_optimal>0.43633231</pennation_angle_at_optimal>
    //   <max_contraction_velocity>10</max_contraction_velocity>
    //   <activation_time_constant>0.01</activation_time_constant>
    //   <deactivation_time_constant>0.040000000000000001</deactivation_time_constant>
    // and an empty TendonForceLengthCurve (strain_at_one_norm_force: default 0.049).
    assert_eq!(p.f0, 5137.0);
    assert_eq!(p.lm_opt, 0.05028880287293);
    assert_eq!(p.lts, 0.25144401436465003);
    assert_eq!(p.penn0, 0.43633231, "pennation carried over");
    assert_eq!(p.vmax, 10.0 * 0.05028880287293);
    assert_eq!(m.activation_time_constant, 0.01);
    assert_eq!(m.deactivation_time_constant, 0.04);
    assert_eq!(p.eps0, 0.049);
    // The scaled brachialis defaults.
    assert_eq!(p.mu, p.lm_opt);
    assert!((p.sigma / p.lm_opt - 0.025125 / 0.123).abs() < 1e-15);
    assert_eq!((p.jt, p.c2), (3.0, 0.531673));
    let c1 = 2.01937 * 5137.0 * 0.05028880287293 / (289.0 * 0.123);
    assert!((p.c1 - c1).abs() < 1e-12 * c1);
    // Law 2 with the file's ForceVelocityCurve (max_eccentric_velocity_force_multiplier
    // 1.3999999999999999) and OpenSim's default fiber_damping 0.1 (absent).
    assert_eq!(p.law, muscle_set::ForceVelocityLaw::EccentricSaturating);
    assert_eq!((p.fecc, p.damping), (1.3999999999999999, 0.1));
    assert!(m.mapping.fitted("hillCurvature").is_some());
}

#[test]
fn subject01_other_muscles_spot_checks() {
    let set = subject01();
    // hamstrings_r, lines 1545-1549: 2700, 0.12363108064316, 0.36975901183183701.
    let h = &set.get("hamstrings_r").unwrap().params;
    assert_eq!(
        (h.f0, h.lm_opt, h.lts),
        (2700.0, 0.12363108064316, 0.36975901183183701)
    );
    // vasti_l: 5000, 0.101374267400811, 0.15847011915529099.
    let v = &set.get("vasti_l").unwrap().params;
    assert_eq!(
        (v.f0, v.lm_opt, v.lts),
        (5000.0, 0.101374267400811, 0.15847011915529099)
    );
}

/// A model with one muscle element `muscle` (the ForceSet starts on line 4).
fn model(muscle: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n\
         <OpenSimDocument Version=\"40000\">\n\
         <Model name=\"tiny\">\n\
         <ForceSet name=\"forceset\">\n\
         <objects>\n\
         {muscle}\n\
         </objects>\n\
         </ForceSet>\n\
         </Model>\n\
         </OpenSimDocument>\n"
    )
}

/// A `class` muscle element `name` of force `f0`, LMopt 0.1 and LTS 0.2, then the `extra`
/// lines (one line each, so the line numbers the tests expect stay put).
fn element(class: &str, name: &str, f0: &str, extra: &[&str]) -> String {
    let mut e = format!(
        "<{class} name=\"{name}\">\n\
         <max_isometric_force>{f0}</max_isometric_force>\n\
         <optimal_fiber_length>0.1</optimal_fiber_length>\n\
         <tendon_slack_length>0.2</tendon_slack_length>\n"
    );
    for line in extra {
        e.push_str(line);
        e.push('\n');
    }
    e + &format!("</{class}>")
}

/// The single-muscle model of a Thelen muscle `name`, F0 100 N and `extra` lines.
fn thelen(name: &str, extra: &[&str]) -> String {
    model(&element("Thelen2003Muscle", name, "100", extra))
}

fn parse(text: &str) -> Result<MuscleSet, muscle_set::Error> {
    osim::parse(text, "tiny.osim", "tiny")
}

#[test]
fn the_three_classes_and_their_defaults() {
    let text = model(
        &[
            element("Thelen2003Muscle", "t", "100", &[]),
            element(
                "Thelen2003Muscle",
                "t2",
                "100",
                &[
                    "<FmaxTendonStrain>0.033</FmaxTendonStrain>",
                    "<max_contraction_velocity>5</max_contraction_velocity>",
                    "<activation_time_constant>0.02</activation_time_constant>",
                    "<deactivation_time_constant>0.07</deactivation_time_constant>",
                ],
            ),
            "<CoordinateLimitForce name=\"not_a_muscle\"><upper_stiffness>1</upper_stiffness></CoordinateLimitForce>".into(),
            element(
                "Millard2012EquilibriumMuscle",
                "m_old",
                "200",
                &[
                    "<MuscleFirstOrderActivationDynamicModel name=\"a\">",
                    "<activation_time_constant>0.012</activation_time_constant>",
                    "<deactivation_time_constant>0.045</deactivation_time_constant>",
                    "</MuscleFirstOrderActivationDynamicModel>",
                    "<TendonForceLengthCurve name=\"c\"><strain_at_one_norm_force>0.06</strain_at_one_norm_force></TendonForceLengthCurve>",
                ],
            ),
            element("Millard2012EquilibriumMuscle", "m", "200", &[]),
            element("DeGrooteFregly2016Muscle", "d", "300", &[]),
            element(
                "DeGrooteFregly2016Muscle",
                "d2",
                "300",
                &[
                    "<tendon_strain_at_one_norm_force>0.1</tendon_strain_at_one_norm_force>",
                    "<activation_time_constant>0.03</activation_time_constant>",
                    "<deactivation_time_constant>0.08</deactivation_time_constant>",
                    "<pennation_angle_at_optimal>0.2</pennation_angle_at_optimal>",
                ],
            ),
        ]
        .join("\n"),
    );
    let set = parse(&text).unwrap_or_else(|e| panic!("{e}"));
    let row = |n: &str| {
        let m = set.get(n).unwrap();
        (
            m.params.eps0,
            m.params.vmax,
            m.activation_time_constant,
            m.deactivation_time_constant,
            m.params.penn0,
        )
    };
    assert_eq!(set.muscles.len(), 6, "the CoordinateLimitForce is skipped");
    assert_eq!(row("t"), (0.04, 1.0, 0.015, 0.05, 0.0));
    assert_eq!(row("t2"), (0.033, 0.5, 0.02, 0.07, 0.0));
    assert_eq!(row("m_old"), (0.06, 1.0, 0.012, 0.045, 0.0));
    assert_eq!(row("m"), (0.049, 1.0, 0.01, 0.04, 0.0));
    assert_eq!(row("d"), (0.049, 1.0, 0.015, 0.06, 0.0));
    assert_eq!(row("d2"), (0.1, 1.0, 0.03, 0.08, 0.2));
    assert_eq!(
        set.get("d").unwrap().source_class,
        "DeGrooteFregly2016Muscle"
    );
}

#[test]
fn unsupported_class_is_refused_with_name_and_line() {
    let text = model(&format!(
        "{}\n\
         <RigidTendonMuscle name=\"rt\">\n\
           <max_isometric_force>100</max_isometric_force>\n\
         </RigidTendonMuscle>",
        element("Thelen2003Muscle", "ok", "100", &[])
    ));
    let e = parse(&text).unwrap_err();
    assert_eq!(
        e.kind,
        ErrorKind::UnsupportedClass("RigidTendonMuscle".into())
    );
    assert_eq!(e.line, Some(11));
    assert_eq!(e.muscle.as_deref(), Some("rt"));
    let msg = e.to_string();
    assert!(
        msg.starts_with("tiny.osim:11: RigidTendonMuscle \"rt\": unsupported muscle class"),
        "{msg}"
    );
}

#[test]
fn unsupported_muscles_are_all_named_or_skipped_and_other_forces_listed() {
    let text = model(&format!(
        "{}\n\
         <Schutte1993Muscle_Deprecated name=\"ecrl\"><max_isometric_force>1</max_isometric_force></Schutte1993Muscle_Deprecated>\n\
         <McKibbenActuator name=\"pneu\"><thread_stiffness>1</thread_stiffness></McKibbenActuator>\n\
         <RigidTendonMuscle name=\"rt\"><max_isometric_force>1</max_isometric_force></RigidTendonMuscle>",
        element("Thelen2003Muscle", "ok", "100", &[])
    ));
    let e = parse(&text).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with(
            "tiny.osim:11: muscles of unsupported classes: ecrl (Schutte1993Muscle_Deprecated, \
             line 11), rt (RigidTendonMuscle, line 13)"
        ),
        "{msg}"
    );
    assert!(msg.contains("--skip-unsupported"), "{msg}");
    let opts = muscle_set::Options {
        skip_unsupported: true,
        ..Default::default()
    };
    let (set, skipped) =
        muscle_set::osim::parse_listing(&text, "tiny.osim", "tiny", &opts).unwrap();
    assert_eq!(set.muscles.len(), 1);
    assert_eq!(set.muscles[0].name, "ok");
    let listed: Vec<(&str, &str, usize, bool)> = skipped
        .iter()
        .map(|s| (s.name.as_str(), s.class.as_str(), s.line, s.muscle))
        .collect();
    assert_eq!(
        listed,
        [
            ("ecrl", "Schutte1993Muscle_Deprecated", 11, true),
            ("pneu", "McKibbenActuator", 12, false),
            ("rt", "RigidTendonMuscle", 13, true),
        ]
    );
}

#[test]
fn missing_optimal_fiber_length_names_muscle_and_line() {
    let text = model(
        "<Millard2012EquilibriumMuscle name=\"soleus_r\">\n\
           <max_isometric_force>5137</max_isometric_force>\n\
           <tendon_slack_length>0.25</tendon_slack_length>\n\
         </Millard2012EquilibriumMuscle>",
    );
    let e = parse(&text).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Missing("optimal_fiber_length".into()));
    assert_eq!(e.line, Some(6), "the line of the muscle element");
    assert_eq!(
        e.to_string(),
        "tiny.osim:6: Millard2012EquilibriumMuscle \"soleus_r\": \
         missing required property <optimal_fiber_length>"
    );
}

#[test]
fn negative_force_names_muscle_property_and_line() {
    let text = model(&element(
        "DeGrooteFregly2016Muscle",
        "vasti_r",
        "-5000",
        &[],
    ));
    let e = parse(&text).unwrap_err();
    assert_eq!(
        e.kind,
        ErrorKind::NotPositive {
            property: "<max_isometric_force>".into(),
            value: -5000.0
        }
    );
    assert_eq!(e.line, Some(7), "the line of the property");
    assert_eq!(
        e.to_string(),
        "tiny.osim:7: DeGrooteFregly2016Muscle \"vasti_r\": \
         <max_isometric_force> = -5000 must be finite and > 0"
    );
}

#[test]
fn other_bad_values_are_refused() {
    let muscle = |extra: &str| thelen("m", &[extra]);
    // Not a number, line 10.
    let e = parse(&muscle("<FmaxTendonStrain>abc</FmaxTendonStrain>")).unwrap_err();
    assert_eq!(
        (e.kind.clone(), e.line),
        (
            ErrorKind::NotANumber {
                property: "FmaxTendonStrain".into(),
                text: "abc".into()
            },
            Some(10)
        )
    );
    // Zero time constant, NaN velocity, pennation of 90 degrees.
    for extra in [
        "<activation_time_constant>0</activation_time_constant>",
        "<max_contraction_velocity>NaN</max_contraction_velocity>",
        "<pennation_angle_at_optimal>-0.1</pennation_angle_at_optimal>",
        "<pennation_angle_at_optimal>1.5707963267948966</pennation_angle_at_optimal>",
    ] {
        let e = parse(&muscle(extra)).unwrap_err();
        assert_eq!(e.muscle.as_deref(), Some("m"), "{extra}");
        assert!(e.line.is_some(), "{extra}");
    }
    // Outside HillMuscle's supported range (F0 <= 1e7 N).
    let text = model(&element("Thelen2003Muscle", "huge", "1e9", &[]));
    let e = parse(&text).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Param(ref p) if p.name == "maxIsometricForce"));
    assert_eq!((e.line, e.muscle.as_deref()), (Some(6), Some("huge")));
}

#[test]
fn duplicate_names_and_empty_sets_are_refused() {
    let one = element("Thelen2003Muscle", "m", "100", &[]);
    let e = parse(&model(&format!("{one}\n{one}"))).unwrap_err();
    assert_eq!((e.kind, e.line), (ErrorKind::DuplicateName, Some(11)));

    let e = parse(&model("")).unwrap_err();
    assert_eq!((e.kind, e.line), (ErrorKind::NoMuscles, Some(5)));

    let e = parse("<OpenSimDocument><Model name=\"x\"/></OpenSimDocument>").unwrap_err();
    assert_eq!(e.kind, ErrorKind::MissingElement("ForceSet".into()));
}

#[test]
fn malformed_xml_is_refused_with_line() {
    // Mismatched end tag on line 9.
    let text = model(
        &element("Thelen2003Muscle", "m", "100", &[])
            .replace("</Thelen2003Muscle>", "</Thelen2003Musle>"),
    );
    let e = parse(&text).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Xml(_)), "{e}");
    assert_eq!(e.line, Some(10), "{e}");
    assert!(
        e.to_string().starts_with("tiny.osim:10: malformed XML"),
        "{e}"
    );

    // Truncated file: the innermost open element is named.
    let text = "<OpenSimDocument>\n<Model name=\"x\">\n<ForceSet>\n<objects>\n";
    let e = parse(text).unwrap_err();
    assert!(
        matches!(e.kind, ErrorKind::Xml(ref m) if m.contains("<objects>")),
        "{e}"
    );
    assert_eq!(e.line, Some(4));

    // Not XML at all.
    let e = parse("max_isometric_force = 3\n").unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Xml(_)), "{e}");

    // Unreadable file.
    let e = muscle_set::read_file("/nonexistent/x.osim").unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Io(_)), "{e}");
}

/// One Thelen, one Millard and one DeGroote muscle with law-2 properties.
fn law2_model() -> String {
    model(
        &[
            element(
                "Thelen2003Muscle",
                "t",
                "100",
                &[
                    "<pennation_angle_at_optimal>0.2</pennation_angle_at_optimal>",
                    "<Flen>1.6</Flen>",
                    "<Af>0.3</Af>",
                    "<KshapeActive>0.5</KshapeActive>",
                ],
            ),
            element(
                "Millard2012EquilibriumMuscle",
                "m",
                "200",
                &[
                    "<pennation_angle_at_optimal>0.3</pennation_angle_at_optimal>",
                    "<fiber_damping>0.05</fiber_damping>",
                    "<ForceVelocityCurve name=\"fv\">",
                    "<max_eccentric_velocity_force_multiplier>1.5</max_eccentric_velocity_force_multiplier>",
                    "</ForceVelocityCurve>",
                ],
            ),
            element("DeGrooteFregly2016Muscle", "d", "300", &[]),
        ]
        .join("\n"),
    )
}

/// Muscle `name` of [`law2_model`] read with the default options, which map it onto law 2.
fn law2_muscle(name: &str) -> MuscleSpec {
    let set = parse(&law2_model()).unwrap_or_else(|e| panic!("{e}"));
    let m = set.get(name).unwrap().clone();
    assert_eq!(
        m.params.law,
        muscle_set::ForceVelocityLaw::EccentricSaturating
    );
    m
}

#[test]
fn thelen_maps_onto_law_2_exactly() {
    let m = law2_muscle("t");
    let p = &m.params;
    // By hand: Fecc = Flen, k = Af, sigma = LMopt sqrt(gamma / 2) = 0.1 sqrt(0.25),
    // Se = 2 (Thelen's lengthening slope factor), d = 0.1 (Thelen has none), alpha0.
    assert_eq!(
        (p.fecc, p.k, p.se, p.damping, p.penn0),
        (1.6, 0.3, 2.0, 0.1, 0.2)
    );
    assert!((p.sigma - 0.05).abs() < 1e-15);
    assert_eq!(p.mu, 0.1);
    assert!(m.mapping.defaulted("fiberDamping").is_some());
    assert_eq!(
        m.mapping.carried("eccentricForceMax").unwrap().source,
        "Flen"
    );
    // Thelen 2003 Eq. 6 at a = fL = 1 (normalised, V = vmax):
    //   shortening  x = (F - 1) / (1 + F/Af)
    //   lengthening x = (F - 1) / ((2 + 2/Af)(Flen - F)/(Flen - 1))
    // holds for HillMuscle's g at x = v/vmax.
    let (af, flen) = (0.3, 1.6);
    for x in [-0.9, -0.5, -0.1, 0.1, 0.5, 2.0] {
        let (g, _) = hill_physics::fv_shape(p, x * p.vmax);
        let xt = if x <= 0.0 {
            (g - 1.0) / (1.0 + g / af)
        } else {
            (g - 1.0) / ((2.0 + 2.0 / af) * (flen - g) / (flen - 1.0))
        };
        assert!((xt - x).abs() < 1e-12, "x = {x}: Thelen gives {xt}");
    }
    // By hand at x = 0.5: beta_e = Af (Flen - 1) / (2 (1 + Af)) = 0.18 / 2.6,
    // g = (beta_e + 0.8) / (beta_e + 0.5) = 1.527027...
    let be = 0.18 / 2.6;
    let (g, _) = hill_physics::fv_shape(p, 0.5 * p.vmax);
    assert!((g - (be + 0.8) / (be + 0.5)).abs() < 1e-14);
    assert!((g - 1.527027).abs() < 1e-6);
}

#[test]
fn millard_carries_plateau_damping_and_fits_k() {
    let m = law2_muscle("m");
    let p = &m.params;
    assert_eq!((p.fecc, p.damping, p.penn0), (1.5, 0.05, 0.3));
    // Millard's isometric slope 5 (default) against law 2's (1 + k)/k: k near 0.25.
    let f = m.mapping.fitted("hillCurvature").unwrap();
    assert_eq!(f.value, p.k);
    assert!((0.2..0.3).contains(&p.k), "{}", p.k);
    assert!(f.max_error > 0.0 && f.max_error < 0.05, "{f:?}");
    let s = m.mapping.fitted("eccentricShapeFactor").unwrap();
    assert_eq!(s.value, p.se);
    assert!(s.max_error < 0.1, "{s:?}");
    // The fitted shortening branch at x = -0.5 by hand: k (1 - 0.5) / (k + 0.5); the
    // Bezier curve through (-1, 0), (-0.9, 0.0125), (0, 1) lies between 0.1 and 0.25.
    let (g, _) = hill_physics::fv_shape(p, -0.5 * p.vmax);
    assert!((g - 0.5 * p.k / (p.k + 0.5)).abs() < 1e-14);
    assert!((0.1..0.25).contains(&g), "{g}");
    // The active curve is not fitted: sigma stays the brachialis ratio.
    assert!((p.sigma / p.lm_opt - 0.025125 / 0.123).abs() < 1e-15);
    assert!(m.mapping.dropped("ActiveForceLengthCurve").is_some());
}

#[test]
fn degroote_plateau_is_its_curve_at_vmax() {
    let p = &law2_muscle("d").params;
    // fV(1) = d1 ln(d2 + d3 + sqrt((d2 + d3)^2 + 1)) + d4, d2 + d3 = -8.523.
    let y: f64 = -8.149 - 0.374;
    let fv1 = -0.3211 * (y + (y * y + 1.0).sqrt()).ln() + 0.8825;
    assert!((fv1 - 1.7938).abs() < 1e-3, "{fv1}");
    assert!((p.fecc - fv1).abs() < 1e-12);
    assert_eq!(p.damping, 0.01, "OpenSim's default fiber_damping");
    assert_eq!(p.penn0, 0.0);
}

#[test]
fn thesis_option_keeps_law_1_and_the_defaults() {
    let opts = muscle_set::Options {
        force_velocity: muscle_set::ForceVelocityLaw::Thesis,
        ..Default::default()
    };
    let set = osim::parse_with(&law2_model(), "tiny.osim", "tiny", &opts).unwrap();
    let d = hill_physics::Params::default();
    for m in &set.muscles {
        let p = &m.params;
        assert_eq!(p.law, muscle_set::ForceVelocityLaw::Thesis, "{}", m.name);
        assert_eq!((p.fecc, p.se, p.damping), (d.fecc, d.se, d.damping));
    }
    let t = set.get("t").unwrap();
    // k = Af and the pennation are still carried; Flen is reported dropped.
    assert_eq!((t.params.k, t.params.penn0), (0.3, 0.2));
    assert!(t.mapping.dropped("Flen=1.6").is_some(), "{:?}", t.mapping);
    assert!(t.mapping.carried("eccentricForceMax").is_none());
    let m = set.get("m").unwrap();
    assert_eq!(m.params.penn0, 0.3);
    assert!(m.mapping.dropped("fiber_damping=0.05").is_some());
}

#[test]
fn set_table_and_documentation_carry_the_new_parameters() {
    let set = parse(&law2_model()).unwrap();
    let start =
        |muscle: &str, name: &str| muscle_set::fmu::start_value(set.get(muscle).unwrap(), name);
    assert_eq!(
        start("t", "forceVelocityLaw"),
        Some(2.0),
        "an Enumeration start"
    );
    assert_eq!(start("t", "eccentricForceMax"), Some(1.6));
    assert_eq!(start("m", "pennationAngleAtOptimal"), Some(0.3));
    assert_eq!(start("m", "fiberDamping"), Some(0.05));
    assert_eq!(
        start("m", "muscleLength"),
        None,
        "not a parameter the set gives"
    );
    // the token follows the table text
    let text = muscle_set::table::to_string(&set);
    assert_eq!(
        muscle_set::fmu::token(&text),
        muscle_set::fmu::token(&text.clone())
    );
    assert_ne!(
        muscle_set::fmu::token(&text),
        muscle_set::fmu::token(&text.replacen("1.6", "1.7", 1))
    );
    let html = muscle_set::fmu::documentation_fragment(&set);
    assert!(html.contains("<table>") && html.ends_with("</table>\n"));
    assert!(html.contains("<td>Thelen2003Muscle</td>"), "{html}");
    assert!(html.contains("hillCurvature="), "{html}");
    let md = muscle_set::mapping::markdown_report(&set);
    assert_eq!(md.lines().filter(|l| l.starts_with("| ")).count(), 1 + 3);
}
