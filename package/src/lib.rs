//! The packager's library: what the `package` command (src/main.rs) and the Python
//! package's extension (python/, `hillmuscle.package_set`) share, so both write the same
//! bytes:
//!
//! - the muscle-set FMU of an OpenSim model or a TOML muscle table ([`set_fmu`]): the
//!   set's variable table (the set's own table plus the unit's table repeated per
//!   muscle), its documentation and `resources/muscles.toml`, around the one prebuilt set
//!   library (no compiler per set);
//! - the zip entries of one FMU ([`fmu_entries`]) and the reproducible zip itself
//!   ([`write_fmu`], every entry with the same timestamp, [`zip_time`]).
//!
//! Everything here returns `Result<_, String>` (a message for the user) and never panics
//! on bad input.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_build::{ModelTable, UnitTable};

/// The error type: a message for the user.
pub type Result<T> = std::result::Result<T, String>;

/// The set's own table and the unit's table (relative to the workspace root).
pub const SET_TABLE: &str = "models/muscle-set/modelDescription/MuscleSet.toml";
/// The unit's table (relative to the workspace root), repeated per muscle in a set.
pub const UNIT_TABLE: &str = "crates/muscle-unit/unit.toml";

/// The two tables a set FMU's variable table is made of: the set's own (what a set has
/// once) and the musculotendon unit's (repeated per muscle).
pub struct SetTables {
    /// models/muscle-set/modelDescription/MuscleSet.toml.
    pub base: ModelTable,
    /// crates/muscle-unit/unit.toml.
    pub unit: UnitTable,
}

impl SetTables {
    /// Reads both tables from the workspace at `root`.
    pub fn load(root: &Path) -> Result<SetTables> {
        Ok(SetTables {
            base: ModelTable::load(&root.join(SET_TABLE)).map_err(|e| e.to_string())?,
            unit: UnitTable::load(&root.join(UNIT_TABLE)).map_err(|e| e.to_string())?,
        })
    }

    /// Parses both tables from their text (copies embedded in a binary); the names are
    /// [`SET_TABLE`] and [`UNIT_TABLE`] in messages.
    pub fn from_text(set_table: &str, unit_table: &str) -> Result<SetTables> {
        let set_path = Path::new(SET_TABLE);
        let dir = set_path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(SetTables {
            base: ModelTable::from_toml_str(set_table, set_path, dir).map_err(|e| e.to_string())?,
            unit: UnitTable::from_toml_str(unit_table, Path::new(UNIT_TABLE))
                .map_err(|e| e.to_string())?,
        })
    }
}

/// A C identifier from a file stem (`my-leg.osim` -> `my_leg`).
pub fn identifier(stem: &str) -> String {
    let mut id: String = stem
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if !id.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        id.insert(0, '_');
    }
    id
}

/// A set's model identifier: `name`, or the file's stem made one ([`identifier`]). A
/// `name` that is no C identifier is an error naming it.
pub fn set_id(file: &Path, name: Option<&str>) -> Result<String> {
    let id = match name {
        Some(n) => n.to_string(),
        None => identifier(&file.file_stem().unwrap_or_default().to_string_lossy()),
    };
    let ok = id.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ok {
        return Err(format!(
            "name {id:?}: a model identifier must be a C identifier (letters, digits, _; not starting with a digit)"
        ));
    }
    Ok(id)
}

/// A muscle set to package: its variable table, documentation fragment and the muscle
/// table that goes into `resources/` (the prebuilt set library reads it).
pub struct SetFmu {
    /// The set FMU's variable table (its modelDescription.xml).
    pub table: ModelTable,
    /// The documentation fragment (the mapping report as HTML).
    pub fragment: String,
    /// `(zip entry name, bytes)`: `resources/muscles.toml`.
    pub resources: Vec<(String, Vec<u8>)>,
    /// The muscle table (the text of `resources/muscles.toml`).
    pub muscles_toml: String,
    /// The muscles, in the FMU's order.
    pub muscles: Vec<String>,
    /// The mapping report (Markdown), headed by the elements left out (listed, see
    /// [`skipped_report`]) and the set's name, file and muscle count.
    pub report: String,
    /// The model's ForceSet elements the set does not carry.
    pub skipped: Vec<muscle_set::Skipped>,
}

/// Reads `file` with `opts` as the set `id` and maps it to a TOML muscle table, which
/// must read back as the same set: the text that goes into the FMU's resources. Returns
/// the set and the text.
pub fn map_set(
    file: &Path,
    id: &str,
    opts: &muscle_set::Options,
) -> Result<(muscle_set::MuscleSet, String, Vec<muscle_set::Skipped>)> {
    let (mut set, skipped) =
        muscle_set::read_file_listing(file, opts).map_err(|e| e.to_string())?;
    // The table's name is the FMU's model identifier (the set library reports it).
    set.name = id.to_string();
    let text = muscle_set::table::to_string(&set);
    let origin = format!("{id}.muscles.toml");
    let back = muscle_set::table::parse(&text, &origin, id).map_err(|e| e.to_string())?;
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
            file.display()
        ));
    }
    Ok((set, text, skipped))
}

