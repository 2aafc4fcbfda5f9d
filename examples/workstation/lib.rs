//! The closed-loop co-manipulation cell of kim2019 with the optimiser of
//! kim2021 §3: the suit streams the worker, ergo estimates the overloading
//! joint torques, the optimiser finds the ergonomic posture, and the robot
//! brings the part to where the worker's hand should be — over the real
//! adapters (FRI 2.7 over UDP, MVN over UDP, CANopen on the in-process bus)
//! and hal-sim's simulated LBR, suit, worker and SoftHand.
//!
//! The `workstation` program runs it; the integration test
//! `tests/tests/workstation.rs` runs it shortened and with faults.

pub mod cell;
pub mod controller;
pub mod report;
pub mod scenario;
