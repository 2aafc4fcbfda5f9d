//! The joint-angle signs the presets document (`ergo_core::body::presets`),
//! checked by where a positive angle moves a hand or a foot from the
//! neutral standing pose (issue 18, 5: the docs said "adduction positive"
//! for every joint while the shoulder is abduction-positive).

use ergo_core::body::Side;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::whole_body::{
    JOINTS, LEFT_ARM, LEFT_LEG, LUMBAR, RIGHT_ARM, RIGHT_LEG,
};
use ergo_tests::subject;
use nalgebra::{SVector, Vector3};

/// (hand, heel, toe) of `side` with joint `j` at `angle` (and `bent` joints
/// set first).
fn points(
    model: &BodyModel<f64, JOINTS>,
    side: Side,
    bent: &[(usize, f64)],
    j: usize,
    angle: f64,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let mut q = SVector::<f64, JOINTS>::zeros();
    for &(k, a) in bent {
        q[k] = a;
    }
    q[j] += angle;
    let kin = Kinematics::compute(model, &Posture::new(Vector3::zeros(), q)).expect("posture");
    let (heel, toe) = kin.heel_toe(side).expect("foot");
    (kin.hand(side).expect("hand"), heel, toe)
}

/// How a positive angle of joint `j` moves the hand, heel and toe.
fn moves(
    side: Side,
    bent: &[(usize, f64)],
    j: usize,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let model = subject::whole_body::<f64>().expect("model");
    let (h0, e0, t0) = points(&model, side, bent, j, 0.0);
    let (h1, e1, t1) = points(&model, side, bent, j, 0.3);
    (h1 - h0, e1 - e0, t1 - t0)
}

#[test]
fn arm_signs() {
    for side in Side::BOTH {
        let arm = if side == Side::Right {
            RIGHT_ARM
        } else {
            LEFT_ARM
        };
        // Lateral is −y on the right, +y on the left.
        let out = if side == Side::Right { -1.0 } else { 1.0 };
        let (hand, _, _) = moves(side, &[], arm);
        assert!(
            hand.x > 0.0 && hand.z > 0.0,
            "{side:?} shoulder flexion: hand {hand}"
        );
        let (hand, _, _) = moves(side, &[], arm + 1);
        assert!(
            hand.y * out > 0.0 && hand.z > 0.0,
            "{side:?} shoulder abduction: hand {hand}"
        );
        // Internal rotation, with the elbow bent 90°: the forearm swings in.
        let (hand, _, _) = moves(side, &[(arm + 3, core::f64::consts::FRAC_PI_2)], arm + 2);
        assert!(
            hand.y * out < 0.0,
            "{side:?} shoulder internal rotation: hand {hand}"
        );
        let (hand, _, _) = moves(side, &[], arm + 3);
        assert!(
            hand.x > 0.0 && hand.z > 0.0,
            "{side:?} elbow flexion: hand {hand}"
        );
    }
}

#[test]
fn leg_signs() {
    for side in Side::BOTH {
        let leg = if side == Side::Right {
            RIGHT_LEG
        } else {
            LEFT_LEG
        };
        let out = if side == Side::Right { -1.0 } else { 1.0 };
        let (_, heel, _) = moves(side, &[], leg);
        assert!(heel.x > 0.0, "{side:?} hip flexion: heel {heel}");
        let (_, heel, _) = moves(side, &[], leg + 1);
        assert!(heel.y * out < 0.0, "{side:?} hip adduction: heel {heel}");
        let (_, heel, toe) = moves(side, &[], leg + 2);
        let turn = toe - heel;
        assert!(
            turn.y * out < 0.0,
            "{side:?} hip internal rotation: toe against heel {turn}"
        );
        let (_, heel, _) = moves(side, &[], leg + 3);
        assert!(
            heel.x < 0.0 && heel.z > 0.0,
            "{side:?} knee flexion: heel {heel}"
        );
        let (_, heel, toe) = moves(side, &[], leg + 4);
        assert!(
            (toe - heel).z > 0.0,
            "{side:?} ankle dorsiflexion: toe against heel {}",
            toe - heel
        );
    }
}

#[test]
fn lumbar_signs() {
    // With both arms raised forward (90° of shoulder flexion) the hands are
    // above the lumbar joint and go where the upper body goes.
    let raised = [
        (RIGHT_ARM, core::f64::consts::FRAC_PI_2),
        (LEFT_ARM, core::f64::consts::FRAC_PI_2),
    ];
    // Lateral bending to the left: both hands move left (+y).
    for side in Side::BOTH {
        let (hand, _, _) = moves(side, &raised, LUMBAR + 1);
        assert!(hand.y > 0.0, "{side:?} lumbar bending: hand {hand}");
    }
    // Axial rotation to the left (arms hanging): the right hand comes
    // forward, the left goes back.
    let (right, _, _) = moves(Side::Right, &[], LUMBAR + 2);
    let (left, _, _) = moves(Side::Left, &[], LUMBAR + 2);
    assert!(
        right.x > 0.0 && left.x < 0.0,
        "lumbar rotation: {right} {left}"
    );
    // Flexion: the raised hands come forward and down.
    let (hand, _, _) = moves(Side::Right, &raised, LUMBAR);
    assert!(hand.x > 0.0 && hand.z < 0.0, "lumbar flexion: hand {hand}");
}
