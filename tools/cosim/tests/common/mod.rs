// Shared helpers of the harness integration tests (included with `mod common;`).
#![allow(dead_code)]

use std::path::PathBuf;

/// The packaged HillMuscle FMU for FMI `version` (2 or 3), packaged first when it has
/// not been built (`cargo run --release -p package`, once per process). Always `Some`:
/// the `Option` keeps the tests' `let Some(..) else`.
pub fn hill_muscle_fmu(version: u32) -> Option<PathBuf> {
    Some(harness::import::packaged::fmu(version, "HillMuscle"))
}

/// Asserts that the error message `msg` contains every one of `parts`.
pub fn assert_mentions(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "\"{p}\" not in the error: {msg}");
    }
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
