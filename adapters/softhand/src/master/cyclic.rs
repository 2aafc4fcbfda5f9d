//! The transmit side of the master: what each phase sends in a cycle, and
//! the safe state's set-point.

use super::grasp::Command;
use super::setup::{self, Step};
use super::{BOOT_ATTEMPTS, Fault, Master, Pending, Phase, bump, ms};
use crate::cia402::{self, State, control};
use crate::wire::cob;
use crate::wire::nmt;
use crate::wire::pdo::Setpoint;
use crate::wire::sdo::Request;

impl Master {
    pub(super) fn boot(&mut self, now_us: u64) {
        let waited = now_us.saturating_sub(self.phase_since_us);
        if self.nmt_sent && waited < ms(self.cfg.boot_timeout_ms) {
            return;
        }
        if self.attempts >= BOOT_ATTEMPTS {
            return self.stop(Fault::NoBootUp);
        }
        self.attempts += 1;
        self.phase_since_us = now_us;
        self.nmt_sent = true;
        let reset = nmt::Repr {
            command: nmt::Command::ResetNode,
            node: self.cfg.node,
        };
        self.push(cob::NMT, &reset, nmt::Repr::emit);
    }

    pub(super) fn configure(&mut self, now_us: u64) {
        if let Some(p) = self.pending {
            if now_us.saturating_sub(p.sent_us) < ms(self.cfg.sdo_timeout_ms) {
                return;
            }
            if p.retried {
                return self.stop(Fault::SdoTimeout(p.step.object()));
            }
            bump(&mut self.counters.sdo_retries);
            return self.send_sdo(p.step, now_us, true);
        }
        match setup::step(&self.cfg, self.rated_ma, self.step) {
            Some(step) => self.send_sdo(step, now_us, false),
            None => {
                self.enter(Phase::Starting, now_us);
                self.start(now_us);
            }
        }
    }

    fn send_sdo(&mut self, step: Step, now_us: u64, retried: bool) {
        let req = match step {
            Step::Read(object, _) => Request::Upload { object },
            Step::Write(object, value) => Request::Download { object, value },
        };
        self.pending = Some(Pending {
            step,
            sent_us: now_us,
            retried,
        });
        self.push(cob::SDO_RX + u16::from(self.cfg.node), &req, Request::emit);
    }

    pub(super) fn start(&mut self, now_us: u64) {
        if !self.nmt_sent {
            self.nmt_sent = true;
            let start = nmt::Repr {
                command: nmt::Command::Start,
                node: self.cfg.node,
            };
            self.push(cob::NMT, &start, nmt::Repr::emit);
        } else if now_us.saturating_sub(self.phase_since_us) > ms(self.cfg.boot_timeout_ms) {
            self.stop(Fault::NoStart);
        }
    }

    pub(super) fn run(&mut self, now_us: u64, command: Command) {
        if now_us.saturating_sub(self.last_heartbeat_us) > ms(self.cfg.heartbeat_timeout_ms) {
            self.stop(Fault::HeartbeatLost);
            return self.hold();
        }
        let Some(fb) = self.feedback.filter(|_| self.fresh) else {
            return self.stale();
        };
        self.missed = 0;
        let state = State::from_statusword(fb.statusword);
        let faulted = matches!(state, State::Fault | State::FaultReactionActive);
        if faulted && !self.resetting {
            self.stop(Fault::DriveFault);
            return self.hold();
        }
        self.resetting &= faulted;
        let current = self.current_ma(&fb);
        let (controlword, target) = match (command, state) {
            (Command::Disable, _) => {
                let _ = self.grasp.update(command, fb.position, current, &self.cfg);
                (control::SHUTDOWN, fb.position)
            }
            (_, State::OperationEnabled) => (
                control::ENABLE_OPERATION,
                self.grasp.update(command, fb.position, current, &self.cfg),
            ),
            (_, s) => {
                self.grasp.resume(fb.position, &self.cfg);
                let cw = cia402::towards_enabled(s).unwrap_or(self.controlword);
                (cw, fb.position)
            }
        };
        self.send_setpoint(controlword, target);
    }

    /// A cycle without fresh feedback: repeat the previous set-point, and
    /// stop after `max_missed_feedback` of them.
    fn stale(&mut self) {
        if !self.synced {
            // No SYNC went out last cycle (the first cycle of the phase):
            // no feedback was due.
            return;
        }
        bump(&mut self.counters.missed_feedback);
        self.missed = self.missed.saturating_add(1);
        if self.missed > self.cfg.max_missed_feedback {
            self.stop(Fault::FeedbackLost);
            return self.hold();
        }
        if self.feedback.is_some() {
            self.send_setpoint(self.controlword, self.grasp.target());
        }
    }

    /// The safe state's set-point: quick stop, target at the last measured
    /// closure; nothing before any feedback came (the hand never ran).
    pub(super) fn hold(&mut self) {
        if let Some(fb) = self.feedback {
            self.send_setpoint(control::QUICK_STOP, fb.position);
        }
    }

    fn send_setpoint(&mut self, controlword: u16, target: i32) {
        self.controlword = controlword;
        let sp = Setpoint {
            controlword,
            target: target.clamp(0, self.cfg.closure_max),
        };
        self.push(cob::RPDO1 + u16::from(self.cfg.node), &sp, Setpoint::emit);
    }
}
