//! Property tests: every codec's `parse` never panics on any bytes and
//! `emit` inverts it; every `Repr` survives `emit` → `parse`; and whatever
//! frames arrive, the master only ever sends targets within
//! `0..=closure_max`, and in its safe state only Quick stop.

use embedded_can::Frame;
use ergo_softhand::cia402::control;
use ergo_softhand::fuzzing::record;
use ergo_softhand::message::{Message, round_trip};
use ergo_softhand::wire::pdo::{Feedback, Setpoint};
use ergo_softhand::wire::sdo::{AbortCode, Object, Request, Response, Value};
use ergo_softhand::wire::{emcy, heartbeat, nmt};
use ergo_softhand::{CanFrame, HandConfig, Master, Phase};
use proptest::prelude::*;

fn value() -> impl Strategy<Value = Value> {
    (any::<[u8; 4]>(), 1u8..=4).prop_map(|(b, n)| Value::new(b, n).expect("1..=4"))
}

fn object() -> impl Strategy<Value = Object> {
    (any::<u16>(), any::<u8>()).prop_map(|(i, s)| Object::new(i, s))
}

fn emitted<const N: usize>(f: impl Fn(&mut [u8]) -> ergo_softhand::wire::Result<usize>) -> Vec<u8> {
    let mut buf = [0u8; N];
    let n = f(&mut buf).expect("emit into buffer_len bytes");
    buf[..n].to_vec()
}

/// The fuzz corpus's session seed: what the hand sends from boot to a grasp.
fn session() -> &'static [u8] {
    static SESSION: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    SESSION.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fuzz/corpus/softhand_frames/session"
        );
        std::fs::read(path).expect("session seed")
    })
}

proptest! {
    #[test]
    fn any_frame_decodes_consistently(id in 0u16..0x800, data in prop::collection::vec(any::<u8>(), 0..=8)) {
        let f = CanFrame::standard(id, &data).expect("frame");
        prop_assert!(round_trip(&f).is_ok());
        if let Ok(m) = Message::decode(&f) {
            // Re-encoding keeps the identifier.
            prop_assert_eq!(m.encode().expect("encode").cob_id(), Some(id));
        }
    }

    #[test]
    fn sdo_requests_round_trip(object in object(), value in value(), code in any::<u32>()) {
        for r in [
            Request::Download { object, value },
            Request::Upload { object },
            Request::Abort { object, code: AbortCode::from(code) },
        ] {
            let bytes = emitted::<8>(|b| r.emit(b));
            prop_assert_eq!(Request::parse(&bytes), Ok(r));
        }
    }

    #[test]
    fn sdo_responses_round_trip(object in object(), value in value(), code in any::<u32>()) {
        for r in [
            Response::DownloadAck { object },
            Response::Upload { object, value },
            Response::Abort { object, code: AbortCode::from(code) },
        ] {
            let bytes = emitted::<8>(|b| r.emit(b));
            prop_assert_eq!(Response::parse(&bytes), Ok(r));
        }
    }

    #[test]
    fn small_reprs_round_trip(cs in any::<u8>(), node in 0u8..=127, state in 0u8..0x80, toggle: bool,
                              code in any::<u16>(), register: u8, m: [u8; 5],
                              cw: u16, target: i32, sw: u16, pos: i32, cur: i16) {
        let n = nmt::Repr { command: cs.into(), node };
        prop_assert_eq!(nmt::Repr::parse(&emitted::<2>(|b| n.emit(b))), Ok(n));
        let h = heartbeat::Repr { state: state.into(), toggle };
        prop_assert_eq!(heartbeat::Repr::parse(&emitted::<1>(|b| h.emit(b))), Ok(h));
        let e = emcy::Repr { code: code.into(), register, manufacturer: m };
        prop_assert_eq!(emcy::Repr::parse(&emitted::<8>(|b| e.emit(b))), Ok(e));
        let s = Setpoint { controlword: cw, target };
        prop_assert_eq!(Setpoint::parse(&emitted::<6>(|b| s.emit(b))), Ok(s));
        let f = Feedback { statusword: sw, position: pos, current_permille: cur };
        prop_assert_eq!(Feedback::parse(&emitted::<8>(|b| f.emit(b))), Ok(f));
    }

    #[test]
    fn the_master_never_sends_a_target_out_of_limits(cut in 0usize..17_000, tail in prop::collection::vec(any::<u8>(), 0..2048)) {
        // A prefix of a real session (so the master is often running), then
        // arbitrary frames.
        let mut bytes = session()[..cut.min(session().len())].to_vec();
        bytes.extend_from_slice(&tail);
        let cfg = HandConfig::default();
        let mut master = Master::new(cfg).expect("config");
        let (mut rest, mut now_us) = (&bytes[..], 0);
        while let Some((frame, command, tail)) = record(rest) {
            master.on_frame(&frame, now_us);
            now_us += 1000;
            let stopped = master.status().phase == Phase::Stopped;
            for f in master.cycle(now_us, command) {
                if f.cob_id() != Some(0x205) {
                    continue;
                }
                let sp = Setpoint::parse(f.data()).expect("the master's own RPDO");
                prop_assert!((0..=cfg.closure_max).contains(&sp.target), "{sp:?}");
                if stopped {
                    prop_assert_eq!(sp.controlword, control::QUICK_STOP);
                }
            }
            rest = tail;
        }
    }
}
