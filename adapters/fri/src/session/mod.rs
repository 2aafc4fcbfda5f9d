//! The client side of a Sunrise FRI session (fact sheet `fri.md` §3), with
//! ergo's safety rules on top of what KUKA's client does.
//!
//! A session works in two phases per monitoring datagram, so the caller's
//! control cycle runs exactly once per message and outside any callback:
//!
//! 1. [`Session::receive`] decodes the datagram and applies the rules
//!    below. The [`Event`] is either [`Event::Silent`] (no reply is due) or
//!    [`Event::Due`]: the decoded [`Monitoring`], a [`Ticket`] for this
//!    message, and the [`Link`] — whether the session will send the
//!    application's set-point ([`Link::Commanding`]) or answers on its own
//!    (a hold it decided, [`Link::Degraded`]; monitoring or mirroring,
//!    [`Link::NotCommanding`]).
//! 2. [`Session::reply`] takes the ticket and the application's
//!    [`Answer`] — [`Answer::Command`] with a [`Setpoint`] or
//!    [`Answer::Hold`] — and writes the reply into the caller's buffer. It
//!    refuses a ticket that is not the current message's: one already
//!    answered ([`Error::AlreadyAnswered`]), or one that a later `receive`
//!    superseded ([`Error::Superseded`]).
//!
//! [`Session::handle`] runs both phases with a closure for the set-point.
//!
//! The reply follows the controller's session state:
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
//!   a set-point computed from it: the link is degraded for it, and the
//!   application's answer is not used.
//! - Connection quality below GOOD in COMMANDING_ACTIVE holds.
//! - A set-point with a non-finite value holds. A controller command mode
//!   the application's [`CommandMode`] cannot serve holds.
//! - The application may hold ([`Answer::Hold`]), for its own reasons (a
//!   stale body state, a fault elsewhere): counted apart.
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
//!
//! [`Error::AlreadyAnswered`]: crate::Error::AlreadyAnswered
//! [`Error::Superseded`]: crate::Error::Superseded

mod config;
mod counters;
mod event;

pub use config::{CommandMode, Config, ConfigError, Setpoint};
pub use counters::Counters;
pub use event::{Action, Answer, Due, Event, HoldReason, Link, Outcome, SilentReason, Ticket};

use crate::codes::{ClientCommandMode, SessionState};
use crate::error::{Error, Result};
use crate::sunrise::{Command, JOINTS, Joints, Monitoring};

/// The client side of one FRI session.
#[derive(Debug, Clone)]
pub struct Session {
    config: Config,
    rx: Monitoring,
    rx_valid: bool,
    last_rx_seq: Option<u32>,
    tx_seq: u32,
    /// Messages counted towards the next reply (one is due at the
    /// receiveMultiplier-th); zero after a reply and in IDLE.
    since_reply: u32,
    last_sent: Option<Joints>,
    pending: Option<Pending>,
    counters: Counters,
}

/// The message awaiting (or given) its reply.
#[derive(Debug, Clone, Copy)]
struct Pending {
    ticket: Ticket,
    state: SessionState,
    plan: Plan,
    answered: bool,
}

/// What the reply to the pending message will be.
#[derive(Debug, Clone, Copy)]
enum Plan {
    /// MONITORING_*.
    Monitor,
    /// COMMANDING_WAIT: this position.
    Mirror(Joints),
    /// COMMANDING_ACTIVE, held by the session at this position.
    Hold(HoldReason, Joints),
    /// COMMANDING_ACTIVE: the application's answer, stepped from `from`
    /// (also where it holds).
    Command { from: Joints },
}

impl Plan {
    fn link(self) -> Link {
        match self {
            Plan::Monitor | Plan::Mirror(_) => Link::NotCommanding,
            Plan::Hold(reason, _) => Link::Degraded(reason),
            Plan::Command { .. } => Link::Commanding,
        }
    }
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
            pending: None,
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

    /// The message of the last datagram handed to [`receive`](Self::receive),
    /// `None` before the first and after one that failed to decode. (It may
    /// be a duplicate or an out-of-order message that got no reply: see the
    /// [`Event`] of that call.)
    pub fn last_message(&self) -> Option<&Monitoring> {
        self.rx_valid.then_some(&self.rx)
    }

