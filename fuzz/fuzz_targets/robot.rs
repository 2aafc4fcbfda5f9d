//! Arbitrary floats into the robot model (FK, Jacobian, dynamics, IK), the
//! part target and the task state machine: each must return a value, an
//! error or a status, never panic. `cargo +nightly fuzz run robot`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    ergo_tests::fuzz::robot(data);
});
