//! The std receiver (feature `std`): a UDP socket (`ergo-udp`'s
//! [`StdSocket`]) feeding a [`Session`]. It only moves bytes: it receives
//! datagrams, stamps each with an [`Instant`] (microseconds since the
//! `std::time::Instant` epoch the caller gives) and hands it, with its
//! source address, to the session, which does everything else.
//!
//! [`Receiver::drain`] takes what is queued without waiting, so a program
//! can call it from its own loop with no thread; [`Receiver::poll`] waits up
//! to a timeout for one datagram.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::vec;
use std::vec::Vec;

use ergo_core::Real;
use ergo_core::time::Instant;
use ergo_udp::{StdSocket, Udp, UdpWait};

use crate::body_mapping::BodyMapping;
use crate::session::{Disposition, Session, SessionConfig};

/// Largest datagram the receiver takes (the u16 payload size plus the
/// header); the reassembly buffer has the same size.
pub const MAX_DATAGRAM: usize = 65_535 + crate::HEADER_LEN;

/// Datagrams [`Receiver::drain`] takes in one call at most.
pub const MAX_DRAIN: usize = 256;

/// A UDP socket and the session it feeds.
#[derive(Debug)]
pub struct Receiver<T: Real, M: BodyMapping<T>> {
    socket: StdSocket,
    session: Session<T, M, Vec<u8>>,
    datagram: Vec<u8>,
    epoch: std::time::Instant,
}

impl<T: Real, M: BodyMapping<T>> Receiver<T, M> {
    /// Binds `local` (MVN's default is port
    /// [`DEFAULT_PORT`](crate::DEFAULT_PORT) on every address). Timestamps
    /// count from `epoch`.
    pub fn bind(
        local: SocketAddr,
        config: SessionConfig,
        mapping: M,
        epoch: std::time::Instant,
    ) -> io::Result<Self> {
        Ok(Self::with_socket(
            UdpSocket::bind(local)?,
            config,
            mapping,
            epoch,
        ))
    }

    /// Uses an already bound socket.
    pub fn with_socket(
        socket: UdpSocket,
        config: SessionConfig,
        mapping: M,
        epoch: std::time::Instant,
    ) -> Self {
        Self {
            socket: StdSocket::from_std(socket),
            session: Session::new(config, mapping, vec![0; MAX_DATAGRAM]),
            datagram: vec![0; MAX_DATAGRAM],
            epoch,
        }
    }

    /// The local address of the socket.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The session: the latest body state, its freshness, the counters.
    pub fn session(&self) -> &Session<T, M, Vec<u8>> {
        &self.session
    }

    /// `t` on the session's clock: microseconds since the epoch.
    pub fn instant(&self, t: std::time::Instant) -> Instant {
        let micros = t.saturating_duration_since(self.epoch).as_micros();
        Instant::from_micros(u64::try_from(micros).unwrap_or(u64::MAX))
    }

    /// Now on the session's clock.
    pub fn now(&self) -> Instant {
        self.instant(std::time::Instant::now())
    }

    /// Handles every datagram already queued (at most [`MAX_DRAIN`])
    /// without waiting; returns how many.
    pub fn drain(&mut self) -> io::Result<usize> {
        for n in 0..MAX_DRAIN {
            if self.next(|s, buf| s.try_recv(buf))?.is_none() {
                return Ok(n);
            }
        }
        Ok(MAX_DRAIN)
    }

    /// Waits up to `timeout` for one datagram and handles it; `Ok(None)`
    /// when nothing arrived.
    pub fn poll(&mut self, timeout: core::time::Duration) -> io::Result<Option<Disposition>> {
        self.next(|s, buf| s.recv_timeout(buf, timeout))
    }

    /// Receives one datagram with `recv`, stamps it and hands it over.
    fn next(
        &mut self,
        recv: impl FnOnce(&mut StdSocket, &mut [u8]) -> io::Result<Option<(usize, SocketAddr)>>,
    ) -> io::Result<Option<Disposition>> {
        let Some((len, from)) = recv(&mut self.socket, &mut self.datagram)? else {
            return Ok(None);
        };
        let now = self.now();
        let datagram = self.datagram.get(..len).unwrap_or_default();
        Ok(Some(self.session.handle(datagram, Some(from.ip()), now)))
    }
}
