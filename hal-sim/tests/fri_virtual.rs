//! ergo-fri's session against the simulated LBR controller in virtual time:
//! every datagram the controller hands out is handled at once by
//! `Session::handle`, and the reply reaches the controller [`LATENCY`]
//! later through a [`Link`]. No socket, no thread, no sleep: each run is
//! exact, so the assertions are.

mod common;

use common::{AMPLITUDE, in_order, sine};
use ergo_core::time::{Duration, Instant};
use ergo_fri::frame::MAX_DATAGRAM_LEN;
use ergo_fri::{
    ClientCommandMode, CommandMode, Config, Counters, Session, SessionState as S, Version,
};
use ergo_hal_sim::faults::{Faults, Window};
use ergo_hal_sim::lbr::{ConfigError, Lbr, LbrConfig, Overlay, Report, SYNC_CYCLES, Wire};
use ergo_hal_sim::link::Link;

/// From a monitoring message to its reply reaching the controller.
const LATENCY: Duration = Duration::from_micros(300);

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

/// Runs the controller configured by `configure` against a session in
/// `mode` with the sine application until the controller has finished.
fn run(
    version: Version,
    mode: CommandMode,
    configure: impl FnOnce(&mut LbrConfig),
) -> (Report, Counters) {
    let mut config = LbrConfig::new(Wire::Sunrise(version), 0);
    configure(&mut config);
    let mut app = sine(f64::from(config.send_period_ms) * 1e-3);
    let mut lbr = Lbr::new(config).expect("settings");
    let mut session = Session::new(Config::lbr_iiwa_14(version, mode)).expect("config");
    let mut replies: Link = Link::new(Faults::default());
    let mut out = [0u8; MAX_DATAGRAM_LEN];
    while let Some(t) = [lbr.next_due(), replies.next_due()]
        .into_iter()
        .flatten()
        .min()
    {
        while let Some(r) = replies.recv(t) {
            lbr.receive(t, &r);
        }
        while let Some(d) = lbr.poll(t) {
            if let Ok(o) = session.handle(&d, &mut out, &mut app)
                && o.len > 0
            {
                replies.send(t + LATENCY, out[..o.len].to_vec());
            }
        }
    }
    (lbr.into_report(), *session.counters())
}

