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

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Parser;
use fmu_build::ModelTable;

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
    /// Also build a muscle-set FMU from FILE (an OpenSim .osim model or a TOML muscle
    /// table); `Gait10dof18musc.fmu` (OpenSim's gait model) is always built.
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
    /// Also cross-build the Windows x86-64 DLLs (x86_64-pc-windows-gnu, in
    /// target/windows) and add them to every FMU (binaries/win64, binaries/x86_64-windows).
    /// Needs the Debian packages rustc-web, cargo-web, rust-web-src, gcc-mingw-w64-x86-64.
    #[arg(long)]
    windows: bool,
    /// Do not write the SSP packages of the experiments (OUT/../ssp/NAME.ssp).
    #[arg(long)]
    no_ssp: bool,
}

/// The experiments shipped as SSP packages (scenarios/NAME.toml; docs/ssp.md).
const SSP_SYSTEMS: &[&str] = &[
    "biceps-curl",
    "isotonic",
    "isometric",
    "curl-dynamic",
    "sinusoid",
    "twitch-elastic-rigid",
];

/// Writes `<out>/../ssp/NAME.ssp` for each of [`SSP_SYSTEMS`], with the FMUs just
/// packaged under `out` (the scenarios name `target/fmu/fmiN/<file>`).
fn write_ssps(root: &Path, out: &Path) -> Result<()> {
    let dir = out.parent().unwrap_or(Path::new(".")).join("ssp");
    for name in SSP_SYSTEMS {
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
        }
    }
}

/// The muscle-set FMU built by default: OpenSim's Gait10dof18musc (data/opensim/).
const DEFAULT_SET: (&str, &str) = (
    "data/opensim/Gait10dof18musc/subject01.osim",
    "Gait10dof18musc",
);

/// A C identifier from a file stem (`my-leg.osim` -> `my_leg`).
fn identifier(stem: &str) -> String {
    let mut id: String = stem
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if !id.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        id.insert(0, '_');
    }
    id
}

/// A built muscle set: its table, documentation fragment, the Linux library (and its
/// path), the Windows DLL.
struct BuiltSet {
    table: ModelTable,
    fragment: String,
    lib: Vec<u8>,
    lib_path: PathBuf,
    dll: Option<Vec<u8>>,
}

