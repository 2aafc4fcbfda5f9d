//! Nothing in a client cycle allocates: decode, session (both phases),
//! encode, and the whole `Client::cycle` over the std UDP socket. A counting global
//! allocator, armed only around those calls on this thread, must see none.

use ergo_tests::alloc_count::{Counting, counted};
use std::net::UdpSocket;
use std::time::Duration;

use ergo_fri::krc::{CmdRepr, MsrRepr};
use ergo_fri::udp::StdSocket;
use ergo_fri::{
    Answer, Client, ClientCommandMode, Command, CommandMode, Config, Cycle, Event, Monitoring,
    OverlayType, Quality, Session, SessionState, Setpoint, Version,
};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn active(seq: u32, v: Version) -> Vec<u8> {
    let mut m = Monitoring::new(seq, 0);
    m.set_connection(SessionState::CommandingActive, Quality::Excellent, 1, 1)
        .set_ipo(
            Some(&[0.1; 7]),
            ClientCommandMode::Torque,
            OverlayType::Joint,
        )
        .set_joint_state(&[0.1; 7], &[1.0; 7], &[1.0; 7], &[0.0; 7])
        .set_timestamp(1, 2);
    let mut out = vec![0u8; m.buffer_len(v)];
    m.emit(v, &mut out).expect("emit");
    out
}

#[test]
fn codec_and_session_do_not_allocate() {
    let v = Version::V2_7;
    let datagrams: Vec<Vec<u8>> = (1..=20).map(|s| active(s, v)).collect();
    let mut session =
        Session::new(Config::lbr_iiwa_14(v, CommandMode::JointPositionTorque)).expect("config");
    let mut m = Monitoring::default();
    let mut out = [0u8; 1500];
    let mut app = |m: &Monitoring| Setpoint {
        joint_position: m.ipo_joint_position().unwrap_or_default(),
        ..Setpoint::default()
    };
    let krc_msr = [MsrRepr::default()];
    let mut krc_buf = [0u8; 916];
    let ((), n) = counted(|| {
        for (i, d) in datagrams.iter().enumerate() {
            m.parse_into(v, d).expect("parse");
            let mut c = Command::new(1, 2);
            c.set_joint_position(&[0.0; 7]).set_joint_torque(&[0.0; 7]);
            c.emit(v, &mut out).expect("emit");
            if i % 2 == 0 {
                let _ = session.handle(d, &mut out, &mut app).expect("handle");
            } else if let Event::Due(due) = session.receive(d).expect("receive") {
                let ticket = due.ticket;
                let answer = Answer::Command(app(due.monitoring));
                let _ = session.reply(ticket, answer, &mut out).expect("reply");
            }
        }
        krc_msr[0].emit(&mut krc_buf).expect("emit");
        let msr = MsrRepr::parse_bytes(&krc_buf).expect("parse");
        CmdRepr::mirror(&msr, 1).emit(&mut out).expect("emit");
    });
    assert_eq!(n, 0, "{n} allocations");
    assert_eq!(session.counters().commands, 20);
}

#[test]
fn client_cycle_over_udp_does_not_allocate() {
    let v = Version::V2_7;
    let controller = UdpSocket::bind("127.0.0.1:0").expect("controller");
    let client_socket = UdpSocket::bind("127.0.0.1:0").expect("client");
    let client_addr = client_socket.local_addr().expect("addr");
    let session =
        Session::new(Config::lbr_iiwa_14(v, CommandMode::JointPositionTorque)).expect("config");
    let mut client = Client::new(
        StdSocket::from_std(client_socket),
        controller.local_addr().expect("addr"),
        session,
    );
    let mut app = |m: &Monitoring| Setpoint {
        joint_position: m.ipo_joint_position().unwrap_or_default(),
        ..Setpoint::default()
    };
    let datagrams: Vec<Vec<u8>> = (1..=20).map(|s| active(s, v)).collect();
    let mut reply = [0u8; 1500];
    let mut total = 0;
    for d in &datagrams {
        controller.send_to(d, client_addr).expect("send");
        let (cycle, n) = counted(|| {
            client
                .cycle(Duration::from_secs(5), &mut app)
                .expect("cycle")
        });
        assert!(matches!(cycle, Cycle::Handled(_)), "{cycle:?}");
        total += n;
        controller.recv_from(&mut reply).expect("reply");
    }
    assert_eq!(total, 0, "{total} allocations in 20 cycles");
}
