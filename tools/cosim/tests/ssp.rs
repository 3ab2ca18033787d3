//! SSP 1.0: every experiment shipped as a package runs in cosim exactly as its system
//! file does (bit for bit), and broken packages are refused before anything is loaded,
//! with an error naming the file, the line, the element and the reason (docs/ssp.md).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use harness::system::System;
use harness::Table;

/// The experiments shipped as target/ssp/NAME.ssp.
const SYSTEMS: [&str; 6] = harness::ssp::EXPERIMENTS;

fn scenario(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.toml"))
}

/// Packages the FMUs the scenarios use when they are missing.
fn fmus() {
    for v in [2, 3] {
        for m in ["HillMuscle", "Limb", "HangingLoad"] {
            harness::import::packaged::fmu(v, m);
        }
    }
}

fn run(system: &System) -> Table {
    system.build(None).unwrap().run().unwrap()
}

/// Equal to the bit (NaN included), column by column.
fn assert_bit_identical(a: &Table, b: &Table, what: &str) {
    assert_eq!(a.names, b.names, "{what}: columns");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.time), bits(&b.time), "{what}: time");
    for (n, (x, y)) in a.names.iter().zip(a.columns.iter().zip(&b.columns)) {
        assert_eq!(bits(x), bits(y), "{what}: column {n}");
    }
}

#[test]
fn round_trip_toml_ssp_cosim_is_bit_identical() {
    fmus();
    let dir = tempfile::tempdir().unwrap();
    for name in SYSTEMS {
        let toml = System::read(scenario(name)).unwrap();
        let ssp = dir.path().join(format!("{name}.ssp"));
        harness::ssp::export(&toml, &ssp).unwrap();
        let again = dir.path().join("again");
        std::fs::create_dir_all(&again).unwrap();
        let again = again.join(format!("{name}.ssp"));
        harness::ssp::export(&toml, &again).unwrap();
        assert!(
            std::fs::read(&ssp).unwrap() == std::fs::read(&again).unwrap(),
            "{name}: exporting twice gives the same bytes"
        );
        let read = harness::ssp::read(&ssp).unwrap();
        let (a, b) = (run(&toml), run(&read.system));
        assert!(a.time.len() > 100, "{name}: the run has steps");
        assert_bit_identical(&a, &b, name);
    }
}

