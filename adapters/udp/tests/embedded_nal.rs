//! An `embedded-nal` stack is a `Udp` socket in a few lines (the adapter of
//! the crate docs), shown over a toy in-memory `UdpFullStack`: datagrams
//! queued for the socket come out with their source, "would block" becomes
//! `Ok(None)`, a short buffer truncates, and sends reach the stack.

use core::net::SocketAddr;
use std::collections::VecDeque;

use embedded_nal::{UdpClientStack, UdpFullStack};
use ergo_udp::Udp;

/// The adapter of the crate docs.
struct Nal<S: UdpFullStack> {
    stack: S,
    socket: S::UdpSocket,
}

impl<S: UdpFullStack> Udp for Nal<S> {
    type Error = S::Error;

    fn try_recv(&mut self, buf: &mut [u8]) -> Result<Option<(usize, SocketAddr)>, S::Error> {
        match self.stack.receive(&mut self.socket, buf) {
            Ok((len, from)) => Ok(Some((len.min(buf.len()), from))),
            Err(nb::Error::WouldBlock) => Ok(None),
            Err(nb::Error::Other(e)) => Err(e),
        }
    }

    fn send_to(&mut self, buf: &[u8], to: SocketAddr) -> Result<(), S::Error> {
        nb::block!(self.stack.send_to(&mut self.socket, to, buf))
    }
}

/// One socket's queues, in memory. Sends block once before they go through,
/// as a stack with a busy transmitter would.
#[derive(Default)]
struct Toy {
    inbox: VecDeque<(Vec<u8>, SocketAddr)>,
    sent: Vec<(Vec<u8>, SocketAddr)>,
    busy: bool,
}

/// A socket of the toy stack: bound to a port or not.
#[derive(Default)]
struct ToySocket {
    port: Option<u16>,
}

#[derive(Debug, PartialEq)]
struct NotBound;

impl UdpClientStack for Toy {
    type UdpSocket = ToySocket;
    type Error = NotBound;

    fn socket(&mut self) -> Result<ToySocket, NotBound> {
        Ok(ToySocket::default())
    }

    fn connect(&mut self, _: &mut ToySocket, _: SocketAddr) -> Result<(), NotBound> {
        Ok(())
    }

    fn send(&mut self, _: &mut ToySocket, _: &[u8]) -> nb::Result<(), NotBound> {
        Err(nb::Error::Other(NotBound))
    }

    fn receive(
        &mut self,
        socket: &mut ToySocket,
        buf: &mut [u8],
    ) -> nb::Result<(usize, SocketAddr), NotBound> {
        socket.port.ok_or(nb::Error::Other(NotBound))?;
        let (bytes, from) = self.inbox.pop_front().ok_or(nb::Error::WouldBlock)?;
        let n = bytes.len().min(buf.len());
        buf[..n].copy_from_slice(&bytes[..n]);
        Ok((n, from))
    }

    fn close(&mut self, _: ToySocket) -> Result<(), NotBound> {
        Ok(())
    }
}

impl UdpFullStack for Toy {
    fn bind(&mut self, socket: &mut ToySocket, port: u16) -> Result<(), NotBound> {
        socket.port = Some(port);
        Ok(())
    }

    fn send_to(
        &mut self,
        socket: &mut ToySocket,
        to: SocketAddr,
        buf: &[u8],
    ) -> nb::Result<(), NotBound> {
        socket.port.ok_or(nb::Error::Other(NotBound))?;
        self.busy = !self.busy;
        if self.busy {
            return Err(nb::Error::WouldBlock);
        }
        self.sent.push((buf.to_vec(), to));
        Ok(())
    }
}

fn addr(s: &str) -> SocketAddr {
    s.parse().expect("address")
}

/// A receive through `&mut`, as a session borrowing the socket does it.
fn borrowed<U: Udp>(mut udp: U, buf: &mut [u8]) -> Result<Option<(usize, SocketAddr)>, U::Error> {
    udp.try_recv(buf)
}

#[test]
fn an_embedded_nal_stack_behind_the_trait() {
    let mut stack = Toy::default();
    let mut socket = stack.socket().expect("socket");
    stack.bind(&mut socket, 30200).expect("bind");
    let controller = addr("192.0.2.1:30200");
    stack.inbox.push_back((vec![1, 2, 3, 4, 5], controller));
    stack.inbox.push_back((vec![6], addr("192.0.2.9:4000")));
    let mut udp = Nal { stack, socket };

    let mut buf = [0u8; 3];
    assert_eq!(udp.try_recv(&mut buf), Ok(Some((3, controller))));
    assert_eq!(buf, [1, 2, 3], "truncated to the buffer");
    assert_eq!(
        borrowed(&mut udp, &mut buf),
        Ok(Some((1, addr("192.0.2.9:4000"))))
    );
    assert_eq!(
        udp.try_recv(&mut buf),
        Ok(None),
        "nothing queued is not an error"
    );

    udp.send_to(&[9, 9], controller).expect("send");
    assert_eq!(udp.stack.sent, [(vec![9, 9], controller)]);
}

#[test]
fn the_stack_errors_come_through() {
    let mut udp = Nal {
        stack: Toy::default(),
        socket: ToySocket::default(),
    };
    assert_eq!(udp.try_recv(&mut [0; 8]), Err(NotBound));
    assert_eq!(udp.send_to(&[1], addr("192.0.2.1:1")), Err(NotBound));
}