/// Reads `file` with `opts`, prints the mapping report, and writes the mapped set as a
/// TOML muscle table `dir/<id>.muscles.toml` (only when its content changes, so that
/// cargo does not rebuild for nothing): the model crate's build script reads that
/// table, so the compiled set is the one mapped here, whatever the options. Returns
/// the set (with its mapping report) and the table's path.
fn map_set(
    file: &Path,
    id: &str,
    dir: &Path,
    opts: &muscle_set::Options,
) -> Result<(muscle_set::MuscleSet, PathBuf)> {
    let set = muscle_set::read_file_with(file, opts).map_err(|e| e.to_string())?;
    println!(
        "muscle set {id} from {} ({} muscles):\n\n{}",
        file.display(),
        set.muscles.len(),
        muscle_set::mapping::markdown_report(&set)
    );
    let path = dir.join(format!("{id}.muscles.toml"));
    let text = muscle_set::table::to_string(&set);
    if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
        std::fs::write(&path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    // The table must give the same set back (the writer's round trip is exact).
    let back = muscle_set::read_file(&path).map_err(|e| e.to_string())?;
    let same = back.name == set.name
        && back.muscles.len() == set.muscles.len()
        && back.muscles.iter().zip(&set.muscles).all(|(a, b)| {
            a.name == b.name
                && a.params == b.params
                && a.activation_time_constant == b.activation_time_constant
                && a.deactivation_time_constant == b.deactivation_time_constant
        });
    if !same {
        return Err(format!(
            "{}: the muscle table does not read back as the mapped set",
            path.display()
        ));
    }
    Ok((set, path))
}

/// Builds the muscle-set cdylib for `file` as model `id` (the set is compiled in:
/// its muscle count and variable table), and its Windows DLL with `win`, and returns
/// them with the set's table.
#[allow(clippy::too_many_arguments)]
fn build_set(
    debug: bool,
    no_build: bool,
    root: &Path,
    lib_dir: &Path,
    file: &Path,
    id: &str,
    opts: &muscle_set::Options,
    win: Option<&windows::Tools>,
) -> Result<BuiltSet> {
    let file = &std::fs::canonicalize(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let dir = root.join("target/muscle-sets").join(id);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    // The model crate's build script reads the mapped table (an absolute path).
    let (set, mapped) = map_set(file, id, &dir, opts)?;
    let file = &mapped;
    let text = muscle_set::fmu::fmu_table(&set, id)?;
    let fragment = muscle_set::fmu::documentation_fragment(&set);
    let table_path = dir.join(format!("{id}.toml"));
    std::fs::write(&table_path, &text).map_err(|e| format!("{}: {e}", table_path.display()))?;
    let table =
        ModelTable::from_toml_str(&text, &table_path, dir.clone()).map_err(|e| e.to_string())?;
    if !no_build {
        let mut cmd = Command::new(cargo());
        cmd.current_dir(root)
            .args(["build", "--lib", "-p", "muscle-set-fmu"])
            .env("HILLMUSCLE_MUSCLES", file)
            .env("HILLMUSCLE_MUSCLE_SET_ID", id);
        if !debug {
            cmd.arg("--release");
        }
        eprintln!(
            "package: running {cmd:?} for {} ({} muscles)",
            file.display(),
            set.muscles.len()
        );
        let status = cmd
            .status()
            .map_err(|e| format!("cannot run cargo build: {e}"))?;
        if !status.success() {
            return Err(format!(
                "cargo build of the muscle set {id} failed ({status})"
            ));
        }
    }
    let lib_path = lib_dir.join("libMuscleSet.so");
    let lib = std::fs::read(&lib_path).map_err(|e| format!("{}: {e}", lib_path.display()))?;
    // The set is compiled into the library: its DLL is built (and read) right here,
    // before the next set's build overwrites MuscleSet.dll.
    let dll = match win {
        Some(tools) => {
            let env = [
                ("HILLMUSCLE_MUSCLES", file.as_os_str()),
                ("HILLMUSCLE_MUSCLE_SET_ID", std::ffi::OsStr::new(id)),
            ];
            if !no_build {
                tools.build(root, debug, &["muscle-set-fmu"], &env)?;
            }
            Some(tools.dll(root, debug, "MuscleSet", id)?)
        }
        None => None,
    };
    Ok(BuiltSet {
        table,
        fragment,
        lib,
        lib_path,
        dll,
    })
}

type Result<T> = std::result::Result<T, String>;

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

fn build(debug: bool, workspace_root: &Path) -> Result<()> {
    let mut cmd = Command::new(cargo());
    cmd.current_dir(workspace_root).args(["build", "--lib"]);
    if !debug {
        cmd.arg("--release");
    }
    for m in MODELS {
        cmd.args(["-p", m.package]);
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

/// Seconds since the epoch used for every timestamp in the FMUs.
fn timestamp(workspace_root: &Path) -> i64 {
    if let Some(t) = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse().ok())
    {
        return t;
    }
    let git = Command::new("git")
        .current_dir(workspace_root)
        .args(["log", "-1", "--format=%ct"])
        .output();
    if let Ok(out) = git {
        if out.status.success() {
            if let Ok(t) = String::from_utf8_lossy(&out.stdout).trim().parse() {
                return t;
            }
        }
    }
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0)
}

/// (year, month, day, hour, minute, second) in UTC of a Unix time.
fn civil(t: i64) -> (i64, u32, u32, u32, u32, u32) {
    let days = t.div_euclid(86_400);
    let secs = t.rem_euclid(86_400);
    // Howard Hinnant's days_from_civil inverse.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (
        y,
        m,
        d,
        (secs / 3600) as u32,
        (secs % 3600 / 60) as u32,
        (secs % 60) as u32,
    )
}

fn zip_time(t: i64) -> zip::DateTime {
    let (y, mo, d, h, mi, s) = civil(t);
    // The zip format cannot go before 1980.
    zip::DateTime::from_date_and_time(
        y.clamp(1980, 2107) as u16,
        mo as u8,
        d as u8,
        h as u8,
        mi as u8,
        s as u8,
    )
    .unwrap_or_default()
}

struct Fmi {
    dir: &'static str,
    platform: &'static str,
    /// The binaries folder of the Windows x86-64 DLL (`--windows`).
    windows_platform: &'static str,
    xml: fn(&ModelTable) -> String,
    /// A function every FMU of this version exports (sanity check of the cdylib).
    probe: &'static str,
}

const FMI_VERSIONS: [Fmi; 2] = [
    Fmi {
        dir: "fmi2",
        platform: "linux64",
        windows_platform: "win64",
        xml: ModelTable::fmi2_model_description,
        probe: "fmi2DoStep",
    },
    Fmi {
        dir: "fmi3",
        platform: "x86_64-linux",
        windows_platform: "x86_64-windows",
        xml: ModelTable::fmi3_model_description,
        probe: "fmi3DoStep",
    },
];

/// The FMUs hold Linux x86-64 binaries (the only platform this project builds on).
fn check_platform() -> Result<()> {
    if std::env::consts::OS == "linux" && std::env::consts::ARCH == "x86_64" {
        Ok(())
    } else {
        Err(format!(
            "packaging for {}-{} is not supported (binaries/linux64 and binaries/x86_64-linux only)",
            std::env::consts::ARCH,
            std::env::consts::OS
        ))
    }
}

/// Whether `name` occurs in the library (its dynamic symbol table holds the
/// exported names); catches packaging a library that is not an FMU.
fn mentions(lib: &[u8], name: &str) -> bool {
    lib.windows(name.len()).any(|w| w == name.as_bytes())
}

fn write_fmu(path: &Path, entries: &[(String, Vec<u8>, u32)], time: zip::DateTime) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| err(&e))?;
    }
    // Write to a temporary name first so a failed run never leaves a broken FMU.
    let tmp = path.with_extension(format!("fmu.{}.part", std::process::id()));
    let file = std::fs::File::create(&tmp).map_err(|e| err(&e))?;
    let mut z = zip::ZipWriter::new(file);
    for (name, data, mode) in entries {
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(time)
            .unix_permissions(*mode);
        z.start_file(name.as_str(), opts).map_err(|e| err(&e))?;
        z.write_all(data).map_err(|e| err(&e))?;
    }
    z.finish().map_err(|e| err(&e))?;
    std::fs::rename(&tmp, path).map_err(|e| err(&e))?;
    Ok(())
}

