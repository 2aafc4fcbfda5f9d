//! A simulated KUKA LBR controller speaking FRI (fact sheet
//! `shared/protocols/fri.md`): Sunrise FRI 1.14/2.5 (variant B), 2.7
//! (variant C) or the older KRC FRI, selectable; stepped by the caller in
//! virtual time ([`Lbr`]), or in real time over real UDP on 127.0.0.1
//! ([`LbrSim`], a thread around the same core).
//!
//! Every send period (1-10 ms) it sends a monitoring message to the client
//! (when a cycle is polled more than a period late, the schedule slips
//! instead of sending a burst), collects the replies, and:
//! - runs the session states, starting in MONITORING_WAIT (IDLE would make
//!   KUKA's example clients quit): WAIT → READY once the quality is GOOD or
//!   better; READY → COMMANDING_WAIT when the script starts an overlay;
//!   COMMANDING_WAIT → ACTIVE after [`SYNC_CYCLES`] consecutive replies that
//!   mirror the interpolator (with torque or wrench when the mode needs it);
//!   ACTIVE → READY when the overlay ends; READY → WAIT when the quality
//!   drops below GOOD; COMMANDING_* → WAIT when it drops to POOR (the overlay
//!   is aborted, as issue reports describe for real controllers; in FAIR the
//!   client must hold on its own); IDLE for the last
//!   [`IDLE_CYCLES`] cycles, to close the session;
//! - computes the connection quality over the last [`QUALITY_WINDOW`] cycles
//!   from the answer rate `a` (replies per expected reply) and the mean reply
//!   latency `l`, relative to the receive period `P = sendPeriod ×
//!   receiveMultiplier`. KUKA's thresholds are not public; these are ergo's:
//!   EXCELLENT if `a ≥ 0.95` and `l ≤ P/2`, GOOD if `a ≥ 0.7` and `l ≤ P`,
//!   FAIR if `a ≥ 0.4` and `l ≤ 2P`, POOR otherwise (also while fewer than
//!   10 cycles have been seen). GOOD survives 10 % loss plus a few percent
//!   of other faults, so a faulty link is still exercised in command mode;
//! - moves the joints. In position control (every mode but TORQUE, and
//!   outside COMMANDING_ACTIVE) with a first-order model
//!   `q̇ = (q_cmd − q)/τ` towards the command (the client's position in
//!   COMMANDING_ACTIVE, else the interpolator's, which holds the start
//!   pose), `q_cmd` clamped to the LBR iiwa 14 joint limits. In a TORQUE
//!   overlay in COMMANDING_ACTIVE, as FRI's joint impedance mode with
//!   stiffness and damping set to zero (kim2019, Experimental Setup:
//!   torque commands over FRI at 500 Hz, "setting the stiffness and
//!   damping gains of the FRI's default joint impedance controller to
//!   zeros"), by rigid-body dynamics of [`LbrConfig::robot`]
//!   ([`ergo_core::robot::iiwa::Iiwa14`]):
//!   `M(q) q̈ + C(q, q̇) q̇ = τ_cmd + τ_ext − D_f q̇`. The controller
//!   compensates the gravity of arm and payload internally, as KUKA's does,
//!   so `g(q)` cancels; `τ_cmd` is the client's additional torque clamped to
//!   the torque limits, `τ_ext = Jᵀ w_ext` the torque of the external wrench
//!   ([`Lbr::set_external_force`]) and `D_f` a viscous joint friction
//!   ([`LbrConfig::friction`]). Each cycle is integrated in
//!   [`LbrConfig::substeps`] steps of semi-implicit Euler with the friction
//!   taken implicitly, `(M + h D_f) q̇⁺ = M q̇ + h (τ_cmd + τ_ext − C q̇)`,
//!   `q⁺ = q + h q̇⁺` (stable for any friction); the joint limits are hard
//!   stops (position clamped, velocity zeroed);
//! - reports the measured position, the commanded torque (the clamped
//!   client torque the controller applied), the external torque estimate
//!   `Jᵀ w_ext` (plus optional uniform noise, seeded) and the measured
//!   torque `τ_cmd + g(q) + τ_ext`, the joint torque a sensor reads with
//!   gravity held by the controller and the external torque in the sign
//!   convention that adds it to the commanded one (KUKA does not publish
//!   its convention). The external wrench acts in every mode; in position
//!   control it only shows up in the reported torques (the position
//!   controller is stiff). The message timestamp is the cycle's time on
//!   the caller's clock (seconds since its epoch): the simulator reads no
//!   clock of its own.
//!
//! Faults act on the controller → client datagrams
//! ([`LbrConfig::faults`]) and on the replies ([`LbrConfig::reply_faults`]),
//! each through a [`Link`](crate::link::Link) in the caller's time, with
//! the shared vocabulary of [`faults`](crate::faults): loss, corruption,
//! truncation, delay, duplication, reordering, stalls, in a time window or
//! always, from a seed, so a run is reproducible; the value faults of
//! `faults` act on the measured joint positions of a message before it is
//! encoded. The [`Report`] logs every cycle: what was sent and handed to
//! the client, and each reply with its latency, so tests can check the
//! client from the outside.
//!
//! The files: [`LbrConfig`] and the constants (`config.rs`), the session
//! states and quality (`session.rs`), the joint models (`dynamics.rs`), the
//! monitoring and reply bytes (`wire.rs`), the [`Report`] (`report.rs`),
//! the stepped core [`Lbr`] (`controller.rs`) and the real-time wrapper
//! [`LbrSim`] (`realtime.rs`).
//!
//! # Example
//!
//! ```
//! use std::net::UdpSocket;
//!
//! use ergo_fri::{SessionState, Version};
//! use ergo_hal_sim::lbr::{LbrConfig, LbrSim, Wire};
//!
//! // A short real-time run with nobody answering: the controller stays in
//! // MONITORING_WAIT and closes with IDLE; the wrench handle works from here.
//! let client = UdpSocket::bind("127.0.0.1:0")?;
//! let sim = LbrSim::spawn(LbrConfig::new(Wire::Sunrise(Version::V2_7), 5), client.local_addr()?)?;
//! sim.external_force().set([0.0, 5.0, 0.0, 0.0, 0.0, 0.0]);
//! let report = sim.join()?;
//! assert_eq!(report.cycles.len(), 8);
//! assert_eq!(report.cycles[0].state, SessionState::MonitoringWait);
//! assert!(report.cycles.iter().all(|c| c.torque == [0.0; 7]));
//! # Ok::<(), std::io::Error>(())
//! ```

mod config;
mod controller;
mod dynamics;
mod realtime;
mod report;
mod session;
mod wire;

pub use config::{
    ConfigError, IDLE_CYCLES, IIWA_STACK_JOINT_DAMPING, LbrConfig, MIRROR_TOLERANCE, Overlay,
    QUALITY_WINDOW, STANDARD_GRAVITY, SYNC_CYCLES, Wire,
};
pub use controller::Lbr;
pub use realtime::{ExternalForce, LbrSim};
pub use report::{CycleLog, Reply, Report};
