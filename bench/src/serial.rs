//! The size of a serialized FMU state, through the FMI 2 C functions of the HillMuscle
//! rlib linked into this binary (fmi-import's linked function table).

use std::sync::Arc;

use fmi_import::fmi2::{Api, Fmi2Slave, Instantiate};
use fmi_import::logger::LogContext;
use fmi_import::Slave;
use fmu_export::Binding;

/// Bytes of `fmi2SerializeFMUstate` for an initialised instance after one step.
pub fn serialized_state_size() -> usize {
    let api = Arc::new(Api::linked(fmi_import::fmi2_linked_functions!()));
    let guid = <HillMuscle::HillMuscle as Binding>::info().instantiation_token;
    let mut s = Fmi2Slave::instantiate(
        api,
        None,
        Instantiate {
            name: "size",
            fmu_type: fmi_import::types::FMI2_CO_SIMULATION,
            guid,
            resource_location: None,
            logging_on: false,
            log: LogContext::Stderr {
                instance: "size".into(),
                verbose: false,
            },
        },
    )
    .expect("fmi2Instantiate");
    s.enter_initialization_mode(None, 0.0, None)
        .expect("initialization");
    s.exit_initialization_mode().expect("initialization");
    s.do_step(0.0, 1e-3, true).expect("fmi2DoStep");
    s.serialize_state().expect("serialize the FMU state").len()
}
