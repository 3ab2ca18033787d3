//! Random FMI 3 call sequences on HillMuscle, Limb and HangingLoad (see src/lib.rs).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| fmi_fuzz::run_case(fmi_fuzz::Ver::Fmi3, false, data));
