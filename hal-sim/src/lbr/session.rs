//! The controller's side of the FRI session: the session states, the
//! connection quality from the reply latency and answer rate, and what the
//! replies do (module docs of [`super`]).

use std::collections::VecDeque;

use ergo_core::time::Instant;
use ergo_fri::{ClientCommandMode, Joints, Quality, SessionState};

use super::config::{LbrConfig, MIRROR_TOLERANCE, QUALITY_WINDOW, SYNC_CYCLES, Wire};
use super::report::Reply;
use super::wire::Decoded;

/// The session of one run.
#[derive(Debug, Clone)]
pub(super) struct Session {
    /// State sent in the current cycle.
    pub(super) state: SessionState,
    /// Quality sent in the current cycle.
    pub(super) quality: Quality,
    /// The overlay running or next (index into the config's overlays).
    overlay: usize,
    /// Consecutive mirroring replies in COMMANDING_WAIT.
    synced: u32,
    /// Per past cycle of the window: the latency (µs) of the reply to its
    /// message, if one came before the next cycle.
    answered: VecDeque<Option<u64>>,
    answered_this_cycle: Option<u64>,
    /// Messages of the quality window: sequence, cycle time, state.
    sent: VecDeque<(u32, Instant, SessionState)>,
    /// The client's last commanded position in COMMANDING_ACTIVE.
    pub(super) client_position: Option<Joints>,
    /// The client's last torque in COMMANDING_ACTIVE.
    pub(super) client_torque: Joints,
    /// The client's sequence counter of the last reply.
    pub(super) last_client_sequence: u32,
}

impl Session {
    /// MONITORING_WAIT (IDLE would make KUKA's example clients quit), POOR.
    pub(super) fn new() -> Self {
        Self {
            state: SessionState::MonitoringWait,
            quality: Quality::Poor,
            overlay: 0,
            synced: 0,
            answered: VecDeque::new(),
            answered_this_cycle: None,
            sent: VecDeque::new(),
            client_position: None,
            client_torque: [0.0; 7],
            last_client_sequence: 0,
        }
    }

    /// The start of cycle `k`: the quality over the window, then the state
    /// (IDLE from `config.cycles` on). Returns whether an overlay was
    /// aborted.
    pub(super) fn advance(&mut self, c: &LbrConfig, k: u64) -> bool {
        if k > 0 {
            self.answered.push_back(self.answered_this_cycle.take());
            if self.answered.len() > QUALITY_WINDOW {
                self.answered.pop_front();
            }
        }
        self.quality = self.compute_quality(c);
        if k >= c.cycles {
            self.state = SessionState::Idle;
            false
        } else {
            self.transition(c, k)
        }
    }

    fn compute_quality(&self, c: &LbrConfig) -> Quality {
        let n = self.answered.len();
        if n < 10 {
            return Quality::Poor;
        }
        let every = f64::from(c.receive_multiplier);
        let latencies: Vec<u64> = self.answered.iter().flatten().copied().collect();
        let rate = latencies.len() as f64 * every / n as f64;
        let mean_us = latencies.iter().sum::<u64>() as f64 / latencies.len().max(1) as f64;
        let p_us = f64::from(c.send_period_ms) * every * 1e3;
        if rate >= 0.95 && mean_us <= p_us / 2.0 {
            Quality::Excellent
        } else if rate >= 0.7 && mean_us <= p_us {
            Quality::Good
        } else if rate >= 0.4 && mean_us <= 2.0 * p_us {
            Quality::Fair
        } else {
            Quality::Poor
        }
    }

