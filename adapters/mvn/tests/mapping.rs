//! Joint angles recovered from simulated segment poses equal the angles
//! that generated them (≤ 1e-5 rad in f32), and the CoM of the mapped body
//! state equals the streamed type-24 CoM (ergo-core's model CoM).
//!
//! The simulated suit (`ergo-hal-sim`) builds segment poses forward from
//! ergo-core's kinematics with its own segment-to-link table; ergo-mvn
//! inverts them with its decomposition: two independent paths.

use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_hal_sim::suit::{Character, Script, Suit, SuitConfig, scripts};
use ergo_mvn::mapping::{Mapping, SegmentPoses};
use ergo_mvn::{Body, Message};
use nalgebra::{SVector, UnitQuaternion, Vector3};

const MASS: f64 = 75.0;
const STATURE: f64 = 1.80;

fn suit(script: Script) -> Suit {
    let a = Anthropometry::de_leva(Sex::Male, MASS, STATURE).expect("anthropometry");
    Suit::new(SuitConfig {
        rate_hz: 120.0,
        characters: vec![Character {
            id: 0,
            name: "worker".into(),
            anthropometry: a,
            script,
            props: 1,
            fingers: true,
        }],
        split_items: None,
        meta_every: 0,
        start_of_day_ms: 0,
    })
    .expect("suit")
}

/// A posture that moves every joint, away from gimbal lock (|second angle| < 1).
fn random_posture(k: u32) -> Posture<f64, { whole_body::JOINTS }> {
    let s = f64::from(k);
    let q = SVector::from_fn(|i, _| {
        let f = (i as f64 + 1.0) * 0.7 + s * 1.3;
        0.9 * f.sin()
    });
    Posture {
        position: Vector3::new(0.1 * s.sin(), -0.2, 0.95),
        orientation: UnitQuaternion::from_euler_angles(0.2 * s.cos(), 0.3 * s.sin(), 1.0 + s),
        q,
    }
}

struct Decoded {
    poses: SegmentPoses<f32>,
    joints: Vec<ergo_mvn::JointAngle>,
    com: ergo_mvn::CenterOfMass,
}

fn decode(datagrams: &[Vec<u8>]) -> Decoded {
    let (mut poses, mut joints, mut com) = (None, None, None);
    for d in datagrams {
        match Message::parse(d).expect("parse").body {
            Body::PoseQuaternion(items) => {
                poses = Some(SegmentPoses::from_items(items).expect("poses"))
            }
            Body::JointAngles(items) => joints = Some(items.collect()),
            Body::CenterOfMass(c) => com = Some(c),
            _ => {}
        }
    }
    Decoded {
        poses: poses.expect("02"),
        joints: joints.expect("20"),
        com: com.expect("24"),
    }
}

fn anthropometry32() -> Anthropometry<f32> {
    Anthropometry::de_leva(Sex::Male, MASS as f32, STATURE as f32).expect("anthropometry")
}

#[test]
fn whole_body_angles_and_com_from_segment_poses() {
    let mut worst = 0.0f64;
    for k in 0..20 {
        let mut suit = suit(Box::new(move |_| random_posture(k)));
        let d = decode(&suit.sample(0.5).expect("sample"));
        let truth = random_posture(k);
        let model = whole_body::model(&anthropometry32()).expect("model");
        let mapping = Mapping::whole_body(&model).expect("mapping");
        let p = mapping.posture(&d.poses).expect("posture");
        for i in 0..whole_body::JOINTS {
            let err = (f64::from(p.q[i]) - truth.q[i]).abs();
            assert!(err <= 1e-5, "posture {k}, joint {i}: error {err:e} rad");
            worst = worst.max(err);
        }
        let base = p.position.cast::<f64>() - truth.position;
        assert!(base.norm() < 1e-6, "base position {base:?}");
        let angle = p.orientation.cast::<f64>().angle_to(&truth.orientation);
        assert!(angle < 1e-5, "base orientation off by {angle:e} rad");
        // The CoM of the mapped state equals the streamed one.
        let kin = Kinematics::compute(&model, &p).expect("kinematics");
        let streamed = mapping.com(&d.com).position;
        let err = (kin.com() - streamed).norm();
        assert!(err < 2e-5, "posture {k}: CoM differs by {err:e} m");
        // Type 20 gives the same angles (through the documented convention).
        let q20 = mapping
            .joint_angles(d.joints.iter().copied())
            .expect("joints");
        assert!((q20 - p.q).amax() < 2e-5, "posture {k}: type 20 vs 02");
    }
    eprintln!("largest joint-angle error over 20 postures: {worst:e} rad");
}

