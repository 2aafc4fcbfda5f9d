//! UDP behind one small trait, for ergo's sans-IO device sessions.
//!
//! [`Udp`] is an unconnected datagram socket, shaped after `embedded-nal`'s
//! `UdpFullStack` and `embedded-nal-async`'s `UnconnectedUdp`: a receive
//! that never waits and says "nothing yet" with `Ok(None)` instead of an
//! error, and a send to an address (`core::net::SocketAddr`). The sessions
//! (`ergo-fri`'s `Client`, `ergo-mvn`'s `Receiver`) are written against it,
//! so firmware calls them when its stack signals data, and std programs use
//! `StdSocket` (feature `std`), which also implements [`UdpWait`], a
//! receive that waits up to a timeout.
//!
//! # Contract
//! - [`Udp::try_recv`] takes one datagram that has already arrived, or
//!   returns `Ok(None)` at once if none has. It writes the datagram's first
//!   `buf.len()` bytes into `buf` and returns how many it wrote, never more
//!   than `buf.len()`: a longer datagram is **truncated** and its tail is
//!   lost (POSIX `recvfrom` does the same). A caller that must tell a
//!   truncated datagram from a whole one passes a buffer one byte longer
//!   than the largest datagram it accepts. Callers in ergo also clamp a
//!   length beyond the buffer to the buffer, so a faulty implementation
//!   cannot make them read out of bounds.
//! - The address returned is the datagram's **source** (IP address and UDP
//!   port) as the stack saw it, unchanged: no name resolution, and an
//!   IPv4-mapped IPv6 address is not turned into IPv4. Sessions filter on
//!   it (ergo-fri compares address and port with the controller's, ergo-mvn
//!   the address with the suit's); it is as trustworthy as the network.
//! - [`Udp::send_to`] hands one datagram to the stack for `to`. `Ok` means
//!   the stack took it, not that it arrived (UDP does not say).
//! - Errors are the stack's own (`Self::Error`); "nothing yet" is never an
//!   error.
//!
//! # Example: an `embedded-nal` stack
//! Any `embedded-nal` [`UdpFullStack`] with a bound socket is a [`Udp`] in
//! a few lines (`tests/embedded_nal.rs` runs this over an in-memory stack):
//! ```
//! use core::net::SocketAddr;
//! use embedded_nal::UdpFullStack;
//!
//! /// An `embedded-nal` stack and one of its sockets, bound to a port.
//! struct Nal<S: UdpFullStack> {
//!     stack: S,
//!     socket: S::UdpSocket,
//! }
//!
//! impl<S: UdpFullStack> ergo_udp::Udp for Nal<S> {
//!     type Error = S::Error;
//!
//!     fn try_recv(&mut self, buf: &mut [u8]) -> Result<Option<(usize, SocketAddr)>, S::Error> {
//!         match self.stack.receive(&mut self.socket, buf) {
//!             Ok((len, from)) => Ok(Some((len.min(buf.len()), from))),
//!             Err(nb::Error::WouldBlock) => Ok(None),
//!             Err(nb::Error::Other(e)) => Err(e),
//!         }
//!     }
//!
//!     fn send_to(&mut self, buf: &[u8], to: SocketAddr) -> Result<(), S::Error> {
//!         // A full transmit queue makes this retry until the stack takes it.
//!         nb::block!(self.stack.send_to(&mut self.socket, to, buf))
//!     }
//! }
//! ```
//! [`UdpFullStack`]: https://docs.rs/embedded-nal/0.9/embedded_nal/trait.UdpFullStack.html
//!
//! # Feature flags
//! - *(none, the default)*: `#![no_std]`, no allocator, builds for
//!   `thumbv7em-none-eabihf`.
//! - `std`: `StdSocket`, the trait over `std::net::UdpSocket`.
#![no_std]
#![forbid(unsafe_code)]

#[cfg(feature = "std")]
extern crate std;

use core::net::SocketAddr;
use core::time::Duration;

#[cfg(feature = "std")]
mod socket;
#[cfg(feature = "std")]
pub use socket::StdSocket;

/// An unconnected UDP socket (see the crate's contract).
pub trait Udp {
    /// The stack's error.
    type Error: core::fmt::Debug;

    /// A datagram that has already arrived: the bytes written into `buf`
    /// (at most `buf.len()`; a longer datagram is truncated) and its
    /// source; `Ok(None)` at once if none is queued.
    fn try_recv(&mut self, buf: &mut [u8]) -> Result<Option<(usize, SocketAddr)>, Self::Error>;

    /// Sends one datagram to `to`.
    fn send_to(&mut self, buf: &[u8], to: SocketAddr) -> Result<(), Self::Error>;
}

/// A [`Udp`] socket that can also wait for the next datagram, for programs
/// with a thread to block (firmware calls [`Udp::try_recv`] when its stack
/// signals data instead).
pub trait UdpWait: Udp {
    /// Like [`Udp::try_recv`], but waits up to `timeout` for a datagram;
    /// `Ok(None)` if none arrived in time.
    fn recv_timeout(
        &mut self,
        buf: &mut [u8],
        timeout: Duration,
    ) -> Result<Option<(usize, SocketAddr)>, Self::Error>;
}

impl<U: Udp + ?Sized> Udp for &mut U {
    type Error = U::Error;

    fn try_recv(&mut self, buf: &mut [u8]) -> Result<Option<(usize, SocketAddr)>, U::Error> {
        U::try_recv(self, buf)
    }

    fn send_to(&mut self, buf: &[u8], to: SocketAddr) -> Result<(), U::Error> {
        U::send_to(self, buf, to)
    }
}

impl<U: UdpWait + ?Sized> UdpWait for &mut U {
    fn recv_timeout(
        &mut self,
        buf: &mut [u8],
        timeout: Duration,
    ) -> Result<Option<(usize, SocketAddr)>, U::Error> {
        U::recv_timeout(self, buf, timeout)
    }
}
