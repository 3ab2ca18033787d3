//! Turns the variable table into OUT_DIR/model_info.rs (the generated binding),
//! included by src/lib.rs.

fn main() {
    fmu_build::build_script("modelDescription/Limb.toml");
}