#[test]
fn sagittal_angles_and_com_from_a_planar_lift() {
    // A lift in the sagittal plane: only flexion joints move, both legs alike,
    // the left arm hangs, the lumbar joint is straight (the sagittal model has none).
    let planar = |t: f64| {
        let mut q = SVector::<f64, { whole_body::JOINTS }>::zeros();
        let s = 0.5 - 0.5 * (t * 2.0).cos();
        for leg in [whole_body::RIGHT_LEG, whole_body::LEFT_LEG] {
            q[leg] = 0.8 * s;
            q[leg + 3] = 1.1 * s;
            q[leg + 4] = 0.3 * s;
        }
        q[whole_body::RIGHT_ARM] = 1.4 * s - 0.2;
        q[whole_body::RIGHT_ARM + 3] = 1.5 - s;
        Posture {
            position: Vector3::new(0.05, 0.0, 0.9),
            orientation: UnitQuaternion::from_euler_angles(0.0, 0.1 * s, 0.0),
            q,
        }
    };
    for k in 0..10 {
        let t = f64::from(k) * 0.37;
        let mut suit = suit(Box::new(planar));
        let d = decode(&suit.sample(t).expect("sample"));
        let model = sagittal::model(&anthropometry32(), Side::Right).expect("model");
        let mapping = Mapping::sagittal(&model, Side::Right).expect("mapping");
        let p = mapping.posture(&d.poses).expect("posture");
        let w = planar(t).q;
        let truth = [
            w[whole_body::RIGHT_LEG],
            w[whole_body::RIGHT_LEG + 3],
            w[whole_body::RIGHT_LEG + 4],
            w[whole_body::RIGHT_ARM],
            w[whole_body::RIGHT_ARM + 3],
        ];
        for (i, want) in truth.iter().enumerate() {
            let err = (f64::from(p.q[i]) - want).abs();
            assert!(err <= 1e-5, "t = {t}, joint {i}: error {err:e} rad");
        }
        let kin = Kinematics::compute(&model, &p).expect("kinematics");
        let err = (kin.com() - mapping.com(&d.com).position).norm();
        assert!(err < 2e-5, "t = {t}: CoM differs by {err:e} m");
        let q20 = mapping
            .joint_angles(d.joints.iter().copied())
            .expect("joints");
        assert!((q20 - p.q).amax() < 2e-5, "t = {t}: type 20 vs 02");
    }
}

#[test]
fn lifting_script_keeps_the_feet_on_the_ground() {
    let a = Anthropometry::de_leva(Sex::Male, MASS, STATURE).expect("anthropometry");
    let model = whole_body::model(&a).expect("model");
    let script = scripts::lifting(&a, 4.0);
    for k in 0..9 {
        let kin = Kinematics::compute(&model, &script(f64::from(k) * 0.5)).expect("kinematics");
        for side in Side::BOTH {
            let (heel, toe) = kin.heel_toe(side).expect("foot");
            assert!(
                heel.z.abs() < 1e-9 && toe.z.abs() < 1e-9,
                "{side:?} foot at {heel:?} {toe:?}"
            );
        }
    }
}

#[test]
fn cop_from_the_streamed_com() {
    use ergo_core::body::environment::Environment;
    use ergo_mvn::{CenterOfMass, ComMotion};
    let env = Environment::<f64>::default();
    let model = whole_body::model(&Anthropometry::de_leva(Sex::Male, MASS, STATURE).expect("a"))
        .expect("model");
    let mapping = Mapping::whole_body(&model).expect("mapping");
    let c = CenterOfMass {
        position: [0.05, -0.01, 1.0],
        motion: Some(ComMotion {
            velocity: [0.0; 3],
            acceleration: [0.981, 0.0, 0.0],
        }),
    };
    // kim2021 eq. 1: x = 0.05 − 1.0 / 9.81 · 0.981 = −0.05.
    let cop = mapping
        .com(&c)
        .cop(&env)
        .expect("acceleration present")
        .expect("cop");
    assert!(
        (cop.x - (-0.05)).abs() < 1e-6 && (cop.y - (-0.01)).abs() < 1e-6,
        "{cop:?}"
    );
    let legacy = CenterOfMass { motion: None, ..c };
    assert!(mapping.com(&legacy).cop(&env).is_none());
    // The alignment moves MVN's frame into ergo's world.
    let mut shifted = mapping;
    shifted.alignment.translation = Vector3::new(1.0, 2.0, 0.0);
    let cop = shifted.com(&c).cop(&env).expect("acc").expect("cop");
    assert!(
        (cop.x - 0.95).abs() < 1e-6 && (cop.y - 1.99).abs() < 1e-6,
        "{cop:?}"
    );
}

#[test]
fn alignment_moves_the_base_and_leaves_the_joint_angles() {
    let mut suit = suit(Box::new(|_| random_posture(3)));
    let d = decode(&suit.sample(0.0).expect("sample"));
    let model = whole_body::model(&anthropometry32()).expect("model");
    let mut mapping = Mapping::whole_body(&model).expect("mapping");
    let plain = mapping.posture(&d.poses).expect("posture");
    mapping.alignment.rotation = UnitQuaternion::from_euler_angles(0.0, 0.0, 1.2);
    mapping.alignment.translation = Vector3::new(-1.0, 0.5, 0.0);
    let moved = mapping.posture(&d.poses).expect("posture");
    assert!((moved.q - plain.q).amax() < 1e-6);
    let want = mapping.alignment.rotation * plain.position + mapping.alignment.translation;
    assert!((moved.position - want).norm() < 1e-5);
    let angle = moved
        .orientation
        .angle_to(&(mapping.alignment.rotation * plain.orientation));
    assert!(angle < 1e-5);
}

mod property {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Any posture away from gimbal lock (second angle of each 3-DoF
        /// group within ±1.4 rad): the angles come back within 1e-5 rad in f32.
        #[test]
        fn whole_body_angles_round_trip(
            q in prop::array::uniform23(-1.4f64..1.4),
            yaw in -3.1f64..3.1, pitch in -0.5f64..0.5, roll in -0.5f64..0.5,
        ) {
            let truth = Posture {
                position: Vector3::new(0.3, -0.2, 0.9),
                orientation: UnitQuaternion::from_euler_angles(roll, pitch, yaw),
                q: SVector::from(q),
            };
            let mut suit = suit(Box::new(move |_| truth));
            let d = decode(&suit.sample(0.0).expect("sample"));
            let model = whole_body::model(&anthropometry32()).expect("model");
            let p = Mapping::whole_body(&model).expect("mapping").posture(&d.poses).expect("posture");
            let err = (p.q.cast::<f64>() - truth.q).amax();
            prop_assert!(err <= 1e-5, "error {err:e} rad");
        }
    }
}
