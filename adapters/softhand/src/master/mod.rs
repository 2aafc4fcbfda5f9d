//! The hand's CANopen master: a sans-I/O state machine that takes received
//! frames and the time, and hands back the frames to send each cycle.
//!
//! Phases (fact sheet sections 2.2–2.7):
//! 1. **Booting**: NMT reset node, wait for the boot-up message (retried
//!    three times).
//! 2. **Configuring**: the SDO sequence of [`setup`], one transfer at a time,
//!    each retried once after `sdo_timeout_ms`.
//! 3. **Starting**: NMT start, wait for the Operational heartbeat.
//! 4. **Running**: every cycle RPDO1 (controlword, target closure), then
//!    SYNC, to which the hand answers with TPDO1 (statusword, position,
//!    current); the CiA 402 state machine is walked to Operation enabled and
//!    the [`grasp`] logic ramps the target.
//! 5. **Stopped**: the safe state, entered on a lost heartbeat, an EMCY, a
//!    drive fault, lost feedback, a node that left Operational, or a failed
//!    configuration. The master then sends Quick stop (controlword 0x0002)
//!    with the target frozen at the last measured closure, never a new
//!    motion, and reports the [`Fault`] until [`Master::reset`].
//!
//! Safety: a set-point is computed only from feedback received since the
//! previous cycle; without it the previous target is repeated (and counted),
//! and after `max_missed_feedback` such cycles the master stops. Targets are
//! clamped to `0..=closure_max`. Every frame the master does not expect is
//! counted in [`Counters`]; none panics. The master never allocates: its
//! transmit queue is a fixed array.

pub mod grasp;
pub mod setup;

use embedded_can::Frame;
use heapless::Vec;

use crate::cia402::{self, State, control};
use crate::config::{ConfigError, HandConfig};
use crate::frame::CanFrame;
use crate::wire::cob::{self, Cob};
use crate::wire::emcy::{self, Code};
use crate::wire::heartbeat::{self, State as NmtState};
use crate::wire::pdo::{Feedback, Setpoint};
use crate::wire::sdo::{AbortCode, Object, Request, Response};
use crate::wire::{nmt, sync};
use grasp::{Command, Grasp, GraspState};
use setup::{Check, Step};

/// Frames the master may queue in one cycle.
pub const MAX_TX: usize = 4;
/// NMT reset attempts before the master gives up booting.
const BOOT_ATTEMPTS: u8 = 3;

/// The phase of the master (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Waiting for the boot-up message after an NMT reset.
    Booting,
    /// Running the SDO configuration.
    Configuring,
    /// NMT start sent, waiting for the Operational heartbeat.
    Starting,
    /// Cyclic exchange.
    Running,
    /// Safe state, until [`Master::reset`].
    Stopped,
}

/// Why the master is in its safe state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// No boot-up message after the NMT resets.
    NoBootUp,
    /// No Operational heartbeat after NMT start.
    NoStart,
    /// The hand's heartbeat stopped for `heartbeat_timeout_ms`.
    HeartbeatLost,
    /// The hand reported a different NMT state while running.
    NodeState(NmtState),
    /// The hand sent an emergency.
    Emcy {
        /// The emergency error code.
        code: Code,
        /// The error register.
        register: u8,
    },
    /// The drive reported CiA 402 Fault.
    DriveFault,
    /// No feedback PDO for `max_missed_feedback` consecutive cycles.
    FeedbackLost,
    /// An SDO transfer of the configuration was aborted by the hand.
    SdoAbort {
        /// The object of the transfer.
        object: Object,
        /// The hand's abort code.
        code: AbortCode,
    },
    /// An SDO transfer got no response, even after a retry.
    SdoTimeout(Object),
    /// The hand is not what the master drives (device type or modes).
    WrongDevice(Object),
}

/// Event counters; all saturate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Frames received in all.
    pub received: u32,
    /// Frames from or about other nodes, on COB-IDs the master does not use,
    /// or arriving in a phase that does not expect them.
    pub unexpected: u32,
    /// Expected frames whose data did not parse (wrong length).
    pub malformed: u32,
    /// Cycles without fresh feedback.
    pub missed_feedback: u32,
    /// Emergencies received (including error resets).
    pub emcy: u32,
    /// SDO transfers retried after a timeout.
    pub sdo_retries: u32,
    /// Cycles in which the hand's feedback came twice (the older was
    /// dropped).
    pub duplicate_feedback: u32,
}

/// What the master reports after a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Status {
    /// The master's phase.
    pub phase: Phase,
    /// The CiA 402 state of the last feedback, if any came.
    pub drive: Option<State>,
    /// The grasp state.
    pub grasp: GraspState,
    /// The last measured closure, ticks.
    pub position: i32,
    /// The last measured current, mA.
    pub current_ma: i32,
    /// The target closure last sent, ticks.
    pub target: i32,
    /// Why the master stopped, in phase `Stopped`.
    pub fault: Option<Fault>,
}

