//! The posture optimiser against scipy's SLSQP and IPOPT on the same problems built
//! with Pinocchio (`tests/refgen/posture_ref.py` for the sagittal model,
//! `tests/refgen/posture_whole_body_ref.py` for the whole body standing on
//! both feet; data in `tests/data/posture/`): from 50 start postures each,
//! ergo's optimum is feasible, and its objective is within 1 % of the
//! reference's or better wherever the reference found a feasible optimum,
//! in every case. ergo's method is local; the test's documented multi-start
//! is 15 seeds along the joint box's diagonal, and on the whole body also
//! the 16 trunk octants (see the whole-body test).

use ergo_core::assess::muscle::ArmMuscles;
use ergo_core::body::Side;
use ergo_core::body::kinematics::Posture;
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::decide::optimal_posture::{
    ArmCapacity, CapacityTerm, Optimizer, PartBox, Problem, SagittalWorkstation, Settings, Start,
    TorqueLimits,
};
use ergo_core::observe::cop::Stance;
use ergo_core::observe::load::Tool;
use ergo_core::observe::sesc::Sesc;
use ergo_tests::posture::capacity_max;
use ergo_tests::{oracle, subject};
use nalgebra::{SVector, Vector3};
use serde::Deserialize;

#[derive(Deserialize)]
struct Reference {
    tool_mass: f64,
    cop_margin: f64,
    threshold: f64,
    capacity_max: f64,
    lower: Vec<f64>,
    upper: Vec<f64>,
    #[serde(default)]
    box_lower: Option<[f64; 3]>,
    #[serde(default)]
    box_upper: Option<[f64; 3]>,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    start: Vec<f64>,
    start_torques: Vec<f64>,
    weights: Vec<f64>,
    runs: Vec<Run>,
}

#[derive(Deserialize)]
struct Run {
    #[serde(default)]
    q: Vec<f64>,
    solver: String,
    objective: f64,
    feasible: bool,
}

/// Solves every case from its start (standing on the right foot's neutral
/// placement) and compares with the reference; returns the counts of cases
/// compared and where ergo is more than 1 % better.
fn compare<const N: usize, const M: usize>(
    r: &Reference,
    model: &BodyModel<f64, N>,
    base: &Problem<'_, f64, N>,
    settings: Settings<f64>,
    octants: Option<(usize, [usize; 4])>,
    tolerated: usize,
) -> (usize, usize) {
    let mut problem = *base;
    problem.lower = SVector::from_column_slice(&r.lower);
    problem.upper = SVector::from_column_slice(&r.upper);
    problem.cop_margin = r.cop_margin;
    // A documented multi-start: 15 seeds evenly along the diagonal of the
    // joint box (at k/16), and the trunk octants if given; generic, not
    // tuned to the optima.
    let mut seeds: Vec<SVector<f64, N>> = (1..16)
        .map(|k| problem.lower + (problem.upper - problem.lower) * (f64::from(k) / 16.0))
        .collect();
    if let Some((trunk, arm)) = octants {
        seeds.extend(trunk_octants(&problem.lower, &problem.upper, trunk, &arm));
    }
    problem.seeds = &seeds;
    let mut opt = Optimizer::<f64, N, M>::new(settings).expect("optimiser");
    let (mut compared, mut better, mut worse) = (0, 0, 0);
    let (mut unreferenced, mut feasible_alone) = (0, 0);
    for (i, c) in r.cases.iter().enumerate() {
        let start = Posture::standing(model, Side::Right, &SVector::from_column_slice(&c.start))
            .expect("start");
        let sol = opt.solve(&problem, &start, Start::Cold).expect("solve");
        oracle::assert_close(
            "start ΔΓ",
            sol.before.torques.as_slice(),
            &c.start_torques,
            1e-9,
        );
        oracle::assert_close("weights", sol.weights.as_slice(), &c.weights, 1e-9);
        let Some(best) = c
            .runs
            .iter()
            .filter(|r| r.feasible)
            .min_by(|a, b| a.objective.total_cmp(&b.objective))
        else {
            unreferenced += 1;
            feasible_alone += usize::from(sol.info.feasible);
            continue;
        };
        assert!(
            sol.info.feasible,
            "case {i}: {:?} {:?}",
            sol.status, sol.info
        );

        let f = sol.after.objective;
        if f > best.objective * 1.01 + 1e-9 {
            println!(
                "case {i}: ergo {f} ({:?}, {:?}) at {:.3?} vs {} {}",
                sol.status,
                sol.info,
                sol.posture.q.as_slice(),
                best.solver,
                best.objective
            );
            worse += 1;
            // Same problem, another basin: from the reference's optimum
            // ergo converges there (or lower).
            let mut from = problem;
            let q = [SVector::<f64, N>::from_column_slice(&best.q)];
            from.seeds = &q;
            let r = opt.solve(&from, &start, Start::Cold).expect("solve");
            assert!(
                r.info.feasible && r.after.objective <= best.objective * (1.0 + 1e-6),
                "case {i}: {:?}",
                r.info
            );
        }
        compared += 1;
        if f < best.objective * 0.99 {
            better += 1;
        }
    }
    println!(
        "{compared} cases compared: ergo more than 1 % better in {better}, more than 1 % worse in {worse}"
    );
    println!(
        "{unreferenced} cases without a feasible reference: ergo feasible in {feasible_alone}"
    );
    assert!(
        worse <= tolerated,
        "{worse} cases worse than the reference by more than 1 %"
    );
    (compared, better)
}

