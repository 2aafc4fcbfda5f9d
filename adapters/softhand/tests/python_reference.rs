//! The codecs against python-canopen (an independent CANopen stack): the
//! frames its SDO client and server, NMT, SYNC, EMCY and heartbeat
//! producers and PDO packing put on the wire (`tests/data/canopen_frames.json`,
//! made by `refgen/canopen_frames.py`). Each frame must decode to the
//! message the Rust side builds independently, and that message must encode
//! to python-canopen's bytes exactly.

use ergo_softhand::CanFrame;
use ergo_softhand::message::Message;
use ergo_softhand::wire::emcy::{self, Code};
use ergo_softhand::wire::heartbeat::{self, State};
use ergo_softhand::wire::pdo::{Feedback, Setpoint};
use ergo_softhand::wire::sdo::{AbortCode, Object, Request, Response, Value};
use ergo_softhand::wire::{nmt, sync};

const NODE: u8 = 5;

fn frames() -> Vec<(String, u16, Vec<u8>)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/canopen_frames.json"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("data")).expect("json");
    json["frames"]
        .as_array()
        .expect("frames")
        .iter()
        .map(|f| {
            let hex = f["data"].as_str().expect("data");
            let data = (0..hex.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).expect("hex"))
                .collect();
            let id = u16::try_from(f["id"].as_u64().expect("id")).expect("11-bit");
            (f["what"].as_str().expect("what").to_owned(), id, data)
        })
        .collect()
}

fn write(index: u16, sub: u8, value: Value) -> [Message; 2] {
    let object = Object::new(index, sub);
    [
        Message::SdoRequest(NODE, Request::Download { object, value }),
        Message::SdoResponse(NODE, Response::DownloadAck { object }),
    ]
}

fn read(index: u16, sub: u8, value: Value) -> [Message; 2] {
    let object = Object::new(index, sub);
    [
        Message::SdoRequest(NODE, Request::Upload { object }),
        Message::SdoResponse(NODE, Response::Upload { object, value }),
    ]
}

fn abort(request: Request, code: AbortCode) -> [Message; 2] {
    let object = request.object();
    [
        Message::SdoRequest(NODE, request),
        Message::SdoResponse(NODE, Response::Abort { object, code }),
    ]
}

/// The messages the Rust side expects for each scenario, in wire order.
fn expected(what: &str) -> Vec<Message> {
    let hb = |s| Message::Heartbeat(NODE, heartbeat::Repr::heartbeat(s));
    let nmt = |c| {
        vec![Message::Nmt(nmt::Repr {
            command: c,
            node: NODE,
        })]
    };
    match what {
        "sdo write i8 0x6060 = 8" => write(0x6060, 0, Value::u8(8)).to_vec(),
        "sdo write u16 0x6073 = 750" => write(0x6073, 0, Value::u16(750)).to_vec(),
        "sdo write i32 0x607A = -1234" => write(0x607A, 0, Value::i32(-1234)).to_vec(),
        "sdo write u16 0x1017 = 10" => write(0x1017, 0, Value::u16(10)).to_vec(),
        "sdo write u32 0x1016:1 = 0x00010032" => write(0x1016, 1, Value::u32(0x0001_0032)).to_vec(),
        "sdo write i16 0x6007 = 2" => write(0x6007, 0, Value::u16(2)).to_vec(),
        "sdo read u32 0x1000" => read(0x1000, 0, Value::u32(0x0002_0192)).to_vec(),
        "sdo read u32 0x1018:1" => read(0x1018, 1, Value::u32(0x0E60)).to_vec(),
        "sdo read i8 0x6061" => read(0x6061, 0, Value::u8(8)).to_vec(),
        "sdo read i32 0x6064" => read(0x6064, 0, Value::i32(-1234)).to_vec(),
        "sdo read i16 0x6078" => read(0x6078, 0, Value::u16((-250i16) as u16)).to_vec(),
        "sdo read of a missing object 0x3000" => abort(
            Request::Upload {
                object: Object::new(0x3000, 0),
            },
            AbortCode::NoObject,
        )
        .to_vec(),
        "sdo write of read-only 0x6041" => abort(
            Request::Download {
                object: Object::new(0x6041, 0),
                value: Value::u16(0),
            },
            AbortCode::ReadOnly,
        )
        .to_vec(),
        "nmt command 0x01" => nmt(nmt::Command::Start),
        "nmt command 0x02" => nmt(nmt::Command::Stop),
        "nmt command 0x80" => nmt(nmt::Command::EnterPreOperational),
        "nmt command 0x81" => nmt(nmt::Command::ResetNode),
        "nmt command 0x82" => nmt(nmt::Command::ResetCommunication),
        "sync" => vec![Message::Sync(sync::Repr { counter: None })],
        "sync counter 7" => vec![Message::Sync(sync::Repr { counter: Some(7) })],
        "emcy over-current" => vec![Message::Emcy(
            NODE,
            emcy::Repr {
                code: Code::OverCurrent,
                register: 0x03,
                manufacturer: [1, 2, 3, 4, 5],
            },
        )],
        "emcy reset" => vec![Message::Emcy(
            NODE,
            emcy::Repr {
                code: Code::NoError,
                register: 0,
                manufacturer: [0; 5],
            },
        )],
        "tpdo1 statusword 0x0237 position -1234 current -250" => vec![Message::Feedback(
            NODE,
            Feedback {
                statusword: 0x0237,
                position: -1234,
                current_permille: -250,
            },
        )],
        "rpdo1 controlword 0x000F target 19000" => vec![Message::Setpoint(
            NODE,
            Setpoint {
                controlword: 0x000F,
                target: 19000,
            },
        )],
        "heartbeat" => vec![
            hb(State::BootUp),
            hb(State::Operational),
            hb(State::Stopped),
            hb(State::PreOperational),
        ],
        other => panic!("no expectation for {other:?}"),
    }
}

#[test]
fn every_python_canopen_frame_decodes_and_re_encodes_exactly() {
    let frames = frames();
    assert_eq!(frames.len(), 41);
    let mut position: std::collections::HashMap<String, usize> = Default::default();
    for (what, id, data) in &frames {
        let frame = CanFrame::standard(*id, data).expect("frame");
        let msg = Message::decode(&frame).unwrap_or_else(|e| panic!("{what}: {e}"));
        let k = position.entry(what.clone()).or_default();
        let want = expected(what);
        assert_eq!(msg, want[*k], "{what}, frame {k}");
        *k += 1;
        let again = want[*k - 1].encode().expect("encode");
        assert_eq!(again.cob_id(), Some(*id), "{what}");
        assert_eq!(embedded_can::Frame::data(&again), &data[..], "{what}");
    }
    // Every scenario was seen whole.
    for (what, n) in &position {
        assert_eq!(*n, expected(what).len(), "{what}");
    }
}
