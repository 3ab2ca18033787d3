//! `cargo run --release -p package`: build the model cdylibs and zip each into
//! an FMI 2.0 and an FMI 3.0 Co-Simulation FMU:
//!
//! ```text
//! target/fmu/fmi2/<Id>.fmu   modelDescription.xml, binaries/linux64/<Id>.so, documentation/index.html
//! target/fmu/fmi3/<Id>.fmu   modelDescription.xml, binaries/x86_64-linux/<Id>.so, documentation/index.html
//! ```
//!
//! Then the experiments whose systems are FMUs only (plus CSV input tables) are written
//! as SSP 1.0 packages, `target/ssp/<NAME>.ssp` (beside the `fmu` directory; `--no-ssp`
//! skips them; docs/ssp.md).
//!
//! With `--windows` every FMU also carries the Windows x86-64 DLL
//! (`binaries/win64/<Id>.dll`, `binaries/x86_64-windows/<Id>.dll`), cross-built with
//! Debian's Rust and MinGW-w64 (see [`windows`] and docs/windows.md).
//!
//! `target/fmu` is under the workspace root whatever `CARGO_TARGET_DIR` says
//! (masters, scripts and tests rely on that path); the cdylibs are taken from
//! cargo's real target directory. Every zip entry carries the same timestamp
//! (`SOURCE_DATE_EPOCH`, else the commit time of `HEAD`, else now), and so does
//! `generationDateAndTime`, so packaging the same build twice gives the same bytes.

use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Parser;
use fmu_build::ModelTable;
// The functions the Python package's extension shares (src/lib.rs).
use package::{check_platform, set_id, zip_time, Binaries, Result, SetFmu, SetTables};

mod windows;

/// One FMU to package. A partner model (limb, load) is one more entry.
struct ModelSpec {
    /// Cargo package that builds the cdylib.
    package: &'static str,
    /// Variable table, relative to the workspace root.
    table: &'static str,
    /// File name of the cdylib cargo produces (the `[lib] name`).
    cdylib: &'static str,
}

const MODELS: &[ModelSpec] = &[
    ModelSpec {
        package: "hill-muscle",
        table: "modelDescription/HillMuscle.toml",
        cdylib: "libHillMuscle.so",
    },
    ModelSpec {
        package: "limb",
        table: "models/limb/modelDescription/Limb.toml",
        cdylib: "libLimb.so",
    },
    ModelSpec {
        package: "load",
        table: "models/hanging-load/modelDescription/HangingLoad.toml",
        cdylib: "libHangingLoad.so",
    },
];

#[derive(Parser, Debug)]
#[command(about = "Build the model cdylibs and package them as FMI 2.0 and FMI 3.0 FMUs")]
struct Args {
    /// Use the debug build instead of the release build.
    #[arg(long)]
    debug: bool,
    /// Output directory (default: <workspace>/target/fmu); FMUs go to DIR/fmi2 and DIR/fmi3.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Do not run cargo build; package the cdylibs that exist.
    #[arg(long)]
    no_build: bool,
    /// Take the cdylibs from DIR instead of <target>/<profile>.
    #[arg(long, value_name = "DIR")]
    lib_dir: Option<PathBuf>,
    /// Package only the muscle-set FMU of FILE (an OpenSim .osim model or a TOML muscle
    /// table): the prebuilt set library, the set's modelDescription.xml and its muscle
    /// table in resources/ (no compiler per set). Without it: the stock FMUs, the
    /// Gait10dof18musc set and the SSP packages.
    #[arg(long, value_name = "FILE")]
    muscles: Option<PathBuf>,
    /// Model identifier of the `--muscles` FMU (default: from the file name).
    #[arg(long, value_name = "ID", requires = "muscles")]
    name: Option<String>,
    /// Force–velocity law of the muscles of OpenSim models in the muscle sets (the
    /// `--muscles` set and Gait10dof18musc): `eccentric-saturating` (law 2, with the
    /// model's eccentric plateau, curvature, damping) or `thesis` (law 1; eccentricForceMax,
    /// eccentricShapeFactor, fiberDamping at their unused defaults). A TOML muscle table
    /// carries its own `forceVelocityLaw`.
    #[arg(
        long,
        value_enum,
        value_name = "LAW",
        default_value = "eccentric-saturating"
    )]
    force_velocity: ForceVelocity,
    /// Leave the muscles of unsupported OpenSim classes out of the `--muscles` set (they
    /// are listed) instead of refusing the model.
    #[arg(long, requires = "muscles")]
    skip_unsupported: bool,
    /// Also cross-build the Windows x86-64 DLLs (x86_64-pc-windows-gnu, in
    /// target/windows) and add them to every FMU (binaries/win64, binaries/x86_64-windows).
    /// Needs the Debian packages rustc-web, cargo-web, rust-web-src, gcc-mingw-w64-x86-64.
    #[arg(long)]
    windows: bool,
    /// Do not write the SSP packages of the experiments (OUT/../ssp/NAME.ssp).
    #[arg(long)]
    no_ssp: bool,
}