    fn transition(&mut self, c: &LbrConfig, k: u64) -> bool {
        use SessionState as S;
        let good = self.quality.allows_commanding();
        let overlay = c.overlays.get(self.overlay).copied();
        let mut aborted = false;
        self.state = match self.state {
            S::CommandingWait | S::CommandingActive if self.quality == Quality::Poor => {
                aborted = true;
                self.overlay += 1;
                S::MonitoringWait
            }
            S::CommandingWait | S::CommandingActive if overlay.is_some_and(|o| k >= o.end) => {
                self.overlay += 1;
                S::MonitoringReady
            }
            S::CommandingWait if self.synced >= SYNC_CYCLES => S::CommandingActive,
            S::MonitoringReady if !good => S::MonitoringWait,
            S::MonitoringReady if overlay.is_some_and(|o| k >= o.start && k < o.end) => {
                self.synced = 0;
                self.client_position = None;
                S::CommandingWait
            }
            S::MonitoringWait | S::Idle if good => S::MonitoringReady,
            S::Idle => S::MonitoringWait,
            other => other,
        };
        aborted
    }

    /// What the client must command now.
    pub(super) fn mode(&self, c: &LbrConfig) -> ClientCommandMode {
        match (self.state, c.overlays.get(self.overlay)) {
            (SessionState::CommandingWait | SessionState::CommandingActive, Some(o)) => o.mode,
            _ => ClientCommandMode::NoCommand,
        }
    }

    /// Whether the arm is in torque control this cycle.
    pub(super) fn torque_control(&self, c: &LbrConfig) -> bool {
        self.state == SessionState::CommandingActive && self.mode(c) == ClientCommandMode::Torque
    }

    /// The message of this cycle went out at `at`.
    pub(super) fn sent(&mut self, sequence: u32, at: Instant) {
        self.sent.push_back((sequence, at, self.state));
        if self.sent.len() > QUALITY_WINDOW {
            self.sent.pop_front();
        }
    }

    /// A decoded reply arriving at `at`: matched to the message it reflects
    /// (`None` if it reflects none of the window), counted for the quality
    /// if it answers the current message, and applied.
    pub(super) fn reply(&mut self, c: &LbrConfig, d: &Decoded, at: Instant) -> Option<Reply> {
        let reflects = |s: u32| match c.wire {
            Wire::Krc => s as u16 == d.reflected as u16,
            Wire::Sunrise(_) => s == d.reflected,
        };
        let &(sequence, sent, state) = self.sent.iter().rev().find(|(s, _, _)| reflects(*s))?;
        let latency_us = at.since(sent).total_micros();
        self.last_client_sequence = d.client_sequence;
        let current = self.sent.back().map(|s| s.0);
        if current == Some(sequence) && self.answered_this_cycle.is_none() {
            self.answered_this_cycle = Some(latency_us);
        }
        self.accept(c, state, d);
        Some(Reply {
            reflected: sequence,
            client_sequence: d.client_sequence,
            position: d.position,
            torque: d.torque,
            wrench: d.wrench,
            latency_us,
            state,
        })
    }

    /// Applies a reply to a message sent in `state`: sync counting in
    /// COMMANDING_WAIT, the command in COMMANDING_ACTIVE.
    fn accept(&mut self, c: &LbrConfig, state: SessionState, d: &Decoded) {
        let needs_extra = match self.mode(c) {
            ClientCommandMode::Torque => d.torque.is_some(),
            ClientCommandMode::Wrench => d.wrench.is_some(),
            _ => true,
        };
        match (self.state, state) {
            (SessionState::CommandingWait, SessionState::CommandingWait) => {
                let mirrors = d.position.is_some_and(|q| {
                    q.iter()
                        .zip(&c.start)
                        .all(|(a, b)| (a - b).abs() < MIRROR_TOLERANCE)
                });
                self.synced = if mirrors && needs_extra {
                    self.synced + 1
                } else {
                    0
                };
            }
            (SessionState::CommandingActive, SessionState::CommandingActive) if needs_extra => {
                if let Some(q) = d.position.filter(|q| q.iter().all(|x| x.is_finite())) {
                    self.client_position = Some(q);
                }
                self.client_torque = d.torque.unwrap_or([0.0; 7]);
            }
            _ => {}
        }
    }
}
