//! The real-time smoke run: ergo-fri's UDP client against the simulated LBR
//! controller's real-time wrapper over real UDP on 127.0.0.1, one short
//! session with a sine overlay, with foreign datagrams queued at the
//! client before it starts. Everything else about the session runs in
//! virtual time (`fri_virtual.rs`); here only what holds on any machine
//! load is asserted, and no timing.

mod common;

use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

use common::{in_order, sine};
use ergo_fri::udp::StdSocket;
use ergo_fri::{
    Client, ClientCommandMode, CommandMode, Config, Cycle, Monitoring, OverlayType, Quality,
    Session, SessionState as S, Version,
};
use ergo_hal_sim::lbr::{LbrConfig, LbrSim, Overlay, Wire};

/// Foreign datagrams sent to the client before the run.
const FOREIGN: u64 = 50;

/// A well-formed monitoring message in COMMANDING_ACTIVE: from the wrong
/// address it must never be answered.
fn intruder_message() -> Vec<u8> {
    let mut m = Monitoring::new(1_000_000, 0);
    m.set_connection(S::CommandingActive, Quality::Excellent, 4, 1)
        .set_ipo(
            Some(&[0.0; 7]),
            ClientCommandMode::JointPosition,
            OverlayType::Joint,
        );
    let mut dg = vec![0u8; m.buffer_len(Version::V2_7)];
    m.emit(Version::V2_7, &mut dg).expect("emit");
    dg
}

#[test]
fn a_short_session_over_udp_ignores_foreign_datagrams() {
    let socket = UdpSocket::bind(SocketAddr::from(([127, 0, 0, 1], 0))).expect("client socket");
    let client_addr = socket.local_addr().expect("addr");
    let intruder = UdpSocket::bind("127.0.0.1:0").expect("intruder");
    let dg = intruder_message();
    for _ in 0..FOREIGN {
        intruder.send_to(&dg, client_addr).expect("send");
    }
    let mut config = LbrConfig::new(Wire::Sunrise(Version::V2_7), 250);
    config.send_period_ms = 4;
    config.overlays = vec![Overlay {
        start: 60,
        end: 200,
        mode: ClientCommandMode::JointPosition,
    }];
    let sim = LbrSim::spawn(config, client_addr).expect("simulator");
    // Generous timeout: the machine may be loaded; three in a row mean the
    // simulator has finished.
    let session = Session::new(Config::lbr_iiwa_14(
        Version::V2_7,
        CommandMode::JointPosition,
    ))
    .expect("config");
    let mut client = Client::new(StdSocket::from_std(socket), sim.addr(), session);
    let mut app = sine(4e-3);
    let (mut timeouts, mut seen_idle) = (0, false);
    for _ in 0..2000 {
        match client
            .cycle(Duration::from_millis(300), &mut app)
            .expect("transport")
        {
            Cycle::Timeout => timeouts += 1,
            Cycle::Handled(o) => {
                timeouts = 0;
                seen_idle |= o.state == S::Idle;
            }
            _ => timeouts = 0,
        }
        if timeouts >= 3 || (seen_idle && timeouts >= 1) {
            break;
        }
    }
    let counters = *client.counters();
    let report = sim.join().expect("simulator run");
    assert_eq!(counters.foreign, FOREIGN, "{counters:?}");
    assert!(report.replies.iter().all(|r| r.reflected < 1_000_000));
    assert!(
        in_order(
            &report.state_sequence(),
            &[S::MonitoringWait, S::CommandingActive, S::Idle]
        ),
        "{:?}",
        report.state_sequence()
    );
    assert!(counters.commands > 0, "{counters:?}");
    assert_eq!(counters.decode_errors, 0);
    assert_eq!(report.bad_replies, 0);
    // Every reply the controller saw was sent and counted by the client.
    assert!(counters.replies as usize >= report.replies.len());
}
