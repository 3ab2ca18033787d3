//! The unit's binding from its table (unit.toml): local value references, the rows and
//! `fmu_export::UnitBinding for Unit`, in OUT_DIR/unit_binding.rs.
fn main() {
    fmu_build::unit_build_script("unit.toml");
}