/// The ForceSet elements of `file` that are not in the set, one line each (empty when
/// none): never dropped silently.
pub fn skipped_report(file: &Path, skipped: &[muscle_set::Skipped]) -> String {
    let mut out = String::new();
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
            .map(|s| format!("  {} ({}, line {})\n", s.name, s.class, s.line))
            .collect();
        if !list.is_empty() {
            out.push_str(&format!(
                "{}: {} {what}:\n{}",
                file.display(),
                list.len(),
                list.concat()
            ));
        }
    }
    out
}

/// The set FMU of `file` as model `id`: the set's variable table (`tables.base` plus
/// `tables.unit` repeated per muscle, O(N)), its documentation and
/// `resources/muscles.toml`. No compiler: the set library is the same prebuilt binary
/// for every set.
pub fn set_fmu(
    tables: &SetTables,
    file: &Path,
    id: &str,
    opts: &muscle_set::Options,
) -> Result<SetFmu> {
    let (set, text, skipped) = map_set(file, id, opts)?;
    let names: Vec<String> = set.muscles.iter().map(|m| m.name.clone()).collect();
    let start = |i: usize, v: &str| muscle_set::fmu::start_value(&set.muscles[i], v);
    let mut table = fmu_build::repeat(&tables.base, &tables.unit, &names, &start);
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
    let report = format!(
        "{}muscle set {id} from {} ({} muscles):\n\n{}",
        skipped_report(file, &skipped),
        file.display(),
        set.muscles.len(),
        muscle_set::mapping::markdown_report(&set)
    );
    Ok(SetFmu {
        table,
        fragment: muscle_set::fmu::documentation_fragment(&set),
        resources: vec![(
            format!("resources/{}", muscle_set::fmu::TABLE_FILE),
            text.clone().into_bytes(),
        )],
        muscles_toml: text,
        muscles: names,
        report,
        skipped,
    })
}

/// Seconds since the epoch used for every timestamp in the FMUs: `SOURCE_DATE_EPOCH`,
/// else the commit time of `HEAD` in `git_dir` (when given), else now.
pub fn timestamp(git_dir: Option<&Path>) -> i64 {
    if let Some(t) = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse().ok())
    {
        return t;
    }
    if let Some(dir) = git_dir {
        let git = Command::new("git")
            .current_dir(dir)
            .args(["log", "-1", "--format=%ct"])
            .output();
        if let Ok(out) = git {
            if out.status.success() {
                if let Ok(t) = String::from_utf8_lossy(&out.stdout).trim().parse() {
                    return t;
                }
            }
        }
    }
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0)
}

/// (year, month, day, hour, minute, second) in UTC of a Unix time.
pub fn civil(t: i64) -> (i64, u32, u32, u32, u32, u32) {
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

/// The zip time of a Unix time (clamped to the zip format's 1980-2107).
pub fn zip_time(t: i64) -> zip::DateTime {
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

/// One FMI version's packaging: folder, platform names, XML writer, probe symbol.
pub struct Fmi {
    /// The output folder (`fmi2`, `fmi3`).
    pub dir: &'static str,
    /// The binaries folder of the Linux x86-64 library.
    pub platform: &'static str,
    /// The binaries folder of the Windows x86-64 DLL (`--windows`).
    pub windows_platform: &'static str,
    /// The modelDescription.xml writer.
    pub xml: fn(&ModelTable) -> String,
    /// A function every FMU of this version exports (sanity check of the cdylib).
    pub probe: &'static str,
}

/// FMI 2.0 and FMI 3.0, in that order.
pub const FMI_VERSIONS: [Fmi; 2] = [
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

/// The [`Fmi`] of FMI `version` (2 or 3).
pub fn fmi(version: u32) -> Result<&'static Fmi> {
    match version {
        2 => Ok(&FMI_VERSIONS[0]),
        3 => Ok(&FMI_VERSIONS[1]),
        v => Err(format!("fmi_version {v}: 2 or 3")),
    }
}

/// The FMUs hold Linux x86-64 binaries (the only platform this project builds on).
pub fn check_platform() -> Result<()> {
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
pub fn mentions(lib: &[u8], name: &str) -> bool {
    lib.windows(name.len()).any(|w| w == name.as_bytes())
}

/// Zips `entries` (`(name, bytes, unix mode)`) into `path`, every entry with `time`,
/// through a temporary file, so a failed run never leaves a broken FMU.
pub fn write_fmu(
    path: &Path,
    entries: &[(String, Vec<u8>, u32)],
    time: zip::DateTime,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| err(&e))?;
    }
    let tmp = path.with_extension(format!("fmu.{}.part", std::process::id()));
    let file = std::fs::File::create(&tmp).map_err(|e| err(&e))?;
    let mut z = zip::ZipWriter::new(file);
    let mut write = || -> Result<()> {
        for (name, data, mode) in entries {
            let opts = zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Deflated)
                .last_modified_time(time)
                .unix_permissions(*mode);
            z.start_file(name.as_str(), opts).map_err(|e| err(&e))?;
            z.write_all(data).map_err(|e| err(&e))?;
        }
        Ok(())
    };
    let written = write().and_then(|()| z.finish().map(drop).map_err(|e| err(&e)));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|e| err(&e))?;
    Ok(())
}

