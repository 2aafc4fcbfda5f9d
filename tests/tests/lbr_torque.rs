//! The simulated LBR in FRI torque mode (joint impedance with zero stiffness
//! and damping, as kim2019 drove it), against ergo-fri's client in
//! `CommandMode::JointPositionTorque` over real UDP on 127.0.0.1:
//!
//! - a computed-torque joint PD towards a target, built on
//!   `ergo_core::robot::iiwa`, brings the arm there;
//! - with zero torque, an external force at the TCP moves the arm along the
//!   force, and the reported external torque is `Jᵀ w`; the measured torque
//!   is the commanded plus gravity plus the external torque;
//! - torques beyond the limits are clamped by the session, and the
//!   controller never applies more than the limits, nor leaves the joint
//!   range;
//! - position mode still follows the first-order model, the external force
//!   only showing in the reported torques.
//!
//! Periods of 4 ms keep the tests robust on a loaded machine; no timing is
//! asserted.

use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

use ergo_core::robot::iiwa::Iiwa14;
use ergo_fri::udp::StdSocket;
use ergo_fri::{
    Client, ClientCommandMode, CommandMode, Config, Cycle, Joints, Monitoring, Session,
    SessionState, Setpoint, Version,
};
use ergo_hal_sim::lbr::{
    IIWA_STACK_JOINT_DAMPING, LbrSim, Overlay, Report, STANDARD_GRAVITY, SimConfig, Wire,
};
use nalgebra::{SVector, Vector3, Vector6};

const VERSION: Version = Version::V2_7;
const PERIOD_MS: u32 = 4;

/// What the client saw in one monitoring message of COMMANDING_ACTIVE.
#[derive(Debug, Clone, Copy)]
struct Seen {
    q: Joints,
    measured_torque: Joints,
    commanded_torque: Joints,
    external_torque: Joints,
}

/// Runs the simulator for `cycles` cycles with one overlay in `mode` from
/// cycle 20 to `cycles − 10` and an external `wrench` at the TCP, and the
/// client with `app` (given the measured position and the cycle time).
fn run(
    mode: ClientCommandMode,
    cycles: u64,
    wrench: [f64; 6],
    mut app: impl FnMut(&Joints, f64) -> (Joints, Joints),
) -> (Report, Vec<Seen>) {
    let socket = UdpSocket::bind(SocketAddr::from(([127, 0, 0, 1], 0))).expect("client socket");
    let mut config = SimConfig::new(
        Wire::Sunrise(VERSION),
        socket.local_addr().expect("addr"),
        cycles,
    );
    config.send_period_ms = PERIOD_MS;
    config.overlays = vec![Overlay {
        start: 20,
        end: cycles - 10,
        mode,
    }];
    let sim = LbrSim::spawn(config).expect("simulator");
    sim.external_force().set(wrench);
    let client_mode = match mode {
        ClientCommandMode::Torque => CommandMode::JointPositionTorque,
        _ => CommandMode::JointPosition,
    };
    let session = Session::new(Config::lbr_iiwa_14(VERSION, client_mode)).expect("config");
    let mut client = Client::new(StdSocket::from_std(socket), sim.addr(), session);
    let period_s = f64::from(PERIOD_MS) * 1e-3;
    let mut seen = Vec::new();
    let mut on_cycle = |m: &Monitoring| {
        let q = m.measured_joint_position().unwrap_or_default();
        if m.session_state() == Some(SessionState::CommandingActive) {
            seen.push(Seen {
                q,
                measured_torque: m.measured_torque().unwrap_or_default(),
                commanded_torque: m.commanded_torque().unwrap_or_default(),
                external_torque: m.external_torque().unwrap_or_default(),
            });
        }
        let (joint_position, torque) = app(&q, period_s);
        Setpoint {
            joint_position,
            torque,
            wrench: [0.0; 6],
        }
    };
    let mut timeouts = 0;
    for _ in 0..(cycles * 4 + 100) {
        match client
            .cycle(Duration::from_millis(300), &mut on_cycle)
            .expect("transport")
        {
            Cycle::Timeout => timeouts += 1,
            Cycle::Handled(o) if o.state == SessionState::Idle => break,
            _ => timeouts = 0,
        }
        if timeouts >= 3 {
            break;
        }
    }
    (sim.join().expect("simulator run"), seen)
}

fn vector(q: &Joints) -> SVector<f64, 7> {
    SVector::from(*q)
}

fn active(report: &Report) -> impl Iterator<Item = &ergo_hal_sim::lbr::CycleLog> {
    report
        .cycles
        .iter()
        .filter(|c| c.state == SessionState::CommandingActive)
}

