use std::path::{Path, PathBuf};

use fmu_build::{Error, ModelTable};

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn hill_muscle() -> ModelTable {
    ModelTable::load(&repo_root().join("modelDescription/HillMuscle.toml"))
        .expect("HillMuscle.toml is valid")
}

const MINIMAL: &str = r#"
[model]
name = "M"
model_identifier = "M"
instantiation_token = "{0}"

[[unit]]
name = "m"
base = { m = 1 }

[[enumeration]]
name = "Mode"
items = [ { name = "a", value = 1 }, { name = "b", value = 3 } ]

[[variable]]
name = "time"
vr = 0
type = "Float64"
causality = "independent"
variability = "continuous"

[[variable]]
name = "u"
vr = 1
type = "Float64"
causality = "input"
variability = "continuous"
unit = "m"
start = 0.0

[[variable]]
name = "y"
vr = 2
type = "Float64"
causality = "output"
variability = "continuous"
depends_on = ["u"]

[[variable]]
name = "mode"
vr = 3
type = "Enumeration"
declared_type = "Mode"
causality = "parameter"
variability = "fixed"
start = 1
"#;

fn parse(text: &str) -> Result<ModelTable, Error> {
    ModelTable::from_toml_str(text, Path::new("test.toml"), PathBuf::new())
}

/// Problems reported for MINIMAL with `from` replaced by `to`.
fn problems(from: &str, to: &str) -> Vec<String> {
    assert!(MINIMAL.contains(from), "{from:?} not in MINIMAL");
    match parse(&MINIMAL.replacen(from, to, 1)) {
        Err(Error::Invalid { problems, .. }) => problems,
        Err(e) => panic!("expected validation problems, got {e}"),
        Ok(_) => panic!("expected validation problems for {to:?}"),
    }
}

fn assert_problem(from: &str, to: &str, needle: &str) {
    let p = problems(from, to);
    assert!(
        p.iter().any(|s| s.contains(needle)),
        "no problem containing {needle:?} in {p:#?}"
    );
}

#[test]
fn minimal_table_is_valid() {
    parse(MINIMAL).unwrap();
}

#[test]
fn hill_muscle_table_is_valid() {
    let t = hill_muscle();
    assert_eq!(t.model_identifier(), "HillMuscle");
    assert_eq!(t.variables.len(), 43);
    let states: Vec<(&str, &str)> = t
        .continuous_states()
        .iter()
        .map(|(s, d)| (s.name.as_str(), d.name.as_str()))
        .collect();
    assert_eq!(
        states,
        [
            ("muscleLength", "muscleVelocity"),
            ("activationState", "activationRate")
        ]
    );
}

#[test]
fn duplicate_name_and_value_reference() {
    assert_problem(
        "name = \"y\"",
        "name = \"u\"",
        "variable \"u\": name declared twice",
    );
    assert_problem(
        "vr = 2",
        "vr = 1",
        "value reference 1 already used by \"u\"",
    );
}

#[test]
fn illegal_causality_variability() {
    assert_problem(
        "causality = \"input\"\nvariability = \"continuous\"",
        "causality = \"input\"\nvariability = \"fixed\"",
        "variable \"u\": causality input with variability fixed is not allowed",
    );
    assert_problem(
        "causality = \"parameter\"\nvariability = \"fixed\"",
        "causality = \"parameter\"\nvariability = \"continuous\"",
        "variable \"mode\"",
    );
    assert_problem(
        "causality = \"independent\"\nvariability = \"continuous\"",
        "causality = \"independent\"\nvariability = \"discrete\"",
        "variable \"time\": causality independent with variability discrete",
    );
}

#[test]
fn start_rules() {
    assert_problem(
        "unit = \"m\"\nstart = 0.0",
        "unit = \"m\"",
        "variable \"u\": inputs need a start value",
    );
    assert_problem(
        "depends_on = [\"u\"]",
        "depends_on = [\"u\"]\nstart = 1.0",
        "variable \"y\": outputs are calculated by the model and must not have a start value",
    );
    assert_problem(
        "variability = \"continuous\"\n\n[[variable]]\nname = \"u\"",
        "variability = \"continuous\"\nstart = 0.0\n\n[[variable]]\nname = \"u\"",
        "variable \"time\": the independent variable must not have a start value",
    );
    assert_problem(
        "start = 0.0",
        "start = 0.0\nmin = 1.0",
        "variable \"u\": start 0 < min 1",
    );
}

