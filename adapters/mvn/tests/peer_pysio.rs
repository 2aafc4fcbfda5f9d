//! Interop with an independent Python parser: pysio-hermes-mvn (fact sheet
//! source S5, which runs against real MVN) decodes the datagrams ergo-mvn
//! emits — the simulated suit's 02, 21, 24, 25 with props and gloves, and
//! 01, 22, 23 built here — to the same values, bit for bit.
//!
//! Skips, with a message, when `python3` or the package is missing
//! (`pip install pysio-hermes-mvn`; `.ci/run` installs it). pysio's type-20
//! decoder is not compared: it builds its joint key as
//! `parent << 16 + child`, which Python parses as `parent << (16 + child)`,
//! so it matches no joint and returns zeros.

// The peer must decode the very same float32 values.
#![allow(clippy::float_cmp)]

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Command;

use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};
use ergo_mvn::{
    AngularKinematics, Body, DatagramCounter, EulerPose, Header, Message, MessageType,
    TrackerKinematics,
};

/// Decoded rows per (file, kind, index).
type Rows = HashMap<(String, String, usize), Vec<f64>>;

fn run_peer(files: &[PathBuf]) -> Option<Rows> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peer/pysio_peer.py");
    let out = match Command::new("python3").arg(script).args(files).output() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("SKIPPED: python3 not available ({e})");
            return None;
        }
    };
    if out.status.code() == Some(77) {
        eprintln!("SKIPPED: {}", String::from_utf8_lossy(&out.stderr).trim());
        return None;
    }
    assert!(
        out.status.success(),
        "peer failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut rows = Rows::new();
    for line in String::from_utf8(out.stdout).expect("utf-8").lines() {
        let mut w = line.split_whitespace();
        let (Some(file), Some(kind), Some(i)) = (w.next(), w.next(), w.next()) else {
            continue;
        };
        let values = w.map(|v| v.parse().expect("float")).collect();
        rows.insert(
            (file.into(), kind.into(), i.parse().expect("index")),
            values,
        );
    }
    Some(rows)
}

fn header(t: MessageType) -> Header {
    Header {
        message_type: t,
        sample_counter: 3,
        datagram_counter: DatagramCounter::SINGLE,
        item_count: 0,
        time_code: 50,
        character_id: 0,
        body_segments: 23,
        props: 0,
        fingers: 0,
    }
}

fn value(i: usize, k: usize) -> f32 {
    ((i * 7 + k * 3) as f32 * 0.37).sin() * 10.0
}

fn synthetic() -> Vec<Vec<u8>> {
    let mut buf = vec![0u8; 4096];
    let mut out = Vec::new();
    let euler: Vec<EulerPose> = (0..23)
        .map(|i| EulerPose {
            segment: i as i32 + 1,
            position_cm: [value(i, 0), value(i, 1), value(i, 2)],
            rotation_deg: [value(i, 3), value(i, 4), value(i, 5)],
        })
        .collect();
    let n = Message::emit_items(&header(MessageType::PoseEuler), &euler, &mut buf).expect("emit");
    out.push(buf[..n].to_vec());
    let angular: Vec<AngularKinematics> = (0..23)
        .map(|i| AngularKinematics {
            segment: i as i32 + 1,
            orientation: [value(i, 0), value(i, 1), value(i, 2), value(i, 3)],
            angular_velocity: [value(i, 4), value(i, 5), value(i, 6)],
            angular_acceleration: [value(i, 7), value(i, 8), value(i, 9)],
        })
        .collect();
    let n = Message::emit_items(&header(MessageType::AngularKinematics), &angular, &mut buf)
        .expect("emit");
    out.push(buf[..n].to_vec());
    let ids = [
        1, 5, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 20, 21, 22,
    ];
    let trackers: Vec<TrackerKinematics> = ids
        .iter()
        .enumerate()
        .map(|(i, &segment)| {
            let v = |k: usize| [value(i, k), value(i, k + 1), value(i, k + 2)];
            TrackerKinematics {
                segment,
                orientation: [value(i, 0), value(i, 1), value(i, 2), value(i, 3)],
                free_acceleration: v(4),
                acceleration: v(7),
                angular_velocity: v(10),
                magnetic_field: v(13),
            }
        })
        .collect();
    let n = Message::emit_items(&header(MessageType::TrackerKinematics), &trackers, &mut buf)
        .expect("emit");
    out.push(buf[..n].to_vec());
    out
}

