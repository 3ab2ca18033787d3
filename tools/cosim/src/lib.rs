//! The HillMuscle co-simulation harness: an FMI 2.0 / 3.0 Co-Simulation importer
//! ([`import`]), a master for several connected FMUs ([`master`]), CSV input/output
//! ([`signal`]), PNG plots ([`plot`]), system files ([`system`]) and the `cosim` command.
//!
//! The harness links no model crate: it loads FMUs from their .fmu files like any other
//! master. See docs/harness.md for the design, coupling schemes and limitations.

pub mod error;
pub mod import;

pub use error::{Error, Result, Status};
pub mod master;
pub mod signal;

pub use master::{Connection, Master, MasterConfig, Rejection, Scheme, VariableStep};
pub use signal::Table;
pub mod plot;
pub mod progress;
pub mod system;
