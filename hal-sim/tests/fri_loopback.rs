//! ergo-fri's client against the simulated LBR controller over real UDP on
//! 127.0.0.1: a whole session with a sine overlay, then the same under
//! faults. Periods of 4-5 ms keep the tests robust on a loaded machine; no
//! timing is asserted.

mod common;

use common::{AMPLITUDE, in_order, run};
use ergo_fri::{ClientCommandMode, CommandMode, SessionState as S, Version};
use ergo_hal_sim::lbr::{Faults, Overlay, Report};

const FULL: [S; 6] = [
    S::MonitoringWait,
    S::MonitoringReady,
    S::CommandingWait,
    S::CommandingActive,
    S::MonitoringReady,
    S::Idle,
];

fn overlay(start: u64, end: u64, mode: ClientCommandMode) -> Vec<Overlay> {
    vec![Overlay { start, end, mode }]
}

/// Positions the client sent in COMMANDING_ACTIVE replies, with the
/// sequence each reflects.
fn active_commands(report: &Report) -> Vec<(u32, ergo_fri::Joints)> {
    report
        .replies
        .iter()
        .filter(|r| r.state == S::CommandingActive)
        .filter_map(|r| Some((r.reflected, r.position?)))
        .collect()
}

/// No fresh set-point from stale data, checked from the controller's side:
/// an ACTIVE reply to a message whose predecessor did not reach the client
/// intact and before it must repeat the client's previous reply (a hold).
/// The previous reply is the one with the client's sequence counter minus
/// one; where the simulator lost that reply, the pair is skipped. No step
/// between consecutive replies exceeds the limit. Returns how many replies
/// after a missed cycle were checked.
fn assert_never_commanded_from_stale(report: &Report, max_step: f64) -> usize {
    let first = report.cycles[0].sequence;
    let delivered = |s: u32| {
        report
            .cycles
            .get(s.wrapping_sub(first) as usize)
            .and_then(|c| c.delivered)
    };
    let sent: std::collections::HashMap<u32, ergo_fri::Joints> = report
        .replies
        .iter()
        .filter_map(|r| Some((r.client_sequence, r.position?)))
        .collect();
    let (mut checked, mut moved) = (0, 0);
    for r in report
        .replies
        .iter()
        .filter(|r| r.state == S::CommandingActive)
    {
        let (Some(q), Some(p)) = (r.position, sent.get(&r.client_sequence.wrapping_sub(1))) else {
            continue;
        };
        for i in 0..7 {
            assert!(
                (q[i] - p[i]).abs() <= max_step + 1e-12,
                "step {} on joint {i} at {}",
                q[i] - p[i],
                r.reflected
            );
        }
        let (this, before) = (
            delivered(r.reflected),
            delivered(r.reflected.wrapping_sub(1)),
        );
        let fresh_data = matches!((before, this), (Some(b), Some(t)) if b < t);
        let changed = q.iter().zip(p).any(|(a, b)| a.to_bits() != b.to_bits());
        assert!(
            fresh_data || !changed,
            "sequence {} commanded although its predecessor was lost, corrupt or late ({before:?}, {this:?})",
            r.reflected
        );
        checked += usize::from(!fresh_data);
        moved += usize::from(changed);
    }
    assert!(moved > 0, "no fresh command at all");
    checked
}