    /// The joint position last sent in the current overlay.
    pub fn last_sent(&self) -> Option<Joints> {
        self.last_sent
    }

    /// Phase 1: decodes one monitoring datagram and applies the session's
    /// rules. A decode error is returned (and counted); nothing is due then.
    /// Any call ends the previous message's ticket.
    pub fn receive(&mut self, datagram: &[u8]) -> Result<Event<'_>> {
        self.counters.received += 1;
        self.pending = None;
        let parsed = self.rx.parse_into(self.config.version, datagram);
        self.rx_valid = parsed.is_ok();
        if let Err(e) = parsed {
            self.counters.decode_errors += 1;
            return Err(e);
        }
        let state = self.rx.session_state().unwrap_or(SessionState::Unknown(-1));
        match self.plan(state) {
            Err(reason) => Ok(Event::Silent { reason, state }),
            Ok(plan) => {
                let ticket = Ticket(self.counters.received);
                self.pending = Some(Pending {
                    ticket,
                    state,
                    plan,
                    answered: false,
                });
                Ok(Event::Due(Due {
                    monitoring: &self.rx,
                    ticket,
                    state,
                    link: plan.link(),
                }))
            }
        }
    }

    /// Phase 2: answers the message of `ticket` with `answer`, writing the
    /// reply into `out` (at least
    /// [`MAX_DATAGRAM_LEN`](crate::frame::MAX_DATAGRAM_LEN) bytes is always
    /// enough). The answer is used only when the message's link is
    /// [`Link::Commanding`]; otherwise the session sends its own reply.
    ///
    /// Refused, with nothing written or counted but [`Counters::refused`]:
    /// a ticket already answered ([`Error::AlreadyAnswered`]) or not the
    /// latest message's ([`Error::Superseded`]). If `out` is too short
    /// ([`Error::BufferTooSmall`]), nothing is sent and the ticket stays
    /// open.
    pub fn reply(&mut self, ticket: Ticket, answer: Answer, out: &mut [u8]) -> Result<Outcome> {
        let pending = match self.pending {
            Some(p) if p.ticket == ticket && !p.answered => p,
            p => {
                self.counters.refused += 1;
                return Err(match p {
                    Some(p) if p.ticket == ticket => Error::AlreadyAnswered,
                    _ => Error::Superseded,
                });
            }
        };
        let mut cmd = Command::new(self.tx_seq, self.rx.sequence_counter());
        let (action, sent) = self.compose(&mut cmd, pending.plan, answer);
        let len = cmd.emit(self.config.version, out)?;
        self.commit(action, sent);
        self.pending = Some(Pending {
            answered: true,
            ..pending
        });
        Ok(Outcome {
            action,
            state: pending.state,
            len,
        })
    }

    /// Both phases for one monitoring datagram; `app` is asked for a
    /// set-point only when the link is [`Link::Commanding`]. Writes the
    /// reply (if any) into `out`, like [`reply`](Self::reply).
    pub fn handle(
        &mut self,
        datagram: &[u8],
        out: &mut [u8],
        app: &mut impl FnMut(&Monitoring) -> Setpoint,
    ) -> Result<Outcome> {
        let (ticket, answer) = match self.receive(datagram)? {
            Event::Silent { reason, state } => return Ok(Outcome::silent(reason, state)),
            Event::Due(due) => (due.ticket, due.answer_with(app)),
        };
        self.reply(ticket, answer, out)
    }

    /// The sequence, state and turn rules for the message in `rx`: the
    /// reply it is due, or why none is.
    fn plan(&mut self, state: SessionState) -> core::result::Result<Plan, SilentReason> {
        let seq = self.rx.sequence_counter();
        let gap = match self.last_rx_seq {
            Some(last) => seq.wrapping_sub(last) as i32,
            None => 1,
        };
        if gap == 0 {
            self.counters.duplicates += 1;
            return Err(SilentReason::Duplicate);
        }
        if gap < 0 {
            self.counters.out_of_order += 1;
            return Err(SilentReason::OutOfOrder);
        }
        self.last_rx_seq = Some(seq);
        self.counters.missed += u64::from(gap.unsigned_abs() - 1);
        if !matches!(
            state,
            SessionState::CommandingWait | SessionState::CommandingActive
        ) {
            self.last_sent = None;
        }
        if matches!(state, SessionState::Idle | SessionState::Unknown(_)) {
            self.since_reply = 0;
            return Err(SilentReason::Idle);
        }
        // KUKA's client counts the messages and answers the
        // receiveMultiplier-th: with 2, the 2nd, 4th, … after IDLE.
        let every = self.rx.receive_multiplier().max(1);
        self.since_reply += 1;
        if self.since_reply < every {
            return Err(SilentReason::NotMyTurn);
        }
        self.since_reply = 0;
        let plan = match state {
            SessionState::CommandingWait => self.ipo().or(self.last_sent).map(Plan::Mirror),
            SessionState::CommandingActive => self.active(gap > 1),
            _ => Some(Plan::Monitor),
        };
        plan.ok_or(SilentReason::NothingToHold)
    }

    /// COMMANDING_ACTIVE: the application's set-point, or a hold.
    fn active(&self, missed: bool) -> Option<Plan> {
        let hold = |reason| self.last_sent.or(self.ipo()).map(|q| Plan::Hold(reason, q));
        let Some(ipo) = self.ipo() else {
            return hold(HoldReason::MissingInterpolator);
        };
        if missed {
            return hold(HoldReason::MissedCycle);
        }
        if !self.rx.quality().is_some_and(|q| q.allows_commanding()) {
            return hold(HoldReason::Quality);
        }
        if !self.config.mode.serves(self.rx.client_command_mode()) {
            return hold(HoldReason::ModeMismatch);
        }
        Some(Plan::Command {
            from: self.last_sent.unwrap_or(ipo),
        })
    }

    /// Fills `cmd` for `plan` and `answer`; returns the action and the
    /// joint position sent, if any.
    fn compose(&self, cmd: &mut Command, plan: Plan, answer: Answer) -> (Action, Option<Joints>) {
        match (plan, answer) {
            (Plan::Monitor, _) => {
                if let Some(q) = self
                    .rx
                    .commanded_joint_position()
                    .filter(|_| self.config.version.is_1x())
                {
                    cmd.set_joint_position(&q);
                }
                (Action::Monitor, None)
            }
            (Plan::Mirror(q), _) => (Action::Mirror, Some(self.position(cmd, &q))),
            (Plan::Hold(reason, q), _) => (Action::Hold(reason), Some(self.position(cmd, &q))),
            (Plan::Command { from }, Answer::Hold) => (
                Action::Hold(HoldReason::Application),
                Some(self.position(cmd, &from)),
            ),
            (Plan::Command { from }, Answer::Command(sp)) => match self.command(cmd, sp, &from) {
                Some((clamped, q)) => (Action::Command { clamped }, Some(q)),
                None => (
                    Action::Hold(HoldReason::InvalidSetpoint),
                    Some(self.position(cmd, &from)),
                ),
            },
        }
    }

    /// Records a reply that was written.
    fn commit(&mut self, action: Action, sent: Option<Joints>) {
        if sent.is_some() {
            self.last_sent = sent;
        }
        let c = &mut self.counters;
        match action {
            Action::Command { clamped } => {
                c.commands += 1;
                c.clamped += u64::from(clamped);
            }
            Action::Hold(reason) => *c.hold(reason) += 1,
            Action::Monitor | Action::Mirror | Action::Silent(_) => {}
        }
        c.replies += 1;
        self.tx_seq = self.tx_seq.wrapping_add(1);
    }

    /// Puts position `q` in `cmd`, with the zero torque or wrench the
    /// controller's command mode needs; returns `q`.
    fn position(&self, cmd: &mut Command, q: &Joints) -> Joints {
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
        *q
    }

    /// Puts the application's set-point, clamped from `from`, in `cmd`;
    /// `None` if a value it uses is not finite. Returns whether a limit cut
    /// it, and the position sent.
    fn command(
        &self,
        cmd: &mut Command,
        mut sp: Setpoint,
        from: &Joints,
    ) -> Option<(bool, Joints)> {
        let used_finite = match self.config.mode {
            CommandMode::JointPosition => true,
            CommandMode::JointPositionTorque => finite(&sp.torque),
            CommandMode::Wrench => finite(&sp.wrench),
        };
        if !(finite(&sp.joint_position) && used_finite) {
            return None;
        }
        let clamped = self.limit(&mut sp, from);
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
        Some((clamped, sp.joint_position))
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
