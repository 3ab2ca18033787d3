//! The FMI 2.0 and FMI 3.0 FMUs give bit-identical results for the same inputs.

mod common;

use common::scenarios::{Case, TWITCH_STEPS};
use common::{DescExt, Slave2, Slave3, Version};

#[test]
fn fmi2_and_fmi3_are_bit_identical() {
    let (Some(f2), Some(f3)) = (common::load(Version::Fmi2), common::load(Version::Fmi3)) else {
        return;
    };
    let n2 = f2.desc.real_signals();
    let n3 = f3.desc.real_signals();
    assert_eq!(n2, n3, "the two model descriptions list different signals");
    for case in [
        Case::Twitch,
        Case::sine(0.005, 2.0, 1.0),
        Case::sine(0.006, 1.0, 0.3),
        Case::rigid_sine(0.004, 2.0, 1.0),
    ] {
        let r2 = case.run::<Slave2>(f2, "fmi2", TWITCH_STEPS);
        let r3 = case.run::<Slave3>(f3, "fmi3", TWITCH_STEPS);
        for (k, (a, b)) in r2.iter().zip(&r3).enumerate() {
            assert_eq!(a, b, "{case:?}: FMI 2 and FMI 3 differ after {k} steps");
        }
    }
}
