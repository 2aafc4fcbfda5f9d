//! The client side of a Sunrise FRI session (fact sheet `fri.md` §3), with
//! ergo's safety rules on top of what KUKA's client does.
//!
//! [`Session::handle`] takes one monitoring datagram and writes the reply
//! (if any) into the caller's buffer. It follows the controller's session
//! state:
//!
//! | state | reply |
//! |---|---|
//! | IDLE, unknown | none |
//! | MONITORING_WAIT / _READY | 1.x: `commandedJointPosition` mirrored; 2.x: header only |
//! | COMMANDING_WAIT | `ipoData.jointPosition` mirrored, plus zero torque (TORQUE) or zero wrench (WRENCH) |
//! | COMMANDING_ACTIVE | the application's set-point, clamped — or a hold |
//!
//! It replies to every `receiveMultiplier`-th accepted message (the first,
//! then every n-th), reflects the message's `sequenceCounter`, and counts
//! its own `sequenceCounter` up by one per reply.
//!
//! # Safety rules
//! - **Hold** means: send again the joint position this session last sent
//!   (or, if it has sent none in this overlay, the interpolator position),
//!   zero additional torque, zero wrench. The robot sees zero commanded
//!   velocity.
//! - A duplicate or an out-of-order message (sequence counter not newer than
//!   the last accepted one, compared modulo 2³²) gets no reply at all.
//! - A message that follows a gap in the sequence counter (a lost, corrupt or
//!   superseded datagram: a missed cycle) is answered with a hold, never with
//!   a set-point computed from it; the application is not even asked.
//! - Connection quality below GOOD in COMMANDING_ACTIVE holds.
//! - A set-point with a non-finite value holds. A controller command mode
//!   the application's [`CommandMode`] cannot serve holds.
//! - Every set-point is clamped to the joint limits, then to the maximum
//!   step per cycle (maximum joint velocity × `sendPeriod` ×
//!   `receiveMultiplier`) from the last position sent; torques and wrench
//!   are clamped to their limits.
//!
//! Each event is counted in [`Counters`]. The session never allocates and
//! never panics.
//!
//! Not supported: the 2.x CARTESIAN_POSE command mode (the client mirrors
//! and holds joint positions only; in COMMANDING_ACTIVE a controller asking
//! for CARTESIAN_POSE gets holds, counted as mode mismatches), and I/O or
//! transformation commands.
//!
//! UNKNOWN in the fact sheet, chosen here: the controller's counter start
//! and wrap (any start is accepted; wrap is modulo 2³²); what a controller
//! does with a hold (it sees an unchanged command, which is legal).

use crate::codes::{ClientCommandMode, SessionState};
use crate::error::Result;
use crate::frame::Version;
use crate::sunrise::{Command, JOINTS, Joints, Monitoring, Wrench};

/// What the application commands in COMMANDING_ACTIVE.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandMode {
    /// Joint positions only (`clientCommandMode` JOINT_POSITION).
    JointPosition,
    /// Joint positions plus joint torques (TORQUE; joint impedance mode).
    JointPositionTorque,
    /// Joint positions plus a Cartesian wrench (WRENCH; Cartesian impedance).
    Wrench,
}

impl CommandMode {
    fn serves(self, controller: Option<ClientCommandMode>) -> bool {
        matches!(
            (self, controller),
            (Self::JointPosition, Some(ClientCommandMode::JointPosition))
                | (Self::JointPositionTorque, Some(ClientCommandMode::Torque))
                | (Self::Wrench, Some(ClientCommandMode::Wrench))
        )
    }
}

/// The application's wish for one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Setpoint {
    /// Joint positions (rad).
    pub joint_position: Joints,
    /// Additional joint torques (N·m), used in [`CommandMode::JointPositionTorque`].
    pub torque: Joints,
    /// Cartesian wrench, used in [`CommandMode::Wrench`].
    pub wrench: Wrench,
}

