//! ergo-fri's KRC FRI codec against `reference/krc_golden.py`, which packs
//! the fact sheet's layout (§4) with Python's `struct` module.

use ergo_fri::Error;
use ergo_fri::krc::{CmdRepr, KrcControl, KrcQuality, KrcState, MsrRepr};
use std::collections::HashMap;
use std::path::PathBuf;

fn golden(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

/// `name -> values` from a `.txt` written by the script.
fn fields(name: &str) -> HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(golden(name)).expect("txt");
    text.lines()
        .map(|l| {
            let mut it = l.split(' ');
            let key = it.next().expect("name").to_owned();
            (key, it.map(|v| v.parse::<f64>().expect("number")).collect())
        })
        .collect()
}

fn same(field: &str, ours: &[f32], reference: &HashMap<String, Vec<f64>>) {
    let r = &reference[field];
    assert_eq!(ours.len(), r.len(), "{field}");
    for (a, b) in ours.iter().zip(r) {
        assert_eq!(f64::from(*a).to_bits(), b.to_bits(), "{field}");
    }
}

fn same_int(field: &str, ours: &[i64], reference: &HashMap<String, Vec<f64>>) {
    let r: Vec<i64> = reference[field].iter().map(|&x| x as i64).collect();
    assert_eq!(ours, &r[..], "{field}");
}

#[test]
fn measurement_matches_python_struct_layout() {
    let bytes = std::fs::read(golden("krc_msr.bin")).expect("bin");
    let f = fields("krc_msr.txt");
    let m = MsrRepr::parse_bytes(&bytes).expect("parse");
    same_int("sendSeqCount", &[m.header.send_seq.into()], &f);
    same_int("reflSeqCount", &[m.header.refl_seq.into()], &f);
    same("realData", &m.krl.real, &f);
    same_int("intData", &m.krl.int.map(i64::from), &f);
    same_int("boolData", &[m.krl.bools.into()], &f);
    same("timestamp", &[m.timestamp], &f);
    assert_eq!(
        (m.state, m.quality, m.control),
        (
            KrcState::Command,
            KrcQuality::Perfect,
            KrcControl::JointImpedance
        )
    );
    same("desiredMsrSampleTime", &[m.desired_msr_sample_time], &f);
    same("desiredCmdSampleTime", &[m.desired_cmd_sample_time], &f);
    same("safetyLimits", &[m.safety_limits], &f);
    same("answerRate", &[m.stats.answer_rate], &f);
    same("latency", &[m.stats.latency], &f);
    same("jitter", &[m.stats.jitter], &f);
    same("missRate", &[m.stats.miss_rate], &f);
    same_int("missCounter", &[m.stats.miss_counter.into()], &f);
    same_int("power", &[m.power.into()], &f);
    same_int("error", &[m.error.into()], &f);
    same_int("warning", &[m.warning.into()], &f);
    same("temperature", &m.temperature, &f);
    same("msrJntPos", &m.msr_jnt_pos, &f);
    same("cmdJntPos", &m.cmd_jnt_pos, &f);
    same("cmdJntPosFriOffset", &m.cmd_jnt_pos_fri_offset, &f);
    same("msrJntTrq", &m.msr_jnt_trq, &f);
    same("estExtJntTrq", &m.est_ext_jnt_trq, &f);
    same("gravity", &m.gravity, &f);
    same("msrCartPos", &m.msr_cart_pos, &f);
    same("cmdCartPos", &m.cmd_cart_pos, &f);
    same("cmdCartPosFriOffset", &m.cmd_cart_pos_fri_offset, &f);
    same("estExtTcpFT", &m.est_ext_tcp_ft, &f);
    same("jacobian", m.jacobian.as_flattened(), &f);
    same("massMatrix", m.mass_matrix.as_flattened(), &f);
    let mut out = [0u8; 916];
    assert_eq!(m.emit(&mut out), Ok(916));
    assert_eq!(&out[..], &bytes[..]);
}

#[test]
fn command_matches_python_struct_layout() {
    let bytes = std::fs::read(golden("krc_cmd.bin")).expect("bin");
    let f = fields("krc_cmd.txt");
    let c = CmdRepr::parse_bytes(&bytes).expect("parse");
    same_int("cmdFlags", &[c.cmd_flags.into()], &f);
    same("realData", &c.krl.real, &f);
    same("jntPos", &c.jnt_pos, &f);
    same("cartPos", &c.cart_pos, &f);
    same("addJntTrq", &c.add_jnt_trq, &f);
    same("addTcpFT", &c.add_tcp_ft, &f);
    same("jntStiffness", &c.jnt_stiffness, &f);
    same("jntDamping", &c.jnt_damping, &f);
    same("cartStiffness", &c.cart_stiffness, &f);
    same("cartDamping", &c.cart_damping, &f);
    let mut out = [0u8; 376];
    assert_eq!(c.emit(&mut out), Ok(376));
    assert_eq!(&out[..], &bytes[..]);
}

#[test]
fn handshake_mirrors_commanded_plus_offset() {
    let m =
        MsrRepr::parse_bytes(&std::fs::read(golden("krc_msr.bin")).expect("bin")).expect("parse");
    let c = CmdRepr::mirror(&m, 7);
    assert_eq!((c.header.send_seq, c.header.refl_seq), (7, 65535));
    for i in 0..7 {
        let expected = m.cmd_jnt_pos[i] + m.cmd_jnt_pos_fri_offset[i];
        assert_eq!(c.jnt_pos[i].to_bits(), expected.to_bits());
    }
}

#[test]
fn rejects_wrong_length_and_identifier() {
    let bytes = std::fs::read(golden("krc_msr.bin")).expect("bin");
    assert_eq!(MsrRepr::parse_bytes(&bytes[..915]), Err(Error::Truncated));
    let mut long = bytes.clone();
    long.push(0);
    assert_eq!(
        MsrRepr::parse_bytes(&long),
        Err(Error::BadLength {
            declared: 916,
            available: 917
        })
    );
    let cmd = std::fs::read(golden("krc_cmd.bin")).expect("bin");
    assert_eq!(
        CmdRepr::parse_bytes(&bytes[..376]),
        Err(Error::WrongMessageId {
            expected: 0x1005,
            found: 0x2006
        })
    );
    let mut bad_size = cmd.clone();
    bad_size[4] = 0;
    assert_eq!(
        CmdRepr::parse_bytes(&bad_size),
        Err(Error::BadLength {
            declared: 256,
            available: 376
        })
    );
}