fn run(args: Args) -> Result<()> {
    check_platform()?;
    let meta = metadata()?;
    let root = &meta.workspace_root;
    let t = timestamp(root);
    // Checked first, so a machine without the tools fails before the long build.
    let win = if args.windows {
        Some(windows::Tools::find(t)?)
    } else {
        None
    };
    if !args.no_build {
        build(args.debug, root)?;
        if let Some(tools) = &win {
            let packages: Vec<&str> = MODELS.iter().map(|m| m.package).collect();
            tools.build(root, args.debug, &packages, &[])?;
        }
    }
    let lib_dir = args.lib_dir.clone().unwrap_or_else(|| {
        meta.target_directory
            .join(if args.debug { "debug" } else { "release" })
    });
    let out = args.out.clone().unwrap_or_else(|| root.join("target/fmu"));
    let ztime = zip_time(t);

    for m in MODELS {
        let table = ModelTable::load(&root.join(m.table)).map_err(|e| e.to_string())?;
        let lib_path = lib_dir.join(m.cdylib);
        let lib = std::fs::read(&lib_path).map_err(|e| {
            format!(
                "{}: {e}{}",
                lib_path.display(),
                if args.no_build {
                    " (run without --no-build to build it)"
                } else {
                    ""
                }
            )
        })?;
        let dll = match &win {
            Some(tools) => {
                let stem = m.cdylib.trim_start_matches("lib").trim_end_matches(".so");
                Some(tools.dll(root, args.debug, stem, table.model_identifier())?)
            }
            None => None,
        };
        write_model(&table, None, &lib, &lib_path, dll.as_deref(), &out, ztime)?;
    }

    let mut sets = vec![(root.join(DEFAULT_SET.0), DEFAULT_SET.1.to_string())];
    if let Some(file) = &args.muscles {
        let id = match &args.name {
            Some(n) => n.clone(),
            None => identifier(&file.file_stem().unwrap_or_default().to_string_lossy()),
        };
        sets.push((file.clone(), id));
    }
    for (file, id) in sets {
        let set = build_set(
            args.debug,
            args.no_build,
            root,
            &lib_dir,
            &file,
            &id,
            &args.force_velocity.options(),
            win.as_ref(),
        )?;
        write_model(
            &set.table,
            Some(&set.fragment),
            &set.lib,
            &set.lib_path,
            set.dll.as_deref(),
            &out,
            ztime,
        )?;
    }
    if !args.no_ssp {
        write_ssps(root, &out)?;
    }
    Ok(())
}

