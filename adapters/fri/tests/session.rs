//! The client session's state handling and safety rules, message by message.

use ergo_fri::{
    Action, ClientCommandMode, CommandMode, Config, HoldReason, Monitoring, OverlayType, Quality,
    Session, SessionState, Setpoint, SilentReason, Version, session::ConfigError,
};
use ergo_fri::{Command, Joints};

const IPO: Joints = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7];

fn datagram(
    v: Version,
    seq: u32,
    state: SessionState,
    quality: Quality,
    mode: ClientCommandMode,
    multiplier: u32,
) -> Vec<u8> {
    let mut m = Monitoring::new(seq, 0);
    m.set_connection(state, quality, 1, multiplier);
    let commanding = matches!(
        state,
        SessionState::CommandingWait | SessionState::CommandingActive
    );
    m.set_ipo(commanding.then_some(&IPO), mode, OverlayType::Joint);
    m.set_commanded_joint_position(&[0.5; 7]);
    let mut out = vec![0u8; m.buffer_len(v)];
    m.emit(v, &mut out).expect("emit");
    out
}

struct Rig {
    v: Version,
    session: Session,
    out: [u8; 1500],
    target: Joints,
}

impl Rig {
    fn new(v: Version, mode: CommandMode) -> Self {
        let session = Session::new(Config::lbr_iiwa_14(v, mode)).expect("config");
        Self {
            v,
            session,
            out: [0; 1500],
            target: [0.1005, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7],
        }
    }

    fn step(
        &mut self,
        seq: u32,
        state: SessionState,
        quality: Quality,
        mode: ClientCommandMode,
    ) -> (Action, Option<Command>) {
        self.step_n(seq, state, quality, mode, 1)
    }

    fn step_n(
        &mut self,
        seq: u32,
        state: SessionState,
        quality: Quality,
        mode: ClientCommandMode,
        n: u32,
    ) -> (Action, Option<Command>) {
        let dg = datagram(self.v, seq, state, quality, mode, n);
        let target = self.target;
        let mut app = |_: &Monitoring| Setpoint {
            joint_position: target,
            torque: [1.0; 7],
            wrench: [0.0; 6],
        };
        let o = self
            .session
            .handle(&dg, &mut self.out, &mut app)
            .expect("handle");
        assert_eq!(o.state, state);
        let cmd =
            (o.len > 0).then(|| Command::parse(self.v, &self.out[..o.len]).expect("reply parses"));
        (o.action, cmd)
    }
}

use ClientCommandMode as M;
use Quality::{Excellent, Fair, Good};
use SessionState::*;

#[test]
fn monitoring_replies_by_version() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPosition);
    let (a, c) = r.step(10, MonitoringWait, Fair, M::NoCommand);
    assert_eq!(a, Action::Monitor);
    let c = c.expect("reply");
    assert_eq!(
        (c.sequence_counter(), c.reflected_sequence_counter()),
        (0, 10)
    );
    assert!(
        c.msg.commandData().is_none(),
        "2.x monitoring reply is header-only"
    );
    let mut r = Rig::new(Version::V1_14, CommandMode::JointPosition);
    let (_, c) = r.step(10, MonitoringReady, Good, M::NoCommand);
    assert_eq!(
        c.expect("reply").joint_position(),
        Some([0.5; 7]),
        "1.x mirrors commandedJointPosition"
    );
}

#[test]
fn idle_is_silent() {
    let mut r = Rig::new(Version::V2_5, CommandMode::JointPosition);
    assert_eq!(
        r.step(1, Idle, Quality::Poor, M::NoCommand),
        (Action::Silent(SilentReason::Idle), None)
    );
}

#[test]
fn wait_mirrors_ipo_and_fills_torque() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPositionTorque);
    let (a, c) = r.step(1, CommandingWait, Excellent, M::Torque);
    assert_eq!(a, Action::Mirror);
    let c = c.expect("reply");
    assert_eq!(c.joint_position(), Some(IPO));
    assert_eq!(c.joint_torque(), Some([0.0; 7]));
    let mut r = Rig::new(Version::V2_7, CommandMode::Wrench);
    let (_, c) = r.step(1, CommandingWait, Excellent, M::Wrench);
    assert_eq!(c.expect("reply").wrench(), Some([0.0; 6]));
}

#[test]
fn active_commands_and_counts_sequence() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPositionTorque);
    r.step(1, CommandingWait, Excellent, M::Torque);
    let (a, c) = r.step(2, CommandingActive, Excellent, M::Torque);
    assert_eq!(a, Action::Command { clamped: false });
    let c = c.expect("reply");
    assert_eq!(
        (c.sequence_counter(), c.reflected_sequence_counter()),
        (1, 2)
    );
    assert_eq!(c.joint_position(), Some(r.target));
    assert_eq!(c.joint_torque(), Some([1.0; 7]));
    assert_eq!(r.session.counters().commands, 1);
}

