//! Properties of the posture optimiser: the paper's finding (kim2021 §4,
//! §5), warm starts on a slowly moving problem, infeasibility reports, the
//! whole-body model with both feet planted.

use ergo_core::cop::Stance;
use ergo_core::kinematics::{Kinematics, Posture};
use ergo_core::load::Tool;
use ergo_core::model::{BodyModel, Side};
use ergo_core::muscle::ArmMuscles;
use ergo_core::optimal_posture::{
    ArmCapacity, CapacityTerm, Kind, Optimizer, PartBox, Problem, Settings, Start, Status,
    TorqueLimits,
};
use ergo_core::presets::{arm, whole_body};
use ergo_core::sesc::Sesc;
use ergo_core::workspace::{ArmRange, DEFAULT_GRID, scan};
use ergo_tests::subject;
use nalgebra::{SVector, Vector3};

fn deg(d: [f64; 5]) -> SVector<f64, 5> {
    SVector::from(d.map(f64::to_radians))
}

fn sagittal_max(arm: &BodyModel<f64, 4>, muscles: &ArmMuscles<f64>) -> f64 {
    let mut range = ArmRange::sampled();
    range.upper[1] = 0.0;
    range.lower[2] = 0.0;
    range.upper[2] = 0.0;
    let mut kin = Kinematics::new(arm);
    scan(
        &mut kin,
        &Posture::zero(),
        Side::Right,
        [0, 1, 2, 3],
        muscles,
        &range,
        &DEFAULT_GRID,
        &mut [],
    )
    .expect("scan")
    .max
}

/// kim2021 Fig. 5-7: with a 3.4 kg tool and M̃ ≥ 80 %, the optimum has a
/// higher capacity than every REBA-risky posture and a lower summed
/// overloading torque than the worst of them; without the capacity
/// constraint the summed torque drops further.
#[test]
fn the_papers_trade_off_is_reproduced() {
    let model = subject::sagittal::<f64>().expect("model");
    let arm = subject::arm::<f64>().expect("arm");
    let muscles = ArmMuscles::mobl().expect("muscles");
    let sesc = Sesc::from_model(&model);
    let tool = Tool::new(3.4, Vector3::zeros()).expect("tool");
    let mut p = Problem::new(
        &model,
        &sesc,
        Side::Right,
        tool,
        Stance::Single(Side::Right),
        TorqueLimits::sagittal(),
    );
    p.lower = deg([-20.0, 0.0, -30.0, 0.0, 10.0]);
    p.upper = deg([90.0, 120.0, 30.0, 90.0, 120.0]);
    p.part_box = Some(PartBox {
        lower: Vector3::new(0.25, -1.0, 0.8),
        upper: Vector3::new(0.7, 1.0, 1.5),
    });
    let capacity = ArmCapacity {
        model: &arm,
        muscles: &muscles,
        joints: ArmCapacity::<f64>::SAGITTAL,
        max: sagittal_max(&arm, &muscles),
        term: CapacityTerm::AtLeast(0.8),
    };
    p.capacity = Some(capacity);
    // The paper gives its six configurations (Fig. 5) as pictures, not
    // angles. These are REBA-risky postures in their spirit (upper arm
    // beyond 45° or elbow outside 60-100°, trunk or legs bent) whose capacity
    // is below the threshold, as all six of the paper's were (Table 1).
    // (Flexion 60-70° with the elbow beyond 110° is REBA-risky too, yet has
    // M̃ above 0.85 in this model.)
    let risky = [
        [0.0, 0.0, 0.0, 80.0, 20.0],
        [30.0, 0.0, 0.0, 90.0, 10.0],
        [0.0, 0.0, 0.0, 85.0, 50.0],
        [10.0, 0.0, 0.0, 20.0, 40.0],
        [20.0, 30.0, 10.0, 10.0, 115.0],
        [45.0, 10.0, 5.0, 50.0, 30.0],
        [0.0, 0.0, 0.0, 5.0, 15.0],
    ];
    let mut opt = Optimizer::<f64, 5, 8>::new(Settings::default()).expect("optimiser");
    let start = Posture::standing(&model, Side::Right, &deg(risky[0])).expect("start");
    let with = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert_eq!(with.status, Status::Converged, "{:?}", with.info);
    let sum = |t: &SVector<f64, 5>| t.abs().sum();
    let mut worst: f64 = 0.0;
    for q in risky {
        let s = Posture::standing(&model, Side::Right, &deg(q)).expect("posture");
        let a = opt.solve(&p, &s, Start::Cold).expect("assess").before;
        let m = a.capacity.expect("capacity");
        assert!(with.after.capacity.expect("capacity") > m, "{q:?}: {m}");
        worst = worst.max(sum(&a.torques));
    }
    assert!(
        sum(&with.after.torques) < worst,
        "{} vs {worst}",
        sum(&with.after.torques)
    );
    p.capacity = None;
    let without = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert_eq!(without.status, Status::Converged);
    assert!(
        sum(&without.after.torques) < sum(&with.after.torques),
        "{} vs {}",
        sum(&without.after.torques),
        sum(&with.after.torques)
    );
    // The discussion's variant: capacity as a weighted objective term.
    p.capacity = Some(ArmCapacity {
        term: CapacityTerm::Objective(50.0),
        ..capacity
    });
    let term = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert!(term.info.feasible);
    assert!(term.after.capacity > without.after.capacity);
}

