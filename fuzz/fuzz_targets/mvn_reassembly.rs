//! Arbitrary datagram sequences into the reassembler (never panics, every
//! joined sample is a valid datagram), and valid split samples in arbitrary
//! order (they join back exactly). `cargo +nightly fuzz run mvn_reassembly`.

#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../adapters/mvn/tests/fuzz_checks/mod.rs"]
#[allow(dead_code)] // each target uses one of the two checks
mod fuzz_checks;

fuzz_target!(|data: &[u8]| fuzz_checks::reassembly(data));