/// Limits and settings of a session.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Wire version the controller speaks.
    pub version: Version,
    /// What the application commands.
    pub mode: CommandMode,
    /// Lower joint limits (rad).
    pub q_min: Joints,
    /// Upper joint limits (rad).
    pub q_max: Joints,
    /// Maximum joint speed (rad/s); the step per cycle is this × cycle time.
    pub max_velocity: Joints,
    /// Maximum additional joint torque magnitude (N·m).
    pub max_torque: Joints,
    /// Maximum wrench magnitude per component (N, N·m).
    pub max_wrench: Wrench,
    /// Cycle time (s) used when the controller omits `sendPeriod`.
    pub fallback_period_s: f64,
}

const DEG: f64 = core::f64::consts::PI / 180.0;

impl Config {
    /// Limits of a KUKA LBR iiwa 14 R820 (KUKA's specification: axis ranges
    /// ±170°, ±120°, ±170°, ±120°, ±170°, ±120°, ±175°; speeds 85, 85, 100,
    /// 75, 130, 135, 135 °/s; torques 320, 320, 176, 176, 110, 40, 40 N·m),
    /// with a wrench limit of 50 N / 10 N·m chosen by ergo.
    pub fn lbr_iiwa_14(version: Version, mode: CommandMode) -> Self {
        let range = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0].map(|d: f64| d * DEG);
        Self {
            version,
            mode,
            q_min: range.map(|r| -r),
            q_max: range,
            max_velocity: [85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0].map(|d: f64| d * DEG),
            max_torque: [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0],
            max_wrench: [50.0, 50.0, 50.0, 10.0, 10.0, 10.0],
            fallback_period_s: 0.001,
        }
    }
}

/// A [`Config`] value that cannot be used, by field name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// `q_min[i] < q_max[i]`, both finite, is violated.
    JointLimits,
    /// `max_velocity` must be finite and positive.
    MaxVelocity,
    /// `max_torque` must be finite and non-negative.
    MaxTorque,
    /// `max_wrench` must be finite and non-negative.
    MaxWrench,
    /// `fallback_period_s` must be finite and positive.
    FallbackPeriod,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::JointLimits => "q_min must be below q_max, both finite",
            Self::MaxVelocity => "max_velocity must be finite and positive",
            Self::MaxTorque => "max_torque must be finite and non-negative",
            Self::MaxWrench => "max_wrench must be finite and non-negative",
            Self::FallbackPeriod => "fallback_period_s must be finite and positive",
        })
    }
}

impl core::error::Error for ConfigError {}

impl Config {
    /// Checks every limit.
    pub fn validate(&self) -> core::result::Result<(), ConfigError> {
        let ok = |v: &[f64], pos: bool| {
            v.iter()
                .all(|&x| x.is_finite() && if pos { x > 0.0 } else { x >= 0.0 })
        };
        let limits = self
            .q_min
            .iter()
            .zip(&self.q_max)
            .all(|(lo, hi)| lo.is_finite() && hi.is_finite() && lo < hi);
        if !limits {
            Err(ConfigError::JointLimits)
        } else if !ok(&self.max_velocity, true) {
            Err(ConfigError::MaxVelocity)
        } else if !ok(&self.max_torque, false) {
            Err(ConfigError::MaxTorque)
        } else if !ok(&self.max_wrench, false) {
            Err(ConfigError::MaxWrench)
        } else if !ok(&[self.fallback_period_s], true) {
            Err(ConfigError::FallbackPeriod)
        } else {
            Ok(())
        }
    }
}

/// Why a reply held position instead of sending the application's set-point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HoldReason {
    /// The sequence counter jumped: at least one cycle was missed.
    MissedCycle,
    /// Connection quality below GOOD.
    Quality,
    /// The controller's `clientCommandMode` is not the application's mode.
    ModeMismatch,
    /// The set-point had a NaN or infinite value.
    InvalidSetpoint,
    /// The message lacks `ipoData.jointPosition`.
    MissingInterpolator,
}

