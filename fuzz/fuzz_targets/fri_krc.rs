//! KRC FRI measurement and command decoders: parse, emit, re-parse.
//! The body is shared with the stable replay in `adapters/fri/tests/fuzz_corpus.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
#[path = "../../adapters/fri/tests/fuzz/checks.rs"]
mod checks;

fuzz_target!(|data: &[u8]| checks::krc(data));