/// The 16 seeds of the trunk's orientation octants: every joint at
/// mid-range except the three trunk joints from `trunk` (flexion, bending,
/// rotation), each at 1/10 or 9/10 of its range (the 8 sign patterns), and
/// the operating arm's joints `arm`, all at 1/10 or all at 9/10.
fn trunk_octants<const N: usize>(
    lower: &SVector<f64, N>,
    upper: &SVector<f64, N>,
    trunk: usize,
    arm: &[usize; 4],
) -> Vec<SVector<f64, N>> {
    let at = |q: &mut SVector<f64, N>, j: usize, high: bool| {
        q[j] = lower[j] + (upper[j] - lower[j]) * if high { 0.9 } else { 0.1 };
    };
    (0..16)
        .map(|pattern: usize| {
            let mut q = (lower + upper) * 0.5;
            for i in 0..3 {
                at(&mut q, trunk + i, pattern & (1 << i) != 0);
            }
            for &j in arm {
                at(&mut q, j, pattern & 8 != 0);
            }
            q
        })
        .collect()
}

#[test]
fn optima_match_scipy_slsqp_on_the_sagittal_problem() {
    let r: Reference = oracle::load("posture/sagittal.json");
    let a = subject::anthropometry::<f64>().expect("anthropometry");
    let w = SagittalWorkstation::new(&a, Side::Right).expect("workstation");
    // ergo's own scan of the sagittal arm agrees with the reference's maximum.
    assert!(
        (w.capacity_max - r.capacity_max).abs() <= 1e-3 * r.capacity_max,
        "{} vs {}",
        w.capacity_max,
        r.capacity_max
    );
    let tool = Tool::new(r.tool_mass, Vector3::zeros()).expect("tool");
    let (Some(lower), Some(upper)) = (r.box_lower, r.box_upper) else {
        panic!("the sagittal reference has a part box");
    };
    let part_box = PartBox {
        lower: Vector3::from(lower),
        upper: Vector3::from(upper),
    };
    // The workstation problem with the reference's tool, box, M_max and
    // threshold (`compare` sets its bounds, margin and seeds).
    let mut p = w.problem(tool, part_box);
    p.capacity = p.capacity.map(|c| ArmCapacity {
        max: r.capacity_max,
        term: CapacityTerm::AtLeast(r.threshold),
        ..c
    });
    let (compared, _) =
        compare::<{ sagittal::JOINTS }, 8>(&r, &w.model, &p, Settings::default(), None, 0);
    assert!(compared >= 45, "{compared}");
}

#[test]
fn optima_match_scipy_slsqp_on_the_whole_body_problem() {
    let r: Reference = oracle::load("posture/whole_body.json");
    let model = subject::whole_body::<f64>().expect("model");
    let arm = subject::arm::<f64>().expect("arm");
    let muscles = ArmMuscles::mobl().expect("muscles");
    let sesc = Sesc::from_model(&model);
    let max = capacity_max(&arm, &muscles, false);
    assert!(
        (max - r.capacity_max).abs() <= 1e-2 * r.capacity_max,
        "{max} vs {}",
        r.capacity_max
    );

    let tool = Tool::new(r.tool_mass, Vector3::zeros()).expect("tool");
    let mut p = Problem::new(
        &model,
        &sesc,
        Side::Right,
        tool,
        Stance::Double,
        TorqueLimits::whole_body(),
    );
    p.capacity = Some(ArmCapacity {
        model: &arm,
        muscles: &muscles,
        joints: ArmCapacity::<f64>::whole_body(Side::Right),
        max: r.capacity_max,
        term: CapacityTerm::AtLeast(r.threshold),
    });
    // The target, "within 1 % in every case", holds with 31 seeds:
    // the 15 of the box diagonal and the 16 trunk octants. With the diagonal
    // alone the local SQP ended in a worse local optimum than the best of
    // SLSQP and IPOPT in 2 of the 24 comparable cases, 35 (7.03 against
    // SLSQP's 6.00) and 38 (6.60 against 6.19): the reference optima extend
    // the trunk and turn it one way (lumbar flexion and rotation −0.5, in
    // case 38 bending +0.5) with the operating arm raised and the free arm
    // near its lower bounds; along the diagonal all joints move together,
    // so no seed has the trunk low and the operating arm high. The octant
    // seeds are generic too (the trunk's 8 sign patterns, the operating arm
    // raised or lowered), not the reference optima.
    let operating = core::array::from_fn(|i| whole_body::RIGHT_ARM + i);
    let octants = Some((whole_body::LUMBAR, operating));
    let (compared, _) =
        compare::<{ whole_body::JOINTS }, 20>(&r, &model, &p, Settings::default(), octants, 0);
    assert!(compared >= 20, "{compared}");
}
