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

mod cyclic;
mod receive;

use heapless::Vec;

use crate::cia402::{State, control};
use crate::config::{ConfigError, HandConfig};
use crate::frame::CanFrame;
use crate::wire::cob;
use crate::wire::emcy::Code;
use crate::wire::heartbeat::{self, State as NmtState};
use crate::wire::pdo::Feedback;
use crate::wire::sdo::{AbortCode, Object, Request};
use crate::wire::sync;
use grasp::{Command, Grasp, GraspState};
use setup::Step;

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
    /// The hand answered an SDO transfer with something the transfer does
    /// not expect (a segmented upload, an acknowledgement of the other
    /// direction); the master aborted it with 0x05040001 (command specifier
    /// not valid), as CiA 301 asks.
    SdoUnexpected(Object),
    /// The hand is not what the master drives (device type or modes).
    WrongDevice(Object),
}

impl core::fmt::Display for Fault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NoBootUp => f.write_str("no boot-up message after the NMT resets"),
            Self::NoStart => f.write_str("no Operational heartbeat after NMT start"),
            Self::HeartbeatLost => f.write_str("the hand's heartbeat stopped"),
            Self::NodeState(s) => write!(f, "the hand left Operational ({s:?})"),
            Self::Emcy { code, register } => {
                write!(
                    f,
                    "emergency {:#06x} (error register {register:#04x})",
                    u16::from(*code)
                )
            }
            Self::DriveFault => f.write_str("the drive reported CiA 402 Fault"),
            Self::FeedbackLost => f.write_str("no feedback PDO for too many cycles"),
            Self::SdoAbort { object, code } => write!(
                f,
                "SDO transfer of {:#06x}:{} aborted with {:#010x}",
                object.index,
                object.subindex,
                u32::from(*code)
            ),
            Self::SdoTimeout(o) => {
                write!(f, "no SDO response for {:#06x}:{}", o.index, o.subindex)
            }
            Self::SdoUnexpected(o) => write!(
                f,
                "unexpected SDO response for {:#06x}:{} (aborted with 0x05040001)",
                o.index, o.subindex
            ),
            Self::WrongDevice(o) => {
                write!(
                    f,
                    "not a CiA 402 hand in CSP mode ({:#06x}:{})",
                    o.index, o.subindex
                )
            }
        }
    }
}

impl core::error::Error for Fault {}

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
    /// The SDO abort to send at the next cycle (an answer the transfer did
    /// not expect).
    abort: Option<Request>,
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
            abort: None,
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

    /// The feedback's current in mA, saturating for absurd rated currents.
    fn current_ma(&self, fb: &Feedback) -> i32 {
        let ma = i64::from(fb.current_permille) * i64::from(self.rated_ma) / 1000;
        ma.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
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

    /// One control cycle at `now_us` (a monotonic clock in µs, called every
    /// `cycle_us`): runs the phase, and returns the frames to send now, in
    /// order.
    pub fn cycle(&mut self, now_us: u64, command: Command) -> &[CanFrame] {
        self.tx.clear();
        if let Some(abort) = self.abort.take() {
            self.push(
                cob::SDO_RX + u16::from(self.cfg.node),
                &abort,
                Request::emit,
            );
        }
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
}
