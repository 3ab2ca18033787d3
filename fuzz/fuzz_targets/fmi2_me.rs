//! Random FMI 2 Model Exchange call sequences (see src/lib.rs): the ME state machine,
//! time, continuous states, derivatives, nominals, event indicators, directional
//! derivatives, and the Co-Simulation functions, which an ME instance refuses.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmi_fuzz::run_case(fmi_fuzz::Ver::Fmi2, true, data));
