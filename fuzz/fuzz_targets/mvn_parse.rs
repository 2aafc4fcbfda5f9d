//! Arbitrary bytes into the MXTP parser: it must refuse them or parse them
//! into a message that re-emits and re-parses to itself, never panic.
//! `cargo +nightly fuzz run mvn_parse`.

#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../adapters/mvn/tests/fuzz_checks/mod.rs"]
#[allow(dead_code)] // each target uses one of the two checks
mod fuzz_checks;

fuzz_target!(|data: &[u8]| fuzz_checks::parse(data));