#[test]
fn step_and_joint_limits_clamp() {
    let mut r = Rig::new(Version::V2_5, CommandMode::JointPosition);
    r.step(1, CommandingWait, Good, M::JointPosition);
    r.target = [3.0, -3.0, 0.3, 0.4, 0.5, 0.6, 0.7];
    let (a, c) = r.step(2, CommandingActive, Good, M::JointPosition);
    assert_eq!(a, Action::Command { clamped: true });
    let q = c.expect("reply").joint_position().expect("q");
    // 85 °/s × 1 ms from the mirrored 0.1 and 0.2.
    let step = 85.0f64.to_radians() * 1e-3;
    assert!(
        (q[0] - (0.1 + step)).abs() < 1e-12 && (q[1] - (0.2 - step)).abs() < 1e-12,
        "{q:?}"
    );
    // Far beyond the limit, many cycles later: stops at 170°.
    for seq in 3..3000 {
        r.step(seq, CommandingActive, Good, M::JointPosition);
    }
    let q = r.session.last_sent().expect("sent");
    assert!((q[0] - 170f64.to_radians()).abs() < 1e-12, "{q:?}");
    assert!((q[1] + 120f64.to_radians()).abs() < 1e-12, "{q:?}");
    assert_eq!(r.session.counters().clamped, 2998);
}

#[test]
fn missed_cycle_holds_then_resumes() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPosition);
    r.step(1, CommandingWait, Good, M::JointPosition);
    let (_, c) = r.step(2, CommandingActive, Good, M::JointPosition);
    let sent = c.expect("reply").joint_position();
    r.target[0] = 0.101;
    let (a, c) = r.step(5, CommandingActive, Good, M::JointPosition);
    assert_eq!(a, Action::Hold(HoldReason::MissedCycle));
    assert_eq!(
        c.expect("reply").joint_position(),
        sent,
        "a hold repeats the last position sent"
    );
    assert_eq!(r.session.counters().missed, 2);
    let (a, _) = r.step(6, CommandingActive, Good, M::JointPosition);
    assert!(matches!(a, Action::Command { .. }));
}

#[test]
fn duplicates_and_old_messages_get_no_reply() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPosition);
    r.step(7, CommandingWait, Good, M::JointPosition);
    assert_eq!(
        r.step(7, CommandingActive, Good, M::JointPosition),
        (Action::Silent(SilentReason::Duplicate), None)
    );
    assert_eq!(
        r.step(6, CommandingActive, Good, M::JointPosition),
        (Action::Silent(SilentReason::OutOfOrder), None)
    );
    let c = r.session.counters();
    assert_eq!((c.duplicates, c.out_of_order, c.replies), (1, 1, 1));
}

#[test]
fn sequence_counter_wraps() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPosition);
    r.step(u32::MAX, CommandingWait, Good, M::JointPosition);
    let (a, _) = r.step(0, CommandingActive, Good, M::JointPosition);
    assert!(matches!(a, Action::Command { .. }), "{a:?}");
}

#[test]
fn quality_below_good_holds() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPosition);
    r.step(1, CommandingWait, Good, M::JointPosition);
    let (a, c) = r.step(2, CommandingActive, Fair, M::JointPosition);
    assert_eq!(a, Action::Hold(HoldReason::Quality));
    assert_eq!(c.expect("reply").joint_position(), Some(IPO));
    assert_eq!(r.session.counters().hold_quality, 1);
}

#[test]
fn mode_mismatch_and_nan_hold() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPosition);
    r.step(1, CommandingWait, Good, M::Torque);
    assert_eq!(
        r.step(2, CommandingActive, Good, M::Torque).0,
        Action::Hold(HoldReason::ModeMismatch)
    );
    r.target[3] = f64::NAN;
    assert_eq!(
        r.step(3, CommandingActive, Good, M::JointPosition).0,
        Action::Hold(HoldReason::InvalidSetpoint)
    );
    let c = r.session.counters();
    assert_eq!((c.hold_mode, c.hold_invalid, c.commands), (1, 1, 0));
}

#[test]
fn replies_to_every_receive_multiplier_th_message() {
    let mut r = Rig::new(Version::V2_5, CommandMode::JointPosition);
    let replied: Vec<bool> = (1..=7)
        .map(|seq| {
            r.step_n(seq, MonitoringReady, Good, M::NoCommand, 3)
                .1
                .is_some()
        })
        .collect();
    assert_eq!(replied, [true, false, false, true, false, false, true]);
}

#[test]
fn corrupt_datagram_is_counted_and_unanswered() {
    let mut r = Rig::new(Version::V2_7, CommandMode::JointPosition);
    let mut dg = datagram(Version::V2_7, 1, MonitoringWait, Good, M::NoCommand, 1);
    dg[10] ^= 1;
    let mut app = |_: &Monitoring| Setpoint::default();
    assert!(r.session.handle(&dg, &mut r.out, &mut app).is_err());
    assert_eq!(r.session.counters().decode_errors, 1);
    assert!(r.session.last_message().is_none());
    dg[10] ^= 1;
    assert!(r.session.handle(&dg, &mut r.out, &mut app).is_ok());
    assert_eq!(
        r.session.last_message().map(Monitoring::sequence_counter),
        Some(1)
    );
}

#[test]
fn bad_configs_are_named() {
    let mut c = Config::lbr_iiwa_14(Version::V2_7, CommandMode::JointPosition);
    c.max_velocity[2] = -1.0;
    assert_eq!(Session::new(c).map(|_| ()), Err(ConfigError::MaxVelocity));
    let mut c = Config::lbr_iiwa_14(Version::V2_7, CommandMode::JointPosition);
    c.q_min[0] = c.q_max[0];
    assert_eq!(Session::new(c).map(|_| ()), Err(ConfigError::JointLimits));
    c = Config::lbr_iiwa_14(Version::V2_7, CommandMode::JointPosition);
    c.fallback_period_s = f64::NAN;
    assert_eq!(
        Session::new(c).map(|_| ()),
        Err(ConfigError::FallbackPeriod)
    );
}
