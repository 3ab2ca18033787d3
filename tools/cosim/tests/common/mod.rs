// Shared helpers of the harness integration tests (included with `mod common;`).
#![allow(dead_code)]

use std::path::PathBuf;

/// The packaged HillMuscle FMU for FMI `version` (2 or 3), or `None` (with a message) when
/// it has not been built; panics instead when HILLMUSCLE_REQUIRE_FMU is set.
pub fn hill_muscle_fmu(version: u32) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join("target/fmu")
        .join(format!("fmi{version}"))
        .join("HillMuscle.fmu");
    if p.is_file() {
        return Some(p);
    }
    if std::env::var_os("HILLMUSCLE_REQUIRE_FMU").is_some() {
        panic!(
            "{} is missing and HILLMUSCLE_REQUIRE_FMU is set: run `cargo run --release -p package`",
            p.display()
        );
    }
    eprintln!(
        "SKIP: {} not built (run `cargo run --release -p package`)",
        p.display()
    );
    None
}

/// Writes an .fmu (zip) with the given entries into `dir`.
pub fn write_zip(dir: &std::path::Path, name: &str, entries: &[(&str, &[u8])]) -> PathBuf {
    use std::io::Write;
    let path = dir.join(name);
    let f = std::fs::File::create(&path).unwrap();
    let mut z = zip::ZipWriter::new(f);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (n, data) in entries {
        z.start_file(*n, opts).unwrap();
        z.write_all(data).unwrap();
    }
    z.finish().unwrap();
    path
}

/// Reads one file out of a zip.
pub fn read_zip_entry(fmu: &std::path::Path, entry: &str) -> Vec<u8> {
    use std::io::Read;
    let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut f = z.by_name(entry).unwrap();
    let mut v = Vec::new();
    f.read_to_end(&mut v).unwrap();
    v
}
