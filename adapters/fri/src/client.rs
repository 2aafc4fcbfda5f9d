//! The receive-answer loop around a [`Session`], over any [`Udp`] socket
//! (`ergo-udp`): firmware implements `Udp` for its own stack; the `std`
//! feature provides `udp::StdSocket`.
//!
//! The client talks to one controller address. It works in the session's
//! two phases:
//!
//! 1. [`Client::receive`] (without waiting: firmware calls it when its
//!    stack signals data) or [`Client::wait`] (up to a timeout, for a
//!    [`UdpWait`] socket) takes a monitoring datagram, ignoring and
//!    counting datagrams from other addresses (at most [`MAX_FOREIGN`] per
//!    call), then every datagram already queued behind it, keeping only the
//!    newest (the older ones are stale: counted, never answered; byte-equal
//!    copies count as duplicates; at most [`MAX_DRAIN`] per call), and
//!    hands it to [`Session::receive`].
//! 2. [`Client::reply`] gives the application's [`Answer`] to
//!    [`Session::reply`] and sends the reply to the controller.
//!
//! [`Client::cycle`] runs both with a closure for the set-point. Every loop
//! is bounded; nothing allocates.

use core::net::SocketAddr;
use core::time::Duration;

use ergo_udp::{Udp, UdpWait};

use crate::error::Error;
use crate::frame::MAX_DATAGRAM_LEN;
use crate::session::{Answer, Counters, Event, Outcome, Session, Setpoint, Ticket};
use crate::sunrise::Monitoring;

/// Foreign datagrams skipped in one call before [`Received::Foreign`] is
/// returned.
pub const MAX_FOREIGN: usize = 16;
/// Queued datagrams examined in one call.
pub const MAX_DRAIN: usize = 16;

/// What [`Client::receive`] or [`Client::wait`] took.
#[must_use = "a due message must be answered with `reply`"]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Received<'a> {
    /// No datagram was queued (or none arrived before the timeout).
    Nothing,
    /// Only foreign datagrams arrived (at most [`MAX_FOREIGN`]).
    Foreign,
    /// The datagram did not decode (counted; nothing is due).
    Rejected(Error),
    /// The session's event for the newest controller datagram.
    Event(Event<'a>),
}

/// What one [`Client::cycle`] did.
#[must_use]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cycle {
    /// No datagram before the timeout.
    Timeout,
    /// Only foreign datagrams arrived (at most [`MAX_FOREIGN`]).
    Foreign,
    /// The datagram did not decode (counted; nothing sent).
    Rejected(Error),
    /// The session handled a datagram.
    Handled(Outcome),
}

/// Why [`Client::reply`] sent nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplyError<E> {
    /// The session refused the reply or could not encode it.
    Session(Error),
    /// The socket failed to send it.
    Udp(E),
}

impl<E: core::fmt::Debug> core::fmt::Display for ReplyError<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Session(e) => write!(f, "reply refused: {e}"),
            Self::Udp(e) => write!(f, "reply not sent: {e:?}"),
        }
    }
}

impl<E: core::fmt::Debug> core::error::Error for ReplyError<E> {}

/// A session plus its socket, the controller's address and the buffers.
#[derive(Debug)]
pub struct Client<U: Udp> {
    udp: U,
    controller: SocketAddr,
    session: Session,
    rx: [[u8; MAX_DATAGRAM_LEN]; 2],
    tx: [u8; MAX_DATAGRAM_LEN],
}

/// How the first controller datagram of a call arrived.
enum First {
    Nothing,
    Foreign,
    Got(usize),
}

impl<U: Udp> Client<U> {
    /// A client running `session` over `udp`, talking to `controller`
    /// (datagrams from any other address or port are foreign).
    pub fn new(udp: U, controller: SocketAddr, session: Session) -> Self {
        Self {
            udp,
            controller,
            session,
            rx: [[0; MAX_DATAGRAM_LEN]; 2],
            tx: [0; MAX_DATAGRAM_LEN],
        }
    }

    /// The session.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// The counters of the session and of this loop.
    pub fn counters(&self) -> &Counters {
        self.session.counters()
    }

    /// The controller's address.
    pub fn controller(&self) -> SocketAddr {
        self.controller
    }

    /// The socket.
    pub fn udp(&self) -> &U {
        &self.udp
    }

    /// The socket, mutably.
    pub fn udp_mut(&mut self) -> &mut U {
        &mut self.udp
    }