/// Why a message got no reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SilentReason {
    /// IDLE, an unknown state or no `connectionInfo`: the client sends
    /// nothing, like KUKA's.
    Idle,
    /// Not the `receiveMultiplier`-th message.
    NotMyTurn,
    /// Same sequence counter as the last accepted message.
    Duplicate,
    /// Older sequence counter than the last accepted message.
    OutOfOrder,
    /// COMMANDING_* without an interpolator position and nothing sent yet
    /// to hold.
    NothingToHold,
}

/// What [`Session::handle`] did with a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// No reply.
    Silent(SilentReason),
    /// Monitoring reply (MONITORING_*).
    Monitor,
    /// Mirrored the interpolator (COMMANDING_WAIT).
    Mirror,
    /// Sent the application's set-point; `clamped` if a limit cut it.
    Command {
        /// A joint, step, torque or wrench limit changed the set-point.
        clamped: bool,
    },
    /// Sent a hold.
    Hold(HoldReason),
}

/// What happened to one datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outcome {
    /// The decision.
    pub action: Action,
    /// The controller's session state in the message.
    pub state: SessionState,
    /// Bytes of reply written (0 if silent).
    pub len: usize,
}

/// Event counters of a session (and of the [`Client`](crate::client::Client)
/// around it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Datagrams handed to the session.
    pub received: u64,
    /// Datagrams that failed to decode or validate.
    pub decode_errors: u64,
    /// Duplicates ignored: the same sequence counter as the last accepted
    /// message, or (in the client loop) a byte-equal copy queued behind it.
    pub duplicates: u64,
    /// Out-of-order messages ignored.
    pub out_of_order: u64,
    /// Sequence numbers skipped (sum of the gaps).
    pub missed: u64,
    /// Replies sent.
    pub replies: u64,
    /// Application set-points sent.
    pub commands: u64,
    /// Set-points cut by a limit.
    pub clamped: u64,
    /// Holds after a missed cycle.
    pub hold_missed: u64,
    /// Holds for quality below GOOD.
    pub hold_quality: u64,
    /// Holds for a command-mode mismatch.
    pub hold_mode: u64,
    /// Holds for a non-finite set-point.
    pub hold_invalid: u64,
    /// Holds for a missing interpolator position.
    pub hold_no_ipo: u64,
    /// Datagrams dropped because a newer one was already waiting.
    pub stale: u64,
    /// Datagrams from an address other than the controller's.
    pub foreign: u64,
    /// Receive timeouts.
    pub timeouts: u64,
}

/// The client side of one FRI session.
#[derive(Debug, Clone)]
pub struct Session {
    config: Config,
    rx: Monitoring,
    rx_valid: bool,
    last_rx_seq: Option<u32>,
    tx_seq: u32,
    since_reply: u32,
    last_sent: Option<Joints>,
    counters: Counters,
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// `x` limited to `[lo, hi]`; unlike `f64::clamp` it never panics.
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    x.max(lo).min(hi)
}

fn clamp_abs(v: &mut [f64], limit: &[f64]) -> bool {
    let mut cut = false;
    for (x, &l) in v.iter_mut().zip(limit) {
        let c = clamp(*x, -l, l);
        cut |= c.to_bits() != x.to_bits();
        *x = c;
    }
    cut
}

impl Session {
    /// A session with `config`, before any message.
    pub fn new(config: Config) -> core::result::Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            rx: Monitoring::default(),
            rx_valid: false,
            last_rx_seq: None,
            tx_seq: 0,
            since_reply: 0,
            last_sent: None,
            counters: Counters::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The event counters.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The counters, for the transport loop around the session.
    pub fn counters_mut(&mut self) -> &mut Counters {
        &mut self.counters
    }

    /// The message of the last datagram handed to [`handle`](Self::handle),
    /// `None` before the first and after one that failed to decode. (It may
    /// be a duplicate or an out-of-order message that got no reply: see the
    /// [`Outcome`] of that call.)
    pub fn last_message(&self) -> Option<&Monitoring> {
        self.rx_valid.then_some(&self.rx)
    }

