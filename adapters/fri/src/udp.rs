//! [`Transport`] over `std::net::UdpSocket` (feature `std`).
//!
//! The client binds a local port (default [`DEFAULT_PORT`] = 30200, fact
//! sheet §3), sends to the configured controller address, and flags every
//! datagram from another address or port as foreign (the [`Client`] ignores
//! and counts them). `recv` waits up to the configured timeout. No
//! allocation per call: the socket mode is switched only when `recv` and
//! `try_recv` alternate.
//!
//! [`Client`]: crate::client::Client

use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

use crate::client::{Datagram, Transport};

/// Default FRI client port.
pub const DEFAULT_PORT: u16 = 30200;

/// A UDP socket talking to one controller.
#[derive(Debug)]
pub struct UdpTransport {
    socket: UdpSocket,
    controller: SocketAddr,
    nonblocking: bool,
}

impl UdpTransport {
    /// Binds `local`, talks to `controller`, waits at most `timeout` in
    /// [`recv`](Transport::recv) (`None` blocks forever, like KUKA's client).
    pub fn bind(
        local: SocketAddr,
        controller: SocketAddr,
        timeout: Option<Duration>,
    ) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(local)?;
        socket.set_read_timeout(timeout)?;
        Ok(Self {
            socket,
            controller,
            nonblocking: false,
        })
    }

    /// Binds `0.0.0.0:30200` (KUKA's default client port).
    pub fn bind_default(
        controller: SocketAddr,
        timeout: Option<Duration>,
    ) -> std::io::Result<Self> {
        Self::bind(
            SocketAddr::from(([0, 0, 0, 0], DEFAULT_PORT)),
            controller,
            timeout,
        )
    }

    /// Uses an already bound socket (so its address can be given to the
    /// controller before the transport exists).
    pub fn from_socket(
        socket: UdpSocket,
        controller: SocketAddr,
        timeout: Option<Duration>,
    ) -> std::io::Result<Self> {
        socket.set_read_timeout(timeout)?;
        Ok(Self {
            socket,
            controller,
            nonblocking: false,
        })
    }

    /// The bound local address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The controller's address.
    pub fn controller(&self) -> SocketAddr {
        self.controller
    }

    fn set_nonblocking(&mut self, on: bool) -> std::io::Result<()> {
        if self.nonblocking != on {
            self.socket.set_nonblocking(on)?;
            self.nonblocking = on;
        }
        Ok(())
    }

    fn receive(&mut self, buffer: &mut [u8]) -> std::io::Result<Option<Datagram>> {
        match self.socket.recv_from(buffer) {
            Ok((len, from)) => Ok(Some(Datagram {
                len,
                from_controller: from == self.controller,
            })),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => Ok(None),
            Err(e) => Err(e),
        }
    }
}

impl Transport for UdpTransport {
    type Error = std::io::Error;

    fn recv(&mut self, buffer: &mut [u8]) -> std::io::Result<Option<Datagram>> {
        self.set_nonblocking(false)?;
        self.receive(buffer)
    }

    fn try_recv(&mut self, buffer: &mut [u8]) -> std::io::Result<Option<Datagram>> {
        self.set_nonblocking(true)?;
        self.receive(buffer)
    }

    fn send(&mut self, datagram: &[u8]) -> std::io::Result<()> {
        self.socket.send_to(datagram, self.controller).map(|_| ())
    }
}