    /// Phase 1 without waiting: the newest controller datagram already
    /// queued, handed to the session.
    pub fn receive(&mut self) -> Result<Received<'_>, U::Error> {
        let first = self.first(|udp, buf| udp.try_recv(buf))?;
        self.take(first)
    }

    /// Phase 2: answers the message of `ticket` (see [`Session::reply`]) and
    /// sends the reply to the controller.
    pub fn reply(
        &mut self,
        ticket: Ticket,
        answer: Answer,
    ) -> Result<Outcome, ReplyError<U::Error>> {
        let outcome = self
            .session
            .reply(ticket, answer, &mut self.tx)
            .map_err(ReplyError::Session)?;
        if let Some(reply) = self.tx.get(..outcome.len).filter(|r| !r.is_empty()) {
            self.udp
                .send_to(reply, self.controller)
                .map_err(ReplyError::Udp)?;
        }
        Ok(outcome)
    }

    /// The first controller datagram into `rx[0]`, through `recv`.
    fn first(
        &mut self,
        mut recv: impl FnMut(&mut U, &mut [u8]) -> Result<Option<(usize, SocketAddr)>, U::Error>,
    ) -> Result<First, U::Error> {
        for _ in 0..MAX_FOREIGN {
            match recv(&mut self.udp, &mut self.rx[0])? {
                None => return Ok(First::Nothing),
                Some((len, from)) if from == self.controller => {
                    return Ok(First::Got(len.min(MAX_DATAGRAM_LEN)));
                }
                Some(_) => self.session.counters_mut().foreign += 1,
            }
        }
        Ok(First::Foreign)
    }

    /// Drains the queue behind the first datagram, keeping the newest, and
    /// hands it to the session.
    fn take(&mut self, first: First) -> Result<Received<'_>, U::Error> {
        let mut len = match first {
            First::Nothing => return Ok(Received::Nothing),
            First::Foreign => return Ok(Received::Foreign),
            First::Got(len) => len,
        };
        let [first, second] = &mut self.rx;
        let (mut current, mut spare) = (first, second);
        for _ in 0..MAX_DRAIN {
            let Some((n, from)) = self.udp.try_recv(spare)? else {
                break;
            };
            let n = n.min(MAX_DATAGRAM_LEN);
            let counters = self.session.counters_mut();
            if from != self.controller {
                counters.foreign += 1;
            } else if spare.get(..n) == current.get(..len) {
                counters.duplicates += 1;
            } else {
                counters.stale += 1;
                core::mem::swap(&mut current, &mut spare);
                len = n;
            }
        }
        let datagram = current.get(..len).unwrap_or_default();
        Ok(match self.session.receive(datagram) {
            Err(e) => Received::Rejected(e),
            Ok(event) => Received::Event(event),
        })
    }
}

impl<U: UdpWait> Client<U> {
    /// Phase 1, waiting up to `timeout` for the first datagram (a timeout is
    /// counted and gives [`Received::Nothing`]).
    pub fn wait(&mut self, timeout: Duration) -> Result<Received<'_>, U::Error> {
        let first = self.first(|udp, buf| udp.recv_timeout(buf, timeout))?;
        if matches!(first, First::Nothing) {
            self.session.counters_mut().timeouts += 1;
        }
        self.take(first)
    }

    /// Both phases: waits up to `timeout` for a message and answers it;
    /// `app` gives the set-point when the session needs one.
    pub fn cycle(
        &mut self,
        timeout: Duration,
        app: &mut impl FnMut(&Monitoring) -> Setpoint,
    ) -> Result<Cycle, U::Error> {
        let (ticket, answer) = match self.wait(timeout)? {
            Received::Nothing => return Ok(Cycle::Timeout),
            Received::Foreign => return Ok(Cycle::Foreign),
            Received::Rejected(e) => return Ok(Cycle::Rejected(e)),
            Received::Event(Event::Silent { reason, state }) => {
                return Ok(Cycle::Handled(Outcome::silent(reason, state)));
            }
            Received::Event(Event::Due(due)) => (due.ticket, due.answer_with(app)),
        };
        match self.reply(ticket, answer) {
            Ok(outcome) => Ok(Cycle::Handled(outcome)),
            Err(ReplyError::Session(e)) => Ok(Cycle::Rejected(e)),
            Err(ReplyError::Udp(e)) => Err(e),
        }
    }
}
