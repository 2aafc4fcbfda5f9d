//! `StdSocket` on 127.0.0.1: the contract of the crate docs (non-blocking
//! receive, truncation, the source address) and the waiting receive.

use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

use ergo_udp::{StdSocket, Udp, UdpWait};

/// Long enough for loopback on a loaded machine; only bounds a failing run.
const PATIENCE: Duration = Duration::from_secs(10);

fn pair() -> (StdSocket, UdpSocket) {
    let rx = StdSocket::bind("127.0.0.1:0").expect("bind");
    let tx = UdpSocket::bind("127.0.0.1:0").expect("bind");
    (rx, tx)
}

#[test]
fn receives_with_source_and_truncates() {
    let (mut rx, tx) = pair();
    let to = rx.local_addr().expect("addr");
    assert_eq!(rx.try_recv(&mut [0; 16]).expect("try_recv"), None);
    tx.send_to(&[1, 2, 3, 4, 5, 6], to).expect("send");
    tx.send_to(&[7, 8], to).expect("send");
    let mut buf = [0u8; 4];
    let (n, from) = rx
        .recv_timeout(&mut buf, PATIENCE)
        .expect("recv")
        .expect("a datagram");
    assert_eq!((n, buf), (4, [1, 2, 3, 4]), "truncated to the buffer");
    assert_eq!(from, tx.local_addr().expect("addr"));
    // The tail of the long one is gone; the next datagram comes whole.
    let (n, _) = rx
        .recv_timeout(&mut buf, PATIENCE)
        .expect("recv")
        .expect("a datagram");
    assert_eq!(&buf[..n], [7, 8]);
    assert_eq!(rx.try_recv(&mut buf).expect("try_recv"), None);
}

#[test]
fn waits_and_times_out_without_error() {
    let (mut rx, _tx) = pair();
    let got = rx
        .recv_timeout(&mut [0; 8], Duration::from_millis(5))
        .expect("a timeout is not an error");
    assert_eq!(got, None);
    // A zero timeout is taken as the shortest the OS accepts.
    assert_eq!(
        rx.recv_timeout(&mut [0; 8], Duration::ZERO).expect("recv"),
        None
    );
}

#[test]
fn sends_to_an_address() {
    let (mut a, b) = pair();
    let to: SocketAddr = b.local_addr().expect("addr");
    a.send_to(&[42], to).expect("send");
    b.set_read_timeout(Some(PATIENCE)).expect("timeout");
    let mut buf = [0u8; 4];
    let (n, from) = b.recv_from(&mut buf).expect("recv");
    assert_eq!(
        (&buf[..n], from),
        (&[42][..], a.local_addr().expect("addr"))
    );
}
