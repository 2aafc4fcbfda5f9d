//! A UDP endpoint in the caller's time: the datagrams a simulation loop
//! hands it, read through [`ergo_udp::Udp`] like a real socket, so the real
//! client code (ergo-fri's [`Client`](ergo_fri::Client), an MVN session's
//! draining) runs unchanged in virtual time.
//!
//! The loop decides when a datagram arrives ([`Endpoint::deliver`], at the
//! time a [`Link`](crate::link::Link) hands it out) and collects what the
//! client sent ([`Endpoint::sent`]); the endpoint itself knows no time.

use std::collections::VecDeque;
use std::convert::Infallible;
use std::net::SocketAddr;
use std::vec::Vec;

use ergo_udp::Udp;

/// A datagram endpoint with an inbox the caller fills and an outbox it
/// empties.
#[derive(Debug, Default)]
pub struct Endpoint {
    inbox: VecDeque<(Vec<u8>, SocketAddr)>,
    outbox: VecDeque<(Vec<u8>, SocketAddr)>,
}

impl Endpoint {
    /// An endpoint with nothing queued.
    pub fn new() -> Self {
        Self::default()
    }

    /// A datagram from `from` arrives now.
    pub fn deliver(&mut self, datagram: Vec<u8>, from: SocketAddr) {
        self.inbox.push_back((datagram, from));
    }

    /// The next datagram the client sent, with its destination.
    pub fn sent(&mut self) -> Option<(Vec<u8>, SocketAddr)> {
        self.outbox.pop_front()
    }
}

impl Udp for Endpoint {
    type Error = Infallible;

    fn try_recv(&mut self, buf: &mut [u8]) -> Result<Option<(usize, SocketAddr)>, Infallible> {
        Ok(self.inbox.pop_front().map(|(d, from)| {
            let n = d.len().min(buf.len());
            buf[..n].copy_from_slice(&d[..n]);
            (n, from)
        }))
    }

    fn send_to(&mut self, buf: &[u8], to: SocketAddr) -> Result<(), Infallible> {
        self.outbox.push_back((buf.to_vec(), to));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn datagrams_pass_in_order_and_truncate_to_the_buffer() {
        let a = SocketAddr::from(([10, 0, 0, 1], 30200));
        let mut e = Endpoint::new();
        e.deliver(vec![1, 2, 3], a);
        e.deliver(vec![4], a);
        let mut buf = [0u8; 2];
        assert_eq!(e.try_recv(&mut buf), Ok(Some((2, a))));
        assert_eq!(buf, [1, 2]);
        assert_eq!(e.try_recv(&mut buf), Ok(Some((1, a))));
        assert_eq!(e.try_recv(&mut buf), Ok(None));
        e.send_to(&[9, 9], a).expect("infallible");
        assert_eq!(e.sent(), Some((vec![9, 9], a)));
        assert_eq!(e.sent(), None);
    }
}
