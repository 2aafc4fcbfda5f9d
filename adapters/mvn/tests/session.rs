//! The sans-IO session with the two-sided sagittal mapping: one sample
//! publishes both sides, each exactly what that side's own mapping gives,
//! so the controller picks its hand from the same state and nothing about
//! the hand flows back into the session.

use std::net::IpAddr;

use ergo_core::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::presets::sagittal;
use ergo_core::time::{Duration, Instant};
use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};
use ergo_mvn::body_mapping::SagittalPair;
use ergo_mvn::items::QuatPose;
use ergo_mvn::mapping::{Alignment, Mapping, SegmentPoses};
use ergo_mvn::session::{Disposition, Session, SessionConfig};
use ergo_mvn::{Body, Message};
use nalgebra::{UnitQuaternion, Vector3};

fn suit() -> (Suit, Anthropometry<f64>) {
    let a = Anthropometry::de_leva(Sex::Female, 62.0, 1.66).expect("anthropometry");
    let suit = Suit::new(SuitConfig {
        rate_hz: 60.0,
        characters: vec![Character {
            id: 3,
            name: "worker".into(),
            anthropometry: a,
            script: scripts::lifting(&a, 2.0),
            props: 0,
            fingers: false,
        }],
        split_items: None,
        meta_every: 0,
        start_of_day_ms: 0,
    })
    .expect("suit");
    (suit, a)
}

#[test]
fn a_sample_publishes_both_sides_each_with_its_own_mapping() {
    let (mut suit, a) = suit();
    let models = Side::BOTH.map(|s| sagittal::model(&a, s).expect("model"));
    let [left, right] = &models;
    let mut pair = SagittalPair::new(left, right).expect("mapping");
    let alignment = Alignment {
        rotation: UnitQuaternion::from_euler_angles(0.0, 0.0, 0.4),
        translation: Vector3::new(1.0, -0.5, 0.0),
    };
    pair.set_alignment(alignment);
    let own = Side::BOTH.map(|s| {
        let mut m = Mapping::sagittal(&models[s.index()], s).expect("mapping");
        m.alignment = alignment;
        m
    });
    let config = SessionConfig {
        character: 3,
        ..SessionConfig::default()
    };
    let mut session = Session::new(config, pair, [0u8; 2048]);
    let from = Some(IpAddr::from([127, 0, 0, 1]));
    for k in 0..20 {
        let t = f64::from(k) * suit.period();
        let now = Instant::from_micros((t * 1e6) as u64);
        let sample = suit.sample(t).expect("sample");
        let updates = sample
            .iter()
            .filter(|d| session.handle(d, from, now) == Disposition::Updated)
            .count();
        assert_eq!(updates, 1);
        let state = session.latest().expect("state");
        assert_eq!((state.character, state.received), (3, now));
        for d in &sample {
            match Message::parse(d).expect("parse").body {
                Body::PoseQuaternion(items) => {
                    let poses = SegmentPoses::from_items(items).expect("poses");
                    for s in Side::BOTH {
                        let p = own[s.index()].posture(&poses).expect("posture");
                        assert_eq!(state.posture_of(s).q, p.q, "{s:?}");
                        assert_eq!(state.posture_of(s).position, p.position, "{s:?}");
                    }
                }
                Body::JointAngles(items) => {
                    for s in Side::BOTH {
                        let q = own[s.index()].joint_angles(items.clone()).expect("angles");
                        assert_eq!(state.joint_angles_of(s), Some(&q), "{s:?}");
                    }
                }
                _ => {}
            }
        }
        let com = state.com.expect("type 24 attached");
        assert!((com.position - alignment.point(&com_mvn(&sample))).norm() < 1e-12);
    }
    assert!(
        session
            .fresh(Duration::from_millis(20), Instant::from_millis(330))
            .is_some()
    );
}

/// The type-24 position of a sample, in MVN's frame.
fn com_mvn(sample: &[Vec<u8>]) -> Vector3<f64> {
    sample
        .iter()
        .find_map(|d| match Message::parse(d).ok()?.body {
            Body::CenterOfMass(c) => Some(Vector3::from(c.position.map(f64::from))),
            _ => None,
        })
        .expect("a type-24 datagram")
}

/// An edit of a sample's pose items.
type Edit = dyn Fn(&mut Vec<QuatPose>);

/// A type-02 datagram of the suit, its items edited by `edit` and its header
/// counts set to 23 body segments, no props and no fingers, re-emitted.
fn edited_pose(suit: &mut Suit, t: f64, edit: &Edit) -> Vec<u8> {
    let sample = suit.sample(t).expect("sample");
    for d in &sample {
        let m = Message::parse(d).expect("parse");
        if let Body::PoseQuaternion(items) = m.body {
            let mut items: Vec<_> = items.collect();
            edit(&mut items);
            let mut header = m.header;
            (header.body_segments, header.props, header.fingers) = (23, 0, 0);
            let mut buf = vec![0u8; 24 + items.len() * 32];
            let n = Message::emit_items(&header, &items, &mut buf).expect("emit");
            buf.truncate(n);
            return buf;
        }
    }
    panic!("no type-02 datagram");
}

#[test]
fn pose_samples_that_contradict_their_header_are_refused_and_counted() {
    // Issue 18, 10: IDs from 0 (every segment shifted by one), a repeated
    // ID, and 65 items with no props and no fingers were all mapped.
    let (mut suit, a) = suit();
    let models = Side::BOTH.map(|s| sagittal::model(&a, s).expect("model"));
    let [left, right] = &models;
    let pair = SagittalPair::new(left, right).expect("mapping");
    let config = SessionConfig {
        character: 3,
        ..SessionConfig::default()
    };
    let mut session = Session::new(config, pair, [0u8; 4096]);
    let from = Some(IpAddr::from([127, 0, 0, 1]));
    let shifted = |items: &mut Vec<QuatPose>| items.iter_mut().for_each(|i| i.segment -= 1);
    let repeated = |items: &mut Vec<QuatPose>| items[5].segment = 5;
    let too_many = |items: &mut Vec<QuatPose>| {
        let first = items[0];
        items.extend((0..42).map(|k| QuatPose {
            segment: 24 + k,
            ..first
        }));
    };
    let cases: [&Edit; 3] = [&shifted, &repeated, &too_many];
    for (k, edit) in cases.into_iter().enumerate() {
        let t = f64::from(k as u32) * suit.period();
        let d = edited_pose(&mut suit, t, edit);
        let now = Instant::from_micros((t * 1e6) as u64);
        assert_eq!(
            session.handle(&d, from, now),
            Disposition::Dropped,
            "case {k}"
        );
        assert_eq!(session.stats().inconsistent, k as u64 + 1, "case {k}");
    }
    assert!(session.latest().is_none());
    // The same sample unedited, with its header's counts, is mapped.
    let t = 3.0 * suit.period();
    let d = edited_pose(&mut suit, t, &|_| {});
    let now = Instant::from_micros((t * 1e6) as u64);
    assert_eq!(session.handle(&d, from, now), Disposition::Updated);
}
