//! The generated FMI 2.0 and FMI 3.0 modelDescription.xml of every model are committed
//! beside its table (`<table folder>/fmi2/modelDescription.xml`, `.../fmi3/...`), so a
//! user sees the interface without building; the package tool puts exactly these bytes
//! into the FMUs. This test keeps them equal to the generator's output. After changing
//! a table: `UPDATE_MODEL_DESCRIPTIONS=1 cargo test -p fmu-build --test committed`.

use std::path::{Path, PathBuf};

use fmu_build::ModelTable;

fn tables() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut dirs = vec![root.join("modelDescription")];
    if let Ok(models) = std::fs::read_dir(root.join("models")) {
        for m in models.flatten() {
            dirs.push(m.path().join("modelDescription"));
        }
    }
    let mut out = Vec::new();
    for d in dirs {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            // The muscle set's own table is the template of every set (its XML is written
            // per set by the package tool, with the muscles), not a model by itself.
            let template = e.file_name() == "MuscleSet.toml";
            if e.path().extension().is_some_and(|x| x == "toml") && !template {
                out.push(e.path());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn committed_model_descriptions_equal_the_generated_ones() {
    let update = std::env::var_os("UPDATE_MODEL_DESCRIPTIONS").is_some();
    let tables = tables();
    // HillMuscle, Limb, HangingLoad at least: a layout change must not empty this test.
    assert!(tables.len() >= 3, "found only {tables:?}");
    let mut stale = Vec::new();
    for table in tables {
        let t = ModelTable::load(&table).unwrap_or_else(|e| panic!("{e}"));
        for (dir, xml) in [
            ("fmi2", t.fmi2_model_description()),
            ("fmi3", t.fmi3_model_description()),
        ] {
            let path = t.dir.join(dir).join("modelDescription.xml");
            if update {
                std::fs::create_dir_all(path.parent().unwrap()).unwrap();
                std::fs::write(&path, &xml).unwrap();
            } else if std::fs::read_to_string(&path).ok().as_deref() != Some(xml.as_str()) {
                stale.push(path.display().to_string());
            }
        }
    }
    assert!(
        stale.is_empty(),
        "stale or missing (regenerate with UPDATE_MODEL_DESCRIPTIONS=1 cargo test -p fmu-build --test committed): {stale:?}"
    );
}