#[test]
fn whole_session_follows_sine_overlay_2_7() {
    let (report, counters) = run(Version::V2_7, CommandMode::JointPosition, |c| {
        c.send_period_ms = 4;
        c.cycles = 700;
        c.overlays = overlay(100, 600, ClientCommandMode::JointPosition);
    });
    let states = report.state_sequence();
    assert!(in_order(&states, &FULL), "{states:?} {counters:?}");
    let commands = active_commands(&report);
    assert!(commands.len() > 300, "{} commands", commands.len());
    // The robot followed the sine on joint 4: the sim commanded and measured
    // excursions near the amplitude, and the first-order lag keeps the
    // tracking error small (A·ω·τ ≈ 6 mrad for τ = 20 ms).
    let start = report.cycles[0].ipo[3];
    let active: Vec<_> = report
        .cycles
        .iter()
        .filter(|c| c.state == S::CommandingActive)
        .collect();
    let peak = active
        .iter()
        .map(|c| (c.commanded[3] - start).abs())
        .fold(0.0, f64::max);
    assert!(
        peak > 0.9 * AMPLITUDE && peak <= AMPLITUDE + 1e-9,
        "peak {peak}"
    );
    let worst = active
        .iter()
        .skip(20)
        .map(|c| (c.commanded[3] - c.measured[3]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.03, "tracking error {worst}");
    // Other joints stayed put.
    assert!(
        active
            .iter()
            .all(|c| (c.commanded[0] - report.cycles[0].ipo[0]).abs() < 1e-12)
    );
    assert_eq!(counters.decode_errors, 0);
    assert_eq!(report.bad_replies, 0);
    // Every reply the controller saw was sent and counted by the client
    // (holds may occur when a loaded machine delays a datagram).
    assert!(counters.replies as usize >= report.replies.len());
    assert!(counters.commands > 300, "{counters:?}");
    assert_never_commanded_from_stale(&report, 85f64.to_radians() * 4e-3);
}

#[test]
fn session_recovers_under_faults() {
    let (report, counters) = run(Version::V2_7, CommandMode::JointPosition, |c| {
        c.send_period_ms = 5;
        c.cycles = 900;
        c.overlays = overlay(100, 850, ClientCommandMode::JointPosition);
        c.faults = Faults {
            loss: 0.10,
            corrupt: 0.02,
            duplicate: 0.03,
            reorder: 0.03,
            jitter_us: 2000,
            reply_loss: 0.02,
            reply_corrupt: 0.02,
            seed: 0x5eed,
            window: None,
        };
    });
    let f = report.faults;
    assert!(
        f.lost > 40 && f.corrupted > 5 && f.duplicated > 5 && f.reordered > 5 && f.delayed > 400,
        "{f:?}"
    );
    let states = report.state_sequence();
    assert!(
        in_order(&states, &[S::MonitoringWait, S::CommandingActive, S::Idle]),
        "{states:?}"
    );
    let checked = assert_never_commanded_from_stale(&report, 85f64.to_radians() * 5e-3);
    assert!(checked > 20, "only {checked} replies after missed cycles");
    // Every event counted on the client side.
    assert!(counters.missed > 40, "{counters:?}");
    assert!(counters.hold_missed > 20, "{counters:?}");
    assert!(
        counters.decode_errors > 0 && counters.decode_errors <= 2 * f.corrupted,
        "{counters:?}"
    );
    assert!(
        counters.duplicates + counters.out_of_order + counters.stale > 0,
        "{counters:?}"
    );
    // Recovery: most ACTIVE replies are fresh commands again.
    let active = report
        .replies
        .iter()
        .filter(|r| r.state == S::CommandingActive)
        .count() as u64;
    assert!(
        counters.commands * 2 > active,
        "{} commands of {active} ACTIVE replies",
        counters.commands
    );
}

#[test]
fn variant_b_sessions_torque_and_wrench() {
    for (version, mode, wire_mode) in [
        (
            Version::V2_5,
            CommandMode::JointPositionTorque,
            ClientCommandMode::Torque,
        ),
        (
            Version::V1_14,
            CommandMode::Wrench,
            ClientCommandMode::Wrench,
        ),
    ] {
        let (report, counters) = run(version, mode, |c| {
            c.send_period_ms = 4;
            c.cycles = 300;
            c.overlays = overlay(60, 250, wire_mode);
        });
        let states = report.state_sequence();
        assert!(in_order(&states, &FULL), "{version:?}: {states:?}");
        let active: Vec<_> = report
            .replies
            .iter()
            .filter(|r| r.state == S::CommandingActive)
            .collect();
        assert!(active.len() > 100, "{version:?}");
        match mode {
            CommandMode::JointPositionTorque => assert!(
                active
                    .iter()
                    .all(|r| r.torque == Some([0.5; 7]) || r.torque == Some([0.0; 7]))
            ),
            _ => assert!(active.iter().all(|r| r.wrench.is_some())),
        }
        assert_eq!(counters.hold_mode, 0, "{version:?}");
    }
}

#[test]
fn foreign_datagrams_are_ignored_and_counted() {
    let (report, counters) = run(Version::V2_7, CommandMode::JointPosition, |c| {
        c.send_period_ms = 4;
        c.cycles = 300;
        c.overlays = overlay(60, 250, ClientCommandMode::JointPosition);
        let client = c.client;
        std::thread::spawn(move || {
            // A well-formed monitoring message in COMMANDING_ACTIVE, from
            // the wrong address: it must never be answered.
            let mut m = ergo_fri::Monitoring::new(1_000_000, 0);
            m.set_connection(S::CommandingActive, ergo_fri::Quality::Excellent, 4, 1)
                .set_ipo(
                    Some(&[0.0; 7]),
                    ClientCommandMode::JointPosition,
                    ergo_fri::OverlayType::Joint,
                );
            let mut dg = vec![0u8; m.buffer_len(Version::V2_7)];
            m.emit(Version::V2_7, &mut dg).expect("emit");
            let intruder = std::net::UdpSocket::bind("127.0.0.1:0").expect("intruder");
            for _ in 0..50 {
                intruder.send_to(&dg, client).expect("send");
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        });
    });
    assert_eq!(counters.foreign, 50, "{counters:?}");
    assert!(report.replies.iter().all(|r| r.reflected < 1_000_000));
    assert!(in_order(&report.state_sequence(), &FULL));
}

#[test]
fn krc_variant_handshake_and_command() {
    use ergo_fri::krc::{self, CmdRepr, KrcState, MsrRepr};
    use ergo_hal_sim::lbr::{LbrSim, SimConfig, Wire};
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").expect("client");
    let mut config = SimConfig::new(Wire::Krc, socket.local_addr().expect("addr"), 400);
    config.send_period_ms = 4;
    config.overlays = overlay(60, 350, ClientCommandMode::JointPosition);
    let start = config.start;
    let sim = LbrSim::spawn(config).expect("sim");
    socket
        .set_read_timeout(Some(std::time::Duration::from_millis(300)))
        .expect("timeout");
    let mut buf = [0u8; 1500];
    let mut out = [0u8; krc::CMD_LEN];
    let (mut send_seq, mut commands) = (0u16, 0u32);
    // friremote.cpp's handshake: answer every measurement, mirror unless in
    // command state; in command state add a small offset on joint 4.
    while let Ok((n, _)) = socket.recv_from(&mut buf) {
        let msr = MsrRepr::parse_bytes(&buf[..n]).expect("measurement parses");
        if msr.state == KrcState::Off {
            break;
        }
        let mut cmd = CmdRepr::mirror(&msr, send_seq);
        if msr.state == KrcState::Command {
            cmd.jnt_pos[3] = start[3] as f32 + 0.05;
            commands += 1;
        }
        send_seq = send_seq.wrapping_add(1);
        cmd.emit(&mut out).expect("emit");
        socket.send_to(&out, sim.addr()).expect("send");
    }
    let report = sim.join().expect("report");
    assert!(commands > 100, "{commands} commands");
    assert!(in_order(
        &report.state_sequence(),
        &[S::MonitoringWait, S::CommandingActive, S::MonitoringReady]
    ));
    let last_active = report
        .cycles
        .iter()
        .rev()
        .find(|c| c.state == S::CommandingActive)
        .expect("active");
    assert!(
        (last_active.measured[3] - (start[3] + 0.05)).abs() < 1e-3,
        "{:?}",
        last_active.measured
    );
    assert_eq!(report.bad_replies, 0);
}

#[test]
fn bad_simulator_settings_are_refused() {
    use ergo_hal_sim::lbr::{LbrSim, SimConfig, Wire};
    let client = "127.0.0.1:9".parse().expect("addr");
    let mut c = SimConfig::new(Wire::Sunrise(Version::V2_7), client, 10);
    c.send_period_ms = 11;
    assert!(LbrSim::spawn(c.clone()).is_err());
    c.send_period_ms = 1;
    c.time_constant_s = -1.0;
    assert!(LbrSim::spawn(c.clone()).is_err());
    c.time_constant_s = 0.02;
    c.receive_multiplier = 0;
    assert!(LbrSim::spawn(c).is_err());
}
