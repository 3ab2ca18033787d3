//! Builds what the extension embeds, with the root workspace's own packager:
//!
//! 1. `cargo run --release -p package -- --no-ssp --out OUT_DIR/fmu` in the root
//!    workspace (python/..), which builds the model libraries and writes the stock FMUs;
//!    the extension embeds `fmi2/HillMuscle.fmu` and `fmi3/HillMuscle.fmu` (the package
//!    tool's bytes) and the prebuilt set library `libMuscleSet.so`, which
//!    `hillmuscle.package_set` zips around each set's modelDescription.xml.
//! 2. `HILLMUSCLE_EPOCH`: the FMUs' zip timestamp (`SOURCE_DATE_EPOCH`, else the commit
//!    time of HEAD), so the sets the extension writes match the package tool's.
//!
//! With `HILLMUSCLE_PACKAGED=DIR` no cargo runs: the package tool has already run with
//! the target directory DIR (`DIR/fmu/fmi{2,3}/HillMuscle.fmu`,
//! `DIR/release/libMuscleSet.so`); scripts/test.d/85-python-package.sh does that, so the
//! extension can be built in the root workspace's target directory, sharing its
//! dependencies (a cold build: ~1 min instead of ~7).
//!
//! The nested cargo uses the root workspace's target directory (`<root>/target`, where
//! `bash scripts/test.sh` and `cargo run -p package` already built everything), or
//! `<root>/target/python-models` when this build itself runs in `<root>/target` (cargo
//! would wait for its own lock). `HILLMUSCLE_WORKSPACE` names the root when the crate is
//! built outside a checkout.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The set's own table and the unit's table in the root workspace (package::SET_TABLE,
/// package::UNIT_TABLE; a build script cannot use the package crate).
const SET_TABLE: &str = "models/muscle-set/modelDescription/MuscleSet.toml";
const UNIT_TABLE: &str = "crates/muscle-unit/unit.toml";

fn main() {
    if let Err(e) = run() {
        eprintln!("hillmuscle build: error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let manifest = PathBuf::from(env("CARGO_MANIFEST_DIR")?);
    let root = match std::env::var_os("HILLMUSCLE_WORKSPACE") {
        Some(r) => PathBuf::from(r),
        None => manifest.join(".."),
    };
    let root = root
        .canonicalize()
        .map_err(|e| format!("the HillMuscle workspace {}: {e}", root.display()))?;
    if !root.join("package/Cargo.toml").is_file() {
        return Err(format!(
            "{} is not a HillMuscle checkout (no package/Cargo.toml): build the Python \
             package from the repository (pip install ./python), or set HILLMUSCLE_WORKSPACE",
            root.display()
        ));
    }
    let out = PathBuf::from(env("OUT_DIR")?);
    let (fmus, lib) = match std::env::var_os("HILLMUSCLE_PACKAGED") {
        // The package tool has run with that target directory (scripts/test.d/85-...).
        Some(dir) => {
            let dir = PathBuf::from(dir);
            (dir.join("fmu"), dir.join("release/libMuscleSet.so"))
        }
        None => {
            let target = nested_target(&root, &out);
            package(&root, &target, &out.join("fmu"))?;
            (out.join("fmu"), target.join("release/libMuscleSet.so"))
        }
    };
    // The set library and the two tables a set's modelDescription.xml is made of.
    for (from, to) in [
        (fmus.join("fmi2/HillMuscle.fmu"), "HillMuscle-fmi2.fmu"),
        (fmus.join("fmi3/HillMuscle.fmu"), "HillMuscle-fmi3.fmu"),
        (lib, "libMuscleSet.so"),
        (root.join(SET_TABLE), "MuscleSet.toml"),
        (root.join(UNIT_TABLE), "unit.toml"),
    ] {
        std::fs::copy(&from, out.join(to)).map_err(|e| {
            let hint = match std::env::var_os("HILLMUSCLE_PACKAGED") {
                Some(_) => {
                    " (HILLMUSCLE_PACKAGED is set: run `cargo run --release -p package` first)"
                }
                None => "",
            };
            format!("{}: {e}{hint}", from.display())
        })?;
    }
    println!("cargo:rustc-env=HILLMUSCLE_EPOCH={}", epoch(&root));
    println!("cargo:rustc-env=HILLMUSCLE_ROOT={}", root.display());
    for dir in [
        "src",
        "crates",
        "models",
        "modelDescription",
        "package",
        "build.rs",
        "Cargo.toml",
        "Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={}", root.join(dir).display());
    }
    for var in [
        "HILLMUSCLE_WORKSPACE",
        "HILLMUSCLE_PACKAGED",
        "SOURCE_DATE_EPOCH",
    ] {
        println!("cargo:rerun-if-env-changed={var}");
    }
    Ok(())
}

fn env(name: &str) -> Result<String, String> {
    std::env::var(name).map_err(|_| format!("{name} is not set (run by cargo)"))
}

/// The target directory of the nested cargo: `<root>/target`, unless this build's own
/// target directory (OUT_DIR = `<dir>/[<triple>/]<profile>/build/<pkg>/out`) is that.
fn nested_target(root: &Path, out: &Path) -> PathBuf {
    let shared = root.join("target");
    let own = out.ancestors().nth(4);
    let own_is_shared = |d: &Path| d.canonicalize().ok() == shared.canonicalize().ok();
    let clash = own.is_some_and(own_is_shared) || out.ancestors().nth(5).is_some_and(own_is_shared);
    if clash {
        shared.join("python-models")
    } else {
        shared
    }
}

/// Runs the root workspace's packager: the stock FMUs into `fmu_dir`.
fn package(root: &Path, target: &Path, fmu_dir: &Path) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root)
        .args([
            "run",
            "--release",
            "-p",
            "package",
            "--",
            "--no-ssp",
            "--out",
        ])
        .arg(fmu_dir);
    // The outer build's configuration (profile, target directory, flags) is not the
    // root workspace's: a plain `cargo run -p package` there, sharing its cache.
    for (key, _) in std::env::vars_os() {
        let k = key.to_string_lossy();
        let keep = ["CARGO_HOME", "CARGO_MAKEFLAGS"].contains(&k.as_ref())
            || [
                "CARGO_NET_",
                "CARGO_HTTP_",
                "CARGO_REGISTRIES_",
                "CARGO_REGISTRY_",
            ]
            .iter()
            .any(|p| k.starts_with(p));
        if k.starts_with("CARGO_") && !keep {
            cmd.env_remove(&key);
        }
    }
    cmd.env("CARGO_TARGET_DIR", target);
    // The packager's own report goes to this build's log, not to maturin's output.
    let output = cmd
        .output()
        .map_err(|e| format!("cannot run cargo in {}: {e}", root.display()))?;
    if !output.status.success() {
        return Err(format!(
            "`cargo run --release -p package` in {} failed ({}):\n{}",
            root.display(),
            output.status,
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    Ok(())
}

/// `SOURCE_DATE_EPOCH`, else the commit time of HEAD, else 0 (the zip format's 1980).
fn epoch(root: &Path) -> i64 {
    if let Some(t) = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse().ok())
    {
        return t;
    }
    Command::new("git")
        .current_dir(root)
        .args(["log", "-1", "--format=%ct"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok())
        .unwrap_or(0)
}
