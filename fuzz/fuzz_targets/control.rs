//! Arbitrary floats into the robot-side control kernels (impedance,
//! damping, external wrench, trajectory, retarget, push detector): each must
//! return a value or an error, never panic. `cargo +nightly fuzz run control`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    ergo_tests::fuzz::control(data);
});
