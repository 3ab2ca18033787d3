//! Turns the variable table into OUT_DIR/model_info.rs (value-reference
//! constants and MODEL_INFO), included by src/lib.rs.

use std::path::Path;

fn main() {
    let table = Path::new("modelDescription/Limb.toml");
    if let Err(e) = fmu_build::generate_for_build(table) {
        panic!(
            "cannot generate model_info.rs from {}:\n{e}",
            table.display()
        );
    }
}
