//! The closed-loop co-manipulation cell of kim2019 with the optimiser of
//! kim2021 §3, as wiring: hal-sim's simulated LBR, suit, worker and
//! SoftHand, the real adapters (FRI 2.7, MVN, CANopen) and the control
//! cycle of [`ergo_cell`], in virtual time ([`virtual_time`]) or in real
//! time over real UDP ([`real_time`]).
//!
//! | module | what |
//! |---|---|
//! | [`scenario`] | the subject, the worker's script, the faults |
//! | [`station`] | the controller side: the three device sessions around the cycle, over any transports |
//! | [`world`] | the simulators and how the worker reacts to the robot |
//! | [`virtual_time`], [`real_time`] | the two ways to run them together |
//! | [`outcome`], [`report`] | what a run produced, printed and drawn |
//!
//! The `workstation` program runs it; the integration test
//! `tests/tests/workstation.rs` runs it shortened and with faults.

pub mod outcome;
pub mod real_time;
pub mod report;
pub mod scenario;
pub mod station;
pub mod virtual_time;
pub mod world;
