//! Properties of the posture optimiser: the paper's finding (kim2021 §4,
//! §5), warm starts on a slowly moving problem, infeasibility reports, the
//! whole-body model with both feet planted, f32, the hand orientation.

use ergo_core::body::Side;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::decide::optimal_posture::{
    ArmCapacity, CapacityTerm, HandOrientation, Kind, Optimizer, PartBox, Settings, Solution,
    Start, Status,
};
use ergo_tests::posture::{SAGITTAL_ROWS, Sagittal, WHOLE_BODY_ROWS, WholeBody};
use nalgebra::{SVector, Vector3};

fn deg(d: [f64; 5]) -> SVector<f64, 5> {
    SVector::from(d.map(f64::to_radians))
}

fn optimizer() -> Optimizer<f64, { sagittal::JOINTS }, SAGITTAL_ROWS> {
    Optimizer::new(Settings::default()).expect("optimiser")
}

fn standing(s: &Sagittal<f64>, q: [f64; 5]) -> Posture<f64, 5> {
    Posture::standing(&s.workstation.model, Side::Right, &deg(q)).expect("posture")
}

/// kim2021 Fig. 5-7: with a 3.4 kg tool and M̃ ≥ 80 %, the optimum has a
/// higher capacity than every REBA-risky posture and a lower summed
/// overloading torque than the worst of them; without the capacity
/// constraint the summed torque drops further.
#[test]
fn the_papers_trade_off_is_reproduced() {
    let s = Sagittal::<f64>::new();
    let mut p = s.problem(false);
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
    let mut opt = optimizer();
    let start = standing(&s, risky[0]);
    let with = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert_eq!(with.status, Status::Converged, "{:?}", with.info);
    let sum = |t: &SVector<f64, 5>| t.abs().sum();
    let mut worst: f64 = 0.0;
    for q in risky {
        let a = opt
            .solve(&p, &standing(&s, q), Start::Cold)
            .expect("assess")
            .before;
        let m = a.capacity.expect("capacity");
        assert!(with.after.capacity.expect("capacity") > m, "{q:?}: {m}");
        worst = worst.max(sum(&a.torques));
    }
    assert!(
        sum(&with.after.torques) < worst,
        "{} vs {worst}",
        sum(&with.after.torques)
    );
    let capacity = p.capacity.expect("capacity");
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
    let s = Sagittal::<f64>::new();
    let mut p = s.problem(false);
    p.capacity = None;
    let mut opt = optimizer();
    let mut total = 0;
    for k in 0..50 {
        let x = 0.3 + 0.002 * k as f64;
        p.part_box = Some(PartBox {
            lower: Vector3::new(x, -1.0, 0.8),
            upper: Vector3::new(x + 0.1, 1.0, 1.5),
        });
        let start = standing(&s, [10.0, 10.0, 5.0, 60.0, 80.0 - 0.2 * k as f64]);
        let r = opt
            .solve(&p, &start, if k == 0 { Start::Cold } else { Start::Warm })
            .expect("solve");
        assert_eq!(r.status, Status::Converged, "{k}: {:?}", r.info);
        if k > 0 {
            total += r.info.iterations;
        }
    }
    assert!(total <= 49 * 3, "{total} iterations over 49 warm solves");
}

#[test]
fn infeasible_constraints_are_named() {
    let s = Sagittal::<f64>::new();
    let mut p = s.problem(false);
    let capacity = p.capacity.expect("capacity");
    p.capacity = None;
    let start = standing(&s, [0.0, 0.0, 0.0, 45.0, 90.0]);
    let mut opt = optimizer();
    // The part 2 m in front of the worker: out of reach.
    p.part_box = Some(PartBox {
        lower: Vector3::new(2.0, -1.0, 0.8),
        upper: Vector3::new(2.5, 1.0, 1.5),
    });
    let r = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert_eq!(r.status, Status::Infeasible, "{:?}", r.info);
    assert!(
        opt.violated().any(|k| k == Kind::PartBox(0)),
        "{:?}",
        opt.violated().collect::<Vec<_>>()
    );
    // M̃ ≥ 1.5 cannot hold: M̃ ≤ 1 by definition.
    p.part_box = None;
    p.capacity = Some(ArmCapacity {
        term: CapacityTerm::AtLeast(1.5),
        ..capacity
    });
    let r = opt.solve(&p, &start, Start::Cold).expect("solve");
    assert_eq!(r.status, Status::Infeasible, "{:?}", r.info);
    assert!(opt.violated().any(|k| k == Kind::Capacity));
}

#[test]
fn whole_body_keeps_both_feet_planted() {
    let w = WholeBody::<f64>::new();
    let p = w.problem(false);
    let feet = |posture: &Posture<f64, 23>| {
        let k = Kinematics::compute(&w.model, posture).expect("kin");
        Side::BOTH.map(|s| k.heel_toe(s).expect("foot"))
    };
    // The cold solve converges within the default budget (46 of 50
    // iterations).
    let mut opt =
        Optimizer::<f64, 23, WHOLE_BODY_ROWS>::new(Settings::default()).expect("optimiser");
    let r = opt.solve(&p, &w.start, Start::Cold).expect("solve");
    println!(
        "{:?} {:?} objective {} -> {}",
        r.status, r.info, r.before.objective, r.after.objective
    );
    assert_eq!(r.status, Status::Converged, "{:?}", r.info);
    assert!(r.info.feasible, "{:?} {:?}", r.status, r.info);
    assert!(r.after.objective < r.before.objective);
    assert!(r.after.capacity.expect("capacity") >= 0.8 - 1e-6);
    let (a, b) = (feet(&w.start), feet(&r.posture));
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
        let s = Sagittal::<T>::new();
        let mut opt =
            Optimizer::<T, 5, SAGITTAL_ROWS>::new(Settings::default()).expect("optimiser");
        let r = opt
            .solve(&s.problem(false), &s.start, Start::Cold)
            .expect("solve");
        (
            ergo_tests::oracle::f64_of(r.after.objective),
            r.info.feasible,
            r.status,
        )
    }
    let (a, fa, sa) = solve::<f64>();
    let (b, fb, sb) = solve::<f32>();
    println!("f64 {a} {sa:?}, f32 {b} {sb:?}");
    assert!(fa && fb);
    assert!((a - b).abs() <= 0.01 * a, "f64 {a} vs f32 {b}");
}

