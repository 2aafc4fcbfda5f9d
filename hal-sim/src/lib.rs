//! Simulated twins of the hardware ergo talks to. Each speaks the real wire
//! format over a real transport (UDP on 127.0.0.1; CAN on an in-process bus
//! behind the `embedded-can` traits), so the real adapter or the real device
//! can replace either side, and each injects faults for tests.
#![forbid(unsafe_code)]

pub mod hand;
pub mod lbr;
pub mod suit;
pub mod worker;
