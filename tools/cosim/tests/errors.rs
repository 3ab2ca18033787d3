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

/// A model description of FMI `version` ("2.0" or "3.0") with one `interface` element
/// (`CoSimulation` or `ModelExchange`) of model identifier `id` and no variables.
fn description(version: &str, interface: &str, id: &str) -> String {
    let token = if version == "2.0" {
        "guid"
    } else {
        "instantiationToken"
    };
    format!(
        "<fmiModelDescription fmiVersion=\"{version}\" {token}=\"x\"><{interface} \
         modelIdentifier=\"{id}\"/><ModelVariables/></fmiModelDescription>"
    )
}

/// The error of loading an FMI 2 co-simulation FMU `name` of model identifier `id` whose
/// binaries/linux64 library is `so`.
fn library_error(name: &str, id: &str, so: &[u8]) -> String {
    let md = description("2.0", "CoSimulation", id);
    let lib = format!("binaries/linux64/{id}.so");
    load_error(name, &[("modelDescription.xml", md.as_bytes()), (&lib, so)])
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
    common::assert_mentions(&m, &["bad.fmu", "not a readable FMU archive"]);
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
    common::assert_mentions(&m, &["badxml.fmu", "modelDescription.xml"]);
}

#[test]
fn model_exchange_only() {
    let m = md_error(
        "me.fmu",
        description("2.0", "ModelExchange", "M").as_bytes(),
    );
    assert!(m.contains("not a Co-Simulation FMU"), "{m}");
}

#[test]
fn missing_binary() {
    let m = md_error(
        "nobin.fmu",
        description("3.0", "CoSimulation", "Nothing").as_bytes(),
    );
    common::assert_mentions(&m, &["Nothing", "binaries/x86_64-linux/Nothing.so"]);
}

#[test]
fn binary_not_a_library() {
    let m = library_error("garbage.fmu", "G", b"not an ELF file");
    common::assert_mentions(&m, &["FMU G", "cannot load shared library"]);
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
    let m = library_error("nosym.fmu", "Hollow", &bytes);
    common::assert_mentions(&m, &["FMU Hollow", "does not export fmi2"]);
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
    common::assert_mentions(&m, &["inst", "fmi2Instantiate"]);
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