/// Zips one model's FMI 2.0 and FMI 3.0 FMUs into `out/fmi{2,3}/<id>.fmu`, with the
/// Windows DLL `dll` beside the Linux library when given. The documentation fragment is
/// `fragment`, else the table's `documentation_fragment` file.
fn write_model(
    table: &ModelTable,
    fragment: Option<&str>,
    lib: &[u8],
    lib_path: &Path,
    dll: Option<&[u8]>,
    out: &Path,
    ztime: zip::DateTime,
) -> Result<()> {
    let id = table.model_identifier().to_string();
    {
        let fragment = match (fragment, table.documentation_fragment_path()) {
            (Some(f), _) => f.to_string(),
            (None, Some(p)) => {
                std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?
            }
            (None, None) => String::new(),
        };
        let html = table.documentation_html(&fragment);
        for fmi in &FMI_VERSIONS {
            if !mentions(lib, fmi.probe) {
                return Err(format!(
                    "{} does not export {} (is it an FMU cdylib?)",
                    lib_path.display(),
                    fmi.probe
                ));
            }
            let mut entries = vec![
                (
                    "modelDescription.xml".to_string(),
                    (fmi.xml)(table).into_bytes(),
                    0o644,
                ),
                (
                    format!("binaries/{}/{id}.so", fmi.platform),
                    lib.to_vec(),
                    0o755,
                ),
            ];
            if let Some(dll) = dll {
                if !mentions(dll, fmi.probe) {
                    return Err(format!(
                        "the Windows DLL of {id} does not export {}",
                        fmi.probe
                    ));
                }
                entries.push((
                    format!("binaries/{}/{id}.dll", fmi.windows_platform),
                    dll.to_vec(),
                    0o755,
                ));
            }
            entries.push((
                "documentation/index.html".to_string(),
                html.clone().into_bytes(),
                0o644,
            ));
            let path = out.join(fmi.dir).join(format!("{id}.fmu"));
            write_fmu(&path, &entries, ztime)?;
            println!("{}", path.display());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(civil(0), (1970, 1, 1, 0, 0, 0));
        assert_eq!(civil(951_782_400), (2000, 2, 29, 0, 0, 0));
        assert_eq!(civil(1_700_000_000), (2023, 11, 14, 22, 13, 20));
    }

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
