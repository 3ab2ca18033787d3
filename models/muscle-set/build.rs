//! The set's own table (its shared variables, capabilities, log categories):
//! OUT_DIR/model_info.rs. The muscles are data, read at instantiation.

fn main() {
    fmu_build::build_script("modelDescription/MuscleSet.toml");
}