    /// The joint position last sent in the current overlay.
    pub fn last_sent(&self) -> Option<Joints> {
        self.last_sent
    }

    /// Handles one monitoring datagram; writes the reply into `out` (at
    /// least [`MAX_DATAGRAM_LEN`](crate::frame::MAX_DATAGRAM_LEN) bytes is
    /// always enough). `app` is asked for a set-point only in
    /// COMMANDING_ACTIVE on a fresh message. A decode error is returned (and
    /// counted); nothing is sent then.
    pub fn handle(
        &mut self,
        datagram: &[u8],
        out: &mut [u8],
        app: &mut impl FnMut(&Monitoring) -> Setpoint,
    ) -> Result<Outcome> {
        self.counters.received += 1;
        let parsed = self.rx.parse_into(self.config.version, datagram);
        self.rx_valid = parsed.is_ok();
        if let Err(e) = parsed {
            self.counters.decode_errors += 1;
            return Err(e);
        }
        let seq = self.rx.sequence_counter();
        let state = self.rx.session_state().unwrap_or(SessionState::Unknown(-1));
        let silent = |reason| {
            Ok(Outcome {
                action: Action::Silent(reason),
                state,
                len: 0,
            })
        };
        let gap = match self.last_rx_seq {
            Some(last) => seq.wrapping_sub(last) as i32,
            None => 1,
        };
        if gap == 0 {
            self.counters.duplicates += 1;
            return silent(SilentReason::Duplicate);
        }
        if gap < 0 {
            self.counters.out_of_order += 1;
            return silent(SilentReason::OutOfOrder);
        }
        self.last_rx_seq = Some(seq);
        let missed = gap > 1;
        self.counters.missed += u64::from(gap.unsigned_abs() - 1);
        if !matches!(
            state,
            SessionState::CommandingWait | SessionState::CommandingActive
        ) {
            self.last_sent = None;
        }
        if matches!(state, SessionState::Idle | SessionState::Unknown(_)) {
            self.since_reply = 0;
            return silent(SilentReason::Idle);
        }
        let every = self.rx.receive_multiplier().max(1);
        if self.since_reply > 0 && self.since_reply < every {
            self.since_reply += 1;
            return silent(SilentReason::NotMyTurn);
        }
        self.since_reply = 1;
        let mut cmd = Command::new(self.tx_seq, seq);
        let action = match state {
            SessionState::CommandingWait => self.mirror(&mut cmd),
            SessionState::CommandingActive => self.active(&mut cmd, missed, app),
            _ => self.monitor(&mut cmd),
        };
        let Some(action) = action else {
            return silent(SilentReason::NothingToHold);
        };
        let len = cmd.emit(self.config.version, out)?;
        self.tx_seq = self.tx_seq.wrapping_add(1);
        self.counters.replies += 1;
        Ok(Outcome { action, state, len })
    }

    fn monitor(&mut self, cmd: &mut Command) -> Option<Action> {
        if let Some(q) = self
            .rx
            .commanded_joint_position()
            .filter(|_| self.config.version.is_1x())
        {
            cmd.set_joint_position(&q);
        }
        Some(Action::Monitor)
    }

    /// COMMANDING_WAIT: mirror the interpolator; fill torque or wrench with
    /// zeros when the controller's command mode needs them.
    fn mirror(&mut self, cmd: &mut Command) -> Option<Action> {
        let q = self.ipo().or(self.last_sent)?;
        self.send_position(cmd, &q);
        Some(Action::Mirror)
    }

    fn send_position(&mut self, cmd: &mut Command, q: &Joints) {
        cmd.set_joint_position(q);
        match self.rx.client_command_mode() {
            Some(ClientCommandMode::Torque) => {
                cmd.set_joint_torque(&[0.0; JOINTS]);
            }
            Some(ClientCommandMode::Wrench) => {
                cmd.set_wrench(&[0.0; 6]);
            }
            _ => {}
        }
        self.last_sent = Some(*q);
    }

