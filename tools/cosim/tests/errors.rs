//! Error paths: every failure is an error value naming the FMU, the function and the
//! status; never a panic.

mod common;

use harness::import::Fmu;
use harness::Error;

fn msg(r: Result<Fmu, Error>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

/// The error of loading an FMU `name` made of `entries`.
fn load_error(name: &str, entries: &[(&str, &[u8])]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = common::write_zip(dir.path(), name, entries);
    msg(Fmu::load(&p))
}

/// The error of loading an FMU `name` of only a modelDescription.xml, `xml`.
fn md_error(name: &str, xml: &[u8]) -> String {
    load_error(name, &[("modelDescription.xml", xml)])
}

#[test]
fn missing_file() {
    let m = msg(Fmu::load("/nonexistent/X.fmu"));
    assert!(m.contains("/nonexistent/X.fmu"), "{m}");
}

#[test]
fn not_a_zip() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.fmu");
    std::fs::write(&p, b"this is not a zip").unwrap();
    let m = msg(Fmu::load(&p));
    assert!(
        m.contains("bad.fmu") && m.contains("not a readable FMU archive"),
        "{m}"
    );
}

#[test]
fn no_model_description() {
    let m = load_error("empty.fmu", &[("readme.txt", b"hi")]);
    assert!(m.contains("no modelDescription.xml"), "{m}");
}

#[test]
fn bad_xml() {
    let m = md_error(
        "badxml.fmu",
        b"<fmiModelDescription fmiVersion=\"2.0\" guid=\"x\"><CoSim",
    );
    assert!(
        m.contains("badxml.fmu") && m.contains("modelDescription.xml"),
        "{m}"
    );
}

#[test]
fn model_exchange_only() {
    let m = md_error(
        "me.fmu",
        b"<fmiModelDescription fmiVersion=\"2.0\" guid=\"x\"><ModelExchange modelIdentifier=\"M\"/><ModelVariables/></fmiModelDescription>",
    );
    assert!(m.contains("not a Co-Simulation FMU"), "{m}");
}

#[test]
fn missing_binary() {
    let m = md_error(
        "nobin.fmu",
        b"<fmiModelDescription fmiVersion=\"3.0\" instantiationToken=\"x\"><CoSimulation modelIdentifier=\"Nothing\"/><ModelVariables/></fmiModelDescription>",
    );
    assert!(
        m.contains("Nothing") && m.contains("binaries/x86_64-linux/Nothing.so"),
        "{m}"
    );
}

#[test]
fn binary_not_a_library() {
    let m = load_error(
        "garbage.fmu",
        &[
            (
                "modelDescription.xml",
                b"<fmiModelDescription fmiVersion=\"2.0\" guid=\"x\"><CoSimulation modelIdentifier=\"G\"/><ModelVariables/></fmiModelDescription>",
            ),
            ("binaries/linux64/G.so", b"not an ELF file"),
        ],
    );
    assert!(
        m.contains("FMU G") && m.contains("cannot load shared library"),
        "{m}"
    );
}

/// An FMI 2 model description over the FMI 3 HillMuscle library: the library exports
/// fmi2* too (one .so serves both), so swap it for a library that has none of them: the
/// FMI 2 binary declared as FMI 3 lacks nothing either; instead declare FMI 3 over a
/// library we know exports only FMI symbols of its own version? HillMuscle exports both,
/// so use a system library (libm) renamed: it lacks every FMI function.
#[test]
fn missing_symbol() {
    let libm = [
        "/lib/x86_64-linux-gnu/libm.so.6",
        "/usr/lib/x86_64-linux-gnu/libm.so.6",
    ]
    .into_iter()
    .find(|p| std::path::Path::new(p).is_file());
    let Some(libm) = libm else {
        eprintln!("SKIP: no libm.so.6 to stand in for a library without FMI functions");
        return;
    };
    let bytes = std::fs::read(libm).unwrap();
    let m = load_error(
        "nosym.fmu",
        &[
            (
                "modelDescription.xml",
                b"<fmiModelDescription fmiVersion=\"2.0\" guid=\"x\"><CoSimulation modelIdentifier=\"Hollow\"/><ModelVariables/></fmiModelDescription>",
            ),
            ("binaries/linux64/Hollow.so", &bytes),
        ],
    );
    assert!(
        m.contains("FMU Hollow") && m.contains("does not export fmi2"),
        "{m}"
    );
}

#[test]
fn wrong_guid_fails_at_instantiate() {
    let Some(fmu) = common::hill_muscle_fmu(2) else {
        return;
    };
    let xml = String::from_utf8(common::read_zip_entry(&fmu, "modelDescription.xml")).unwrap();
    let start = xml.find("guid=\"").unwrap() + 6;
    let end = start + xml[start..].find('"').unwrap();
    let bad = format!(
        "{}{{00000000-0000-0000-0000-000000000000}}{}",
        &xml[..start],
        &xml[end..]
    );
    let so = common::read_zip_entry(&fmu, "binaries/linux64/HillMuscle.so");
    let dir = tempfile::tempdir().unwrap();
    let p = common::write_zip(
        dir.path(),
        "badguid.fmu",
        &[
            ("modelDescription.xml", bad.as_bytes()),
            ("binaries/linux64/HillMuscle.so", &so),
        ],
    );
    let f = Fmu::load(&p).unwrap();
    let e = f
        .instantiate("inst", false)
        .err()
        .expect("instantiate must fail");
    let m = e.to_string();
    assert!(m.contains("inst") && m.contains("fmi2Instantiate"), "{m}");
}

#[test]
fn failing_calls_name_instance_function_status() {
    for v in [2, 3] {
        let Some(path) = common::hill_muscle_fmu(v) else {
            return;
        };
        let fmu = Fmu::load(&path).unwrap();
        let mut i = fmu.instantiate("bad_params", false).unwrap();
        // An invalid parameter (F0 <= 0) is refused at set time or at initialisation.
        let r = i
            .set("maxIsometricForce", -1.0)
            .and_then(|_| i.enter_initialization_mode(None, 0.0, None))
            .and_then(|_| i.exit_initialization_mode());
        let m = r.expect_err("F0 = -1 must be refused").to_string();
        assert!(m.contains("bad_params"), "{m}");
        assert!(m.contains("fmi"), "{m}");
        assert!(m.contains("Error") || m.contains("Discard"), "{m}");
        // Unknown variables are an error value too.
        let m = i.get("noSuchVariable").unwrap_err().to_string();
        assert!(m.contains("noSuchVariable"), "{m}");
    }
}
