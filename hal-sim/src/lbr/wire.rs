//! The bytes of the simulated controller: monitoring messages in Sunrise FRI
//! (variants B and C) or KRC FRI, and the client's replies decoded.

use ergo_core::time::Instant;
use ergo_fri::krc::{self, CmdRepr, KrcQuality, KrcState, MsrRepr};
use ergo_fri::{
    ClientCommandMode, Command, ControlMode, DriveState, Joints, Monitoring, OperationMode,
    OverlayType, Quality, SafetyState, SessionState, Version, Wrench,
};

use super::config::Wire;

/// What one monitoring message says.
#[derive(Debug, Clone, Copy)]
pub(super) struct Message {
    /// Its sequence counter.
    pub(super) sequence: u32,
    /// The client sequence counter it reflects (the last reply's).
    pub(super) reflected: u32,
    /// Session state.
    pub(super) state: SessionState,
    /// Connection quality.
    pub(super) quality: Quality,
    /// What the client must command (NO_COMMAND outside COMMANDING_*).
    pub(super) mode: ClientCommandMode,
    /// Send period (ms) and receive multiplier.
    pub(super) period_ms: u32,
    /// Replies are due every this many messages.
    pub(super) receive_multiplier: u32,
    /// Interpolator position.
    pub(super) ipo: Joints,
    /// Measured position.
    pub(super) measured: Joints,
    /// Position commanded to the joints.
    pub(super) commanded: Joints,
    /// Measured torque.
    pub(super) measured_torque: Joints,
    /// Additional torque applied.
    pub(super) torque: Joints,
    /// External torque estimate.
    pub(super) external_torque: Joints,
    /// When the cycle ran: the timestamp (the caller's clock, seconds
    /// since its epoch; the simulator reads no wall clock).
    pub(super) time: Instant,
}

/// A decoded reply.
#[derive(Debug, Clone, Copy)]
pub(super) struct Decoded {
    /// Monitoring counter it reflects.
    pub(super) reflected: u32,
    /// The client's own counter.
    pub(super) client_sequence: u32,
    /// Commanded joint positions, if any.
    pub(super) position: Option<Joints>,
    /// Commanded torques, if any.
    pub(super) torque: Option<Joints>,
    /// Commanded wrench, if any.
    pub(super) wrench: Option<Wrench>,
}

/// The datagram of `m` in `wire`.
pub(super) fn monitoring(wire: Wire, m: &Message) -> Vec<u8> {
    match wire {
        Wire::Sunrise(v) => sunrise(v, m),
        Wire::Krc => krc(m),
    }
}

fn sunrise(v: Version, m: &Message) -> Vec<u8> {
    let commanding = matches!(
        m.state,
        SessionState::CommandingWait | SessionState::CommandingActive
    );
    let control = match m.mode {
        ClientCommandMode::Torque => ControlMode::JointImpedance,
        ClientCommandMode::Wrench => ControlMode::CartesianImpedance,
        _ => ControlMode::Position,
    };
    let overlay = if commanding {
        OverlayType::Joint
    } else {
        OverlayType::NoOverlay
    };
    let us = m.time.total_micros();
    let mut out = Monitoring::new(m.sequence, m.reflected);
    out.set_connection(m.state, m.quality, m.period_ms, m.receive_multiplier)
        .set_robot(
            DriveState::Active,
            SafetyState::NormalOperation,
            OperationMode::Automatic,
            control,
        )
        .set_joint_state(
            &m.measured,
            &m.measured_torque,
            &m.torque,
            &m.external_torque,
        )
        .set_timestamp((us / 1_000_000) as u32, (us % 1_000_000) as u32 * 1000)
        .set_ipo(commanding.then_some(&m.ipo), m.mode, overlay);
    if v.is_1x() {
        out.set_commanded_joint_position(&m.commanded);
    }
    let mut bytes = vec![0u8; out.buffer_len(v)];
    // Every field is set with seven joints, into a buffer of buffer_len.
    let len = out
        .emit(v, &mut bytes)
        .expect("the simulator's monitoring message is valid");
    bytes.truncate(len);
    bytes
}

fn krc(m: &Message) -> Vec<u8> {
    let state = match m.state {
        SessionState::CommandingActive => KrcState::Command,
        SessionState::Idle => KrcState::Off,
        _ => KrcState::Monitor,
    };
    let quality = match m.quality {
        Quality::Excellent => KrcQuality::Perfect,
        Quality::Good => KrcQuality::Ok,
        Quality::Fair => KrcQuality::Bad,
        _ => KrcQuality::Unacceptable,
    };
    let to_f32 = |v: &Joints| v.map(|x| x as f32);
    let msr = MsrRepr {
        header: krc::Header {
            send_seq: m.sequence as u16,
            refl_seq: m.reflected as u16,
        },
        state,
        quality,
        desired_msr_sample_time: m.period_ms as f32 * 1e-3,
        desired_cmd_sample_time: m.period_ms as f32 * 1e-3,
        power: 0x7f,
        msr_jnt_pos: to_f32(&m.measured),
        cmd_jnt_pos: to_f32(&m.commanded),
        msr_jnt_trq: to_f32(&m.measured_torque),
        est_ext_jnt_trq: to_f32(&m.external_torque),
        ..MsrRepr::default()
    };
    let mut bytes = vec![0u8; krc::MSR_LEN];
    // MSR_LEN bytes are all the measurement needs.
    msr.emit(&mut bytes)
        .expect("a KRC measurement fits MSR_LEN bytes");
    bytes
}

/// The reply in `bytes`, `None` if it does not decode.
pub(super) fn reply(wire: Wire, bytes: &[u8]) -> Option<Decoded> {
    match wire {
        Wire::Sunrise(v) => Command::parse(v, bytes).ok().map(|c| Decoded {
            reflected: c.reflected_sequence_counter(),
            client_sequence: c.sequence_counter(),
            position: c.joint_position(),
            torque: c.joint_torque(),
            wrench: c.wrench(),
        }),
        Wire::Krc => CmdRepr::parse_bytes(bytes).ok().map(|c| Decoded {
            reflected: u32::from(c.header.refl_seq),
            client_sequence: u32::from(c.header.send_seq),
            position: (c.cmd_flags & krc::flags::JNTPOS != 0).then(|| c.jnt_pos.map(f64::from)),
            torque: (c.cmd_flags & krc::flags::JNTTRQ != 0).then(|| c.add_jnt_trq.map(f64::from)),
            wrench: None,
        }),
    }
}
