//! Simulated twins of the hardware ergo talks to. Each speaks the real wire
//! format over a real transport (UDP on 127.0.0.1; CAN on an in-process bus
//! behind the `embedded-can` traits), so the real adapter or the real device
//! can replace either side, and each injects faults for tests.
//!
//! Every simulator can be stepped by the caller in virtual time: no
//! threads, no sockets, no sleeps, the same wire bytes through the same
//! adapters, cycle by cycle, so closed-loop tests are exact and independent
//! of the machine's load. The real-time modes for the programs are thin
//! wrappers over the same stepped cores:
//!
//! | simulator | stepped core | real time |
//! |---|---|---|
//! | LBR controller (FRI) | [`lbr::Lbr`] | [`lbr::LbrSim`] (UDP) |
//! | MVN suit | [`suit::Suit`] + [`link::Link`] | [`suit::Streamer`] (UDP) |
//! | SoftHand (CANopen) | [`hand::SimHand`] on [`hand::Bus`] | [`hand::RealTime`] |
//! | worker | [`worker::Worker`] | — |
//!
//! In virtual time, [`net::Endpoint`] stands in for a UDP socket on the
//! client's side, so the clients read their datagrams through the same
//! [`ergo_udp::Udp`] trait as over real UDP.
//!
//! One seeded generator ([`rng`]) and one fault vocabulary ([`faults`])
//! serve all of them; a [`link::Link`] acts the faults out on datagrams or
//! CAN frames in the caller's time ([`ergo_core::time`]).
#![forbid(unsafe_code)]

pub mod faults;
pub mod hand;
pub mod lbr;
pub mod link;
pub mod net;
pub mod rng;
pub mod suit;
pub mod worker;