/// The whole-body optimiser in f32 (an M4-class board) finds the f64
/// optimum's objective from the test's cold start, within 1 % (measured:
/// 0.06 %, 10.1181 against 10.1124), and holds it when seeded with the f64
/// solution (cast to f32), within 0.1 % (measured 1e-7 relative; it ends
/// `Stalled`, stationary to f32 rounding). The bounds cover the f32 forward
/// differences (step 1e-3) and tolerances (optimality 1e-4 of `1 + f`,
/// feasibility 1e-4) of [`Settings::default`]. Before the f32 damping of
/// [`Settings::default`] was raised to 1e-4, the cold f32 solve stopped at
/// 33.6 after 24 iterations: its QPs ran on a Hessian singular to f32
/// rounding.
#[test]
fn whole_body_f32_agrees_with_f64() {
    const J: usize = whole_body::JOINTS;
    let w = WholeBody::<f64>::new();
    let long = Settings {
        max_iterations: 100,
        ..Settings::default()
    };
    let mut opt = Optimizer::<f64, J, WHOLE_BODY_ROWS>::new(long).expect("optimiser");
    let r = opt
        .solve(&w.problem(false), &w.start, Start::Cold)
        .expect("solve");
    assert_eq!(r.status, Status::Converged);
    let mut w32 = WholeBody::<f32>::new();
    let mut opt32 =
        Optimizer::<f32, J, WHOLE_BODY_ROWS>::new(Settings::default()).expect("optimiser");
    let cold = opt32
        .solve(&w32.problem(false), &w32.start, Start::Cold)
        .expect("solve");
    w32.seeds = vec![r.posture.q.map(|q| q as f32)];
    let seeded = opt32
        .solve(&w32.problem(true), &w32.start, Start::Cold)
        .expect("solve");
    let a = r.after.objective;
    let (b, c) = (
        f64::from(cold.after.objective),
        f64::from(seeded.after.objective),
    );
    println!(
        "f64 {a} {:?}, f32 cold {b} {:?}, f32 seeded {c} {:?}",
        r.status, cold.status, seeded.status
    );
    assert!(cold.info.feasible, "cold f32 {:?}", cold.status);
    assert_eq!(cold.status, Status::Converged);
    assert!((a - b).abs() <= 1e-2 * a, "f64 {a} vs f32 cold {b}");
    assert!(seeded.info.feasible);
    assert!((a - c).abs() <= 1e-3 * a, "f64 {a} vs f32 seeded {c}");
}

/// A tool axis held within 10° of horizontal-forward: the optimum keeps it
/// there, the unconstrained optimum does not, and the constraint costs
/// objective.
#[test]
fn hand_orientation_is_held() {
    let s = Sagittal::<f64>::new();
    let mut p = s.problem(false);
    p.capacity = None;
    let mut opt =
        Optimizer::<f64, 5, { SAGITTAL_ROWS + 1 }>::new(Settings::default()).expect("optimiser");
    // The forearm's long axis (hand link −z) should point forward (world +x).
    let axis = -Vector3::z();
    let direction = Vector3::x();
    let hand = |r: &Solution<f64, 5>| {
        let kin = Kinematics::compute(&s.workstation.model, &r.posture).expect("kin");
        kin.rotation(s.workstation.model.hand(Side::Right).expect("hand").link)
            .expect("link")
    };
    let angle = |r: &Solution<f64, 5>| {
        direction
            .dot(&(hand(r) * axis))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    };
    let free = opt.solve(&p, &s.start, Start::Cold).expect("solve");
    p.orientation = Some(HandOrientation::Axis {
        axis,
        direction,
        tolerance: 10f64.to_radians(),
    });
    let held = opt.solve(&p, &s.start, Start::Cold).expect("solve");
    assert_eq!(held.status, Status::Converged, "{:?}", held.info);
    println!("free {:.1}°, held {:.1}°", angle(&free), angle(&held));
    assert!(angle(&free) > 10.5, "{}", angle(&free));
    assert!(angle(&held) <= 10.0 + 1e-4, "{}", angle(&held));
    assert!(held.after.objective >= free.after.objective);
    // A full rotation target: the hand link as in the held optimum.
    p.orientation = Some(HandOrientation::Rotation {
        rotation: hand(&held),
        tolerance: 5f64.to_radians(),
    });
    let r = opt.solve(&p, &s.start, Start::Cold).expect("solve");
    assert!(r.info.feasible, "{:?}", r.info);
    // Bad targets are refused.
    p.orientation = Some(HandOrientation::Axis {
        axis: Vector3::new(0.0, 0.0, 2.0),
        direction,
        tolerance: 0.1,
    });
    assert!(opt.solve(&p, &s.start, Start::Cold).is_err());
}