/// Our decoding of a datagram as rows in the peer's layout, or `None` for
/// types the peer is not compared on. Tracker rows are in the peer's
/// sensor order, which is the order of the 17 tracker segment IDs.
fn ours(d: &[u8]) -> Option<(&'static str, Vec<Vec<f64>>)> {
    let wide = |v: &[f32]| v.iter().map(|&x| f64::from(x)).collect::<Vec<_>>();
    let cat = |parts: &[&[f32]]| parts.iter().flat_map(|p| wide(p)).collect::<Vec<_>>();
    let m = Message::parse(d).expect("parse");
    Some(match m.body {
        // The peer skips props and fingers, and turns Y-up into Z-up: (z, x, y).
        Body::PoseQuaternion(i) => (
            "pose_quaternion",
            i.take(23)
                .map(|p| cat(&[&p.position, &p.orientation]))
                .collect(),
        ),
        Body::PoseEuler(i) => (
            "pose_euler",
            i.map(|p| {
                let [x, y, z] = p.position_cm;
                let [a, b, c] = p.rotation_deg;
                wide(&[z, x, y, c, a, b])
            })
            .collect(),
        ),
        Body::LinearKinematics(i) => (
            "linear_segments",
            i.take(23)
                .map(|l| cat(&[&l.position, &l.velocity, &l.acceleration]))
                .collect(),
        ),
        Body::AngularKinematics(i) => (
            "angular_segments",
            i.map(|a| cat(&[&a.orientation, &a.angular_velocity, &a.angular_acceleration]))
                .collect(),
        ),
        Body::TrackerKinematics(i) => (
            "motion_trackers",
            i.map(|t| {
                cat(&[
                    &t.orientation,
                    &t.free_acceleration,
                    &t.acceleration,
                    &t.angular_velocity,
                    &t.magnetic_field,
                ])
            })
            .collect(),
        ),
        Body::CenterOfMass(c) => {
            let m = c.motion.expect("36-byte form");
            (
                "com",
                vec![cat(&[&c.position, &m.velocity, &m.acceleration])],
            )
        }
        Body::TimeCode(t) => ("time", vec![vec![f64::from(t.to_millis()) / 1000.0]]),
        _ => return None,
    })
}

#[test]
fn pysio_decodes_what_ergo_emits() {
    let a = Anthropometry::de_leva(Sex::Male, 80.0, 1.75).expect("anthropometry");
    let mut suit = Suit::new(SuitConfig {
        rate_hz: 60.0,
        characters: vec![Character {
            id: 0,
            name: "peer".into(),
            anthropometry: a,
            script: scripts::lifting(&a, 2.0),
            props: 2,
            fingers: true,
        }],
        split_items: None,
        meta_every: 0,
        start_of_day_ms: 13 * 3_600_000 + 5 * 60_000 + 7_250,
    })
    .expect("suit");
    let mut datagrams = suit.sample(0.4).expect("sample");
    datagrams.extend(synthetic());
    let dir = std::env::temp_dir().join(format!("ergo-mvn-peer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let files: Vec<PathBuf> = datagrams
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let p = dir.join(format!("d{i:02}"));
            std::fs::write(&p, d).expect("write");
            p
        })
        .collect();
    let peer = run_peer(&files);
    let _ = std::fs::remove_dir_all(&dir);
    let Some(peer) = peer else { return };
    let mut compared = std::collections::BTreeSet::new();
    for (i, d) in datagrams.iter().enumerate() {
        let Some((kind, rows)) = ours(d) else {
            continue;
        };
        let file = format!("d{i:02}");
        for (k, want) in rows.iter().enumerate() {
            let got = peer
                .get(&(file.clone(), kind.to_string(), k))
                .unwrap_or_else(|| panic!("peer did not decode {kind} item {k} of {file}"));
            if kind == "time" {
                assert!((got[0] - want[0]).abs() < 1e-6, "time {got:?} vs {want:?}");
            } else {
                assert_eq!(got, want, "{kind} item {k}");
            }
        }
        compared.insert(kind);
    }
    let all = [
        "angular_segments",
        "com",
        "linear_segments",
        "motion_trackers",
        "pose_euler",
        "pose_quaternion",
        "time",
    ];
    assert_eq!(compared.into_iter().collect::<Vec<_>>(), all);
}