#[test]
fn warm_starts_on_a_slowly_moving_problem_take_few_iterations() {
    let model = subject::sagittal::<f64>().expect("model");
    let sesc = Sesc::from_model(&model);
    let tool = Tool::new(3.4, Vector3::zeros()).expect("tool");
    let mut p = Problem::new(
        &model,
        &sesc,
        Side::Right,
        tool,
        Stance::Single(Side::Right),
        TorqueLimits::sagittal(),
    );
    p.lower = deg([-20.0, 0.0, -30.0, 0.0, 10.0]);
    p.upper = deg([90.0, 120.0, 30.0, 90.0, 120.0]);
    let mut opt = Optimizer::<f64, 5, 8>::new(Settings::default()).expect("optimiser");
    let mut total = 0;
    for k in 0..50 {
        let x = 0.3 + 0.002 * k as f64;
        p.part_box = Some(PartBox {
            lower: Vector3::new(x, -1.0, 0.8),
            upper: Vector3::new(x + 0.1, 1.0, 1.5),
        });
        let q = deg([10.0, 10.0, 5.0, 60.0, 80.0 - 0.2 * k as f64]);
        let start = Posture::standing(&model, Side::Right, &q).expect("start");
        let s = opt
            .solve(&p, &start, if k == 0 { Start::Cold } else { Start::Warm })
            .expect("solve");
        assert_eq!(s.status, Status::Converged, "{k}: {:?}", s.info);
        if k > 0 {
            total += s.info.iterations;
        }
    }
    assert!(total <= 49 * 3, "{total} iterations over 49 warm solves");
}

#[test]
fn infeasible_constraints_are_named() {
    let model = subject::sagittal::<f64>().expect("model");
    let arm = subject::arm::<f64>().expect("arm");
    let muscles = ArmMuscles::mobl().expect("muscles");
    let sesc = Sesc::from_model(&model);
    let tool = Tool::new(3.4, Vector3::zeros()).expect("tool");
    let mut p = Problem::new(
        &model,
        &sesc,
        Side::Right,
        tool,
        Stance::Single(Side::Right),
        TorqueLimits::sagittal(),
    );
    p.lower = deg([-20.0, 0.0, -30.0, 0.0, 10.0]);
    p.upper = deg([90.0, 120.0, 30.0, 90.0, 120.0]);
    let start =
        Posture::standing(&model, Side::Right, &deg([0.0, 0.0, 0.0, 45.0, 90.0])).expect("start");
    let mut opt = Optimizer::<f64, 5, 8>::new(Settings::default()).expect("optimiser");
    // The part 2 m in front of the worker: out of reach.
    p.part_box = Some(PartBox {
        lower: Vector3::new(2.0, -1.0, 0.8),
        upper: Vector3::new(2.5, 1.0, 1.5),
    });
    let s = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert_eq!(s.status, Status::Infeasible, "{:?}", s.info);
    assert!(
        opt.violated().any(|k| k == Kind::PartBox(0)),
        "{:?}",
        opt.violated().collect::<Vec<_>>()
    );
    // M̃ ≥ 1.5 cannot hold: M̃ ≤ 1 by definition.
    p.part_box = None;
    p.capacity = Some(ArmCapacity {
        model: &arm,
        muscles: &muscles,
        joints: ArmCapacity::<f64>::SAGITTAL,
        max: sagittal_max(&arm, &muscles),
        term: CapacityTerm::AtLeast(1.5),
    });
    let s = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert_eq!(s.status, Status::Infeasible, "{:?}", s.info);
    assert!(opt.violated().any(|k| k == Kind::Capacity));
}