/// `cosim run` of the TOML and of the package (and of the bare .ssd beside its FMUs)
/// write the same CSV bytes.
#[test]
fn cli_runs_package_and_bare_ssd() {
    fmus();
    let dir = tempfile::tempdir().unwrap();
    let cosim = |args: &[&std::ffi::OsStr]| {
        let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
            .args(args)
            .arg("--no-progress")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let ssp = dir.path().join("biceps-curl.ssp");
    let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("ssp")
        .arg("export")
        .arg(scenario("biceps-curl"))
        .arg("-o")
        .arg(&ssp)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = |n: &str| dir.path().join(n);
    let s = scenario("biceps-curl");
    cosim(&[
        "run".as_ref(),
        s.as_os_str(),
        "--output".as_ref(),
        csv("toml.csv").as_os_str(),
    ]);
    cosim(&[
        "run".as_ref(),
        ssp.as_os_str(),
        "--output".as_ref(),
        csv("ssp.csv").as_os_str(),
    ]);
    let unpacked = unpack(&ssp, &dir.path().join("unpacked"));
    let ssd = unpacked.join("SystemStructure.ssd");
    cosim(&[
        "simulate".as_ref(),
        ssd.as_os_str(),
        "--output".as_ref(),
        csv("ssd.csv").as_os_str(),
    ]);
    let toml = std::fs::read(csv("toml.csv")).unwrap();
    assert!(toml.len() > 10_000);
    assert_eq!(toml, std::fs::read(csv("ssp.csv")).unwrap(), ".ssp");
    assert_eq!(toml, std::fs::read(csv("ssd.csv")).unwrap(), "bare .ssd");
}

/// Extracts a package into `dir`.
fn unpack(ssp: &Path, dir: &Path) -> PathBuf {
    let f = std::fs::File::open(ssp).unwrap();
    zip::ZipArchive::new(f).unwrap().extract(dir).unwrap();
    dir.to_path_buf()
}

/// An exported package of `name` unpacked into a fresh directory.
fn unpacked(name: &str) -> (tempfile::TempDir, PathBuf) {
    fmus();
    let dir = tempfile::tempdir().unwrap();
    let ssp = dir.path().join(format!("{name}.ssp"));
    harness::ssp::export(&System::read(scenario(name)).unwrap(), &ssp).unwrap();
    let d = unpack(&ssp, &dir.path().join("x"));
    (dir, d)
}

/// Replaces the first occurrence of `from` after the first line containing `after` in
/// `file`; returns the (1-based) line of the replacement.
fn edit(file: &Path, after: &str, from: &str, to: &str) -> usize {
    let text = std::fs::read_to_string(file).unwrap();
    let start = text
        .find(after)
        .unwrap_or_else(|| panic!("{after} not in {file:?}"));
    let at = start
        + text[start..]
            .find(from)
            .unwrap_or_else(|| panic!("{from} not found"));
    let line = text[..at].matches('\n').count() + 1;
    let new = format!("{}{to}{}", &text[..at], &text[at + from.len()..]);
    std::fs::write(file, new).unwrap();
    line
}

fn read_err(ssd: &Path) -> String {
    match harness::ssp::read(ssd) {
        Ok(_) => panic!("{ssd:?} was accepted"),
        // Printed for docs/ssp.md (`cargo test -p harness --test ssp -- --nocapture`).
        Err(e) => {
            eprintln!("refused: {e}");
            e.to_string()
        }
    }
}

/// Edits `file` of the unpacked `system` package (`after`, `from`, `to` as [`edit`] takes
/// them) and checks that reading the package is refused with an error that names the file,
/// the edited line and every one of `parts`.
fn refused(system: &str, file: &str, (after, from, to): (&str, &str, &str), parts: &[&str]) {
    let (_dir, d) = unpacked(system);
    let line = edit(&d.join(file), after, from, to);
    let msg = read_err(&d.join("SystemStructure.ssd"));
    common::assert_mentions(&msg, &[&format!("{file} line {line}:")]);
    common::assert_mentions(&msg, parts);
}

#[test]
fn missing_fmu_is_refused_and_nothing_runs() {
    let (dir, d) = unpacked("biceps-curl");
    let ssd = d.join("SystemStructure.ssd");
    let line = edit(
        &ssd,
        "<ssd:Component name=\"limb\"",
        "<ssd:Component",
        "<ssd:Component",
    );
    std::fs::remove_file(d.join("resources/Limb.fmu")).unwrap();
    let msg = read_err(&ssd);
    common::assert_mentions(
        &msg,
        &[
            &format!("line {line}:"),
            "Component \"limb\"",
            "\"resources/Limb.fmu\" not found",
        ],
    );
    // The same as a package through the CLI: an error, and no result file.
    let ssp = dir.path().join("broken.ssp");
    let mut entries = Vec::new();
    for e in [
        "SystemStructure.ssd",
        "resources/HillMuscle.fmu",
        "resources/elastic.ssv",
    ] {
        entries.push((e, std::fs::read(d.join(e)).unwrap()));
    }
    let refs: Vec<(&str, &[u8])> = entries.iter().map(|(n, b)| (*n, b.as_slice())).collect();
    common::write_zip(dir.path(), "broken.ssp", &refs);
    let out = dir.path().join("out.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("run")
        .arg(&ssp)
        .arg("--output")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    common::assert_mentions(
        &err,
        &[
            "broken.ssp: SystemStructure.ssd line",
            "Component \"limb\"",
            "not found",
        ],
    );
    assert!(!out.exists(), "nothing was simulated");
}

#[test]
fn connection_to_unknown_connector_is_refused() {
    refused(
        "biceps-curl",
        "SystemStructure.ssd",
        (
            "<ssd:Connection ",
            "endConnector=\"totalLength\"",
            "endConnector=\"totalLenght\"",
        ),
        &["endConnector \"totalLenght\"", "component \"elastic\""],
    );
}

#[test]
fn connector_type_mismatch_is_refused() {
    refused(
        "biceps-curl",
        "SystemStructure.ssd",
        (
            "name=\"elastic\"",
            "<ssc:Real unit=\"m\"/>",
            "<ssc:Integer/>",
        ),
        &[
            "Connector \"elastic.totalLength\"",
            "type mismatch",
            "ssc:Integer",
            "Float64",
        ],
    );
}

#[test]
fn connector_unit_mismatch_is_refused() {
    refused(
        "biceps-curl",
        "SystemStructure.ssd",
        ("name=\"rigid\"", "unit=\"m/s\"", "unit=\"mm/s\""),
        &[
            "Connector \"rigid.totalLengthRate\"",
            "unit mismatch",
            "\"mm/s\"",
            "\"m/s\"",
        ],
    );
}

#[test]
fn parameter_naming_unknown_variable_is_refused() {
    refused(
        "biceps-curl",
        "resources/elastic.ssv",
        (
            "<ssv:Parameters>",
            "name=\"tendonModel\"",
            "name=\"tendonModle\"",
        ),
        &[
            "Parameter \"elastic.tendonModle\"",
            "HillMuscle.fmu (component elastic) has no variable tendonModle",
        ],
    );
}

#[test]
fn parameter_type_mismatch_is_refused() {
    refused(
        "biceps-curl",
        "resources/limb.ssv",
        (
            "name=\"motionMode\"",
            "<ssv:Integer value=\"2\"/>",
            "<ssv:Real value=\"2.0\"/>",
        ),
        &["Parameter \"limb.motionMode\"", "type mismatch"],
    );
}

/// A parameter given in another unit of the same dimension is converted (kN -> N); one
/// of another dimension is refused.
#[test]
fn parameter_units_are_converted_or_refused() {
    let (_dir, d) = unpacked("isotonic");
    let ssv = d.join("resources/load.ssv");
    let kn =
        "<ssv:Units><ssc:Unit xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
              name=\"kN\"><ssc:BaseUnit kg=\"1\" m=\"1\" s=\"-2\" factor=\"1000\"/></ssc:Unit>\
              </ssv:Units></ssv:ParameterSet>";
    edit(&ssv, "<ssv:Parameters>", "</ssv:ParameterSet>", kn);
    edit(
        &ssv,
        "name=\"weight\"",
        "value=\"100.0\" unit=\"N\"",
        "value=\"0.25\" unit=\"kN\"",
    );
    let ssd = d.join("SystemStructure.ssd");
    let s = harness::ssp::read(&ssd).unwrap();
    let load = s
        .system
        .file
        .fmus
        .iter()
        .find(|f| f.name == "load")
        .unwrap();
    assert_eq!(load.parameters["weight"].as_float(), Some(250.0));
    let line = edit(&ssv, "name=\"initialLength\"", "unit=\"m\"", "unit=\"kN\"");
    let msg = read_err(&ssd);
    common::assert_mentions(
        &msg,
        &[
            &format!("line {line}:"),
            "Parameter \"load.initialLength\"",
            "unit mismatch",
            "\"kN\"",
            "\"m\"",
        ],
    );
}

#[test]
fn connection_unit_mismatch_is_refused() {
    refused(
        "isotonic",
        "SystemStructure.ssd",
        (
            "<ssd:Connections>",
            "startElement=\"muscle\" startConnector=\"tendonForce\"",
            "startElement=\"load\" startConnector=\"totalLength\"",
        ),
        &[
            "Connection load.totalLength -> load.tendonForce",
            "unit mismatch: \"m\" cannot be converted to \"N\"",
        ],
    );
}
