//! [`Udp`] and [`UdpWait`] over `std::net::UdpSocket` (feature `std`).

use std::io::{self, ErrorKind};
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::Duration;

use crate::{Udp, UdpWait};

/// A `std::net::UdpSocket` as a [`Udp`] socket.
///
/// [`try_recv`](Udp::try_recv) switches the socket to non-blocking mode,
/// [`recv_timeout`](UdpWait::recv_timeout) back to blocking with a read
/// timeout; the mode and the timeout are changed only when they differ
/// from the last call's, so a loop of one wait and a few drains costs two
/// mode switches per cycle and no allocation. A datagram longer than the
/// buffer is truncated (the OS discards the tail).
#[derive(Debug)]
pub struct StdSocket {
    socket: UdpSocket,
    nonblocking: bool,
    timeout: Option<Duration>,
}

impl StdSocket {
    /// Binds `addr`.
    pub fn bind(addr: impl ToSocketAddrs) -> io::Result<Self> {
        UdpSocket::bind(addr).map(Self::from_std)
    }

    /// Wraps an already bound socket (so its address can be given to the
    /// peer before the session exists). The socket should be in blocking
    /// mode with no read timeout, as `UdpSocket::bind` leaves it; the first
    /// call sets what it needs either way.
    pub fn from_std(socket: UdpSocket) -> Self {
        Self {
            socket,
            nonblocking: false,
            // Unknown: the first `recv_timeout` sets it.
            timeout: Some(Duration::ZERO),
        }
    }

    /// The bound local address.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The socket, for options this type does not set. Do not change its
    /// blocking mode or read timeout through it: this type remembers them.
    pub fn get_ref(&self) -> &UdpSocket {
        &self.socket
    }

    /// Gives the socket back.
    pub fn into_inner(self) -> UdpSocket {
        self.socket
    }

    fn set_nonblocking(&mut self, on: bool) -> io::Result<()> {
        if self.nonblocking != on {
            self.socket.set_nonblocking(on)?;
            self.nonblocking = on;
        }
        Ok(())
    }

    fn receive(&mut self, buf: &mut [u8]) -> io::Result<Option<(usize, SocketAddr)>> {
        match self.socket.recv_from(buf) {
            Ok((len, from)) => Ok(Some((len.min(buf.len()), from))),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => Ok(None),
            Err(e) => Err(e),
        }
    }
}

impl Udp for StdSocket {
    type Error = io::Error;

    fn try_recv(&mut self, buf: &mut [u8]) -> io::Result<Option<(usize, SocketAddr)>> {
        self.set_nonblocking(true)?;
        self.receive(buf)
    }

    fn send_to(&mut self, buf: &[u8], to: SocketAddr) -> io::Result<()> {
        // A non-blocking send can fail with WouldBlock when the OS buffer is
        // full; that is reported like any other send error.
        self.socket.send_to(buf, to).map(|_| ())
    }
}

impl UdpWait for StdSocket {
    /// Waits up to `timeout` (at least 1 µs: the OS refuses a zero read
    /// timeout).
    fn recv_timeout(
        &mut self,
        buf: &mut [u8],
        timeout: Duration,
    ) -> io::Result<Option<(usize, SocketAddr)>> {
        self.set_nonblocking(false)?;
        let timeout = Some(timeout.max(Duration::from_micros(1)));
        if self.timeout != timeout {
            self.socket.set_read_timeout(timeout)?;
            self.timeout = timeout;
        }
        self.receive(buf)
    }
}