#[test]
fn depends_on_rules() {
    assert_problem(
        "depends_on = [\"u\"]",
        "depends_on = [\"v\"]",
        "depends_on names \"v\", which is not a variable",
    );
    assert_problem(
        "depends_on = [\"u\"]",
        "depends_on = [\"mode\"]",
        "depends_on names \"mode\", which is a parameter",
    );
}

#[test]
fn enumeration_start_within_items() {
    assert_problem(
        "start = 1\n",
        "start = 2\n",
        "variable \"mode\": start 2 is not an item value of Mode (1, 3)",
    );
    assert_problem(
        "declared_type = \"Mode\"",
        "declared_type = \"Nope\"",
        "not a declared [[enumeration]]",
    );
}

#[test]
fn unknown_unit_and_field() {
    assert_problem(
        "unit = \"m\"\nstart",
        "unit = \"km\"\nstart",
        "unit \"km\" is not declared",
    );
    match parse(&MINIMAL.replacen("vr = 1", "vr = 1\nstrat = 2.0", 1)) {
        Err(Error::Parse { message, .. }) => assert!(message.contains("strat"), "{message}"),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn float_type_name_not_an_enumeration_name() {
    assert_problem(
        "name = \"Mode\"",
        "name = \"m\"",
        "enumeration \"m\" has the name of the generated Float64 type",
    );
}

#[test]
fn all_problems_reported_at_once() {
    let text = MINIMAL
        .replacen("vr = 2", "vr = 1", 1)
        .replacen("start = 1\n", "start = 7\n", 1);
    match parse(&text) {
        Err(e @ Error::Invalid { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("2 problem(s)"), "{msg}");
            assert!(msg.contains("\"y\"") && msg.contains("\"mode\""), "{msg}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn fmi2_indices_are_one_based_positions() {
    let t = hill_muscle();
    assert_eq!(t.fmi2_index("time"), Some(1));
    assert_eq!(t.fmi2_index("totalLength"), Some(2));
    assert_eq!(t.fmi2_index("activation"), Some(4));
    assert_eq!(t.fmi2_index("excitation"), Some(5));
    let ft = t.variable("tendonForce").unwrap();
    assert_eq!(t.fmi2_dependencies(ft).as_deref(), Some("2 3 4 7 15"));
    assert_eq!(t.fmi3_dependencies(ft).as_deref(), Some("1 2 3 11 25"));
    let xml = t.fmi2_model_description();
    assert!(
        xml.contains(r#"<Unknown index="6" dependencies="2 3 4 7 15"/>"#),
        "{xml}"
    );
    assert!(
        xml.contains(
            r#"<Unknown index="7" dependencies="2 7" dependenciesKind="fixed constant"/>"#
        ),
        "{xml}"
    );
    assert!(xml.contains(r#"<!-- index 6 -->"#));
}

#[test]
fn minimal_rust_constant_names() {
    let t = hill_muscle();
    let src = t.rust_source();
    for (name, vr) in [
        ("TIME", 0),
        ("TOTAL_LENGTH", 1),
        ("TOTAL_LENGTH_RATE", 2),
        ("ACTIVATION", 3),
        ("TENDON_FORCE", 10),
        ("TENDON_MODEL", 100),
        ("RELATIVE_TOLERANCE", 101),
        ("MAX_ISOMETRIC_FORCE", 110),
        ("PASSIVE_C1", 119),
        ("PASSIVE_C2", 120),
    ] {
        let line = format!("pub const {name}: u32 = {vr};");
        assert!(src.contains(&line), "missing {line}");
    }
    assert!(src.contains("pub const ELASTIC: i64 = 1;"));
    assert!(src.contains("pub const DEFAULT_STOP_TIME: f64 = 0.3;"));
}

#[test]
fn output_is_deterministic() {
    let a = hill_muscle();
    let b = hill_muscle();
    assert_eq!(a.fmi2_model_description(), b.fmi2_model_description());
    assert_eq!(a.fmi3_model_description(), b.fmi3_model_description());
    assert_eq!(a.rust_source(), b.rust_source());
    assert_eq!(
        a.documentation_html("<p>x</p>"),
        b.documentation_html("<p>x</p>")
    );
}

/// Parse the whole document; return the element names in document order
/// with their attributes.
fn elements(xml: &str) -> Vec<(String, Vec<(String, String)>)> {
    use quick_xml::events::Event;
    let mut r = quick_xml::Reader::from_str(xml);
    r.config_mut().check_end_names = true;
    let mut out = Vec::new();
    let mut depth = 0i32;
    loop {
        match r
            .read_event()
            .unwrap_or_else(|e| panic!("not well-formed at {}: {e}", r.buffer_position()))
        {
            ev @ (Event::Start(_) | Event::Empty(_)) => {
                let (Event::Start(e) | Event::Empty(e)) = &ev else {
                    unreachable!()
                };
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.expect("well-formed attribute");
                        (
                            String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                            a.unescape_value().expect("valid escapes").into_owned(),
                        )
                    })
                    .collect();
                out.push((
                    String::from_utf8(e.name().as_ref().to_vec()).unwrap(),
                    attrs,
                ));
                if matches!(ev, Event::Start(_)) {
                    depth += 1;
                }
            }
            Event::End(_) => depth -= 1,
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(depth, 0, "unbalanced elements");
    out
}

fn attr<'a>(e: &'a (String, Vec<(String, String)>), k: &str) -> Option<&'a str> {
    e.1.iter().find(|(n, _)| n == k).map(|(_, v)| v.as_str())
}

fn names(els: &[(String, Vec<(String, String)>)]) -> Vec<&str> {
    els.iter().map(|e| e.0.as_str()).collect()
}

/// An element of [`elements`]: its name and attributes.
type El = (String, Vec<(String, String)>);

/// The elements named `tag`, in document order.
fn tagged<'a>(els: &'a [El], tag: &str) -> Vec<&'a El> {
    els.iter().filter(|e| e.0 == tag).collect()
}

/// The first element named `tag`.
fn first<'a>(els: &'a [El], tag: &str) -> &'a El {
    els.iter()
        .find(|e| e.0 == tag)
        .unwrap_or_else(|| panic!("no <{tag}>"))
}

/// The attribute `k` of the elements named `tag`, in document order.
fn attrs<'a>(els: &'a [El], tag: &str, k: &str) -> Vec<&'a str> {
    tagged(els, tag)
        .into_iter()
        .map(|e| attr(e, k).unwrap())
        .collect()
}

