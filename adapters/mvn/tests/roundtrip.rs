//! Round trips: every datagram the simulated suit emits parses and re-emits
//! to the same bytes, and (proptest) item values, headers and the
//! variable-layout payloads survive emit → parse unchanged.

// Round trips are bit-exact: the floats must come back identical.
#![allow(clippy::float_cmp)]

use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};
use ergo_mvn::scaling::{ScalePoint, ScaleSegment, Scaling};
use ergo_mvn::{
    AngularKinematics, Body, CenterOfMass, ComMotion, DatagramCounter, EulerPose, Header, Item,
    Items, JointAngle, LinearKinematics, Message, MessageType, MetaData, PointPosition, QuatPose,
    TimeCode, TrackerKinematics,
};
use proptest::prelude::*;

#[test]
fn every_simulated_datagram_round_trips() {
    let a = Anthropometry::de_leva(Sex::Female, 62.0, 1.65).expect("anthropometry");
    let character = |id: u8, props: u8, fingers: bool| Character {
        id,
        name: format!("w{id}"),
        anthropometry: a,
        script: scripts::lifting(&a, 3.0),
        props,
        fingers,
    };
    for split_items in [None, Some(17)] {
        let mut suit = Suit::new(SuitConfig {
            rate_hz: 240.0,
            characters: vec![character(0, 0, false), character(3, 4, true)],
            split_items,
            meta_every: 2,
            start_of_day_ms: 23 * 3_600_000,
        })
        .expect("suit");
        let mut types = std::collections::BTreeSet::new();
        for k in 0..4 {
            for d in suit.sample(f64::from(k) / 240.0).expect("sample") {
                let m = Message::parse(&d).expect("parse");
                types.insert(m.header.message_type.code());
                let mut out = vec![0u8; m.buffer_len()];
                assert_eq!(m.emit(&mut out), Ok(d.len()));
                assert_eq!(out, d, "{:?}", m.header);
            }
        }
        let want: Vec<[u8; 2]> = [*b"02", *b"12", *b"20", *b"21", *b"24", *b"25"].into();
        assert_eq!(types.into_iter().collect::<Vec<_>>(), want);
    }
}

fn finite() -> impl Strategy<Value = f32> {
    prop_oneof![
        -1e6f32..1e6f32,
        Just(0.0f32),
        Just(-0.0f32),
        Just(f32::MIN_POSITIVE)
    ]
}

fn f3() -> impl Strategy<Value = [f32; 3]> {
    [finite(), finite(), finite()]
}

fn f4() -> impl Strategy<Value = [f32; 4]> {
    [finite(), finite(), finite(), finite()]
}

fn header() -> impl Strategy<Value = Header> {
    (
        any::<u32>(),
        0u8..128,
        any::<bool>(),
        any::<u32>(),
        any::<u8>(),
        any::<[u8; 3]>(),
        any::<u8>(),
    )
        .prop_map(|(sample, part, last, time, ch, [b, p, f], count)| Header {
            message_type: MessageType::Unknown(*b"99"),
            sample_counter: sample,
            datagram_counter: DatagramCounter { part, last },
            item_count: count,
            time_code: time,
            character_id: ch,
            body_segments: b,
            props: p,
            fingers: f,
        })
}

