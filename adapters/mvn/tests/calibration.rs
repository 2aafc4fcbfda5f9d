//! Static calibration poses from the stream: accepted when MVN's CoM is
//! still, refused while the worker moves, and usable for the SESC
//! identification of kim2021 eq. 3 (which then recovers the model's own
//! SESC vectors from CoPs equal to the CoM projection).

use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::math::RankSettings;
use ergo_core::observe::identification::{Selection, SescIdentification};
use ergo_core::observe::sesc::Sesc;
use ergo_hal_sim::suit::{Character, Script, Suit, SuitConfig, scripts};
use ergo_mvn::calibration::{CalibrationError, CalibrationPose, StaticLimits};
use ergo_mvn::mapping::{ComState, Mapping, SegmentPoses};
use ergo_mvn::{Body, CenterOfMass, Message};
use nalgebra::{SVector, UnitQuaternion, Vector2, Vector3};

fn a() -> Anthropometry<f64> {
    Anthropometry::de_leva(Sex::Male, 75.0, 1.80).expect("anthropometry")
}

/// Posture and CoM of one simulated sample, mapped onto the sagittal model.
fn observe(script: Script, t: f64) -> (Posture<f64, 5>, ComState<f64>) {
    let mut suit = Suit::new(SuitConfig {
        rate_hz: 100.0,
        characters: vec![Character {
            id: 0,
            name: "cal".into(),
            anthropometry: a(),
            script,
            props: 0,
            fingers: false,
        }],
        split_items: None,
        meta_every: 0,
        start_of_day_ms: 0,
    })
    .expect("suit");
    let model = sagittal::model(&a(), Side::Right).expect("model");
    let mapping = Mapping::sagittal(&model, Side::Right).expect("mapping");
    let (mut posture, mut com) = (None, None);
    for d in suit.sample(t).expect("sample") {
        match Message::parse(&d).expect("parse").body {
            Body::PoseQuaternion(i) => {
                posture = Some(
                    mapping
                        .posture(&SegmentPoses::from_items(i).expect("poses"))
                        .expect("posture"),
                );
            }
            Body::CenterOfMass(c) => com = Some(mapping.com(&c)),
            _ => {}
        }
    }
    (posture.expect("02"), com.expect("24"))
}

/// A held sagittal pose: hips, knees, shoulder and elbow flexed.
fn held(k: u32) -> Script {
    let s = f64::from(k);
    Box::new(move |_| {
        let mut q = SVector::<f64, { whole_body::JOINTS }>::zeros();
        for leg in [whole_body::RIGHT_LEG, whole_body::LEFT_LEG] {
            q[leg] = 0.1 + 0.3 * (0.7 * s).sin().abs();
            q[leg + 3] = 0.6 * (1.3 * s).cos().abs();
            q[leg + 4] = 0.2 * (0.9 * s).sin();
        }
        q[whole_body::RIGHT_ARM] = 1.5 * (0.4 * s).sin();
        q[whole_body::RIGHT_ARM + 3] = 1.2 * (0.8 * s).cos().abs();
        Posture {
            position: Vector3::new(0.0, 0.0, 0.95),
            orientation: UnitQuaternion::from_euler_angles(0.0, 0.2 * (0.5 * s).sin(), 0.0),
            q,
        }
    })
}

#[test]
fn static_poses_identify_the_sesc() {
    let model = sagittal::model(&a(), Side::Right).expect("model");
    let selection = Selection::<12>::structural(&model, [true, false, true]).expect("selection");
    let truth = Sesc::from_model(&model);
    let mut id = SescIdentification::new(selection, truth).expect("identification");
    for k in 0..21 {
        let (posture, com) = observe(held(k), 0.5);
        // The force plate under a static pose reads the CoM's projection.
        let kin = Kinematics::compute(&model, &posture).expect("kinematics");
        let cop = kin.com().xy();
        let pose =
            CalibrationPose::new(posture, &com, cop, &StaticLimits::default()).expect("static");
        assert!(
            pose.cop_offset() < 1e-4,
            "MVN CoM vs CoP: {}",
            pose.cop_offset()
        );
        pose.add_to(&mut id, &model).expect("add");
    }
    let identified = id.solve(&RankSettings::default()).expect("solve");
    assert_eq!(identified.rank, 12);
    assert!(
        identified.rms_residual < 1e-4,
        "{}",
        identified.rms_residual
    );
}

#[test]
fn moving_and_legacy_poses_are_refused() {
    // Mid-lift the CoM moves.
    let (posture, com) = observe(scripts::lifting(&a(), 2.0), 0.5);
    let r = CalibrationPose::new(posture, &com, Vector2::zeros(), &StaticLimits::default());
    assert!(
        matches!(r, Err(CalibrationError::NotStatic { speed, .. }) if speed > 0.02),
        "{r:?}"
    );
    let legacy = Mapping::sagittal(
        &sagittal::model(&a(), Side::Right).expect("model"),
        Side::Right,
    )
    .expect("mapping")
    .com(&CenterOfMass {
        position: [0.0, 0.0, 1.0],
        motion: None,
    });
    let r = CalibrationPose::new(posture, &legacy, Vector2::zeros(), &StaticLimits::default());
    assert!(matches!(r, Err(CalibrationError::NoComMotion)));
    let r = CalibrationPose::new(
        posture,
        &com,
        Vector2::new(f64::NAN, 0.0),
        &StaticLimits::default(),
    );
    assert!(matches!(r, Err(CalibrationError::BadCop)));
}