/// Both descriptions' root: the FMI version, and the token under that version's name only.
#[test]
fn xml_roots_carry_version_and_token() {
    let t = hill_muscle();
    for (xml, version, token, other) in [
        (
            t.fmi2_model_description(),
            "2.0",
            "guid",
            "instantiationToken",
        ),
        (
            t.fmi3_model_description(),
            "3.0",
            "instantiationToken",
            "guid",
        ),
    ] {
        let els = elements(&xml);
        let root = &els[0];
        assert_eq!(root.0, "fmiModelDescription");
        assert_eq!(attr(root, "fmiVersion"), Some(version));
        let expected = t.model.instantiation_token.as_str();
        assert_eq!(attr(root, token), Some(expected), "{version}");
        assert_eq!(attr(root, other), None, "{version}");
    }
}

#[test]
fn fmi2_xml_structure() {
    let t = hill_muscle();
    let xml = t.fmi2_model_description();
    let els = elements(&xml);
    let root = &els[0];
    assert_eq!(attr(root, "generationTool"), Some("HillMuscle fmu-build"));
    assert_eq!(attr(root, "variableNamingConvention"), Some("flat"));
    assert_eq!(attr(root, "numberOfEventIndicators"), Some("0"));
    let n = names(&els);
    // Top-level order required by the FMI 2 schema.
    let order: Vec<usize> = [
        "CoSimulation",
        "UnitDefinitions",
        "TypeDefinitions",
        "LogCategories",
        "DefaultExperiment",
        "ModelVariables",
        "ModelStructure",
    ]
    .iter()
    .map(|x| {
        n.iter()
            .position(|y| y == x)
            .unwrap_or_else(|| panic!("no {x}"))
    })
    .collect();
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
    let cs = &els[order[0]];
    assert_eq!(attr(cs, "modelIdentifier"), Some("HillMuscle"));
    assert_eq!(attr(cs, "canGetAndSetFMUstate"), Some("true"));
    assert_eq!(
        n.iter().filter(|x| **x == "ScalarVariable").count(),
        t.variables.len()
    );
    let sv = tagged(&els, "ScalarVariable");
    let time = sv[0];
    assert_eq!(attr(time, "causality"), Some("independent"));
    assert_eq!(attr(time, "initial"), None);
    let tm = sv
        .iter()
        .find(|e| attr(e, "name") == Some("tendonModel"))
        .unwrap();
    assert_eq!(attr(tm, "initial"), Some("exact"));
    let en = els
        .iter()
        .find(|e| e.0 == "Enumeration" && attr(e, "declaredType").is_some())
        .unwrap();
    assert_eq!(attr(en, "declaredType"), Some("TendonModel"));
    assert_eq!(attr(en, "start"), Some("1"));
    // Unit and nominal on the declared type, min/max/start on the variable.
    assert!(
        xml.contains(r#"<Real declaredType="m, nominal 0.1" min="0" max="1e30" start="0.14145"/>"#),
        "{xml}"
    );
    assert!(
        xml.contains(
            "<SimpleType name=\"m, nominal 0.1\">\n      <Real unit=\"m\" nominal=\"0.1\"/>"
        ),
        "{xml}"
    );
    assert_eq!(
        els.iter()
            .filter(|e| e.0 == "Real" && attr(e, "unit").is_some())
            .count(),
        tagged(&els, "SimpleType").len() - t.enumerations.len()
    );
    // Outputs, Derivatives (muscleVelocity, activationRate), then InitialUnknowns: the
    // outputs, the states and their derivatives (all initial="calculated").
    let unknowns = tagged(&els, "Unknown");
    assert_eq!(unknowns.len(), 15);
    let idx: Vec<_> = unknowns.iter().map(|e| attr(e, "index").unwrap()).collect();
    assert_eq!(
        idx,
        ["6", "7", "8", "9", "41", "10", "16", "6", "7", "8", "9", "10", "15", "16", "41"]
    );
    assert_eq!(attr(unknowns[4], "dependencies"), Some("2 7"));
    assert_eq!(attr(unknowns[6], "dependencies"), Some("5 15"));
    assert_eq!(attr(unknowns[7], "dependencies"), None);
    // derivative="index of the state" on the derivatives' <Real>
    let ders: Vec<_> = els
        .iter()
        .filter(|e| e.0 == "Real" && attr(e, "derivative").is_some())
        .map(|e| attr(e, "derivative").unwrap())
        .collect();
    assert_eq!(ders, ["7", "15"]);
    let me = first(&els, "ModelExchange");
    assert_eq!(attr(me, "providesDirectionalDerivative"), Some("true"));
}

#[test]
fn fmi3_xml_structure() {
    let t = hill_muscle();
    let xml = t.fmi3_model_description();
    let els = elements(&xml);
    let cs = first(&els, "CoSimulation");
    assert_eq!(attr(cs, "canGetAndSetFMUState"), Some("true"));
    assert_eq!(attr(cs, "hasEventMode"), Some("false"));
    let et = first(&els, "EnumerationType");
    assert_eq!(attr(et, "name"), Some("TendonModel"));
    assert_eq!(tagged(&els, "Item").len(), 12);
    let vars: Vec<_> = els
        .iter()
        .filter(|e| {
            (e.0 == "Float64" || e.0 == "Enumeration") && attr(e, "valueReference").is_some()
        })
        .collect();
    assert_eq!(vars.len(), t.variables.len());
    // fmi-sim's FMI 3 reader refuses unit and nominal on a variable: they are on the
    // Float64Type the variable declares.
    let types = tagged(&els, "Float64Type");
    for (e, v) in vars.iter().zip(&t.variables) {
        assert_eq!(attr(e, "name"), Some(v.name.as_str()));
        assert_eq!(attr(e, "valueReference"), Some(v.vr.to_string().as_str()));
        assert_eq!(attr(e, "unit"), None, "{}", v.name);
        assert_eq!(attr(e, "nominal"), None, "{}", v.name);
        if e.0 == "Float64" {
            let ty = attr(e, "declaredType").map(|d| {
                *types
                    .iter()
                    .find(|t| attr(t, "name") == Some(d))
                    .unwrap_or_else(|| panic!("{}: no Float64Type {d}", v.name))
            });
            assert_eq!(
                ty.and_then(|t| attr(t, "unit")),
                v.unit.as_deref(),
                "{}",
                v.name
            );
            assert_eq!(
                ty.and_then(|t| attr(t, "nominal"))
                    .map(|n| n.parse::<f64>().unwrap()),
                v.nominal,
                "{}",
                v.name
            );
        }
    }
    assert_eq!(
        xml.matches("<Float64 name=\"time\" valueReference=\"0\" description=\"Simulation time\" causality=\"independent\" variability=\"continuous\" declaredType=\"s\"/>").count(),
        1
    );
    assert_eq!(
        xml.matches("<Float64Type name=\"N, nominal 100\" unit=\"N\" nominal=\"100\"/>")
            .count(),
        1
    );
    let outputs = tagged(&els, "Output");
    assert_eq!(outputs.len(), 5);
    assert_eq!(attr(outputs[0], "valueReference"), Some("10"));
    assert_eq!(attr(outputs[0], "dependencies"), Some("1 2 3 11 25"));
    assert_eq!(attr(outputs[1], "dependencies"), Some("1 11"));
    assert_eq!(attr(outputs[1], "dependenciesKind"), Some("fixed constant"));
    let iu = attrs(&els, "InitialUnknown", "valueReference");
    assert_eq!(iu, ["10", "11", "12", "13", "20", "25", "26", "14"]);
    let csd = attrs(&els, "ContinuousStateDerivative", "valueReference");
    assert_eq!(csd, ["20", "26"]);
    let ders: Vec<_> = els
        .iter()
        .filter(|e| e.0 == "Float64" && attr(e, "derivative").is_some())
        .map(|e| (attr(e, "name").unwrap(), attr(e, "derivative").unwrap()))
        .collect();
    assert_eq!(ders, [("muscleVelocity", "11"), ("activationRate", "25")]);
    let me = first(&els, "ModelExchange");
    assert_eq!(attr(me, "providesAdjointDerivatives"), Some("true"));
}

#[test]
fn documentation_page() {
    let t = hill_muscle();
    let frag = std::fs::read_to_string(t.documentation_fragment_path().unwrap()).unwrap();
    let html = t.documentation_html(&frag);
    assert!(html.starts_with("<!DOCTYPE html>\n<html"));
    let els = elements(&html.replacen("<!DOCTYPE html>", "", 1));
    let n = names(&els);
    assert!(n.contains(&"pre"), "fragment inserted");
    assert!(html.contains("dLM/dt = beta (tau - tau0) / (tau + alpha)"));
    // Variable table: header row + one row per variable, inside the table after "Variables".
    let rows_with_code_name = t
        .variables
        .iter()
        .filter(|v| {
            html.contains(&format!("<td>\n          <code>{}</code>", v.name))
                || html.contains(&format!("<code>{}</code>\n        </td>", v.name))
        })
        .count();
    assert_eq!(rows_with_code_name, t.variables.len(), "{html}");
    assert!(html.contains("<td>0.14145</td>"));
}
