//! # ergo-softhand: the Pisa/IIT SoftHand as a CANopen CiA 402 device
//!
//! No official CAN protocol exists for the SoftHand, so this crate models it
//! as what a CAN-connected gripper drive is in industry: a CANopen CiA
//! 301/402 device, with the qbrobotics commands mapped as in the fact sheet
//! `protocols/softhand-can.md`, section 2.7 (closure 0..19000 ticks in
//! cyclic synchronous position mode, currents in ‰ of the rated current, the
//! qb watchdog as a heartbeat consumer).
//!
//! - [`wire`]: allocation-free frame codecs (NMT, heartbeat, SYNC, EMCY,
//!   expedited SDO with abort codes, the hand's PDOs), smoltcp-style.
//! - [`cia402`]: statusword states, controlword commands, object indices.
//! - [`master`]: the sans-I/O master: boot, SDO configuration, NMT start,
//!   the CiA 402 state machine, cyclic set-points and feedback, grasp logic,
//!   and the safe state on a lost heartbeat or an emergency.
//! - [`transport`]: the master over the `embedded-can` blocking and `nb`
//!   traits; the `socketcan` module (feature `socketcan`) opens a
//!   Linux CAN socket.
//! - [`busload`]: the bus load of the cyclic traffic.
//! - [`message`]: any frame of the bus decoded by its COB-ID; [`fuzzing`]
//!   drives arbitrary bytes through it and the master.
//!
//! The crate is `#![no_std]`, allocation-free and builds for
//! `thumbv7em-none-eabihf`.
//!
//! ```
//! use ergo_softhand::{HandConfig, Master, Command, Phase};
//!
//! let mut master = Master::new(HandConfig::default())?;
//! // The first cycle resets the hand (NMT 0x81 to node 5) and sends the
//! // master's own heartbeat.
//! let frames = master.cycle(0, Command::Open);
//! assert_eq!(frames[0].cob_id(), Some(0x000));
//! assert_eq!(embedded_can::Frame::data(&frames[0]), &[0x81, 5]);
//! assert_eq!(master.status().phase, Phase::Booting);
//! # Ok::<(), ergo_softhand::ConfigError>(())
//! ```
//!
//! ## Feature flags
//! - `socketcan`: the SocketCAN transport (Linux, std).
//! - `std`: nothing but `std` (implied by `socketcan`).
#![no_std]
#![forbid(unsafe_code)]

#[cfg(feature = "std")]
extern crate std;

pub mod busload;
pub mod cia402;
pub mod config;
pub mod frame;
pub mod fuzzing;
pub mod master;
pub mod message;
#[cfg(feature = "socketcan")]
pub mod socketcan;
pub mod transport;
pub mod wire;

pub use config::{ConfigError, HandConfig};
pub use frame::CanFrame;
pub use master::grasp::{Command, GraspState};
pub use master::{Counters, Fault, Master, Phase, Status};
pub use transport::{Driver, LinkCounters};