#[test]
fn joint_pd_in_torque_mode_reaches_its_target() {
    let robot = Iiwa14::<f64>::new();
    let start = SimConfig::new(
        Wire::Sunrise(VERSION),
        "127.0.0.1:1".parse().expect("addr"),
        1,
    )
    .start;
    let offset = SVector::from([0.2, -0.2, 0.3, 0.3, -0.3, 0.2, 0.4]);
    let target = vector(&start) + offset;
    // Critically damped at ω = 10 rad/s through the model's M(q) and C(q, q̇),
    // plus a stiffness D_f ω that overcomes the viscous friction on the
    // light wrist joints (link 7 has 0.001 kg·m²: friction, not inertia,
    // rules it).
    let (omega, zeta) = (10.0, 1.0);
    let mut previous: Option<SVector<f64, 7>> = None;
    let (report, seen) = run(ClientCommandMode::Torque, 500, [0.0; 6], |q, dt| {
        let q = vector(q);
        let qd = previous.map_or(SVector::zeros(), |p| (q - p) / dt);
        previous = Some(q);
        let m = robot.mass_matrix(&q).expect("M");
        let c = robot.coriolis_torques(&q, &qd).expect("C");
        let acc = (target - q) * (omega * omega) - qd * (2.0 * zeta * omega);
        let friction = (target - q) * (IIWA_STACK_JOINT_DAMPING * omega);
        (q.into(), (m * acc + c + friction).into())
    });
    assert!(seen.len() > 300, "{} active cycles", seen.len());
    let last = active(&report).last().expect("active cycles");
    let error = (vector(&last.measured) - target).amax();
    assert!(
        error < 5e-3,
        "final error {error} rad: {} vs {target}",
        vector(&last.measured)
    );
    // It moved there: the first active cycle was still at the start.
    assert!((vector(&seen[0].q) - vector(&start)).amax() < 1e-2);
}

#[test]
fn external_force_moves_the_arm_and_is_reported() {
    let robot = Iiwa14::<f64>::new();
    let wrench = [0.0, 5.0, 0.0, 0.0, 0.0, 0.0];
    let w = Vector6::from(wrench);
    let (report, seen) = run(ClientCommandMode::Torque, 90, wrench, |q, _| (*q, [0.0; 7]));
    assert!(seen.len() > 30, "{} active cycles", seen.len());
    let tcp = |q: &Joints| {
        robot
            .forward_kinematics(&vector(q))
            .expect("fk")
            .translation
            .vector
    };
    let first = active(&report).next().expect("active");
    let last = active(&report).last().expect("active");
    let moved = tcp(&last.measured) - tcp(&first.measured);
    let force = Vector3::new(wrench[0], wrench[1], wrench[2]);
    assert!(moved.norm() > 1e-3, "moved {moved}");
    assert!(
        moved.dot(&force) > 0.7 * moved.norm() * force.norm(),
        "moved {moved} under {force}"
    );
    let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    for s in &seen {
        let q = vector(&s.q);
        let expected = robot.jacobian(&q).expect("J").transpose() * w;
        let ext = vector(&s.external_torque);
        assert!((ext - expected).amax() < 1e-9, "{ext} vs {expected}");
        let gravity = robot.gravity_torques(&q, &g).expect("g");
        let sensed = vector(&s.commanded_torque) + gravity + ext;
        assert!((vector(&s.measured_torque) - sensed).amax() < 1e-9);
    }
    // The wrench is set just after the spawn: surely in effect by the overlay.
    for c in active(&report) {
        let expected = robot.jacobian(&vector(&c.measured)).expect("J").transpose() * w;
        assert!((vector(&c.external_torque) - expected).amax() < 1e-9);
    }
}

#[test]
fn torques_beyond_the_limits_are_clamped() {
    let robot = Iiwa14::<f64>::new();
    let limits = robot.torque_max;
    let (report, seen) = run(ClientCommandMode::Torque, 60, [0.0; 6], |q, _| {
        let huge = core::array::from_fn(|i| if i % 2 == 0 { 1e4 } else { -1e4 });
        (*q, huge)
    });
    assert!(!seen.is_empty());
    let active_replies: Vec<Joints> = report
        .replies
        .iter()
        .filter(|r| r.state == SessionState::CommandingActive)
        .filter_map(|r| r.torque)
        .collect();
    assert!(!active_replies.is_empty());
    let mut at_limit = 0;
    for t in &active_replies {
        for i in 0..7 {
            assert!(t[i].abs() <= limits[i], "joint {i} sent {}", t[i]);
            at_limit += usize::from(limits[i] - t[i].abs() < 1e-12);
        }
    }
    assert!(at_limit > 0, "the session did not clamp");
    let range = robot.q_max;
    for c in &report.cycles {
        for i in 0..7 {
            assert!(c.torque[i].abs() <= limits[i], "applied {}", c.torque[i]);
            assert!(
                c.measured[i].abs() <= range[i],
                "joint {i} at {}",
                c.measured[i]
            );
        }
    }
}

#[test]
fn position_mode_keeps_the_first_order_model() {
    let wrench = [10.0, 0.0, -5.0, 0.0, 1.0, 0.0];
    let mut k = 0.0f64;
    let (report, seen) = run(ClientCommandMode::JointPosition, 120, wrench, |q, _| {
        k += 1.0;
        let mut target = *q;
        target[3] += 0.002 * (0.1 * k).sin();
        (target, [0.0; 7])
    });
    assert!(seen.len() > 50);
    let config = SimConfig::new(
        Wire::Sunrise(VERSION),
        "127.0.0.1:1".parse().expect("addr"),
        1,
    );
    let dt = f64::from(PERIOD_MS) * 1e-3;
    let alpha = 1.0 - (-dt / config.time_constant_s).exp();
    for pair in report.cycles.windows(2) {
        for i in 0..7 {
            let expected =
                pair[0].measured[i] + (pair[1].commanded[i] - pair[0].measured[i]) * alpha;
            assert!((pair[1].measured[i] - expected).abs() < 1e-12);
        }
    }
    // The force shows up only in the reported external torque.
    let robot = Iiwa14::<f64>::new();
    let w = Vector6::from(wrench);
    for c in active(&report) {
        let expected = robot.jacobian(&vector(&c.measured)).expect("J").transpose() * w;
        assert!(expected.norm() > 1.0);
        assert!((vector(&c.external_torque) - expected).amax() < 1e-9);
    }
}
