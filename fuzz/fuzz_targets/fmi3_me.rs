//! Random FMI 3 Model Exchange call sequences (see src/lib.rs): as `fmi2_me`, plus
//! fmi3GetNumberOf*, fmi3UpdateDiscreteStates and fmi3GetAdjointDerivative.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmi_fuzz::run_case(fmi_fuzz::Ver::Fmi3, true, data));