#[test]
fn whole_body_keeps_both_feet_planted() {
    let a = subject::anthropometry::<f64>().expect("anthropometry");
    let model = subject::whole_body::<f64>().expect("model");
    let arm_model = arm::model(&a, Side::Right).expect("arm");
    let muscles = ArmMuscles::mobl().expect("muscles");
    let sesc = Sesc::from_model(&model);
    let tool = Tool::new(3.4, Vector3::zeros()).expect("tool");
    let mut p = Problem::new(
        &model,
        &sesc,
        Side::Right,
        tool,
        Stance::Double,
        TorqueLimits::whole_body(),
    );
    let mut lower = SVector::<f64, 23>::repeat(-0.5);
    let mut upper = SVector::<f64, 23>::repeat(0.5);
    for leg in [whole_body::RIGHT_LEG, whole_body::LEFT_LEG] {
        lower[leg + 3] = 0.0;
        upper[leg + 3] = 2.0;
        upper[leg] = 1.5;
    }
    for i in 0..4 {
        lower[whole_body::RIGHT_ARM + i] = [0.0, 0.0, -0.78, 0.17][i];
        upper[whole_body::RIGHT_ARM + i] = [1.57, 1.57, 0.78, 2.09][i];
    }
    p.lower = lower;
    p.upper = upper;
    let mut kin = Kinematics::new(&arm_model);
    let max = scan(
        &mut kin,
        &Posture::zero(),
        Side::Right,
        [0, 1, 2, 3],
        &muscles,
        &ArmRange::sampled(),
        &DEFAULT_GRID,
        &mut [],
    )
    .expect("scan")
    .max;
    p.capacity = Some(ArmCapacity {
        model: &arm_model,
        muscles: &muscles,
        joints: ArmCapacity::<f64>::whole_body(Side::Right),
        max,
        term: CapacityTerm::AtLeast(0.8),
    });
    let mut q = SVector::<f64, 23>::zeros();
    q[whole_body::RIGHT_ARM] = 1.2;
    q[whole_body::RIGHT_ARM + 1] = 0.3;
    q[whole_body::RIGHT_ARM + 3] = 0.5;
    q[whole_body::LUMBAR] = 0.3;
    let start = Posture::standing(&model, Side::Right, &q).expect("start");
    let feet = |posture: &Posture<f64, 23>| {
        let k = Kinematics::compute(&model, posture).expect("kin");
        Side::BOTH.map(|s| k.heel_toe(s).expect("foot"))
    };
    // The default budget of 30 iterations ends a few per mille above the
    // converged objective (67 iterations); the posture is feasible either way.
    let mut opt = Optimizer::<f64, 23, 20>::new(Settings::default()).expect("optimiser");
    let s = opt.solve(&p, &start, Start::Cold).expect("solve");
    println!(
        "{:?} {:?} objective {} -> {}",
        s.status, s.info, s.before.objective, s.after.objective
    );
    assert!(s.info.feasible, "{:?} {:?}", s.status, s.info);
    assert!(s.after.objective < s.before.objective);
    assert!(s.after.capacity.expect("capacity") >= 0.8 - 1e-6);
    let (a, b) = (feet(&start), feet(&s.posture));
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.0 - y.0).norm() < 1e-5 && (x.1 - y.1).norm() < 1e-5,
            "{x:?} vs {y:?}"
        );
    }
}

