//! The client loop over a scripted in-memory transport: stale datagrams are
//! dropped, byte-equal copies count as duplicates, foreign ones are ignored,
//! and a transport that reports more bytes than the buffer holds does not
//! make the client panic.

use std::collections::VecDeque;

use ergo_fri::{
    Client, ClientCommandMode, CommandMode, Config, Cycle, Datagram, Monitoring, OverlayType,
    Quality, Session, SessionState, Setpoint, SilentReason, Transport, Version,
};

const V: Version = Version::V2_7;

#[derive(Default)]
struct Scripted {
    /// (bytes, from the controller, claimed length override)
    queue: VecDeque<(Vec<u8>, bool, Option<usize>)>,
    sent: Vec<Vec<u8>>,
}

impl Scripted {
    fn take(&mut self, buffer: &mut [u8]) -> Option<Datagram> {
        let (bytes, from_controller, claimed) = self.queue.pop_front()?;
        let n = bytes.len().min(buffer.len());
        buffer[..n].copy_from_slice(&bytes[..n]);
        Some(Datagram {
            len: claimed.unwrap_or(n),
            from_controller,
        })
    }
}

impl Transport for Scripted {
    type Error = ();

    fn recv(&mut self, buffer: &mut [u8]) -> Result<Option<Datagram>, ()> {
        Ok(self.take(buffer))
    }

    fn try_recv(&mut self, buffer: &mut [u8]) -> Result<Option<Datagram>, ()> {
        Ok(self.take(buffer))
    }

    fn send(&mut self, datagram: &[u8]) -> Result<(), ()> {
        self.sent.push(datagram.to_vec());
        Ok(())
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

fn client(queue: Vec<(Vec<u8>, bool, Option<usize>)>) -> Client<Scripted> {
    let session = Session::new(Config::lbr_iiwa_14(V, CommandMode::JointPosition)).expect("config");
    Client::new(
        Scripted {
            queue: queue.into(),
            sent: Vec::new(),
        },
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
        (monitoring(1), true, None),
        (monitoring(2), true, None),
        (monitoring(3), true, None),
    ]);
    let Cycle::Handled(o) = c.cycle(&mut app()).expect("cycle") else {
        panic!("not handled")
    };
    assert!(matches!(o.action, ergo_fri::Action::Command { .. }));
    assert_eq!(c.counters().stale, 2);
    assert_eq!(
        c.session().last_message().map(Monitoring::sequence_counter),
        Some(3)
    );
    assert_eq!(c.transport().sent.len(), 1);
    assert_eq!(c.cycle(&mut app()), Ok(Cycle::Timeout));
}

#[test]
fn byte_equal_copies_are_duplicates_and_foreign_ones_ignored() {
    let m = monitoring(1);
    let mut c = client(vec![
        (m.clone(), false, None),
        (m.clone(), true, None),
        (m.clone(), true, None),
        (m, false, None),
    ]);
    assert!(matches!(c.cycle(&mut app()), Ok(Cycle::Handled(_))));
    let k = c.counters();
    assert_eq!((k.foreign, k.duplicates, k.stale, k.replies), (2, 1, 0, 1));
}

#[test]
fn a_repeat_in_a_later_cycle_gets_no_reply() {
    let mut c = client(vec![(monitoring(1), true, None)]);
    c.cycle(&mut app()).expect("cycle");
    c.transport_mut()
        .queue
        .push_back((monitoring(1), true, None));
    let Cycle::Handled(o) = c.cycle(&mut app()).expect("cycle") else {
        panic!("not handled")
    };
    assert_eq!(o.action, ergo_fri::Action::Silent(SilentReason::Duplicate));
    assert_eq!(c.transport().sent.len(), 1);
}

#[test]
fn only_foreign_datagrams_end_the_cycle() {
    let queue = (0..ergo_fri::client::MAX_FOREIGN + 1)
        .map(|_| (monitoring(1), false, None))
        .collect();
    let mut c = client(queue);
    assert_eq!(c.cycle(&mut app()), Ok(Cycle::Foreign));
    assert_eq!(c.counters().foreign, ergo_fri::client::MAX_FOREIGN as u64);
}

#[test]
fn overlong_length_claims_are_clamped() {
    let mut c = client(vec![(monitoring(1), true, Some(1 << 20))]);
    // 1500 bytes of a shorter datagram plus stale buffer contents: the 2.7
    // frame's length check rejects it, nothing is sent.
    assert!(matches!(c.cycle(&mut app()), Ok(Cycle::Rejected(_))));
    assert!(c.transport().sent.is_empty());
    assert_eq!(c.counters().decode_errors, 1);
}
