//! Arbitrary QP data into the solver: it must refuse the data or end in a
//! status, never panic. `cargo +nightly fuzz run qp`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    ergo_tests::fuzz::qp(data);
});
