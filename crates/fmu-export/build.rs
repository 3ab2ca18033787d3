//! Generates the binding of the test model of `tests/kit.rs` (OUT_DIR/model_info.rs),
//! so the export layer's state machine and kit are tested without a real model.

fn main() {
    fmu_build::build_script("tests/counter/Counter.toml");
}
