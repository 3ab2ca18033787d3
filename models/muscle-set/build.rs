//! The set's variable table from its muscle file, then its binding. The muscle file is
//! `HILLMUSCLE_MUSCLES` (an OpenSim .osim or a TOML muscle table; the package tool sets
//! it for `--muscles FILE`), the model identifier `HILLMUSCLE_MUSCLE_SET_ID`; by default
//! OpenSim's Gait10dof18musc (data/opensim/Gait10dof18musc/subject01.osim).

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=HILLMUSCLE_MUSCLES");
    println!("cargo:rerun-if-env-changed=HILLMUSCLE_MUSCLE_SET_ID");
    println!("cargo:rerun-if-changed=../../modelDescription/HillMuscle.toml");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    let file = std::env::var_os("HILLMUSCLE_MUSCLES")
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest.join("../../data/opensim/Gait10dof18musc/subject01.osim"));
    let id = std::env::var("HILLMUSCLE_MUSCLE_SET_ID").unwrap_or_else(|_| "Gait10dof18musc".into());
    println!("cargo:rerun-if-changed={}", file.display());
    let set = muscle_set::read_file(&file).unwrap_or_else(|e| panic!("{e}"));
    let text = muscle_set::fmu::fmu_table(&set, &id).unwrap_or_else(|e| panic!("{e}"));
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap_or_default());
    let table = out.join(format!("{id}.toml"));
    std::fs::write(&table, text).unwrap_or_else(|e| panic!("{}: {e}", table.display()));
    std::fs::write(
        out.join("muscles.rs"),
        format!(
            "/// Number of muscles of this set.\npub const MUSCLES: usize = {};\n/// The muscle names, in table order.\npub const MUSCLE_NAMES: [&str; MUSCLES] = {:?};\n",
            set.muscles.len(),
            set.muscles.iter().map(|m| m.name.as_str()).collect::<Vec<_>>()
        ),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    fmu_build::build_script(&table.display().to_string());
}