/// Writes `<out>/../ssp/NAME.ssp` for each of [`harness::ssp::EXPERIMENTS`], with the FMUs just
/// packaged under `out` (the scenarios name `target/fmu/fmiN/<file>`).
fn write_ssps(root: &Path, out: &Path) -> Result<()> {
    let dir = out.parent().unwrap_or(Path::new(".")).join("ssp");
    for name in harness::ssp::EXPERIMENTS {
        let file = root.join("scenarios").join(format!("{name}.toml"));
        let mut system = harness::system::System::read(&file).map_err(|e| e.to_string())?;
        for f in &mut system.file.fmus {
            let version = f
                .path
                .parent()
                .and_then(Path::file_name)
                .unwrap_or_default();
            let fmu = f.path.file_name().unwrap_or_default();
            f.path = out.join(version).join(fmu);
        }
        let path = dir.join(format!("{name}.ssp"));
        harness::ssp::export(&system, &path).map_err(|e| format!("{}: {e}", file.display()))?;
        println!("{}", path.display());
    }
    Ok(())
}

/// `--force-velocity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ForceVelocity {
    Thesis,
    EccentricSaturating,
}

impl ForceVelocity {
    fn options(self) -> muscle_set::Options {
        muscle_set::Options {
            force_velocity: match self {
                ForceVelocity::Thesis => muscle_set::ForceVelocityLaw::Thesis,
                ForceVelocity::EccentricSaturating => {
                    muscle_set::ForceVelocityLaw::EccentricSaturating
                }
            },
            ..Default::default()
        }
    }
}

/// The muscle-set FMU built by default: OpenSim's Gait10dof18musc (data/opensim/).
const DEFAULT_SET: (&str, &str) = (
    "data/opensim/Gait10dof18musc/subject01.osim",
    "Gait10dof18musc",
);

/// The set FMU of `file` as model `id` ([`package::set_fmu`]); prints the mapping report
/// and writes the muscle table to `target/muscle-sets/<id>/<id>.muscles.toml`.
fn set_fmu(root: &Path, file: &Path, id: &str, opts: &muscle_set::Options) -> Result<SetFmu> {
    let tables = SetTables::load(root)?;
    let set = package::set_fmu(&tables, file, id, opts)?;
    println!("{}", set.report);
    let dir = root.join("target/muscle-sets").join(id);
    let path = dir.join(format!("{id}.muscles.toml"));
    std::fs::create_dir_all(&dir)
        .and_then(|()| std::fs::write(&path, &set.muscles_toml))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(set)
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("package: error: {e}");
        std::process::exit(1);
    }
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

struct Metadata {
    workspace_root: PathBuf,
    target_directory: PathBuf,
}

fn metadata() -> Result<Metadata> {
    let out = Command::new(cargo())
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("cargo metadata: bad JSON: {e}"))?;
    let path = |key: &str| {
        v.get(key)
            .and_then(|p| p.as_str())
            .map(PathBuf::from)
            .ok_or_else(|| format!("cargo metadata: no {key}"))
    };
    Ok(Metadata {
        workspace_root: path("workspace_root")?,
        target_directory: path("target_directory")?,
    })
}

fn build(debug: bool, workspace_root: &Path, packages: &[&str]) -> Result<()> {
    let mut cmd = Command::new(cargo());
    cmd.current_dir(workspace_root).args(["build", "--lib"]);
    if !debug {
        cmd.arg("--release");
    }
    for p in packages {
        cmd.args(["-p", p]);
    }
    eprintln!("package: running {cmd:?}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run cargo build: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build failed ({status})"));
    }
    Ok(())
}

