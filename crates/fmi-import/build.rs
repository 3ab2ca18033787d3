//! Compiles the FMI 2 logger shim (csrc/fmi2_logger.c) when the `logger` feature is on.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    #[cfg(feature = "logger")]
    {
        println!("cargo:rerun-if-changed=csrc/fmi2_logger.c");
        cc::Build::new()
            .file("csrc/fmi2_logger.c")
            .warnings(true)
            .compile("fmi_import_logger");
    }
}
