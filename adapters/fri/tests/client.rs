//! The client loop over a scripted in-memory socket: stale datagrams are
//! dropped, byte-equal copies count as duplicates, foreign ones (another
//! address or port) are ignored, a socket that reports more bytes than the
//! buffer holds does not make the client panic, and the two phases refuse a
//! reply to anything but the current message.

use std::collections::VecDeque;
use std::net::SocketAddr;
use std::time::Duration;

use ergo_fri::{
    Answer, Client, ClientCommandMode, CommandMode, Config, Cycle, Error, Event, Link, Monitoring,
    OverlayType, Quality, Received, ReplyError, Session, SessionState, Setpoint, SilentReason, Udp,
    UdpWait, Version,
};

const V: Version = Version::V2_7;
const TIMEOUT: Duration = Duration::from_millis(1);

fn controller() -> SocketAddr {
    "192.0.2.1:30200".parse().expect("address")
}

/// The controller's address on another port: foreign too.
fn foreign() -> SocketAddr {
    "192.0.2.1:30201".parse().expect("address")
}

#[derive(Default)]
struct Scripted {
    /// (bytes, source, claimed length override)
    queue: VecDeque<(Vec<u8>, SocketAddr, Option<usize>)>,
    sent: Vec<(Vec<u8>, SocketAddr)>,
}

impl Udp for Scripted {
    type Error = ();

    fn try_recv(&mut self, buffer: &mut [u8]) -> Result<Option<(usize, SocketAddr)>, ()> {
        let Some((bytes, from, claimed)) = self.queue.pop_front() else {
            return Ok(None);
        };
        let n = bytes.len().min(buffer.len());
        buffer[..n].copy_from_slice(&bytes[..n]);
        Ok(Some((claimed.unwrap_or(n), from)))
    }

    fn send_to(&mut self, datagram: &[u8], to: SocketAddr) -> Result<(), ()> {
        self.sent.push((datagram.to_vec(), to));
        Ok(())
    }
}

impl UdpWait for Scripted {
    fn recv_timeout(
        &mut self,
        buffer: &mut [u8],
        _: Duration,
    ) -> Result<Option<(usize, SocketAddr)>, ()> {
        self.try_recv(buffer)
    }
}

fn monitoring(seq: u32) -> Vec<u8> {
    let mut m = Monitoring::new(seq, 0);
    m.set_connection(SessionState::CommandingActive, Quality::Good, 1, 1)
        .set_ipo(
            Some(&[0.0; 7]),
            ClientCommandMode::JointPosition,
            OverlayType::Joint,
        );
    let mut out = vec![0u8; m.buffer_len(V)];
    m.emit(V, &mut out).expect("emit");
    out
}

fn client(queue: Vec<(Vec<u8>, SocketAddr, Option<usize>)>) -> Client<Scripted> {
    let session = Session::new(Config::lbr_iiwa_14(V, CommandMode::JointPosition)).expect("config");
    Client::new(
        Scripted {
            queue: queue.into(),
            sent: Vec::new(),
        },
        controller(),
        session,
    )
}

fn app() -> impl FnMut(&Monitoring) -> Setpoint {
    |m: &Monitoring| Setpoint {
        joint_position: m.ipo_joint_position().unwrap_or_default(),
        ..Setpoint::default()
    }
}

#[test]
fn keeps_only_the_newest_queued_datagram() {
    let mut c = client(vec![
        (monitoring(1), controller(), None),
        (monitoring(2), controller(), None),
        (monitoring(3), controller(), None),
    ]);
    let Cycle::Handled(o) = c.cycle(TIMEOUT, &mut app()).expect("cycle") else {
        panic!("not handled")
    };
    assert!(matches!(o.action, ergo_fri::Action::Command { .. }));
    assert_eq!(c.counters().stale, 2);
    assert_eq!(
        c.session().last_message().map(Monitoring::sequence_counter),
        Some(3)
    );
    assert_eq!(c.udp().sent.len(), 1);
    assert_eq!(
        c.udp().sent[0].1,
        controller(),
        "replies go to the controller"
    );
    assert_eq!(c.cycle(TIMEOUT, &mut app()), Ok(Cycle::Timeout));
    assert_eq!(c.counters().timeouts, 1);
}

