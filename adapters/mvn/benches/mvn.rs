//! Time per datagram of the MXTP parser and of the stream-to-body mapping
//! (criterion), on datagrams of the simulated suit.
//!
//! - `parse/*`: `Message::parse` (header, sizes, every float checked) and
//!   then every item decoded (`parse_decode/*`): type 02 with the 23 body
//!   segments, type 02 with gloves (63 items), type 20 (28 joints).
//! - `map/*`: a type-02 datagram to body state, parse included: `SegmentPoses` from the
//!   items plus `Mapping::posture` (base pose and joint angles), for the
//!   whole-body (f32, f64) and sagittal (f32) presets; and type 20 to joint
//!   angles.
//!
//! `cargo bench -p ergo-mvn --bench mvn`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ergo_core::Real;
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};
use ergo_mvn::mapping::{Mapping, SegmentPoses};
use ergo_mvn::{Body, Message, MessageType};

/// One sample of the suit: the type-02 and type-20 datagrams.
fn sample(fingers: bool) -> (Vec<u8>, Vec<u8>) {
    let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    let mut suit = Suit::new(SuitConfig {
        rate_hz: 120.0,
        characters: vec![Character {
            id: 0,
            name: "bench".into(),
            anthropometry: a,
            script: scripts::lifting(&a, 2.0),
            props: 0,
            fingers,
        }],
        split_items: None,
        meta_every: 0,
        start_of_day_ms: 0,
    })
    .expect("suit");
    let out = suit.sample(0.7).expect("sample");
    let of = |t: MessageType| {
        out.iter()
            .find(|d| Message::parse(d).is_ok_and(|m| m.header.message_type == t))
            .cloned()
            .expect("datagram")
    };
    (
        of(MessageType::PoseQuaternion),
        of(MessageType::JointAngles),
    )
}

/// Parses and decodes every item; returns a sum so nothing is optimised away.
fn parse_decode(d: &[u8]) -> f32 {
    match Message::parse(d).map(|m| m.body) {
        Ok(Body::PoseQuaternion(i)) => i.map(|p| p.position[2] + p.orientation[0]).sum(),
        Ok(Body::JointAngles(i)) => i.map(|j| j.angles_deg[2]).sum(),
        _ => f32::NAN,
    }
}

fn poses<T: Real>(d: &[u8]) -> SegmentPoses<T> {
    match Message::parse(d).map(|m| m.body) {
        Ok(Body::PoseQuaternion(i)) => SegmentPoses::from_items(i).expect("poses"),
        _ => unreachable!("a type-02 datagram"),
    }
}

fn bench_parse(c: &mut Criterion) {
    let (body, joints) = sample(false);
    let (gloves, _) = sample(true);
    assert_eq!((body.len(), gloves.len(), joints.len()), (760, 2040, 584));
    let mut g = c.benchmark_group("parse");
    for (name, d) in [
        ("02_23_items", &body),
        ("02_63_items", &gloves),
        ("20_28_joints", &joints),
    ] {
        g.bench_function(name, |b| b.iter(|| Message::parse(black_box(d)).is_ok()));
    }
    g.finish();
    let mut g = c.benchmark_group("parse_decode");
    for (name, d) in [
        ("02_23_items", &body),
        ("02_63_items", &gloves),
        ("20_28_joints", &joints),
    ] {
        g.bench_function(name, |b| b.iter(|| parse_decode(black_box(d))));
    }
    g.finish();
}

fn bench_map(c: &mut Criterion) {
    let (body, joints) = sample(false);
    let a32 = Anthropometry::<f32>::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    let a64 = Anthropometry::<f64>::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry");
    let wb32 = Mapping::whole_body(&whole_body::model(&a32).expect("model")).expect("mapping");
    let wb64 = Mapping::whole_body(&whole_body::model(&a64).expect("model")).expect("mapping");
    let sag32 = Mapping::sagittal(
        &sagittal::model(&a32, Side::Right).expect("model"),
        Side::Right,
    )
    .expect("mapping");
    let mut g = c.benchmark_group("map");
    g.bench_function("02_to_whole_body_f32", |b| {
        b.iter(|| wb32.posture(&poses(black_box(&body))).map(|p| p.q.sum()))
    });
    g.bench_function("02_to_whole_body_f64", |b| {
        b.iter(|| wb64.posture(&poses(black_box(&body))).map(|p| p.q.sum()))
    });
    g.bench_function("02_to_sagittal_f32", |b| {
        b.iter(|| sag32.posture(&poses(black_box(&body))).map(|p| p.q.sum()))
    });
    g.bench_function("20_to_whole_body_f32", |b| {
        b.iter(
            || match Message::parse(black_box(&joints)).map(|m| m.body) {
                Ok(Body::JointAngles(i)) => wb32.joint_angles(i).map(|q| q.sum()),
                _ => unreachable!("a type-20 datagram"),
            },
        )
    });
    g.finish();
}

criterion_group!(benches, bench_parse, bench_map);
criterion_main!(benches);
