//! The HillMuscle co-simulation harness: an FMI 2.0 / 3.0 Co-Simulation importer
//! ([`import`]), a master for several connected FMUs ([`master`]), CSV input/output
//! ([`signal`]), PNG plots ([`plot`]), system files ([`system`]) and the `cosim` command.
//!
//! The harness links no model crate: it loads FMUs from their .fmu files like any other
//! master. See docs/harness.md for the design, coupling schemes and limitations.

/// The error type: the importer's ([`fmi_import::error`]).
pub mod error {
    pub use fmi_import::error::*;
}
/// The FMU importer: the `fmi-import` crate.
pub use fmi_import as import;

pub use error::{Error, Result, Status};
pub mod master;
pub mod signal;

pub use master::{Connection, Master, MasterConfig, Rejection, Scheme, VariableStep};
pub use signal::Table;
pub mod plot;
pub mod progress;
pub mod ssp;
pub mod system;
