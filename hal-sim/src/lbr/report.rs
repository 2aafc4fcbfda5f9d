//! What a simulated LBR run did, cycle by cycle and reply by reply, so tests
//! can check the client from the outside.

use ergo_fri::{Joints, Quality, SessionState, Wrench};

use crate::faults::FaultCounts;

/// A reply the simulator received.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reply {
    /// Monitoring counter it reflects.
    pub reflected: u32,
    /// The client's own counter.
    pub client_sequence: u32,
    /// Commanded joint positions, if any.
    pub position: Option<Joints>,
    /// Commanded torques, if any.
    pub torque: Option<Joints>,
    /// Commanded wrench, if any.
    pub wrench: Option<Wrench>,
    /// Time from the cycle of the reflected message to this reply's
    /// arrival (µs).
    pub latency_us: u64,
    /// Session state of the reflected message.
    pub state: SessionState,
}

/// One cycle of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleLog {
    /// Monitoring sequence counter.
    pub sequence: u32,
    /// Session state sent.
    pub state: SessionState,
    /// Quality sent.
    pub quality: Quality,
    /// Interpolator position sent.
    pub ipo: Joints,
    /// Measured position (the arm's, before any value fault of the message).
    pub measured: Joints,
    /// Position the controller commanded to its joints this cycle.
    pub commanded: Joints,
    /// Additional torque the controller applied this cycle (the client's,
    /// clamped to the torque limits), N·m.
    pub torque: Joints,
    /// External torque `Jᵀ w_ext` this cycle (without noise), N·m.
    pub external_torque: Joints,
    /// Order in which the first intact copy was handed to the client
    /// (index over all datagrams handed out), `None` if no intact copy was.
    pub delivered: Option<u64>,
}

/// What happened in a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Every cycle.
    pub cycles: Vec<CycleLog>,
    /// Every accepted reply, in arrival order.
    pub replies: Vec<Reply>,
    /// Replies that did not decode (or decoded with the wrong identifier),
    /// or reflect no message of the quality window.
    pub bad_replies: u64,
    /// Overlays aborted because the quality dropped.
    pub aborted_overlays: u64,
    /// Faults on the controller → client datagrams.
    pub faults: FaultCounts,
    /// Faults on the client → controller replies.
    pub reply_faults: FaultCounts,
}

impl Report {
    /// Latencies of all replies (µs).
    #[must_use]
    pub fn latencies_us(&self) -> Vec<u64> {
        self.replies.iter().map(|r| r.latency_us).collect()
    }

    /// The states the session went through, consecutive repeats removed.
    #[must_use]
    pub fn state_sequence(&self) -> Vec<SessionState> {
        let mut out: Vec<SessionState> = Vec::new();
        for c in &self.cycles {
            if out.last() != Some(&c.state) {
                out.push(c.state);
            }
        }
        out
    }
}
