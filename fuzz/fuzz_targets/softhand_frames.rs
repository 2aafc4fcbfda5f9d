//! Arbitrary CAN frames through every SoftHand frame decoder (parse → emit →
//! parse must agree) and through the hand master, which must never panic.
//! `cargo +nightly fuzz run softhand_frames`.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err((first, again)) = ergo_softhand::fuzzing::run(data) {
        panic!("decode {first:?} re-decodes as {again:?}");
    }
});
