//! The simulated LBR in FRI torque mode (joint impedance with zero stiffness
//! and damping, as kim2019 drove it), against ergo-fri's session in
//! `CommandMode::JointPositionTorque`, stepped in virtual time: every
//! monitoring datagram is handled at once by `Session::handle` and the
//! reply reaches the controller [`LATENCY`] later through a `Link`. Each
//! run is exact, so are the cycle counts asserted:
//!
//! - a computed-torque joint PD towards a target, built on
//!   `ergo_core::robot::iiwa`, brings the arm there;
//! - with zero torque, an external force at the TCP moves the arm along the
//!   force, and the reported external torque is `Jᵀ w`; the measured torque
//!   is the commanded plus gravity plus the external torque;
//! - torques beyond the limits are clamped by the session, and the
//!   controller never applies more than the limits, nor leaves the joint
//!   range;
//! - a NaN in the measured position (a value fault) makes the client hold,
//!   never command from it;
//! - position mode still follows the first-order model, the external force
//!   only showing in the reported torques.

use ergo_core::robot::iiwa::Iiwa14;
use ergo_core::time::{Duration, Instant};
use ergo_fri::frame::MAX_DATAGRAM_LEN;
use ergo_fri::{
    ClientCommandMode, CommandMode, Config, Counters, Joints, Monitoring, Session, SessionState,
    Setpoint, Version,
};
use ergo_hal_sim::faults::{Faults, Window};
use ergo_hal_sim::lbr::{
    CycleLog, IIWA_STACK_JOINT_DAMPING, Lbr, LbrConfig, Overlay, Report, STANDARD_GRAVITY,
    SYNC_CYCLES, Wire,
};
use ergo_hal_sim::link::Link;
use nalgebra::{SVector, Vector3, Vector6};

const VERSION: Version = Version::V2_7;
const PERIOD_MS: u32 = 4;
/// From a monitoring message to its reply reaching the controller.
const LATENCY: Duration = Duration::from_micros(300);
/// The overlay starts at this cycle, and ends 10 cycles before the run.
const OVERLAY_START: u64 = 20;
/// The first COMMANDING_ACTIVE cycle: the session mirrors the interpolator
/// for SYNC_CYCLES cycles first.
const FIRST_ACTIVE: u64 = OVERLAY_START + SYNC_CYCLES as u64;

/// What the client saw in one monitoring message of COMMANDING_ACTIVE.
#[derive(Debug, Clone, Copy)]
struct Seen {
    q: Joints,
    measured_torque: Joints,
    commanded_torque: Joints,
    external_torque: Joints,
}

/// The run: `cycles` cycles with one overlay in `mode` from
/// [`OVERLAY_START`] to `cycles − 10`, an external `wrench` at the TCP,
/// `faults` on the monitoring datagrams, and the client with `app` (given
/// the measured position and the cycle time).
struct Run {
    report: Report,
    seen: Vec<Seen>,
    counters: Counters,
}

/// The number of COMMANDING_ACTIVE cycles of a run of `cycles`.
fn active_cycles(cycles: u64) -> usize {
    (cycles - 10 - FIRST_ACTIVE) as usize
}

fn run(
    mode: ClientCommandMode,
    cycles: u64,
    wrench: [f64; 6],
    faults: Faults,
    mut app: impl FnMut(&Joints, f64) -> (Joints, Joints),
) -> Run {
    let mut config = LbrConfig::new(Wire::Sunrise(VERSION), cycles);
    config.send_period_ms = PERIOD_MS;
    config.overlays = vec![Overlay {
        start: OVERLAY_START,
        end: cycles - 10,
        mode,
    }];
    config.faults = faults;
    let mut lbr = Lbr::new(config).expect("settings");
    lbr.set_external_force(wrench);
    let client_mode = match mode {
        ClientCommandMode::Torque => CommandMode::JointPositionTorque,
        _ => CommandMode::JointPosition,
    };
    let mut session = Session::new(Config::lbr_iiwa_14(VERSION, client_mode)).expect("config");
    let period_s = f64::from(PERIOD_MS) * 1e-3;
    let mut seen = Vec::new();
    let mut on_cycle = |m: &Monitoring| {
        let q = m.measured_joint_position().unwrap_or_default();
        seen.push(Seen {
            q,
            measured_torque: m.measured_torque().unwrap_or_default(),
            commanded_torque: m.commanded_torque().unwrap_or_default(),
            external_torque: m.external_torque().unwrap_or_default(),
        });
        let (joint_position, torque) = app(&q, period_s);
        Setpoint {
            joint_position,
            torque,
            wrench: [0.0; 6],
        }
    };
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
            let o = session
                .handle(&d, &mut out, &mut on_cycle)
                .expect("decodes");
            if o.len > 0 {
                replies.send(t + LATENCY, out[..o.len].to_vec());
            }
        }
    }
    Run {
        report: lbr.into_report(),
        seen,
        counters: *session.counters(),
    }
}

