#![no_std]
#![forbid(unsafe_code)]
//! The Xsens MVN real-time network stream ("MXTP") for ergo.
//!
//! - **Wire** ([`header`], [`items`], [`com`], [`timecode`], [`meta`],
//!   [`scaling`], [`message`]): a zero-copy, allocation-free parser and
//!   emitter of the 24-byte header and message types 01, 02, 03, 12, 13,
//!   20–25, after the fact sheet `protocols/mvn.md` (§2–§4). Unknown types
//!   are skipped by their payload size.
//! - **Reassembly** ([`reassembly`]): samples split over several datagrams
//!   (datagram counter with the last-part bit, §1) joined in a
//!   caller-provided buffer.
//! - **Body state** ([`segments`], [`mapping`]): segment poses (02) and
//!   joint angles (20) onto ergo-core's `sagittal` and `whole_body` models,
//!   the CoM (24) in ergo's world frame with its CoP (kim2021 eq. 1), and
//!   static SESC calibration poses ([`calibration`], eq. 3).
//! - **Session** ([`session`], [`body_mapping`]): sans-IO and no_std:
//!   datagrams in with their source and the caller's timestamp, the latest
//!   body state out (posture, joint angles, CoM, character, sample counter,
//!   time code, when it was received). It filters by source and character,
//!   reassembles, drops late and duplicate samples, and publishes data that
//!   do not depend on the hand the controller serves (both sides, or the
//!   whole body).
//! - **Receiver** (`receiver`, feature `std`): a `std::net::UdpSocket`
//!   (through `ergo-udp`) on port 9763 that only moves bytes into the
//!   session, without waiting (`drain`) or up to a timeout (`poll`).
//!
//! # Contract
//!
//! - [`Message::parse`] never panics: a datagram that is too short, has a
//!   bad magic, a payload size that disagrees with its length, an item count
//!   that does not fit, a non-finite float or a bad string gives an [`Error`]
//!   variant naming the fault. After it succeeds no accessor can fail.
//! - Emitters return [`Error::BufferTooSmall`] instead of panicking.
//! - Parsing every type, decoding every item, re-emitting the message,
//!   reassembling and the session (with the whole-body mapping) are free of
//!   reachable panics: `adapters/mvn/panic-check` links a Cortex-M4F program
//!   whose panic handler is an undefined symbol (`cargo build --release` in
//!   that folder fails if a panic survives fat LTO).
//! - Nothing allocates; `no_std` builds for `thumbv7em-none-eabihf`.
//!
//! # Example
//!
//! ```
//! use ergo_mvn::{Body, Message};
//!
//! // The fact sheet's type-24 vector (§12).
//! let bytes = [
//!     0x4d, 0x58, 0x54, 0x50, 0x32, 0x34, 0, 0, 0, 0x07, 0x80, 0x01, 0, 0, 0x03, 0xe8,
//!     0x00, 0x17, 0, 0, 0, 0, 0x00, 0x24, 0x3c, 0x23, 0xd7, 0x0a, 0x3c, 0xa3, 0xd7, 0x0a,
//!     0x3f, 0x73, 0x33, 0x33, 0x3d, 0xcc, 0xcc, 0xcd, 0x3e, 0x4c, 0xcc, 0xcd, 0x3e, 0x99,
//!     0x99, 0x9a, 0x3f, 0x80, 0, 0, 0x40, 0, 0, 0, 0x40, 0x40, 0, 0,
//! ];
//! let msg = Message::parse(&bytes)?;
//! assert_eq!(msg.header.sample_counter, 7);
//! let Body::CenterOfMass(com) = msg.body else { panic!("not a CoM datagram") };
//! assert_eq!(com.position, [0.01, 0.02, 0.95]);
//! # Ok::<(), ergo_mvn::Error>(())
//! ```

#[cfg(feature = "std")]
extern crate std;

pub mod body_mapping;
mod bytes;
pub mod calibration;
pub mod com;
pub mod error;
pub mod header;
pub mod items;
pub mod mapping;
pub mod message;
pub mod meta;
pub mod reassembly;
#[cfg(feature = "std")]
pub mod receiver;
pub mod scaling;
pub mod segments;
pub mod session;
pub mod timecode;

pub use com::{CenterOfMass, ComMotion};
pub use error::Error;
pub use header::{DEFAULT_PORT, Datagram, DatagramCounter, HEADER_LEN, Header, MessageType};
pub use items::{
    AngularKinematics, EulerPose, Item, Items, JointAngle, LinearKinematics, PointPosition,
    QuatPose, TrackerKinematics,
};
pub use message::{Body, Message};
pub use meta::MetaData;
pub use scaling::{ScalePoint, ScaleSegment, Scaling};
pub use timecode::TimeCode;
