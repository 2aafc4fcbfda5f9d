//! The receive-handle-reply loop around a [`Session`], over any datagram
//! transport: firmware implements [`Transport`] for its own UDP stack; the
//! `std` feature provides `udp::UdpTransport`.
//!
//! One [`Client::cycle`] waits for a monitoring datagram (ignoring and
//! counting datagrams from other addresses, at most [`MAX_FOREIGN`] per
//! cycle), then takes every datagram already queued behind it, keeping only
//! the newest (the older ones are stale: counted, never answered; byte-equal
//! copies count as duplicates; at most [`MAX_DRAIN`] per cycle), hands it to
//! the session and sends the reply.
//! Every loop is bounded; nothing allocates.

use crate::frame::MAX_DATAGRAM_LEN;
use crate::session::{Counters, Outcome, Session, Setpoint};
use crate::sunrise::Monitoring;

/// Foreign datagrams skipped in one cycle before [`Cycle::Foreign`] is
/// returned.
pub const MAX_FOREIGN: usize = 16;
/// Queued datagrams examined in one cycle.
pub const MAX_DRAIN: usize = 16;

/// A received datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Datagram {
    /// Bytes written into the buffer.
    pub len: usize,
    /// Whether it came from the configured controller address and port.
    pub from_controller: bool,
}

/// A datagram link to the controller.
pub trait Transport {
    /// The transport's error.
    type Error: core::fmt::Debug;

    /// Waits for a datagram up to the transport's timeout; `None` on
    /// timeout. A datagram longer than `buffer` is truncated to it (a `len`
    /// beyond the buffer is taken as the buffer's length).
    fn recv(&mut self, buffer: &mut [u8]) -> Result<Option<Datagram>, Self::Error>;

    /// Returns a datagram that is already queued, without waiting.
    fn try_recv(&mut self, buffer: &mut [u8]) -> Result<Option<Datagram>, Self::Error>;

    /// Sends one datagram to the controller.
    fn send(&mut self, datagram: &[u8]) -> Result<(), Self::Error>;
}

/// What one cycle did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cycle {
    /// No datagram before the timeout.
    Timeout,
    /// Only foreign datagrams arrived (at most [`MAX_FOREIGN`]).
    Foreign,
    /// The datagram did not decode (counted; nothing sent).
    Rejected(crate::Error),
    /// The session handled a datagram.
    Handled(Outcome),
}

/// A session plus its transport and buffers.
#[derive(Debug)]
pub struct Client<T: Transport> {
    transport: T,
    session: Session,
    rx: [[u8; MAX_DATAGRAM_LEN]; 2],
    tx: [u8; MAX_DATAGRAM_LEN],
}

impl<T: Transport> Client<T> {
    /// A client running `session` over `transport`.
    pub fn new(transport: T, session: Session) -> Self {
        Self {
            transport,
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

    /// The transport.
    pub fn transport(&self) -> &T {
        &self.transport
    }

    /// The transport, mutably.
    pub fn transport_mut(&mut self) -> &mut T {
        &mut self.transport
    }

    /// Runs one cycle; `app` gives the set-point in COMMANDING_ACTIVE.
    pub fn cycle(
        &mut self,
        app: &mut impl FnMut(&Monitoring) -> Setpoint,
    ) -> Result<Cycle, T::Error> {
        let mut len = match self.wait()? {
            Wait::Timeout => return Ok(Cycle::Timeout),
            Wait::Foreign => return Ok(Cycle::Foreign),
            Wait::Got(len) => len,
        };
        let [first, second] = &mut self.rx;
        let (mut current, mut spare) = (first, second);
        for _ in 0..MAX_DRAIN {
            let Some(d) = self.transport.try_recv(spare)? else {
                break;
            };
            let n = d.len.min(MAX_DATAGRAM_LEN);
            if !d.from_controller {
                self.session.counters_mut().foreign += 1;
            } else if spare.get(..n) == current.get(..len) {
                self.session.counters_mut().duplicates += 1;
            } else {
                self.session.counters_mut().stale += 1;
                core::mem::swap(&mut current, &mut spare);
                len = n;
            }
        }
        let datagram = current.get(..len).unwrap_or_default();
        match self.session.handle(datagram, &mut self.tx, app) {
            Err(e) => Ok(Cycle::Rejected(e)),
            Ok(outcome) => {
                if let Some(reply) = self.tx.get(..outcome.len).filter(|r| !r.is_empty()) {
                    self.transport.send(reply)?;
                }
                Ok(Cycle::Handled(outcome))
            }
        }
    }

    /// Waits for a controller datagram into `rx[0]`.
    fn wait(&mut self) -> Result<Wait, T::Error> {
        for _ in 0..MAX_FOREIGN {
            match self.transport.recv(&mut self.rx[0])? {
                None => {
                    self.session.counters_mut().timeouts += 1;
                    return Ok(Wait::Timeout);
                }
                Some(d) if d.from_controller => return Ok(Wait::Got(d.len.min(MAX_DATAGRAM_LEN))),
                Some(_) => self.session.counters_mut().foreign += 1,
            }
        }
        Ok(Wait::Foreign)
    }
}

enum Wait {
    Timeout,
    Foreign,
    Got(usize),
}