#[test]
fn byte_equal_copies_are_duplicates_and_foreign_ones_ignored() {
    let m = monitoring(1);
    let mut c = client(vec![
        (m.clone(), foreign(), None),
        (m.clone(), controller(), None),
        (m.clone(), controller(), None),
        (m, foreign(), None),
    ]);
    assert!(matches!(
        c.cycle(TIMEOUT, &mut app()),
        Ok(Cycle::Handled(_))
    ));
    let k = c.counters();
    assert_eq!((k.foreign, k.duplicates, k.stale, k.replies), (2, 1, 0, 1));
}

#[test]
fn a_repeat_in_a_later_cycle_gets_no_reply() {
    let mut c = client(vec![(monitoring(1), controller(), None)]);
    assert!(matches!(
        c.cycle(TIMEOUT, &mut app()),
        Ok(Cycle::Handled(_))
    ));
    c.udp_mut()
        .queue
        .push_back((monitoring(1), controller(), None));
    let Cycle::Handled(o) = c.cycle(TIMEOUT, &mut app()).expect("cycle") else {
        panic!("not handled")
    };
    assert_eq!(o.action, ergo_fri::Action::Silent(SilentReason::Duplicate));
    assert_eq!(c.udp().sent.len(), 1);
}

#[test]
fn only_foreign_datagrams_end_the_cycle() {
    let queue = (0..ergo_fri::client::MAX_FOREIGN + 1)
        .map(|_| (monitoring(1), foreign(), None))
        .collect();
    let mut c = client(queue);
    assert_eq!(c.cycle(TIMEOUT, &mut app()), Ok(Cycle::Foreign));
    assert_eq!(c.counters().foreign, ergo_fri::client::MAX_FOREIGN as u64);
}

#[test]
fn overlong_length_claims_are_clamped() {
    let mut c = client(vec![(monitoring(1), controller(), Some(1 << 20))]);
    // 1500 bytes of a shorter datagram plus stale buffer contents: the 2.7
    // frame's length check rejects it, nothing is sent.
    assert!(matches!(
        c.cycle(TIMEOUT, &mut app()),
        Ok(Cycle::Rejected(_))
    ));
    assert!(c.udp().sent.is_empty());
    assert_eq!(c.counters().decode_errors, 1);
}

#[test]
fn two_phases_answer_the_newest_message_once() {
    let mut c = client(vec![
        (monitoring(1), controller(), None),
        (monitoring(2), controller(), None),
    ]);
    let ticket = match c.receive().expect("receive") {
        Received::Event(Event::Due(due)) => {
            assert_eq!(due.monitoring.sequence_counter(), 2, "the newest");
            assert_eq!(due.link, Link::Commanding);
            due.ticket
        }
        other => panic!("{other:?}"),
    };
    let hold = c.reply(ticket, Answer::Hold).expect("reply");
    assert_eq!(
        hold.action,
        ergo_fri::Action::Hold(ergo_fri::HoldReason::Application)
    );
    assert_eq!(
        c.reply(ticket, Answer::Hold),
        Err(ReplyError::Session(Error::AlreadyAnswered))
    );
    assert_eq!(c.udp().sent.len(), 1, "a refused reply sends nothing");
    assert_eq!(c.receive().expect("receive"), Received::Nothing);
    // The next message supersedes the ticket even before it is answered.
    c.udp_mut()
        .queue
        .push_back((monitoring(3), controller(), None));
    let Received::Event(Event::Due(due)) = c.receive().expect("receive") else {
        panic!("due")
    };
    let newer = due.ticket;
    c.udp_mut()
        .queue
        .push_back((monitoring(3), controller(), None));
    let Received::Event(Event::Silent { reason, .. }) = c.receive().expect("receive") else {
        panic!("silent")
    };
    assert_eq!(reason, SilentReason::Duplicate);
    assert_eq!(
        c.reply(newer, Answer::Hold),
        Err(ReplyError::Session(Error::Superseded))
    );
    let k = c.counters();
    assert_eq!((k.replies, k.hold_app, k.refused, k.timeouts), (1, 1, 2, 0));
}
