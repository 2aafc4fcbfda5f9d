//! The std socket for a [`Client`](crate::client::Client) (feature `std`):
//! `ergo-udp`'s [`StdSocket`], whose [`UdpWait`] receive waits with a
//! timeout, bound to KUKA's client port.
//!
//! The client binds a local port (default [`DEFAULT_PORT`] = 30200, fact
//! sheet §3) and sends to the controller address it is given; every
//! datagram from another address or port is foreign (the client ignores
//! and counts it).
//!
//! [`UdpWait`]: ergo_udp::UdpWait

use std::net::SocketAddr;

pub use ergo_udp::StdSocket;

/// Default FRI client port.
pub const DEFAULT_PORT: u16 = 30200;

/// Binds `0.0.0.0:30200` (KUKA's default client port).
pub fn bind_default() -> std::io::Result<StdSocket> {
    StdSocket::bind(SocketAddr::from(([0, 0, 0, 0], DEFAULT_PORT)))
}