#[derive(Clone, Copy, Debug)]
struct Pending {
    step: Step,
    sent_us: u64,
    retried: bool,
}

/// The CANopen master of one hand. See the module docs.
#[derive(Debug)]
pub struct Master {
    cfg: HandConfig,
    phase: Phase,
    phase_since_us: u64,
    attempts: u8,
    step: usize,
    pending: Option<Pending>,
    rated_ma: u32,
    last_heartbeat_us: u64,
    next_master_heartbeat_us: u64,
    feedback: Option<Feedback>,
    fresh: bool,
    missed: u8,
    controlword: u16,
    grasp: Grasp,
    fault: Option<Fault>,
    counters: Counters,
    nmt_sent: bool,
    resetting: bool,
    synced: bool,
    tx: Vec<CanFrame, MAX_TX>,
}

/// Adds one to a counter, saturating.
fn bump(counter: &mut u32) {
    *counter = counter.saturating_add(1);
}

const fn ms(v: u16) -> u64 {
    v as u64 * 1000
}

impl Master {
    /// A master for the hand `cfg` describes; it starts booting at the first
    /// [`Master::cycle`].
    ///
    /// # Errors
    /// The [`ConfigError`] of [`HandConfig::validate`].
    pub fn new(cfg: HandConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            phase: Phase::Booting,
            phase_since_us: 0,
            attempts: 0,
            step: 0,
            pending: None,
            rated_ma: 0,
            last_heartbeat_us: 0,
            next_master_heartbeat_us: 0,
            feedback: None,
            fresh: false,
            missed: 0,
            controlword: control::DISABLE_VOLTAGE,
            grasp: Grasp::at(0),
            fault: None,
            counters: Counters::default(),
            nmt_sent: false,
            resetting: false,
            synced: false,
            tx: Vec::new(),
        })
    }

    /// The settings.
    #[must_use]
    pub const fn config(&self) -> &HandConfig {
        &self.cfg
    }

    /// The event counters.
    #[must_use]
    pub const fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The rated current read from the hand (0x6075), mA; 0 before
    /// configuration.
    #[must_use]
    pub const fn rated_current_ma(&self) -> u32 {
        self.rated_ma
    }

    /// The master's report.
    #[must_use]
    pub fn status(&self) -> Status {
        let fb = self.feedback;
        Status {
            phase: self.phase,
            drive: fb.map(|f| State::from_statusword(f.statusword)),
            grasp: self.grasp.state(),
            position: fb.map_or(0, |f| f.position),
            current_ma: fb.map_or(0, |f| self.current_ma(&f)),
            target: self.grasp.target(),
            fault: self.fault,
        }
    }

    /// Leaves the safe state: a communication fault restarts from the NMT
    /// reset; a drive fault or an emergency resumes the cyclic exchange with
    /// a CiA 402 fault reset. Does nothing outside `Stopped`.
    pub fn reset(&mut self, now_us: u64) {
        if self.phase != Phase::Stopped {
            return;
        }
        let resume = matches!(
            self.fault,
            Some(Fault::Emcy { .. } | Fault::DriveFault | Fault::FeedbackLost)
        );
        self.fault = None;
        self.missed = 0;
        if resume {
            self.last_heartbeat_us = now_us;
            self.resetting = true;
            self.grasp.resume(self.status().position, &self.cfg);
            self.enter(Phase::Running, now_us);
        } else {
            self.attempts = 0;
            self.feedback = None;
            self.enter(Phase::Booting, now_us);
        }
    }

    fn current_ma(&self, fb: &Feedback) -> i32 {
        (i64::from(fb.current_permille) * i64::from(self.rated_ma) / 1000) as i32
    }

    fn enter(&mut self, phase: Phase, now_us: u64) {
        self.phase = phase;
        self.phase_since_us = now_us;
        self.nmt_sent = false;
    }

    fn stop(&mut self, fault: Fault) {
        if self.phase != Phase::Stopped {
            self.phase = Phase::Stopped;
            self.fault = Some(fault);
            self.pending = None;
            self.grasp.fault();
        }
    }

    /// Takes one received frame. Frames that do not belong to this hand, or
    /// that the current phase does not expect, are counted and ignored.
    pub fn on_frame(&mut self, frame: &impl Frame, now_us: u64) {
        bump(&mut self.counters.received);
        let node = self.cfg.node;
        let cob = match frame.id() {
            embedded_can::Id::Standard(id) if !frame.is_remote_frame() => {
                Cob::classify(id.as_raw())
            }
            _ => return bump(&mut self.counters.unexpected),
        };
        let data = frame.data();
        match cob {
            Cob::Heartbeat(n) if n == node => self.on_heartbeat(data, now_us),
            Cob::Emcy(n) if n == node => self.on_emcy(data),
            Cob::SdoResponse(n) if n == node => self.on_sdo(data),
            Cob::Tpdo { pdo: 1, node: n } if n == node => self.on_feedback(data),
            _ => bump(&mut self.counters.unexpected),
        }
    }

    fn on_heartbeat(&mut self, data: &[u8], now_us: u64) {
        let Ok(hb) = heartbeat::Repr::parse(data) else {
            return bump(&mut self.counters.malformed);
        };
        match (self.phase, hb.state) {
            (Phase::Booting, NmtState::BootUp) => {
                self.step = 0;
                self.enter(Phase::Configuring, now_us);
            }
            (Phase::Starting, NmtState::Operational) => {
                self.last_heartbeat_us = now_us;
                self.grasp = Grasp::at(0);
                self.enter(Phase::Running, now_us);
            }
            (Phase::Running, NmtState::Operational) | (Phase::Stopped, _) => {
                self.last_heartbeat_us = now_us;
            }
            (Phase::Running, other) => self.stop(Fault::NodeState(other)),
            (Phase::Configuring | Phase::Starting, _) => {}
            (Phase::Booting, _) => bump(&mut self.counters.unexpected),
        }
    }

    fn on_emcy(&mut self, data: &[u8]) {
        let Ok(e) = emcy::Repr::parse(data) else {
            return bump(&mut self.counters.malformed);
        };
        bump(&mut self.counters.emcy);
        if !e.is_reset() {
            self.stop(Fault::Emcy {
                code: e.code,
                register: e.register,
            });
        }
    }

    fn on_feedback(&mut self, data: &[u8]) {
        let Ok(fb) = Feedback::parse(data) else {
            return bump(&mut self.counters.malformed);
        };
        if !matches!(self.phase, Phase::Running | Phase::Stopped) {
            return bump(&mut self.counters.unexpected);
        }
        if self.fresh {
            bump(&mut self.counters.duplicate_feedback);
        }
        self.feedback = Some(fb);
        self.fresh = true;
    }

    fn on_sdo(&mut self, data: &[u8]) {
        let Ok(resp) = Response::parse(data) else {
            return bump(&mut self.counters.malformed);
        };
        let Some(p) = self.pending.filter(|p| p.step.object() == resp.object()) else {
            return bump(&mut self.counters.unexpected);
        };
        match (p.step, resp) {
            (_, Response::Abort { object, code }) => self.stop(Fault::SdoAbort { object, code }),
            (Step::Write(..), Response::DownloadAck { .. }) => self.sdo_done(),
            (Step::Read(object, check), Response::Upload { value, .. }) => {
                let v = value.to_u32();
                let ok = match check {
                    Check::DeviceType => v & 0xFFFF == cia402::od::DEVICE_TYPE_SERVO & 0xFFFF,
                    Check::SupportsCsp => v & cia402::od::SUPPORTS_CSP != 0,
                    Check::RatedCurrent => {
                        self.rated_ma = v;
                        v > 0
                    }
                };
                if ok {
                    self.sdo_done();
                } else {
                    self.stop(Fault::WrongDevice(object));
                }
            }
            _ => bump(&mut self.counters.unexpected),
        }
    }

    fn sdo_done(&mut self) {
        self.pending = None;
        self.step += 1;
    }

    /// One control cycle at `now_us` (a monotonic clock in µs, called every
    /// `cycle_us`): runs the phase, and returns the frames to send now, in
    /// order.
    pub fn cycle(&mut self, now_us: u64, command: Command) -> &[CanFrame] {
        self.tx.clear();
        match self.phase {
            Phase::Booting => self.boot(now_us),
            Phase::Configuring => self.configure(now_us),
            Phase::Starting => self.start(now_us),
            Phase::Running => self.run(now_us, command),
            Phase::Stopped => self.hold(),
        }
        self.synced = self.phase == Phase::Running
            || (self.phase == Phase::Stopped && self.feedback.is_some());
        if self.synced {
            self.push(cob::SYNC, &sync::Repr { counter: None }, sync::Repr::emit);
        }
        if now_us >= self.next_master_heartbeat_us {
            self.next_master_heartbeat_us = now_us + ms(self.cfg.master_heartbeat_ms);
            let id = cob::HEARTBEAT + u16::from(self.cfg.master_node);
            let hb = heartbeat::Repr::heartbeat(NmtState::Operational);
            self.push(id, &hb, heartbeat::Repr::emit);
        }
        self.fresh = false;
        &self.tx
    }

    /// Queues one frame; `emit` writes its data.
    fn push<R>(
        &mut self,
        cob_id: u16,
        repr: &R,
        emit: fn(&R, &mut [u8]) -> crate::wire::Result<usize>,
    ) {
        let mut buf = [0; 8];
        let frame = emit(repr, &mut buf)
            .ok()
            .and_then(|n| CanFrame::standard(cob_id, &buf[..n]));
        if let Some(f) = frame {
            // MAX_TX covers the most one cycle queues (RPDO, SYNC, heartbeat).
            let _ = self.tx.push(f);
        }
    }

    fn boot(&mut self, now_us: u64) {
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

    fn configure(&mut self, now_us: u64) {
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

    fn start(&mut self, now_us: u64) {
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

    fn run(&mut self, now_us: u64, command: Command) {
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
    fn hold(&mut self) {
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
