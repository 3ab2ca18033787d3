//! The FMUs this workspace packages (`target/fmu/fmi{2,3}/<Model>.fmu`), built on demand
//! for tests: when one is missing, `cargo run --release -p package` runs once per process.
//! Tests therefore never pass by skipping the FMU they test.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, OnceLock};

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `<workspace>/target/fmu/fmi<version>/<model>.fmu`, whether it exists or not.
pub fn fmu_path(version: u32, model: &str) -> PathBuf {
    workspace_root()
        .join("target/fmu")
        .join(format!("fmi{version}"))
        .join(format!("{model}.fmu"))
}

/// The packaged FMU, packaging the workspace first if it is missing. Panics with the
/// packaging tool's output when packaging fails or does not produce the file.
pub fn fmu(version: u32, model: &str) -> PathBuf {
    let p = fmu_path(version, model);
    if p.is_file() {
        return p;
    }
    package();
    assert!(
        p.is_file(),
        "{} is still missing after `cargo run --release -p package`",
        p.display()
    );
    p
}

/// Runs `cargo run --release -p package` in the workspace root, once per process (later
/// calls wait for the first and return its outcome).
pub fn package() {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    static LOCK: Mutex<()> = Mutex::new(());
    let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let r = DONE.get_or_init(|| {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| env!("CARGO").into());
        eprintln!("packaging the FMUs: cargo run --release -p package");
        let out = Command::new(&cargo)
            .args(["run", "--release", "-q", "-p", "package"])
            .current_dir(workspace_root())
            .output()
            .map_err(|e| format!("cannot run {}: {e}", Path::new(&cargo).display()))?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!(
                "`cargo run --release -p package` failed ({}):\n{}",
                out.status,
                String::from_utf8_lossy(&out.stderr)
            ))
        }
    });
    if let Err(e) = r {
        panic!("{e}");
    }
}
