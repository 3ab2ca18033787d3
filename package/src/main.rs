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

/// A muscle set to package: its variable table, documentation fragment and the muscle
/// table that goes into `resources/` (the prebuilt set library reads it).
struct SetFmu {
    table: ModelTable,
    fragment: String,
    resources: Vec<(String, Vec<u8>)>,
}

/// Reads `file` with `opts` as the set `id`, prints the mapping report, and writes the
/// mapped set as a TOML muscle table (`dir/<id>.muscles.toml`, which must read back as
/// the same set): the text that goes into the FMU's resources. Returns the set and text.
fn map_set(
    file: &Path,
    id: &str,
    dir: &Path,
    opts: &muscle_set::Options,
) -> Result<(muscle_set::MuscleSet, String)> {
    let (mut set, skipped) =
        muscle_set::read_file_listing(file, opts).map_err(|e| e.to_string())?;
    // The table's name is the FMU's model identifier (the set library reports it).
    set.name = id.to_string();
    print_skipped(file, &skipped);
    println!(
        "muscle set {id} from {} ({} muscles):\n\n{}",
        file.display(),
        set.muscles.len(),
        muscle_set::mapping::markdown_report(&set)
    );
    let path = dir.join(format!("{id}.muscles.toml"));
    let text = muscle_set::table::to_string(&set);
    std::fs::write(&path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
    let back = muscle_set::table::parse(&text, &path.display().to_string(), id)
        .map_err(|e| e.to_string())?;
    let same = back.name == set.name
        && back.muscles.len() == set.muscles.len()
        && back.muscles.iter().zip(&set.muscles).all(|(a, b)| {
            a.name == b.name
                && a.params == b.params
                && a.activation_time_constant == b.activation_time_constant
                && a.deactivation_time_constant == b.deactivation_time_constant
                && a.starts == b.starts
        });
    if !same {
        return Err(format!(
            "{}: the muscle table does not read back as the mapped set",
            path.display()
        ));
    }
    Ok((set, text))
}

/// Lists the ForceSet elements of `file` that are not in the set (never dropped silently).
fn print_skipped(file: &Path, skipped: &[muscle_set::Skipped]) {
    for (muscle, what) in [
        (
            true,
            "muscles of unsupported classes, left out (--skip-unsupported)",
        ),
        (
            false,
            "forces that are no muscle (actuators, limit and contact forces), not in the set",
        ),
    ] {
        let list: Vec<String> = skipped
            .iter()
            .filter(|s| s.muscle == muscle)
            .map(|s| format!("  {} ({}, line {})", s.name, s.class, s.line))
            .collect();
        if !list.is_empty() {
            println!(
                "{}: {} {what}:\n{}",
                file.display(),
                list.len(),
                list.join("\n")
            );
        }
    }
}

/// The set FMU of `file` as model `id`: the set's variable table (the set's own table,
/// models/muscle-set/modelDescription/MuscleSet.toml, plus the unit's table repeated per
/// muscle, O(N)), its documentation and `resources/muscles.toml`. No compiler: the set
/// library is the same prebuilt binary for every set.
fn set_fmu(root: &Path, file: &Path, id: &str, opts: &muscle_set::Options) -> Result<SetFmu> {
    let dir = root.join("target/muscle-sets").join(id);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let (set, text) = map_set(file, id, &dir, opts)?;
    let base = ModelTable::load(&root.join(SET_TABLE)).map_err(|e| e.to_string())?;
    let unit = fmu_build::UnitTable::load(&root.join(UNIT_TABLE)).map_err(|e| e.to_string())?;
    let names: Vec<String> = set.muscles.iter().map(|m| m.name.clone()).collect();
    let start = |i: usize, v: &str| muscle_set::fmu::start_value(&set.muscles[i], v);
    let mut table = fmu_build::repeat(&base, &unit, &names, &start);
    let m = &mut table.model;
    m.name = id.to_string();
    m.model_identifier = id.to_string();
    m.instantiation_token = muscle_set::fmu::token(&text);
    m.description = Some(format!(
        "{} HillMuscle musculotendon units of the muscle set '{id}' in one FMU (each as HillMuscle, see its documentation)",
        set.muscles.len()
    ));
    let problems = table.check();
    if !problems.is_empty() {
        return Err(format!("muscle set {id}: {}", problems.join("; ")));
    }
    Ok(SetFmu {
        table,
        fragment: muscle_set::fmu::documentation_fragment(&set),
        resources: vec![(
            format!("resources/{}", muscle_set::fmu::TABLE_FILE),
            text.into_bytes(),
        )],
    })
}

/// The set's own table and the unit's table (relative to the workspace root).
const SET_TABLE: &str = "models/muscle-set/modelDescription/MuscleSet.toml";
const UNIT_TABLE: &str = "crates/muscle-unit/unit.toml";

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

/// The `--muscles` set's model identifier: `--name` or the file's stem made one.
fn set_id(file: &Path, name: Option<&String>) -> Result<String> {
    let id = match name {
        Some(n) => n.clone(),
        None => identifier(&file.file_stem().unwrap_or_default().to_string_lossy()),
    };
    let ok = id.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ok {
        return Err(format!(
            "--name {id:?}: a model identifier must be a C identifier (letters, digits, _; not starting with a digit)"
        ));
    }
    Ok(id)
}

fn run(args: Args) -> Result<()> {
    check_platform()?;
    let meta = metadata()?;
    let root = &meta.workspace_root;
    let t = timestamp(root);
    let opts = muscle_set::Options {
        skip_unsupported: args.skip_unsupported,
        ..args.force_velocity.options()
    };
    // `--muscles`: that set only, its file and name checked before anything is built.
    let user_set = match &args.muscles {
        Some(file) => {
            let id = set_id(file, args.name.as_ref())?;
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
            write_model(&table, None, &bin, &[], &out, ztime)?;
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
        write_model(
            &set.table,
            Some(&set.fragment),
            &bin,
            &set.resources,
            &out,
            ztime,
        )?;
    }
    if !only_set && !args.no_ssp {
        write_ssps(root, &out)?;
    }
    Ok(())
}

/// The cargo package of the set library (built once, for every set).
const SET_PACKAGE: &str = "muscle-set-fmu";

/// A model's libraries: the Linux one (and its path, for messages), the Windows DLL.
struct Binaries<'a> {
    lib: &'a [u8],
    lib_path: &'a Path,
    dll: Option<&'a [u8]>,
}

/// Zips one model's FMI 2.0 and FMI 3.0 FMUs into `out/fmi{2,3}/<id>.fmu`, with the
/// Windows DLL `dll` beside the Linux library when given. The documentation fragment is
/// `fragment`, else the table's `documentation_fragment` file.
fn write_model(
    table: &ModelTable,
    fragment: Option<&str>,
    bin: &Binaries,
    resources: &[(String, Vec<u8>)],
    out: &Path,
    ztime: zip::DateTime,
) -> Result<()> {
    let (lib, lib_path, dll) = (bin.lib, bin.lib_path, bin.dll);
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
            for (name, data) in resources {
                entries.push((name.clone(), data.clone(), 0o644));
            }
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
