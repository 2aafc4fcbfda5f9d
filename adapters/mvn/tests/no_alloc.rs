//! No allocation per datagram: a counting global allocator, armed only
//! around the calls on this thread, sees none while datagrams of every type
//! are parsed and iterated, split samples reassembled, samples mapped onto
//! both presets, and sessions with the whole-body and the two-sided
//! sagittal mapping handle a whole split sample.

use ergo_tests::alloc_count::{Counting, counted};
use std::net::IpAddr;

use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::time::Instant;
use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};
use ergo_mvn::body_mapping::SagittalPair;
use ergo_mvn::mapping::{Mapping, SegmentPoses};
use ergo_mvn::reassembly::{Outcome, Reassembler};
use ergo_mvn::session::{Disposition, Session, SessionConfig};
use ergo_mvn::{Body, Message};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Touches every decoded value so nothing is optimised away.
fn consume(m: &Message<'_>) -> f32 {
    match &m.body {
        Body::PoseQuaternion(i) => i.clone().map(|p| p.position[0] + p.orientation[0]).sum(),
        Body::JointAngles(i) => i.clone().map(|j| j.angles_deg[2]).sum(),
        Body::LinearKinematics(i) => i.clone().map(|l| l.acceleration[2]).sum(),
        Body::CenterOfMass(c) => c.position[2],
        Body::TimeCode(t) => f32::from(t.millis),
        Body::MetaData(meta) => meta.name().map_or(0.0, |n| n.len() as f32),
        _ => 0.0,
    }
}

#[test]
fn datagrams_are_handled_without_allocating() {
    let (_, n) = counted(|| std::hint::black_box(vec![1u8; 16]));
    assert_eq!(n, 1, "the counter works");

    let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    let config = |split_items| SuitConfig {
        rate_hz: 100.0,
        characters: vec![Character {
            id: 0,
            name: "worker".into(),
            anthropometry: a,
            script: scripts::lifting(&a, 2.0),
            props: 1,
            fingers: true,
        }],
        split_items,
        meta_every: 1,
        start_of_day_ms: 0,
    };
    let whole = Suit::new(config(None))
        .expect("suit")
        .sample(0.3)
        .expect("sample");
    let split = Suit::new(config(Some(16)))
        .expect("suit")
        .sample(0.3)
        .expect("sample");
    let wb = whole_body::model(&a).expect("model");
    let sag = sagittal::model(&a, Side::Right).expect("model");
    let map_wb = Mapping::whole_body(&wb).expect("mapping");
    let map_sag = Mapping::sagittal(&sag, Side::Right).expect("mapping");
    let mut buf = [0u8; 4096];
    let left = sagittal::model(&a, Side::Left).expect("model");
    let pair = SagittalPair::new(&left, &sag).expect("mapping");
    let mut whole_session = Session::new(SessionConfig::default(), map_wb, vec![0u8; 8192]);
    let mut pair_session = Session::new(SessionConfig::default(), pair, [0u8; 8192]);
    let from = Some(IpAddr::from([127, 0, 0, 1]));
    let now = Instant::from_millis(300);

    let (sum, n) = counted(|| {
        let mut sum = 0.0f32;
        for d in &whole {
            let m = Message::parse(d).expect("parse");
            sum += consume(&m);
            if let Body::PoseQuaternion(items) = &m.body {
                let poses = SegmentPoses::<f64>::from_items(items.clone()).expect("poses");
                sum += map_wb.posture(&poses).expect("posture").q.sum() as f32;
                sum += map_sag.posture(&poses).expect("posture").q.sum() as f32;
            }
            if let Body::JointAngles(items) = &m.body {
                sum += map_wb.joint_angles(items.clone()).expect("joints").sum() as f32;
            }
        }
        let mut r = Reassembler::new(&mut buf[..]);
        for d in &split {
            if let Ok(Outcome::Complete(joined)) = r.push(d) {
                sum += consume(&Message::parse(joined).expect("parse"));
            }
        }
        for d in &split {
            if whole_session.handle(d, from, now) == Disposition::Updated {
                sum += 1.0;
            }
            if pair_session.handle(d, from, now) == Disposition::Updated {
                sum += 1.0;
            }
        }
        sum
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "{n} allocations while handling datagrams");
    assert!(
        whole_session
            .latest()
            .is_some_and(|s| s.joint_angles.is_some() && s.com.is_some())
    );
    assert!(
        pair_session
            .latest()
            .is_some_and(|s| s.joint_angles.is_some() && s.com.is_some())
    );
}
