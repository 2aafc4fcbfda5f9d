//! ergo-fri against Google's protobuf library, through the committed output
//! of `reference/golden.py` (same `proto/fri.proto`), both directions:
//! - `py_*.bin`: datagrams Python encoded; ergo-fri decodes them and must
//!   read every field Python wrote (`py_*.txt`), and re-encode the unpacked
//!   ones byte for byte;
//! - `rust_*.bin`: datagrams ergo-fri encodes (checked unchanged here);
//!   `rust_*.txt` is what Python decoded from them, field by field.
//!
//! Regenerate: `python3 reference/golden.py encode`; for the Rust side
//! `ERGO_FRI_BLESS=1 cargo test -p ergo-fri --test golden` then
//! `python3 reference/golden.py decode`.

mod common;

use common::flat::{Flat, assert_same_fields};
use ergo_fri::{Command, Error, Monitoring, Version, proto};
use std::path::PathBuf;

fn golden(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

fn read(name: &str) -> Vec<u8> {
    std::fs::read(golden(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn lines(name: &str) -> Vec<String> {
    String::from_utf8(read(name))
        .expect("utf-8")
        .lines()
        .map(str::to_owned)
        .collect()
}

fn version_of(stem: &str) -> Version {
    if stem.contains("_1_14") {
        Version::V1_14
    } else if stem.contains("_2_5") {
        Version::V2_5
    } else {
        Version::V2_7
    }
}

const PY_MONITORING: [&str; 5] = [
    "py_monitoring_1_14_wait",
    "py_monitoring_2_5_active",
    "py_monitoring_2_7_torque_wait",
    "py_monitoring_2_7_packed",
    "py_monitoring_2_5_unknown_fields",
];
const PY_COMMAND: [&str; 3] = [
    "py_command_2_5_position",
    "py_command_2_7_position_torque",
    "py_command_1_14_wrench_io",
];

#[test]
fn decodes_python_monitoring_field_by_field() {
    for stem in PY_MONITORING {
        let v = version_of(stem);
        let bytes = read(&format!("{stem}.bin"));
        let m = Monitoring::parse(v, &bytes).unwrap_or_else(|e| panic!("{stem}: {e}"));
        assert_same_fields(
            &Flat::monitoring(&m.msg),
            &lines(&format!("{stem}.txt")),
            stem,
        );
        // Re-encoding: identical for Python's unpacked joint arrays and with
        // no unknown fields to drop.
        let mut out = [0u8; 1500];
        let n = m.emit(v, &mut out).expect("emit");
        assert_eq!(n, m.buffer_len(v));
        if !stem.ends_with("packed") && !stem.ends_with("unknown_fields") {
            assert_eq!(&out[..n], &bytes[..], "{stem}: re-encoding differs");
        } else {
            // Packed joint arrays go out unpacked (longer); unknown fields are
            // dropped (shorter).
            assert_ne!(n, bytes.len(), "{stem}");
            assert_eq!(Monitoring::parse(v, &out[..n]).as_ref(), Ok(&m));
        }
    }
}

#[test]
fn decodes_python_commands_field_by_field() {
    for stem in PY_COMMAND {
        let v = version_of(stem);
        let bytes = read(&format!("{stem}.bin"));
        let c = Command::parse(v, &bytes).unwrap_or_else(|e| panic!("{stem}: {e}"));
        assert_same_fields(&Flat::command(&c.msg), &lines(&format!("{stem}.txt")), stem);
        let mut out = [0u8; 1500];
        let n = c.emit(v, &mut out).expect("emit");
        assert_eq!(&out[..n], &bytes[..], "{stem}: re-encoding differs");
    }
}

#[test]
fn typed_accessors_on_python_message() {
    use ergo_fri::{ClientCommandMode, DriveState, Quality, SessionState};
    let m = Monitoring::parse(Version::V2_7, &read("py_monitoring_2_7_torque_wait.bin"))
        .expect("parse");
    assert_eq!(m.sequence_counter(), 70000);
    assert_eq!(m.session_state(), Some(SessionState::CommandingWait));
    assert_eq!(m.quality(), Some(Quality::Excellent));
    assert_eq!(m.client_command_mode(), Some(ClientCommandMode::Torque));
    assert_eq!(m.drive_state(), Some(DriveState::Active));
    assert_eq!(m.send_period_ms(), Some(2));
    assert_eq!(m.receive_multiplier(), 1);
    let ipo = m.ipo_joint_position().expect("ipo");
    assert!((ipo[3] - (0.2502 + 0.3)).abs() < 1e-15);
    assert!(m.commanded_joint_position().is_none());
}

/// Wrong variant: 2.7 framing fed to a 2.5 decoder and the reverse both fail,
/// as they do between KUKA's clients (fact sheet §2.4).
#[test]
fn variants_do_not_read_each_other() {
    let framed = read("py_monitoring_2_7_torque_wait.bin");
    assert!(Monitoring::parse(Version::V2_5, &framed).is_err());
    let bare = read("py_monitoring_2_5_active.bin");
    assert!(Monitoring::parse(Version::V2_7, &bare).is_err());
}

#[test]
fn rejects_bad_datagrams_with_distinct_errors() {
    let framed = read("py_monitoring_2_7_torque_wait.bin");
    let bare = read("py_monitoring_2_5_active.bin");
    // Truncated protobuf (a record cut in half).
    assert_eq!(
        Monitoring::parse(Version::V2_5, &bare[..bare.len() - 3]),
        Err(Error::Truncated)
    );
    // Truncated frame.
    assert_eq!(
        Monitoring::parse(Version::V2_7, &framed[..framed.len() - 1]),
        Err(Error::Truncated)
    );
    // Bad CRC: flip one payload byte.
    let mut corrupt = framed.clone();
    corrupt[40] ^= 0x10;
    assert!(matches!(
        Monitoring::parse(Version::V2_7, &corrupt),
        Err(Error::BadCrc { .. })
    ));
    // A well-formed message with the command identifier.
    let mut m = Monitoring::parse(Version::V2_5, &bare).expect("parse");
    m.msg.header.messageIdentifier = 0x34001;
    assert!(matches!(
        m.emit(Version::V2_5, &mut [0u8; 1500]),
        Err(Error::WrongMessageId { .. })
    ));
    assert_eq!(
        Monitoring::parse(Version::V2_5, &raw(&m.msg)),
        Err(Error::WrongMessageId {
            expected: 0x245142,
            found: 0x34001
        })
    );
    // A command datagram does not decode as a monitoring message.
    let cmd = read("py_command_2_5_position.bin");
    assert_eq!(
        Monitoring::parse(Version::V2_5, &cmd),
        Err(Error::Malformed)
    );
    // Oversize: 8 values in commandData.jointPosition, built by hand
    // (header record, then commandData { jointPosition { 8 × (0x09 + f64) } }).
    let mut values = Vec::new();
    for _ in 0..8 {
        values.push(0x09);
        values.extend_from_slice(&1.0f64.to_le_bytes());
    }
    let mut dg = vec![0x0a, 0x08, 0x08, 0x81, 0x80, 0x0d, 0x10, 0x05, 0x18, 0x01];
    dg.extend_from_slice(&[0x12, (values.len() + 2) as u8, 0x0a, values.len() as u8]);
    dg.extend_from_slice(&values);
    assert_eq!(Command::parse(Version::V2_5, &dg), Err(Error::Oversize));
    // The same with 7 values parses.
    let seven = [&dg[..10], &[0x12, 65, 0x0a, 63], &values[..63]].concat();
    assert!(Command::parse(Version::V2_5, &seven).is_ok());
    let mut m = Command::parse(Version::V2_5, &cmd).expect("parse");
    // Fewer than 7 joints.
    m.msg.commandData.jointPosition.value.truncate(6);
    let mut out = [0u8; 1500];
    assert_eq!(
        m.emit(Version::V2_5, &mut out),
        Err(Error::JointCount {
            field: "commandData.jointPosition",
            count: 6
        }),
        "emit refuses 6 joints"
    );
    let mut writer: &mut [u8] = &mut out;
    micropb::MessageEncode::encode(&m.msg, &mut micropb::PbEncoder::new(&mut writer))
        .expect("encode");
    let n = micropb::MessageEncode::compute_size(&m.msg);
    assert_eq!(
        Command::parse(Version::V2_5, &out[..n]),
        Err(Error::JointCount {
            field: "commandData.jointPosition",
            count: 6
        })
    );
    // Missing required header field.
    assert_eq!(
        Monitoring::parse(Version::V2_5, &[0x0a, 0x02, 0x08, 0x01]),
        Err(Error::MissingField("header.sequenceCounter"))
    );
    assert_eq!(
        Monitoring::parse(Version::V2_5, &[]),
        Err(Error::MissingField("header"))
    );
    // Malformed: field number 0.
    assert_eq!(
        Monitoring::parse(Version::V2_5, &[0x00, 0x00]),
        Err(Error::Malformed)
    );
    // Too small an output buffer.
    let c = Command::parse(Version::V2_5, &cmd).expect("parse");
    assert!(matches!(
        c.emit(Version::V2_5, &mut out[..20]),
        Err(Error::BufferTooSmall { .. })
    ));
}

#[test]
fn unknown_enum_values_are_kept() {
    use ergo_fri::SessionState;
    let mut m =
        Monitoring::parse(Version::V2_5, &read("py_monitoring_2_5_active.bin")).expect("parse");
    m.msg.connectionInfo.sessionState = proto::FRISessionState(9);
    let mut out = [0u8; 1500];
    let n = m.emit(Version::V2_5, &mut out).expect("emit");
    let back = Monitoring::parse(Version::V2_5, &out[..n]).expect("parse");
    assert_eq!(back.session_state(), Some(SessionState::Unknown(9)));
}

/// Bare protobuf straight from micropb, bypassing ergo-fri's validation, for
/// building invalid messages.
fn raw(msg: &impl micropb::MessageEncode) -> Vec<u8> {
    let mut out = vec![0u8; msg.compute_size()];
    let mut writer: &mut [u8] = &mut out;
    msg.encode(&mut micropb::PbEncoder::new(&mut writer))
        .expect("encode");
    out
}

/// The messages ergo-fri encodes for the Python side to decode.
fn rust_cases() -> Vec<(&'static str, Vec<u8>, Vec<String>)> {
    let mut out = Vec::new();
    let q = [0.1, -0.2, 0.3, -1.2, 0.5, 0.6, -0.7];
    let tau = [1.5, 0.0, -2.25, 0.125, 0.0, 3.0, -0.5];
    let mut push = |name: &'static str, v: Version, c: Command| {
        let mut buf = vec![0u8; c.buffer_len(v)];
        let n = c.emit(v, &mut buf).expect("emit");
        assert_eq!(n, buf.len());
        out.push((name, buf, Flat::command(&c.msg)));
    };
    push(
        "rust_command_2_7_header_only",
        Version::V2_7,
        Command::new(0, 1),
    );
    let mut c = Command::new(3, 4);
    c.set_joint_position(&q);
    push("rust_command_2_5_position", Version::V2_5, c.clone());
    c.set_joint_torque(&tau);
    push("rust_command_2_7_position_torque", Version::V2_7, c);
    let mut c = Command::new(70_000, 4_294_967_295);
    c.set_joint_position(&q)
        .set_wrench(&[10.0, -5.0, 0.5, 0.25, -0.125, 0.0]);
    push("rust_command_1_14_wrench", Version::V1_14, c);
    // A monitoring message as ergo's simulator builds one: Python's 2.7 one
    // decoded and re-emitted.
    let m = Monitoring::parse(Version::V2_7, &read("py_monitoring_2_7_torque_wait.bin"))
        .expect("parse");
    let mut buf = vec![0u8; m.buffer_len(Version::V2_7)];
    m.emit(Version::V2_7, &mut buf).expect("emit");
    out.push((
        "rust_monitoring_2_7_torque_wait",
        buf,
        Flat::monitoring(&m.msg),
    ));
    out
}

#[test]
fn python_decodes_rust_encodings_field_by_field() {
    let bless = std::env::var_os("ERGO_FRI_BLESS").is_some();
    for (name, bytes, fields) in rust_cases() {
        let bin = format!("{name}.bin");
        if bless {
            std::fs::write(golden(&bin), &bytes).expect("write");
            continue;
        }
        assert_eq!(
            read(&bin),
            bytes,
            "{name}: ergo-fri's encoding changed; re-bless and re-run golden.py decode"
        );
        let mut python = lines(&format!("{name}.txt"));
        let len = python.pop().expect("datagram_len line");
        assert_eq!(len, format!("datagram_len {}", bytes.len()));
        let identical = python.pop().expect("re-encoding line");
        assert_eq!(identical, "python_reencoding_identical True", "{name}");
        assert_same_fields(&fields, &python, name);
    }
}

/// Sizes KUKA's client produces (fact sheet §2.4): 18 B header-only 2.7
/// command, 77 B position only, 143 B position + torque (151 B framed).
#[test]
fn command_sizes_match_the_sdk() {
    let q = [0.0; 7];
    let v = Version::V2_7;
    assert_eq!(Command::new(0, 1).buffer_len(v), 18);
    let mut c = Command::new(5, 6);
    c.set_joint_position(&q);
    assert_eq!(c.buffer_len(Version::V2_5), 77);
    c.set_joint_torque(&q);
    assert_eq!(c.buffer_len(Version::V2_5), 143);
    assert_eq!(c.buffer_len(v), 151);
}