/// The cycles (indices) at which the session state changes, with the new
/// state.
fn transitions(report: &Report) -> Vec<(usize, S)> {
    let mut out = vec![(0, report.cycles[0].state)];
    for (k, w) in report.cycles.windows(2).enumerate() {
        if w[1].state != w[0].state {
            out.push((k + 1, w[1].state));
        }
    }
    out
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
    // Ten cycles to measure the quality, the overlay requested at cycle
    // 100, SYNC_CYCLES mirrored replies, the overlay's end at 600, IDLE.
    let sync = 100 + SYNC_CYCLES as usize;
    assert_eq!(
        transitions(&report),
        [
            (0, S::MonitoringWait),
            (10, S::MonitoringReady),
            (100, S::CommandingWait),
            (sync, S::CommandingActive),
            (600, S::MonitoringReady),
            (700, S::Idle),
        ]
    );
    assert_eq!(report.state_sequence(), FULL);
    let commands = active_commands(&report);
    assert_eq!(commands.len(), 600 - sync);
    assert_eq!(counters.commands as usize, 600 - sync);
    // Every message but IDLE answered, every reply accepted, 300 µs late.
    assert_eq!(counters.replies, 700);
    assert_eq!(report.replies.len(), 700);
    assert!(report.latencies_us().iter().all(|&l| l == 300));
    assert_eq!((counters.decode_errors, counters.missed), (0, 0));
    assert_eq!(report.bad_replies, 0);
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
    assert!(worst < 0.01, "tracking error {worst}");
    // Other joints stayed put.
    assert!(
        active
            .iter()
            .all(|c| (c.commanded[0] - report.cycles[0].ipo[0]).abs() < 1e-12)
    );
    assert_eq!(
        assert_never_commanded_from_stale(&report, 85f64.to_radians() * 4e-3),
        0
    );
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
            delay: Duration::from_micros(2000),
            seed: 0x5eed,
            ..Faults::default()
        };
        c.reply_faults = Faults {
            loss: 0.02,
            corrupt: 0.02,
            seed: 0x5eee,
            ..Faults::default()
        };
    });
    let f = report.faults;
    assert!(
        f.lost > 60 && f.corrupted > 5 && f.duplicated > 10 && f.reordered > 10 && f.delayed > 700,
        "{f:?}"
    );
    let r = report.reply_faults;
    assert!(r.lost > 5 && r.corrupted > 5, "{r:?}");
    let states = report.state_sequence();
    assert!(
        in_order(&states, &[S::MonitoringWait, S::CommandingActive, S::Idle]),
        "{states:?}"
    );
    let checked = assert_never_commanded_from_stale(&report, 85f64.to_radians() * 5e-3);
    assert!(checked > 40, "only {checked} replies after missed cycles");
    // Every event counted on both sides.
    assert_eq!(counters.received, f.delivered);
    assert!(counters.missed >= f.lost, "{counters:?}");
    assert!(counters.hold_missed > 40, "{counters:?}");
    assert!(
        counters.decode_errors > 0 && counters.decode_errors <= f.corrupted,
        "{counters:?}"
    );
    assert!(
        counters.duplicates > 0 && counters.out_of_order > 0,
        "{counters:?}"
    );
    assert_eq!(
        report.replies.len() as u64 + report.bad_replies,
        r.delivered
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
fn a_stalled_stream_aborts_the_overlay() {
    // Nothing reaches the client for 0.4 s (200 cycles) in COMMANDING_ACTIVE:
    // the answer rate falls below 0.4 and the controller aborts the overlay.
    let (report, counters) = run(Version::V2_7, CommandMode::JointPosition, |c| {
        c.send_period_ms = 2;
        c.cycles = 600;
        c.overlays = overlay(50, 550, ClientCommandMode::JointPosition);
        c.faults.stall = Some(Window::new(
            Instant::from_millis(400),
            Instant::from_millis(800),
        ));
    });
    assert_eq!(report.faults.stalled, 200);
    assert_eq!(report.aborted_overlays, 1);
    // Cycle 200 is the first stalled one; the window of 100 cycles holds
    // fewer than 40 answers once 61 cycles have gone unanswered, and 70
    // again (GOOD) 70 cycles after the stall.
    assert_eq!(
        transitions(&report),
        [
            (0, S::MonitoringWait),
            (10, S::MonitoringReady),
            (50, S::CommandingWait),
            (50 + SYNC_CYCLES as usize, S::CommandingActive),
            (200 + 61, S::MonitoringWait),
            (400 + 70, S::MonitoringReady),
            (600, S::Idle),
        ]
    );
    // The client commanded every ACTIVE message it got: those before the
    // stall; it saw the gap of 200 only in MONITORING_WAIT.
    assert_eq!(counters.commands, 200 - 55);
    assert_eq!(counters.hold_missed, 0);
    assert_eq!(counters.missed, 200);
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
        assert_eq!(report.state_sequence(), FULL, "{version:?}");
        let active: Vec<_> = report
            .replies
            .iter()
            .filter(|r| r.state == S::CommandingActive)
            .collect();
        assert_eq!(active.len(), 250 - 60 - SYNC_CYCLES as usize, "{version:?}");
        match mode {
            CommandMode::JointPositionTorque => {
                assert!(active.iter().all(|r| r.torque == Some([0.5; 7])));
            }
            _ => assert!(
                active
                    .iter()
                    .all(|r| r.wrench == Some([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
            ),
        }
        assert_eq!(counters.hold_mode, 0, "{version:?}");
        assert_eq!(counters.commands as usize, active.len(), "{version:?}");
    }
}

#[test]
fn krc_variant_handshake_and_command() {
    use ergo_fri::krc::{self, CmdRepr, KrcState, MsrRepr};
    let mut config = LbrConfig::new(Wire::Krc, 400);
    config.send_period_ms = 4;
    config.overlays = overlay(60, 350, ClientCommandMode::JointPosition);
    let start = config.start;
    let mut lbr = Lbr::new(config).expect("settings");
    let mut out = [0u8; krc::CMD_LEN];
    let (mut send_seq, mut commands) = (0u16, 0u32);
    // friremote.cpp's handshake: answer every measurement, mirror unless in
    // command state; in command state add a small offset on joint 4.
    while let Some(t) = lbr.next_due() {
        while let Some(d) = lbr.poll(t) {
            let msr = MsrRepr::parse_bytes(&d).expect("measurement parses");
            if msr.state == KrcState::Off {
                continue;
            }
            let mut cmd = CmdRepr::mirror(&msr, send_seq);
            if msr.state == KrcState::Command {
                cmd.jnt_pos[3] = start[3] as f32 + 0.05;
                commands += 1;
            }
            send_seq = send_seq.wrapping_add(1);
            cmd.emit(&mut out).expect("emit");
            lbr.receive(t + LATENCY, &out);
        }
    }
    let report = lbr.into_report();
    assert_eq!(commands as usize, 350 - 60 - SYNC_CYCLES as usize);
    assert_eq!(report.state_sequence(), FULL);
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
    let mut c = LbrConfig::new(Wire::Sunrise(Version::V2_7), 10);
    c.send_period_ms = 11;
    assert_eq!(Lbr::new(c.clone()).err(), Some(ConfigError::SendPeriod));
    c.send_period_ms = 1;
    c.time_constant_s = -1.0;
    assert_eq!(Lbr::new(c.clone()).err(), Some(ConfigError::TimeConstant));
    c.time_constant_s = 0.02;
    c.receive_multiplier = 0;
    assert_eq!(
        Lbr::new(c.clone()).err(),
        Some(ConfigError::ReceiveMultiplier)
    );
    c.receive_multiplier = 1;
    c.substeps = 0;
    assert_eq!(Lbr::new(c.clone()).err(), Some(ConfigError::Substeps));
    c.substeps = 1;
    c.friction = f64::NAN;
    assert_eq!(Lbr::new(c.clone()).err(), Some(ConfigError::Friction));
    c.friction = 0.0;
    c.external_torque_noise = -1.0;
    let e = Lbr::new(c).expect_err("refused");
    assert_eq!(e, ConfigError::ExternalTorqueNoise);
    assert!(e.to_string().contains("external_torque_noise"));
}
