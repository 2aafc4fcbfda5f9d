//! Criterion benches of the hot path: decode of a full monitoring message,
//! encode of a command, and a whole client cycle (decode + session +
//! encode), all for FRI 2.7 (variant C, CRC included).
//! `cargo bench -p ergo-fri --bench codec`.

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_fri::{
    ClientCommandMode, Command, CommandMode, Config, ControlMode, DriveState, Monitoring,
    OperationMode, OverlayType, Quality, SafetyState, Session, SessionState, Setpoint, Version,
};
use std::hint::black_box;

const V: Version = Version::V2_7;

/// A monitoring message as the simulator sends it in COMMANDING_ACTIVE:
/// every field the SDK's checklist needs (fact sheet §3).
fn full_monitoring(seq: u32) -> Vec<u8> {
    let q = [0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.05];
    let mut m = Monitoring::new(seq, seq.wrapping_sub(1));
    m.set_connection(SessionState::CommandingActive, Quality::Excellent, 1, 1)
        .set_robot(
            DriveState::Active,
            SafetyState::NormalOperation,
            OperationMode::Automatic,
            ControlMode::Position,
        )
        .set_joint_state(&q, &[1.5; 7], &[1.25; 7], &[0.0625; 7])
        .set_timestamp(1_760_000_000, 123_456_789)
        .set_ipo(
            Some(&q),
            ClientCommandMode::JointPosition,
            OverlayType::Joint,
        );
    let mut out = vec![0u8; m.buffer_len(V)];
    m.emit(V, &mut out).expect("emit");
    out
}

fn benches(c: &mut Criterion) {
    let datagram = full_monitoring(1);
    println!("monitoring datagram: {} bytes", datagram.len());
    let mut m = Monitoring::default();
    c.bench_function("decode monitoring 2.7 (full)", |b| {
        b.iter(|| m.parse_into(V, black_box(&datagram)).expect("parse"))
    });

    // Python's 2.7 golden message: the above plus two I/Os, a measured and
    // an interpolator pose, redundancy, a requested transformation, the
    // external force.
    let rich: &[u8] = include_bytes!("../tests/golden/py_monitoring_2_7_torque_wait.bin");
    c.bench_function("decode monitoring 2.7 (784 B, I/O + poses)", |b| {
        b.iter(|| m.parse_into(V, black_box(rich)).expect("parse"))
    });

    let mut out = [0u8; 1500];
    let q = [0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.05];
    c.bench_function("encode command 2.7 (position + torque)", |b| {
        b.iter(|| {
            let mut cmd = Command::new(black_box(7), black_box(8));
            cmd.set_joint_position(black_box(&q))
                .set_joint_torque(black_box(&[0.5; 7]));
            cmd.emit(V, &mut out).expect("emit")
        })
    });

    // Whole cycle: a fresh message each iteration (consecutive counters), so
    // the session takes the command path, not the duplicate or hold path.
    let datagrams: Vec<Vec<u8>> = (1..=1024).map(full_monitoring).collect();
    let mut session =
        Session::new(Config::lbr_iiwa_14(V, CommandMode::JointPosition)).expect("config");
    let mut app = |m: &Monitoring| {
        let mut q = m.ipo_joint_position().unwrap_or_default();
        q[3] += 1e-4;
        Setpoint {
            joint_position: q,
            ..Setpoint::default()
        }
    };
    let mut i = 0usize;
    c.bench_function("client cycle 2.7 (decode + session + encode)", |b| {
        b.iter(|| {
            if i == datagrams.len() {
                // Start a new session so counters stay consecutive.
                session = Session::new(*session.config()).expect("config");
                i = 0;
            }
            let o = session
                .handle(black_box(&datagrams[i]), &mut out, &mut app)
                .expect("handle");
            i += 1;
            o
        })
    });
    assert!(session.counters().hold_missed == 0 && session.counters().commands > 0);
}

criterion_group!(codec, benches);
criterion_main!(codec);
