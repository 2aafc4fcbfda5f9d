//! The event counters of a session and of the client loop around it.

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
    /// Holds the application asked for ([`Answer::Hold`](super::Answer::Hold)).
    pub hold_app: u64,
    /// Replies refused: a ticket already answered or superseded.
    pub refused: u64,
    /// Datagrams dropped because a newer one was already waiting.
    pub stale: u64,
    /// Datagrams from an address other than the controller's.
    pub foreign: u64,
    /// Receive timeouts.
    pub timeouts: u64,
}

impl Counters {
    /// The counter of holds for `reason`.
    pub(super) fn hold(&mut self, reason: super::HoldReason) -> &mut u64 {
        use super::HoldReason as H;
        match reason {
            H::MissedCycle => &mut self.hold_missed,
            H::Quality => &mut self.hold_quality,
            H::ModeMismatch => &mut self.hold_mode,
            H::InvalidSetpoint => &mut self.hold_invalid,
            H::MissingInterpolator => &mut self.hold_no_ipo,
            H::Application => &mut self.hold_app,
        }
    }
}