fn run(args: Args) -> Result<()> {
    check_platform()?;
    let meta = metadata()?;
    let root = &meta.workspace_root;
    let t = package::timestamp(Some(root));
    let opts = muscle_set::Options {
        skip_unsupported: args.skip_unsupported,
        ..args.force_velocity.options()
    };
    // `--muscles`: that set only, its file and name checked before anything is built.
    let user_set = match &args.muscles {
        Some(file) => {
            let id = set_id(file, args.name.as_deref())?;
            Some(set_fmu(root, file, &id, &opts)?)
        }
        None => None,
    };
    let only_set = user_set.is_some();
    // Checked first, so a machine without the tools fails before the long build.
    let win = if args.windows {
        Some(windows::Tools::find(t)?)
    } else {
        None
    };
    let mut packages: Vec<&str> = vec![SET_PACKAGE];
    if !only_set {
        packages.extend(MODELS.iter().map(|m| m.package));
    }
    if !args.no_build {
        build(args.debug, root, &packages)?;
        if let Some(tools) = &win {
            tools.build(root, args.debug, &packages, &[])?;
        }
    }
    let lib_dir = args.lib_dir.clone().unwrap_or_else(|| {
        meta.target_directory
            .join(if args.debug { "debug" } else { "release" })
    });
    let out = args.out.clone().unwrap_or_else(|| root.join("target/fmu"));
    // absolute: the SSP packages name the FMUs from the scenarios' folder
    let out = match out.is_absolute() {
        true => out,
        false => std::env::current_dir()
            .map_err(|e| format!("current directory: {e}"))?
            .join(out),
    };
    let ztime = zip_time(t);
    let read_lib = |file: &str| -> Result<(Vec<u8>, PathBuf)> {
        let path = lib_dir.join(file);
        let lib = std::fs::read(&path).map_err(|e| {
            let hint = if args.no_build {
                " (run without --no-build to build it)"
            } else {
                ""
            };
            format!("{}: {e}{hint}", path.display())
        })?;
        Ok((lib, path))
    };

    if !only_set {
        for m in MODELS {
            let table = ModelTable::load(&root.join(m.table)).map_err(|e| e.to_string())?;
            let (lib, lib_path) = read_lib(m.cdylib)?;
            let dll = match &win {
                Some(tools) => {
                    let stem = m.cdylib.trim_start_matches("lib").trim_end_matches(".so");
                    Some(tools.dll(root, args.debug, stem, table.model_identifier())?)
                }
                None => None,
            };
            let bin = Binaries {
                lib: &lib,
                lib_path: &lib_path,
                dll: dll.as_deref(),
            };
            print_paths(package::write_model(&table, None, &bin, &[], &out, ztime)?);
        }
    }
    // Every set: the one prebuilt set library around its table and resources.
    let sets = match user_set {
        Some(s) => vec![s],
        None => vec![set_fmu(
            root,
            &root.join(DEFAULT_SET.0),
            DEFAULT_SET.1,
            &opts,
        )?],
    };
    let (lib, lib_path) = read_lib("libMuscleSet.so")?;
    for set in sets {
        let id = set.table.model_identifier();
        let dll = match &win {
            Some(tools) => Some(tools.dll(root, args.debug, "MuscleSet", id)?),
            None => None,
        };
        let bin = Binaries {
            lib: &lib,
            lib_path: &lib_path,
            dll: dll.as_deref(),
        };
        print_paths(package::write_model(
            &set.table,
            Some(&set.fragment),
            &bin,
            &set.resources,
            &out,
            ztime,
        )?);
    }
    if !only_set && !args.no_ssp {
        write_ssps(root, &out)?;
    }
    Ok(())
}

/// The cargo package of the set library (built once, for every set).
const SET_PACKAGE: &str = "muscle-set-fmu";

/// Prints the paths of the FMUs [`package::write_model`] wrote.
fn print_paths(paths: Vec<PathBuf>) {
    for path in paths {
        println!("{}", path.display());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn models_have_distinct_identifiers_and_valid_tables() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut ids = std::collections::HashSet::new();
        for m in MODELS {
            let t = ModelTable::load(&root.join(m.table)).unwrap();
            assert!(ids.insert(t.model_identifier().to_string()));
            assert_eq!(m.cdylib, format!("lib{}.so", t.model_identifier()));
        }
    }
}