    fn hold(&mut self, cmd: &mut Command, reason: HoldReason) -> Option<Action> {
        let q = self.last_sent.or(self.ipo())?;
        self.send_position(cmd, &q);
        let c = &mut self.counters;
        *match reason {
            HoldReason::MissedCycle => &mut c.hold_missed,
            HoldReason::Quality => &mut c.hold_quality,
            HoldReason::ModeMismatch => &mut c.hold_mode,
            HoldReason::InvalidSetpoint => &mut c.hold_invalid,
            HoldReason::MissingInterpolator => &mut c.hold_no_ipo,
        } += 1;
        Some(Action::Hold(reason))
    }

    fn active(
        &mut self,
        cmd: &mut Command,
        missed: bool,
        app: &mut impl FnMut(&Monitoring) -> Setpoint,
    ) -> Option<Action> {
        let Some(ipo) = self.ipo() else {
            return self.hold(cmd, HoldReason::MissingInterpolator);
        };
        if missed {
            return self.hold(cmd, HoldReason::MissedCycle);
        }
        if !self.rx.quality().is_some_and(|q| q.allows_commanding()) {
            return self.hold(cmd, HoldReason::Quality);
        }
        if !self.config.mode.serves(self.rx.client_command_mode()) {
            return self.hold(cmd, HoldReason::ModeMismatch);
        }
        let mut sp = app(&self.rx);
        let used_finite = match self.config.mode {
            CommandMode::JointPosition => true,
            CommandMode::JointPositionTorque => finite(&sp.torque),
            CommandMode::Wrench => finite(&sp.wrench),
        };
        if !(finite(&sp.joint_position) && used_finite) {
            return self.hold(cmd, HoldReason::InvalidSetpoint);
        }
        let from = self.last_sent.unwrap_or(ipo);
        let clamped = self.limit(&mut sp, &from);
        cmd.set_joint_position(&sp.joint_position);
        match self.config.mode {
            CommandMode::JointPosition => {}
            CommandMode::JointPositionTorque => {
                cmd.set_joint_torque(&sp.torque);
            }
            CommandMode::Wrench => {
                cmd.set_wrench(&sp.wrench);
            }
        }
        self.last_sent = Some(sp.joint_position);
        self.counters.commands += 1;
        self.counters.clamped += u64::from(clamped);
        Some(Action::Command { clamped })
    }

    /// The interpolator position, if present and finite.
    fn ipo(&self) -> Option<Joints> {
        self.rx.ipo_joint_position().filter(|q| finite(q))
    }

    /// The cycle time the controller announces (s).
    fn period_s(&self) -> f64 {
        let every = f64::from(self.rx.receive_multiplier().max(1));
        self.rx
            .send_period_ms()
            .map_or(self.config.fallback_period_s, |ms| f64::from(ms) * 1e-3)
            * every
    }

    /// Clamps `sp` to the joint limits, the step limit from `from`, and the
    /// torque and wrench limits; returns whether anything was cut.
    fn limit(&self, sp: &mut Setpoint, from: &Joints) -> bool {
        let c = &self.config;
        let dt = self.period_s();
        let mut cut = false;
        for (i, q) in sp.joint_position.iter_mut().enumerate() {
            let step = c.max_velocity[i] * dt;
            let limited = clamp(
                clamp(*q, from[i] - step, from[i] + step),
                c.q_min[i],
                c.q_max[i],
            );
            cut |= limited.to_bits() != q.to_bits();
            *q = limited;
        }
        match c.mode {
            CommandMode::JointPosition => cut,
            CommandMode::JointPositionTorque => cut | clamp_abs(&mut sp.torque, &c.max_torque),
            CommandMode::Wrench => cut | clamp_abs(&mut sp.wrench, &c.max_wrench),
        }
    }
}
