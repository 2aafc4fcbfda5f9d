//! The client session's state handling and safety rules, message by message,
//! through `handle` and through its two phases (`receive`, then `reply` with
//! the ticket).

use ergo_fri::{
    Action, Answer, ClientCommandMode, CommandMode, Config, Error, Event, HoldReason, Link,
    Monitoring, OverlayType, Quality, Session, SessionState, Setpoint, SilentReason, Version,
    session::ConfigError,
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
    // The receiveMultiplier-th message and every one after it, as KUKA's
    // client counts (issue 18, 6: ergo answered the 1st, 4th, 7th).
    assert_eq!(replied, [false, false, true, false, false, true, false]);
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

/// A set-point far from the interpolator: used only if the session sends it.
fn far() -> Answer {
    Answer::Command(Setpoint {
        joint_position: [1.0; 7],
        ..Setpoint::default()
    })
}

#[test]
fn the_link_says_what_the_session_needs() {
    let v = Version::V2_7;
    let mut s = Session::new(Config::lbr_iiwa_14(v, CommandMode::JointPosition)).expect("config");
    let mut out = [0u8; 1500];
    let cases = [
        (
            MonitoringReady,
            Good,
            1,
            Link::NotCommanding,
            Action::Monitor,
        ),
        (CommandingWait, Good, 2, Link::NotCommanding, Action::Mirror),
        (
            CommandingActive,
            Good,
            3,
            Link::Commanding,
            Action::Command { clamped: true },
        ),
        (
            CommandingActive,
            Fair,
            4,
            Link::Degraded(HoldReason::Quality),
            Action::Hold(HoldReason::Quality),
        ),
        (
            CommandingActive,
            Good,
            6,
            Link::Degraded(HoldReason::MissedCycle),
            Action::Hold(HoldReason::MissedCycle),
        ),
    ];
    for (state, quality, seq, link, action) in cases {
        let dg = datagram(v, seq, state, quality, M::JointPosition, 1);
        let Event::Due(due) = s.receive(&dg).expect("receive") else {
            panic!("{state:?}: a reply is due")
        };
        assert_eq!((due.state, due.link), (state, link), "{state:?}");
        assert_eq!(due.monitoring.sequence_counter(), seq);
        assert_eq!(due.wants_setpoint(), link == Link::Commanding);
        let ticket = due.ticket;
        let before = s.last_sent();
        // The same far set-point every time: only the commanding link uses it.
        let o = s.reply(ticket, far(), &mut out).expect("reply");
        assert_eq!((o.action, o.state), (action, state), "{state:?}");
        let q = Command::parse(v, &out[..o.len])
            .expect("parses")
            .joint_position();
        match action {
            Action::Mirror => assert_eq!(q, Some(IPO)),
            Action::Hold(_) => assert_eq!(q, before, "{state:?}: holds the last position"),
            _ => {}
        }
    }
}

#[test]
fn an_application_hold_repeats_the_last_position_and_is_counted() {
    let v = Version::V2_7;
    let mut s =
        Session::new(Config::lbr_iiwa_14(v, CommandMode::JointPositionTorque)).expect("config");
    let mut out = [0u8; 1500];
    let mut answer = |s: &mut Session, seq, answer| {
        let dg = datagram(v, seq, CommandingActive, Good, M::Torque, 1);
        let Event::Due(due) = s.receive(&dg).expect("receive") else {
            panic!("due")
        };
        let ticket = due.ticket;
        let o = s.reply(ticket, answer, &mut out).expect("reply");
        (o.action, Command::parse(v, &out[..o.len]).expect("parses"))
    };
    let (a, sent) = answer(&mut s, 1, far());
    assert_eq!(a, Action::Command { clamped: true });
    let (a, held) = answer(&mut s, 2, Answer::Hold);
    assert_eq!(a, Action::Hold(HoldReason::Application));
    assert_eq!(held.joint_position(), sent.joint_position());
    assert_eq!(held.joint_torque(), Some([0.0; 7]), "a hold adds no torque");
    let c = s.counters();
    assert_eq!((c.commands, c.hold_app, c.replies), (1, 1, 2));
}

#[test]
fn a_reply_to_anything_but_the_current_message_is_refused() {
    let v = Version::V2_7;
    let mut s = Session::new(Config::lbr_iiwa_14(v, CommandMode::JointPosition)).expect("config");
    let mut out = [0u8; 1500];
    let active = |seq| datagram(v, seq, CommandingActive, Good, M::JointPosition, 1);
    let ticket = |e: Event<'_>| match e {
        Event::Due(due) => due.ticket,
        other => panic!("{other:?}"),
    };

    // Answered twice.
    let first = ticket(s.receive(&active(1)).expect("receive"));
    assert!(s.reply(first, Answer::Hold, &mut out).is_ok());
    assert_eq!(s.reply(first, far(), &mut out), Err(Error::AlreadyAnswered));

    // Superseded by a newer message, answered or not.
    let second = ticket(s.receive(&active(2)).expect("receive"));
    let third = ticket(s.receive(&active(3)).expect("receive"));
    assert_eq!(s.reply(second, far(), &mut out), Err(Error::Superseded));
    assert_eq!(s.reply(first, far(), &mut out), Err(Error::Superseded));

    // Superseded by a duplicate that got no reply, and by a corrupt datagram.
    assert!(matches!(
        s.receive(&active(3)),
        Ok(Event::Silent {
            reason: SilentReason::Duplicate,
            ..
        })
    ));
    assert_eq!(s.reply(third, far(), &mut out), Err(Error::Superseded));
    let fourth = ticket(s.receive(&active(4)).expect("receive"));
    let mut corrupt = active(5);
    corrupt[10] ^= 1;
    assert!(s.receive(&corrupt).is_err());
    assert_eq!(s.reply(fourth, far(), &mut out), Err(Error::Superseded));

    let c = s.counters();
    assert_eq!((c.replies, c.refused), (1, 5));
}

#[test]
fn a_short_buffer_sends_nothing_and_keeps_the_ticket() {
    let v = Version::V2_7;
    let mut s = Session::new(Config::lbr_iiwa_14(v, CommandMode::JointPosition)).expect("config");
    let dg = datagram(v, 1, CommandingActive, Good, M::JointPosition, 1);
    let Event::Due(due) = s.receive(&dg).expect("receive") else {
        panic!("due")
    };
    let ticket = due.ticket;
    let mut short = [0u8; 8];
    assert!(matches!(
        s.reply(ticket, far(), &mut short),
        Err(Error::BufferTooSmall { .. })
    ));
    assert_eq!((s.counters().replies, s.last_sent()), (0, None));
    let mut out = [0u8; 1500];
    let o = s.reply(ticket, far(), &mut out).expect("reply");
    let c = Command::parse(v, &out[..o.len]).expect("parses");
    assert_eq!(
        c.sequence_counter(),
        0,
        "the failed reply used no sequence number"
    );
}
