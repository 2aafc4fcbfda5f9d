//! The simulated SoftHand: a CANopen CiA 301/402 slave with the object
//! dictionary `ergo-softhand` configures, on an in-process CAN bus, with the
//! hand's mechanics at 1 kHz (fact sheet `protocols/softhand-can.md`,
//! sections 2 and 2.7), and a socketcand bridge (section 5) so a CANopen
//! master in another process can drive it.
//!
//! - [`bus`]: the in-process bus behind the `embedded-can` traits;
//! - [`od`]: the object dictionary and its PDO mapping;
//! - [`drive`]: the CiA 402 state machine;
//! - [`dynamics`]: position loop, current regulator, current limit, contact;
//! - [`slave`]: the node itself ([`SimHand`]), with the heartbeat consumer as
//!   the qb watchdog and the fault injection;
//! - [`socketcand`]: the text-protocol bridge on 127.0.0.1;
//! - [`realtime`]: the hand stepped at 1 kHz of wall-clock time, for a
//!   master in another process.
//!
//! The master of `ergo-softhand` and the simulated hand in lockstep, one
//! millisecond per loop, from power-on to a drive that follows set-points:
//!
//! ```
//! use ergo_hal_sim::hand::{Bus, HandParams, SimHand};
//! use ergo_softhand::cia402::State;
//! use ergo_softhand::{Command, HandConfig, Master, Driver, Phase};
//!
//! let bus = Bus::new();
//! let mut master = Driver::new(bus.port(), Master::new(HandConfig::default())?);
//! let mut hand = SimHand::new(bus.port(), HandParams::default());
//! let mut status = master.cycle(0, Command::Open);
//! hand.step(0);
//! for ms in 1..200 {
//!     status = master.cycle(ms * 1000, Command::Open);
//!     hand.step(ms * 1000);
//! }
//! assert_eq!(status.phase, Phase::Running);
//! assert_eq!(status.drive, Some(State::OperationEnabled));
//! assert_eq!(hand.dictionary().mode, 8); // cyclic synchronous position
//! # Ok::<(), ergo_softhand::ConfigError>(())
//! ```

pub mod bus;
pub mod drive;
pub mod dynamics;
pub mod od;
pub mod realtime;
pub mod slave;
pub mod socketcand;

pub use bus::{Bus, Port};
pub use dynamics::Object;
pub use realtime::RealTime;
pub use slave::{HandParams, SimHand};
pub use socketcand::Bridge;
