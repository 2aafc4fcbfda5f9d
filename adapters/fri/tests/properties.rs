//! Property tests: `parse(emit(x)) == x` for Sunrise monitoring and command
//! messages (every version) and for the KRC packets, over random values.

use ergo_fri::krc::{self, CmdRepr, MsrRepr};
use ergo_fri::{
    ClientCommandMode, Command, ControlMode, DriveState, Monitoring, OperationMode, OverlayType,
    Quality, SafetyState, SessionState, Version,
};
use proptest::prelude::*;

fn version() -> impl Strategy<Value = Version> {
    prop_oneof![
        Just(Version::V1_14),
        Just(Version::V2_5),
        Just(Version::V2_7)
    ]
}

fn joints() -> impl Strategy<Value = [f64; 7]> {
    prop::array::uniform7(-1e6f64..1e6)
}

fn code() -> impl Strategy<Value = i32> {
    // Known codes and unknown ones (kept as Unknown(raw)).
    prop_oneof![0i32..5, any::<i32>()]
}

prop_compose! {
    fn monitoring()(
        seq in any::<u32>(), refl in any::<u32>(), state in code(), quality in code(), period in 1u32..100,
        mult in 0u32..10, q in joints(), tau in joints(), ipo in prop::option::of(joints()), mode in code(),
        drives in code(), sec in any::<u32>(), nanos in 0u32..1_000_000_000, commanded in prop::option::of(joints()),
    ) -> Monitoring {
        let mut m = Monitoring::new(seq, refl);
        m.set_connection(SessionState::from(state), Quality::from(quality), period, mult)
            .set_robot(DriveState::from(drives), SafetyState::NormalOperation, OperationMode::Automatic, ControlMode::Position)
            .set_joint_state(&q, &tau, &tau, &q)
            .set_timestamp(sec, nanos)
            .set_ipo(ipo.as_ref(), ClientCommandMode::from(mode), OverlayType::Joint);
        if let Some(c) = commanded {
            m.set_commanded_joint_position(&c);
        }
        m
    }
}

prop_compose! {
    fn command()(seq in any::<u32>(), refl in any::<u32>(), q in prop::option::of(joints()),
                 tau in prop::option::of(joints()), w in prop::option::of(prop::array::uniform6(-1e3f64..1e3))) -> Command {
        let mut c = Command::new(seq, refl);
        if let Some(q) = q { c.set_joint_position(&q); }
        if let Some(t) = tau { c.set_joint_torque(&t); }
        if let Some(w) = w { c.set_wrench(&w); }
        c
    }
}

fn f32s<const N: usize>() -> impl Strategy<Value = [f32; N]> {
    prop::array::uniform(-1e4f32..1e4)
}

prop_compose! {
    fn msr()(send in any::<u16>(), refl in any::<u16>(), state in any::<u16>(), quality in any::<u16>(),
             q in f32s::<7>(), cmd in f32s::<7>(), cart in f32s::<12>(), ft in f32s::<6>(), real in f32s::<16>(),
             int in prop::array::uniform16(any::<i32>()), miss in any::<u32>(), jac in prop::array::uniform6(f32s::<7>())) -> MsrRepr {
        MsrRepr {
            header: krc::Header { send_seq: send, refl_seq: refl },
            krl: krc::KrlData { real, int, bools: send ^ refl },
            state: state.into(),
            quality: quality.into(),
            stats: krc::Statistics { miss_counter: miss, ..Default::default() },
            msr_jnt_pos: q,
            cmd_jnt_pos: cmd,
            msr_cart_pos: cart,
            est_ext_tcp_ft: ft,
            jacobian: jac,
            ..MsrRepr::default()
        }
    }
}

proptest! {
    #[test]
    fn monitoring_round_trips(v in version(), m in monitoring()) {
        let mut buf = vec![0u8; m.buffer_len(v)];
        prop_assert_eq!(m.emit(v, &mut buf), Ok(buf.len()));
        prop_assert_eq!(Monitoring::parse(v, &buf), Ok(m));
    }

    #[test]
    fn command_round_trips(v in version(), c in command()) {
        let mut buf = vec![0u8; c.buffer_len(v)];
        prop_assert_eq!(c.emit(v, &mut buf), Ok(buf.len()));
        prop_assert_eq!(Command::parse(v, &buf), Ok(c));
    }

    #[test]
    fn krc_round_trips(m in msr(), flags in any::<u32>(), q in f32s::<7>()) {
        let mut buf = [0u8; krc::MSR_LEN];
        prop_assert_eq!(m.emit(&mut buf), Ok(krc::MSR_LEN));
        prop_assert_eq!(MsrRepr::parse_bytes(&buf), Ok(m));
        let c = CmdRepr { cmd_flags: flags, jnt_pos: q, ..CmdRepr::mirror(&m, m.header.refl_seq) };
        let mut buf = [0u8; krc::CMD_LEN];
        prop_assert_eq!(c.emit(&mut buf), Ok(krc::CMD_LEN));
        prop_assert_eq!(CmdRepr::parse_bytes(&buf), Ok(c));
    }

    /// A truncated 2.7 datagram is always rejected. A bare (variant B)
    /// protobuf cut at a record boundary is a valid shorter message; then
    /// it must be exactly those whole records, nothing misread.
    #[test]
    fn truncation_is_rejected_or_exact(v in version(), m in monitoring(), cut in 1usize..64) {
        let mut buf = vec![0u8; m.buffer_len(v)];
        m.emit(v, &mut buf).expect("emit");
        let n = buf.len().saturating_sub(cut);
        match Monitoring::parse(v, &buf[..n]) {
            Err(_) => {}
            Ok(short) => {
                prop_assert!(!v.is_framed());
                let mut again = vec![0u8; short.buffer_len(v)];
                short.emit(v, &mut again).expect("emit");
                prop_assert_eq!(&again[..], &buf[..n]);
            }
        }
    }
}
