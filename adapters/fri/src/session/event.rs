//! What the two phases of a [`Session`](super::Session) say: the [`Event`]
//! of a received message, and the [`Outcome`] of the reply.

use crate::codes::SessionState;
use crate::session::config::Setpoint;
use crate::sunrise::Monitoring;

/// What [`Session::receive`](super::Session::receive) made of a message.
#[must_use = "a due message must be answered with `reply`"]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event<'a> {
    /// No reply is due.
    Silent {
        /// Why.
        reason: SilentReason,
        /// The controller's session state in the message.
        state: SessionState,
    },
    /// The message must be answered: call
    /// [`reply`](super::Session::reply) with its ticket.
    Due(Due<'a>),
}

/// A message the session must answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Due<'a> {
    /// The decoded message.
    pub monitoring: &'a Monitoring,
    /// This message's ticket, for [`reply`](super::Session::reply).
    pub ticket: Ticket,
    /// The controller's session state in the message.
    pub state: SessionState,
    /// The link, and so what the session needs from the application.
    pub link: Link,
}

impl Due<'_> {
    /// Whether the session sends the application's answer: only then does
    /// an [`Answer::Command`] move the robot.
    pub fn wants_setpoint(&self) -> bool {
        self.link == Link::Commanding
    }

    /// [`Answer::Command`] with `app`'s set-point when the session wants
    /// one, [`Answer::Hold`] (which it ignores) otherwise: `app` runs only
    /// when its answer is used.
    pub fn answer_with(&self, app: impl FnOnce(&Monitoring) -> Setpoint) -> Answer {
        if self.wants_setpoint() {
            Answer::Command(app(self.monitoring))
        } else {
            Answer::Hold
        }
    }
}

/// Identifies one received message; a reply with any other message's
/// ticket is refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ticket(pub(super) u64);

/// The state of the command link, as the session sees it in one message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Link {
    /// COMMANDING_ACTIVE on a fresh message with quality GOOD or better and
    /// the command mode the application serves: the session sends the
    /// application's answer (clamped), so it needs a set-point.
    Commanding,
    /// COMMANDING_ACTIVE, but the session holds for this reason whatever
    /// the application answers (a missed cycle, quality below GOOD, a
    /// command-mode mismatch, no interpolator position).
    Degraded(HoldReason),
    /// MONITORING_* or COMMANDING_WAIT: the session monitors or mirrors the
    /// interpolator whatever the application answers.
    NotCommanding,
}

/// The application's answer to a due message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Answer {
    /// Command this set-point (clamped to the limits).
    Command(Setpoint),
    /// Hold position ([`HoldReason::Application`]).
    Hold,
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
    /// The application answered [`Answer::Hold`].
    Application,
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

/// What was done with a message.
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

/// What happened to one message.
#[must_use]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outcome {
    /// The decision.
    pub action: Action,
    /// The controller's session state in the message.
    pub state: SessionState,
    /// Bytes of reply written (0 if silent).
    pub len: usize,
}

impl Outcome {
    /// No reply, for `reason`, to a message in `state`.
    pub fn silent(reason: SilentReason, state: SessionState) -> Self {
        Self {
            action: Action::Silent(reason),
            state,
            len: 0,
        }
    }
}
