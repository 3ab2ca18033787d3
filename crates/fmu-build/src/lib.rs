//! One variable table (`modelDescription/<Model>.toml`) -> the Rust value-reference
//! constants and `MODEL_INFO` (via the model crate's build.rs), the FMI 2.0 and
//! FMI 3.0 modelDescription.xml files and documentation/index.html (via the
//! package tool). Nothing else describes a model's interface, so none of these
//! can drift from each other.

mod compose;
mod html;
mod rust;
mod table;
mod xml;

use std::path::{Path, PathBuf};

pub use compose::{repeat, Compose, UnitModelSection, UnitTable, REPEAT_BASE, REPEAT_STRIDE};
pub use table::{
    BaseUnit, Causality, DefaultExperiment, EnumItem, Enumeration, Error, Initial, LogCategory,
    ModelSection, ModelTable, Unit, VarType, Variability, Variable,
};

/// For a model crate's build.rs: load the table, write `OUT_DIR/model_info.rs`
/// and tell cargo to rerun when the table changes.
pub fn generate_for_build(table: &Path) -> Result<(), Error> {
    println!("cargo:rerun-if-changed={}", table.display());
    let t = ModelTable::load(table)?;
    for s in &t.sources {
        println!("cargo:rerun-if-changed={}", s.display());
    }
    let out_dir = std::env::var_os("OUT_DIR")
        .map(PathBuf::from)
        .ok_or_else(|| {
            Error::Other("OUT_DIR is not set (generate_for_build is for build scripts)".into())
        })?;
    let out = out_dir.join("model_info.rs");
    write_if_changed(&out, &t.rust_source())
}

/// For the build.rs of a unit's crate: load the unit table and write
/// `OUT_DIR/unit_binding.rs` (local value references, the rows, `UnitBinding`).
pub fn unit_build_script(table: &str) {
    let path = Path::new(table);
    println!("cargo:rerun-if-changed={}", path.display());
    let run = || -> Result<(), Error> {
        let t = UnitTable::load(path)?;
        let out_dir = std::env::var_os("OUT_DIR")
            .map(PathBuf::from)
            .ok_or_else(|| Error::Other("OUT_DIR is not set".into()))?;
        write_if_changed(&out_dir.join("unit_binding.rs"), &t.rust_source())
    };
    if let Err(e) = run() {
        panic!(
            "cannot generate unit_binding.rs from {}:\n{e}",
            path.display()
        );
    }
}

/// The whole build.rs of a model crate: generate from `table`, or fail the build with
/// every problem of the table listed.
pub fn build_script(table: &str) {
    let table = Path::new(table);
    if let Err(e) = generate_for_build(table) {
        panic!(
            "cannot generate model_info.rs from {}:\n{e}",
            table.display()
        );
    }
}

/// Write `contents` to `path` unless it already holds exactly that (keeps
/// mtimes stable, so nothing downstream rebuilds needlessly).
pub fn write_if_changed(path: &Path, contents: &str) -> Result<(), Error> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == contents) {
        return Ok(());
    }
    std::fs::write(path, contents).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

impl ModelTable {
    /// Path of the documentation fragment named by `model.documentation_fragment`.
    pub fn documentation_fragment_path(&self) -> Option<PathBuf> {
        self.model
            .documentation_fragment
            .as_ref()
            .map(|f| self.dir.join(f))
    }
}