fn vector(q: &Joints) -> SVector<f64, 7> {
    SVector::from(*q)
}

fn active(report: &Report) -> impl Iterator<Item = &CycleLog> {
    report
        .cycles
        .iter()
        .filter(|c| c.state == SessionState::CommandingActive)
}

/// The ACTIVE cycles are exactly `FIRST_ACTIVE..cycles − 10`.
fn assert_active_span(report: &Report, cycles: u64) {
    let first = report.cycles[0].sequence;
    let span: Vec<u64> = active(report)
        .map(|c| u64::from(c.sequence - first))
        .collect();
    assert_eq!(span, (FIRST_ACTIVE..cycles - 10).collect::<Vec<_>>());
}

fn start() -> Joints {
    LbrConfig::new(Wire::Sunrise(VERSION), 1).start
}

#[test]
fn joint_pd_in_torque_mode_reaches_its_target() {
    let robot = Iiwa14::<f64>::new();
    let start = start();
    let offset = SVector::from([0.2, -0.2, 0.3, 0.3, -0.3, 0.2, 0.4]);
    let target = vector(&start) + offset;
    // Critically damped at ω = 10 rad/s through the model's M(q) and C(q, q̇),
    // plus a stiffness D_f ω that overcomes the viscous friction on the
    // light wrist joints (link 7 has 0.001 kg·m²: friction, not inertia,
    // rules it).
    let (omega, zeta) = (10.0, 1.0);
    let mut previous: Option<SVector<f64, 7>> = None;
    let r = run(
        ClientCommandMode::Torque,
        500,
        [0.0; 6],
        Faults::default(),
        |q, dt| {
            let q = vector(q);
            let qd = previous.map_or(SVector::zeros(), |p| (q - p) / dt);
            previous = Some(q);
            let m = robot.mass_matrix(&q).expect("M");
            let c = robot.coriolis_torques(&q, &qd).expect("C");
            let acc = (target - q) * (omega * omega) - qd * (2.0 * zeta * omega);
            let friction = (target - q) * (IIWA_STACK_JOINT_DAMPING * omega);
            (q.into(), (m * acc + c + friction).into())
        },
    );
    assert_active_span(&r.report, 500);
    assert_eq!(r.seen.len(), active_cycles(500));
    assert_eq!(r.counters.commands as usize, active_cycles(500));
    let last = active(&r.report).last().expect("active cycles");
    let error = (vector(&last.measured) - target).amax();
    assert!(
        error < 5e-3,
        "final error {error} rad: {} vs {target}",
        vector(&last.measured)
    );
    // It moved there: the first active cycle was still at the start.
    assert!((vector(&r.seen[0].q) - vector(&start)).amax() < 1e-2);
}

#[test]
fn external_force_moves_the_arm_and_is_reported() {
    let robot = Iiwa14::<f64>::new();
    let wrench = [0.0, 5.0, 0.0, 0.0, 0.0, 0.0];
    let w = Vector6::from(wrench);
    let r = run(
        ClientCommandMode::Torque,
        90,
        wrench,
        Faults::default(),
        |q, _| (*q, [0.0; 7]),
    );
    assert_active_span(&r.report, 90);
    assert_eq!(r.seen.len(), active_cycles(90));
    let tcp = |q: &Joints| {
        robot
            .forward_kinematics(&vector(q))
            .expect("fk")
            .translation
            .vector
    };
    let first = active(&r.report).next().expect("active");
    let last = active(&r.report).last().expect("active");
    let moved = tcp(&last.measured) - tcp(&first.measured);
    let force = Vector3::new(wrench[0], wrench[1], wrench[2]);
    assert!(moved.norm() > 1e-3, "moved {moved}");
    assert!(
        moved.dot(&force) > 0.7 * moved.norm() * force.norm(),
        "moved {moved} under {force}"
    );
    let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    for s in &r.seen {
        let q = vector(&s.q);
        let expected = robot.jacobian(&q).expect("J").transpose() * w;
        let ext = vector(&s.external_torque);
        assert!((ext - expected).amax() < 1e-9, "{ext} vs {expected}");
        let gravity = robot.gravity_torques(&q, &g).expect("g");
        let sensed = vector(&s.commanded_torque) + gravity + ext;
        assert!((vector(&s.measured_torque) - sensed).amax() < 1e-9);
    }
    // The wrench acts from the first cycle on.
    for c in &r.report.cycles {
        let expected = robot.jacobian(&vector(&c.measured)).expect("J").transpose() * w;
        assert!((vector(&c.external_torque) - expected).amax() < 1e-9);
    }
}