/// A model's libraries: the Linux one (and its path, for messages), the Windows DLL.
pub struct Binaries<'a> {
    /// The Linux x86-64 shared library.
    pub lib: &'a [u8],
    /// Where `lib` came from (messages only).
    pub lib_path: &'a Path,
    /// The Windows x86-64 DLL, if any.
    pub dll: Option<&'a [u8]>,
}

/// The documentation fragment: `fragment`, else the table's `documentation_fragment`
/// file, else none.
pub fn fragment_of(table: &ModelTable, fragment: Option<&str>) -> Result<String> {
    match (fragment, table.documentation_fragment_path()) {
        (Some(f), _) => Ok(f.to_string()),
        (None, Some(p)) => std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display())),
        (None, None) => Ok(String::new()),
    }
}

/// The zip entries `(name, bytes, unix mode)` of one model's FMU of version `fmi`:
/// modelDescription.xml, the library (and the DLL), documentation/index.html (around
/// `fragment`), then `resources`. An error when a library does not export the version's
/// probe function.
pub fn fmu_entries(
    table: &ModelTable,
    fragment: &str,
    bin: &Binaries,
    resources: &[(String, Vec<u8>)],
    fmi: &Fmi,
) -> Result<Vec<(String, Vec<u8>, u32)>> {
    let id = table.model_identifier();
    if !mentions(bin.lib, fmi.probe) {
        return Err(format!(
            "{} does not export {} (is it an FMU cdylib?)",
            bin.lib_path.display(),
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
            bin.lib.to_vec(),
            0o755,
        ),
    ];
    if let Some(dll) = bin.dll {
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
        table.documentation_html(fragment).into_bytes(),
        0o644,
    ));
    for (name, data) in resources {
        entries.push((name.clone(), data.clone(), 0o644));
    }
    Ok(entries)
}

/// Zips one model's FMI 2.0 and FMI 3.0 FMUs into `out/fmi{2,3}/<id>.fmu`, with the
/// Windows DLL beside the Linux library when given. The documentation fragment is
/// `fragment`, else the table's `documentation_fragment` file. Returns the paths.
pub fn write_model(
    table: &ModelTable,
    fragment: Option<&str>,
    bin: &Binaries,
    resources: &[(String, Vec<u8>)],
    out: &Path,
    ztime: zip::DateTime,
) -> Result<Vec<PathBuf>> {
    let id = table.model_identifier();
    let fragment = fragment_of(table, fragment)?;
    let mut paths = Vec::new();
    for fmi in &FMI_VERSIONS {
        let entries = fmu_entries(table, &fragment, bin, resources, fmi)?;
        let path = out.join(fmi.dir).join(format!("{id}.fmu"));
        write_fmu(&path, &entries, ztime)?;
        paths.push(path);
    }
    Ok(paths)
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
    fn identifiers() {
        assert_eq!(identifier("my-leg"), "my_leg");
        assert_eq!(identifier("1leg"), "_1leg");
        let f = Path::new("data/x-y.osim");
        assert_eq!(set_id(f, None).unwrap(), "x_y");
        assert_eq!(set_id(f, Some("Leg2")).unwrap(), "Leg2");
        assert!(set_id(f, Some("2leg")).unwrap_err().contains("\"2leg\""));
        assert!(fmi(4).is_err());
    }

    #[test]
    fn embedded_tables_give_the_same_set_xml() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let text = |p: &str| std::fs::read_to_string(root.join(p)).unwrap();
        let from_files = SetTables::load(&root).unwrap();
        let from_text = SetTables::from_text(&text(SET_TABLE), &text(UNIT_TABLE)).unwrap();
        let file = root.join("data/opensim/Gait10dof18musc/subject01.osim");
        let opts = muscle_set::Options::default();
        let a = set_fmu(&from_files, &file, "X", &opts).unwrap();
        let b = set_fmu(&from_text, &file, "X", &opts).unwrap();
        assert_eq!(a.muscles.len(), 18);
        assert_eq!(
            a.table.fmi2_model_description(),
            b.table.fmi2_model_description()
        );
        assert_eq!(
            a.table.fmi3_model_description(),
            b.table.fmi3_model_description()
        );
    }
}