/// The optimiser in f32 (an M4-class board) reaches the f64 optimum's
/// objective within 1 % and keeps the constraints within its tolerance.
#[test]
fn f32_agrees_with_f64() {
    fn solve<T: ergo_core::Real>() -> (f64, bool, Status) {
        let model = subject::sagittal::<T>().expect("model");
        let arm = subject::arm::<T>().expect("arm");
        let muscles = ArmMuscles::<T>::mobl().expect("muscles");
        let sesc = Sesc::from_model(&model);
        let r = |x: f64| ergo_core::real::<T>(x);
        let d = |v: [f64; 5]| SVector::<T, 5>::from(v.map(|x| r(x.to_radians())));
        let tool = Tool::new(r(3.4), Vector3::zeros()).expect("tool");
        let mut p = Problem::new(
            &model,
            &sesc,
            Side::Right,
            tool,
            Stance::Single(Side::Right),
            TorqueLimits::sagittal(),
        );
        p.lower = d([-20.0, 0.0, -30.0, 0.0, 10.0]);
        p.upper = d([90.0, 120.0, 30.0, 90.0, 120.0]);
        p.part_box = Some(PartBox {
            lower: Vector3::new(r(0.25), r(-1.0), r(0.8)),
            upper: Vector3::new(r(0.7), r(1.0), r(1.5)),
        });
        let mut range = ArmRange::sampled();
        range.upper[1] = T::zero();
        range.lower[2] = T::zero();
        range.upper[2] = T::zero();
        let mut kin = Kinematics::new(&arm);
        let max = scan(
            &mut kin,
            &Posture::zero(),
            Side::Right,
            [0, 1, 2, 3],
            &muscles,
            &range,
            &DEFAULT_GRID,
            &mut [],
        )
        .expect("scan")
        .max;
        p.capacity = Some(ArmCapacity {
            model: &arm,
            muscles: &muscles,
            joints: ArmCapacity::<T>::SAGITTAL,
            max,
            term: CapacityTerm::AtLeast(r(0.8)),
        });
        let start = Posture::standing(&model, Side::Right, &d([10.0, 20.0, 10.0, 45.0, 90.0]))
            .expect("start");
        let mut opt = Optimizer::<T, 5, 8>::new(Settings::default()).expect("optimiser");
        let s = opt.solve(&p, &start, Start::Cold).expect("solve");
        (
            ergo_tests::oracle::f64_of(s.after.objective),
            s.info.feasible,
            s.status,
        )
    }
    let (a, fa, sa) = solve::<f64>();
    let (b, fb, sb) = solve::<f32>();
    println!("f64 {a} {sa:?}, f32 {b} {sb:?}");
    assert!(fa && fb);
    assert!((a - b).abs() <= 0.01 * a, "f64 {a} vs f32 {b}");
}

/// A tool axis held within 10° of horizontal-forward: the optimum keeps it
/// there, the unconstrained optimum does not, and the constraint costs
/// objective.
#[test]
fn hand_orientation_is_held() {
    use ergo_core::optimal_posture::HandOrientation;
    let model = subject::sagittal::<f64>().expect("model");
    let sesc = Sesc::from_model(&model);
    let tool = Tool::new(3.4, Vector3::zeros()).expect("tool");
    let mut p = Problem::new(
        &model,
        &sesc,
        Side::Right,
        tool,
        Stance::Single(Side::Right),
        TorqueLimits::sagittal(),
    );
    p.lower = deg([-20.0, 0.0, -30.0, 0.0, 10.0]);
    p.upper = deg([90.0, 120.0, 30.0, 90.0, 120.0]);
    p.part_box = Some(PartBox {
        lower: Vector3::new(0.25, -1.0, 0.8),
        upper: Vector3::new(0.7, 1.0, 1.5),
    });
    let start = Posture::standing(&model, Side::Right, &deg([10.0, 20.0, 10.0, 45.0, 90.0]))
        .expect("start");
    let mut opt = Optimizer::<f64, 5, 9>::new(Settings::default()).expect("optimiser");
    // The forearm's long axis (hand link −z) should point forward (world +x).
    let axis = -Vector3::z();
    let direction = Vector3::x();
    let angle = |s: &ergo_core::optimal_posture::Solution<f64, 5>| {
        let kin = Kinematics::compute(&model, &s.posture).expect("kin");
        let r = kin
            .rotation(model.hand(Side::Right).expect("hand").link)
            .expect("link");
        direction
            .dot(&(r * axis))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    };
    let free = opt.solve(&p, &start, Start::Cold).expect("solve");
    p.orientation = Some(HandOrientation::Axis {
        axis,
        direction,
        tolerance: 10f64.to_radians(),
    });
    let held = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert_eq!(held.status, Status::Converged, "{:?}", held.info);
    println!("free {:.1}°, held {:.1}°", angle(&free), angle(&held));
    assert!(angle(&free) > 10.5, "{}", angle(&free));
    assert!(angle(&held) <= 10.0 + 1e-4, "{}", angle(&held));
    assert!(held.after.objective >= free.after.objective);
    // A full rotation target: the hand link as in the held optimum.
    let kin = Kinematics::compute(&model, &held.posture).expect("kin");
    let rotation = kin
        .rotation(model.hand(Side::Right).expect("hand").link)
        .expect("link");
    p.orientation = Some(HandOrientation::Rotation {
        rotation,
        tolerance: 5f64.to_radians(),
    });
    let s = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert!(s.info.feasible, "{:?}", s.info);
    // Bad targets are refused.
    p.orientation = Some(HandOrientation::Axis {
        axis: Vector3::new(0.0, 0.0, 2.0),
        direction,
        tolerance: 0.1,
    });
    assert!(opt.solve(&p, &start, Start::Cold).is_err());
}