#[test]
fn torques_beyond_the_limits_are_clamped() {
    let robot = Iiwa14::<f64>::new();
    let limits = robot.torque_max;
    let huge: Joints = core::array::from_fn(|i| if i % 2 == 0 { 1e4 } else { -1e4 });
    let clamped: Joints = core::array::from_fn(|i| huge[i].signum() * limits[i]);
    let r = run(
        ClientCommandMode::Torque,
        60,
        [0.0; 6],
        Faults::default(),
        |q, _| (*q, huge),
    );
    assert_active_span(&r.report, 60);
    // The session cut every set-point to the limits, on every joint.
    let active_replies: Vec<Joints> = r
        .report
        .replies
        .iter()
        .filter(|r| r.state == SessionState::CommandingActive)
        .filter_map(|r| r.torque)
        .collect();
    assert_eq!(active_replies.len(), active_cycles(60));
    let bits = |t: &Joints| t.map(f64::to_bits);
    assert!(active_replies.iter().all(|t| bits(t) == bits(&clamped)));
    assert_eq!(r.counters.clamped as usize, active_cycles(60));
    // The controller applies them from the cycle after the first ACTIVE
    // reply: zero in the first ACTIVE cycle, the limits from the next on.
    let applied: Vec<Joints> = active(&r.report).map(|c| c.torque).collect();
    assert_eq!(bits(&applied[0]), bits(&[0.0; 7]));
    assert!(applied[1..].iter().all(|t| bits(t) == bits(&clamped)));
    let range = robot.q_max;
    for c in &r.report.cycles {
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
fn a_nan_in_the_measured_position_is_held_never_commanded() {
    // Value faults on the monitoring messages of cycles 40-69: a joint
    // position replaced by NaN in about half of them. The application
    // commands the position it measures.
    let period = Duration::from_millis(u64::from(PERIOD_MS));
    let at = |k: u64| Instant::ZERO + Duration::from_micros(period.total_micros() * k);
    let faults = Faults {
        nan: 0.5,
        window: Some(Window::new(at(40), at(70))),
        seed: 21,
        ..Faults::default()
    };
    let r = run(ClientCommandMode::Torque, 100, [0.0; 6], faults, |q, _| {
        (*q, [0.0; 7])
    });
    let nan = r.report.faults.nan;
    assert!(nan > 5, "{nan} NaN values");
    let with_nan = r
        .seen
        .iter()
        .filter(|s| s.q.iter().any(|x| x.is_nan()))
        .count();
    assert_eq!(
        with_nan as u64, nan,
        "every NaN reached the client in ACTIVE"
    );
    assert_eq!(r.counters.hold_invalid, nan);
    assert_eq!(
        r.counters.commands as usize,
        active_cycles(100) - nan as usize
    );
    // No reply carried a NaN, and the arm itself never had one.
    assert!(r.report.replies.iter().all(|r| {
        r.position.is_none_or(|q| q.iter().all(|x| x.is_finite()))
            && r.torque.is_none_or(|t| t.iter().all(|x| x.is_finite()))
    }));
    assert!(
        r.report
            .cycles
            .iter()
            .all(|c| c.measured.iter().all(|x| x.is_finite()))
    );
}

#[test]
fn position_mode_keeps_the_first_order_model() {
    let wrench = [10.0, 0.0, -5.0, 0.0, 1.0, 0.0];
    let mut k = 0.0f64;
    let r = run(
        ClientCommandMode::JointPosition,
        120,
        wrench,
        Faults::default(),
        |q, _| {
            k += 1.0;
            let mut target = *q;
            target[3] += 0.002 * (0.1 * k).sin();
            (target, [0.0; 7])
        },
    );
    assert_active_span(&r.report, 120);
    assert_eq!(r.seen.len(), active_cycles(120));
    let config = LbrConfig::new(Wire::Sunrise(VERSION), 1);
    let dt = f64::from(PERIOD_MS) * 1e-3;
    let alpha = 1.0 - (-dt / config.time_constant_s).exp();
    for pair in r.report.cycles.windows(2) {
        for i in 0..7 {
            let expected =
                pair[0].measured[i] + (pair[1].commanded[i] - pair[0].measured[i]) * alpha;
            assert!((pair[1].measured[i] - expected).abs() < 1e-12);
        }
    }
    // The commanded position moved in ACTIVE: the client's, not the start.
    assert!(active(&r.report).any(|c| (c.commanded[3] - start()[3]).abs() > 1e-4));
    // The force shows up only in the reported external torque.
    let robot = Iiwa14::<f64>::new();
    let w = Vector6::from(wrench);
    for c in active(&r.report) {
        let expected = robot.jacobian(&vector(&c.measured)).expect("J").transpose() * w;
        assert!(expected.norm() > 1.0);
        assert!((vector(&c.external_torque) - expected).amax() < 1e-9);
    }
}