fn round_trip<I: Item + PartialEq + std::fmt::Debug>(
    h: &Header,
    items: &[I],
    parse: fn(Body<'_>) -> Option<Items<'_, I>>,
) {
    let mut buf = vec![0u8; 24 + items.len() * I::SIZE];
    let n = Message::emit_items(h, items, &mut buf).expect("emit");
    assert_eq!(n, buf.len());
    let m = Message::parse(&buf).expect("parse");
    let want = Header {
        message_type: I::TYPE,
        item_count: items.len() as u8,
        ..*h
    };
    assert_eq!(m.header, want);
    let got: Vec<I> = parse(m.body).expect("type").collect();
    assert_eq!(got, items);
}

proptest! {
    #[test]
    fn quaternion_poses(h in header(), v in prop::collection::vec((any::<i32>(), f3(), f4()), 0..70)) {
        let items: Vec<_> = v.into_iter().map(|(segment, position, orientation)| QuatPose { segment, position, orientation }).collect();
        round_trip(&h, &items, |b| if let Body::PoseQuaternion(i) = b { Some(i) } else { None });
    }

    #[test]
    fn euler_poses_and_points(h in header(), v in prop::collection::vec((any::<i32>(), f3(), f3()), 0..30)) {
        let e: Vec<_> = v.iter().map(|&(segment, position_cm, rotation_deg)| EulerPose { segment, position_cm, rotation_deg }).collect();
        round_trip(&h, &e, |b| if let Body::PoseEuler(i) = b { Some(i) } else { None });
        let p: Vec<_> = v.iter().map(|&(id, position_cm, _)| PointPosition { id, position_cm }).collect();
        round_trip(&h, &p, |b| if let Body::PointPositions(i) = b { Some(i) } else { None });
    }

    #[test]
    fn joint_angles(h in header(), v in prop::collection::vec((any::<i32>(), any::<i32>(), f3()), 0..30)) {
        let items: Vec<_> = v.into_iter().map(|(parent, child, angles_deg)| JointAngle { parent, child, angles_deg }).collect();
        round_trip(&h, &items, |b| if let Body::JointAngles(i) = b { Some(i) } else { None });
    }

    #[test]
    fn segment_kinematics(h in header(), v in prop::collection::vec((any::<i32>(), f4(), f3(), f3(), f3()), 0..30)) {
        let lin: Vec<_> = v.iter().map(|&(segment, _, position, velocity, acceleration)| LinearKinematics { segment, position, velocity, acceleration }).collect();
        round_trip(&h, &lin, |b| if let Body::LinearKinematics(i) = b { Some(i) } else { None });
        let ang: Vec<_> = v.iter().map(|&(segment, orientation, angular_velocity, angular_acceleration, _)| AngularKinematics { segment, orientation, angular_velocity, angular_acceleration }).collect();
        round_trip(&h, &ang, |b| if let Body::AngularKinematics(i) = b { Some(i) } else { None });
        let trk: Vec<_> = v.iter().map(|&(segment, orientation, a, b, c)| TrackerKinematics { segment, orientation, free_acceleration: a, acceleration: b, angular_velocity: c, magnetic_field: a }).collect();
        round_trip(&h, &trk, |b| if let Body::TrackerKinematics(i) = b { Some(i) } else { None });
    }

    #[test]
    fn variable_payloads(h in header(), p in f3(), v in f3(), a in f3(), legacy in any::<bool>(),
                         ms in 0u64..86_400_000, text in "[a-z:0-9 \n]{0,80}",
                         names in prop::collection::vec("[A-Za-z]{0,12}", 0..5),
                         points in prop::collection::vec((any::<i16>(), 0i16..i16::MAX, "[a-z]{0,8}", any::<u32>(), f3()), 0..5)) {
        let com = CenterOfMass { position: p, motion: (!legacy).then_some(ComMotion { velocity: v, acceleration: a }) };
        let tc = TimeCode::from_millis(ms);
        let meta = MetaData::new(&text).expect("short text");
        let segments: Vec<_> = names.iter().map(|n| ScaleSegment { name: n, origin: p }).collect();
        let pts: Vec<_> = points.iter().map(|(s, pt, n, f, x)| ScalePoint { segment: *s, point: *pt, name: n, flags: *f, position: *x }).collect();
        let scaling = Scaling::Built { segments: &segments, points: &pts };
        for body in [Body::CenterOfMass(com), Body::TimeCode(tc), Body::MetaData(meta), Body::Scaling(scaling)] {
            let mut buf = vec![0u8; 4096];
            let n = Message::emit_single(&h, &body, &mut buf).expect("emit");
            let m = Message::parse(&buf[..n]).expect("parse");
            prop_assert_eq!(m.header.sample_counter, h.sample_counter);
            match (&m.body, &body) {
                (Body::Scaling(got), Body::Scaling(want)) => {
                    prop_assert_eq!(got.segments().collect::<Vec<_>>(), want.segments().collect::<Vec<_>>());
                    prop_assert_eq!(got.points().collect::<Vec<_>>(), want.points().collect::<Vec<_>>());
                }
                (got, want) => prop_assert_eq!(got, want),
            }
            prop_assert_eq!(tc.to_millis() as u64, ms);
        }
    }

    #[test]
    fn arbitrary_bytes_never_panic(data in prop::collection::vec(any::<u8>(), 0..200), t in 0usize..11) {
        // A valid header with an arbitrary payload of a known type.
        let codes = [*b"01", *b"02", *b"03", *b"12", *b"13", *b"20", *b"21", *b"22", *b"23", *b"24", *b"25"];
        let mut d = b"MXTP".to_vec();
        d.extend_from_slice(&codes[t]);
        d.extend_from_slice(&[0, 0, 0, 1, 0x80, (data.len() / 16) as u8, 0, 0, 0, 0, 0, 23, 0, 0, 0, 0]);
        d.extend_from_slice(&(data.len() as u16).to_be_bytes());
        d.extend_from_slice(&data);
        if let Ok(m) = Message::parse(&d) {
            let mut out = vec![0u8; m.buffer_len()];
            m.emit(&mut out).expect("emit");
            prop_assert_eq!(Message::parse(&out).expect("re-parse"), m);
        }
        let _ = Message::parse(&data);
    }
}
