//! The QP solver against DAQP and quadprog (`tests/data/qp/reference.json`,
//! written by `tests/refgen/qp_ref.py`): random problems and the hand-load
//! QP of vanderspaa2020 eq. 1; plus warm starts and infeasibility.

use ergo_core::decide::handload::{Contact, ContactForce, HandLoad, HandLoad4};
use ergo_core::decide::qp::{Constraint, QpSolver, Settings, Status};
use ergo_tests::oracle::load;
use ergo_tests::random_qp::{Rng, generate};
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use serde::Deserialize;

#[derive(Deserialize)]
struct RandomProblem {
    h: Vec<Vec<f64>>,
    f: Vec<f64>,
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
    daqp: Vec<f64>,
    quadprog: Vec<f64>,
}

#[derive(Deserialize)]
struct ContactSpec {
    point: [f64; 3],
    normal: [f64; 3],
    max_push: f64,
    max_pull: f64,
    friction: f64,
}

#[derive(Deserialize)]
struct HandLoadCase {
    name: String,
    rpy: [f64; 3],
    translation: [f64; 3],
    com: [f64; 3],
    mass: f64,
    gravity: f64,
    contacts: Vec<ContactSpec>,
    daqp: Option<Vec<f64>>,
    quadprog: Option<Vec<f64>>,
}

#[derive(Deserialize)]
struct Reference {
    random: Vec<RandomProblem>,
    hand_load: Vec<HandLoadCase>,
}

fn close(what: &str, x: &[f64], want: &[f64], tol: f64) {
    let scale = 1.0 + want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = x
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err <= tol * scale, "{what}: error {err:.3e}");
}

#[test]
fn random_problems_match_daqp_and_quadprog() {
    let data: Reference = load("qp/reference.json");
    assert_eq!(data.random.len(), 20);
    for (k, p) in data.random.iter().enumerate() {
        let h = SMatrix::<f64, 20, 20>::from_fn(|i, j| p.h[i][j]);
        let f = SVector::<f64, 20>::from_fn(|i, _| p.f[i]);
        let a = SMatrix::<f64, 40, 20>::from_fn(|i, j| p.a[i][j]);
        let b = SVector::<f64, 40>::from_fn(|i, _| p.b[i]);
        let inf = SVector::<f64, 20>::repeat(f64::INFINITY);
        let bl = SVector::<f64, 40>::repeat(f64::NEG_INFINITY);
        let mut qp =
            QpSolver::new(&h, &f, &-inf, &inf, &a, &bl, &b, Settings::default()).expect("problem");
        assert_eq!(qp.solve(), Status::Solved);
        let x: Vec<f64> = qp.solution().iter().copied().collect();
        close(&format!("problem {k} vs DAQP"), &x, &p.daqp, 1e-8);
        close(&format!("problem {k} vs quadprog"), &x, &p.quadprog, 1e-8);
        ergo_tests::qp::assert_kkt(&qp, &h, &f, &-inf, &inf, &a, &bl, &b, 1e-9);
    }
}

fn contacts<const K: usize>(case: &HandLoadCase) -> [Contact<f64>; K] {
    core::array::from_fn(|i| {
        let c = &case.contacts[i];
        Contact {
            point: Vector3::from(c.point),
            normal: Vector3::from(c.normal),
            max_push: c.max_push,
            max_pull: c.max_pull,
            friction: c.friction,
        }
    })
}

fn pose(case: &HandLoadCase) -> Isometry3<f64> {
    let [r, p, y] = case.rpy;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(case.translation)),
        UnitQuaternion::from_euler_angles(r, p, y),
    )
}

/// Checks the forces of a solve against both references.
fn check_forces(forces: &[ContactForce<f64>], case: &HandLoadCase) {
    let x: Vec<f64> = forces
        .iter()
        .flat_map(|f| [f.normal, f.tangential[0], f.tangential[1]])
        .collect();
    for (name, want) in [("DAQP", &case.daqp), ("quadprog", &case.quadprog)] {
        close(
            &format!("{} vs {name}", case.name),
            &x,
            want.as_ref().expect("feasible case"),
            1e-8,
        );
    }
}

/// Solves a case with `K` contacts; checks it against both references and
/// the balance of the weight.
fn check_case<const K: usize, const N: usize, const M: usize>(case: &HandLoadCase) {
    let build = |mass: f64| {
        HandLoad::<f64, K, N, M>::new(
            &pose(case),
            &Vector3::from(case.com),
            mass,
            case.gravity,
            &contacts::<K>(case),
        )
        .expect("problem")
    };
    let forces = build(case.mass).solve().forces.expect("balanced");
    check_forces(&forces, case);
    let total = forces.iter().fold(Vector3::zeros(), |s, f| s + f.force);
    assert!((total - Vector3::z() * case.mass * case.gravity).norm() < 1e-9);
    // The same problem rebuilt in place over a solved lighter one, warm.
    let mut q = build(0.5 * case.mass);
    q.solve().forces.expect("balanced");
    q.update(
        &pose(case),
        &Vector3::from(case.com),
        case.mass,
        case.gravity,
        &contacts::<K>(case),
    )
    .expect("problem");
    let forces = q.solve().forces.expect("balanced");
    check_forces(&forces, case);
    // And cold in the same workspace.
    q.reset();
    let forces = q.solve().forces.expect("balanced");
    check_forces(&forces, case);
}

#[test]
fn hand_load_matches_daqp_and_quadprog() {
    let data: Reference = load("qp/reference.json");
    let case = |name: &str| {
        data.hand_load
            .iter()
            .find(|c| c.name == name)
            .expect("case")
    };
    check_case::<4, 12, 22>(case("four"));
    check_case::<8, 24, 38>(case("eight"));
    let top = case("top_only");
    assert!(top.daqp.is_none(), "DAQP finds no distribution either");
    let mut p = HandLoad4::new(
        &pose(top),
        &Vector3::from(top.com),
        top.mass,
        top.gravity,
        &contacts::<4>(top),
    )
    .expect("problem");
    let solution = p.solve();
    assert_eq!(solution.status, Status::Infeasible);
    assert_eq!(solution.forces, None);
    assert_eq!(solution.info.status, Status::Infeasible);
}

#[test]
fn infeasible_problems_name_their_constraints() {
    // x ≤ −1 and x ≥ 1 through two rows, plus a bound.
    let h = SMatrix::<f64, 2, 2>::identity();
    let a = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 1.0, 1.0);
    let inf = SVector::<f64, 2>::repeat(f64::INFINITY);
    let bl = SVector::from([f64::NEG_INFINITY, 1.0]);
    let bu = SVector::from([-1.0, f64::INFINITY]);
    let upper = SVector::from([f64::INFINITY, -1.0]);
    let mut qp = QpSolver::new(
        &h,
        &SVector::zeros(),
        &-inf,
        &upper,
        &a,
        &bl,
        &bu,
        Settings::default(),
    )
    .expect("problem");
    assert_eq!(qp.solve(), Status::Infeasible);
    let set = qp.infeasible_set();
    assert!(
        set.contains(&Constraint::Row(0)) || set.contains(&Constraint::Row(1)),
        "{set:?}"
    );
    // Inconsistent equalities.
    let eq = SVector::from([0.0, 3.0]);
    let a = SMatrix::<f64, 2, 2>::new(1.0, 1.0, 2.0, 2.0);
    let mut qp = QpSolver::new(
        &h,
        &SVector::zeros(),
        &-inf,
        &inf,
        &a,
        &eq,
        &eq,
        Settings::default(),
    )
    .expect("problem");
    assert_eq!(qp.solve(), Status::Infeasible);
    // Consistent but redundant equalities are fine.
    let eq = SVector::from([1.0, 2.0]);
    let mut qp = QpSolver::new(
        &h,
        &SVector::zeros(),
        &-inf,
        &inf,
        &a,
        &eq,
        &eq,
        Settings::default(),
    )
    .expect("problem");
    assert_eq!(qp.solve(), Status::Solved);
    assert!((qp.solution() - SVector::from([0.5, 0.5])).norm() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn warm_starts_give_the_cold_solution(seed in 1u64..1_000_000, drift in prop::collection::vec(-0.5..0.5f64, 20), steps in 1usize..6) {
        let mut rng = Rng(seed);
        let p = generate::<20, 40>(&mut rng, 1e4, 10);
        let inf = SVector::<f64, 20>::repeat(f64::INFINITY);
        let bl = SVector::<f64, 40>::repeat(f64::NEG_INFINITY);
        let mut warm = QpSolver::new(&p.h, &p.f, &-inf, &inf, &p.a, &bl, &p.bu, Settings::default()).expect("problem");
        prop_assert_eq!(warm.solve(), Status::Solved);
        let drift = SVector::<f64, 20>::from_iterator(drift);
        for k in 1..=steps {
            let f = p.f + drift * k as f64;
            warm.update_linear(&f, &-inf, &inf, &bl, &p.bu).expect("update");
            prop_assert_eq!(warm.solve(), Status::Solved);
            let mut cold = QpSolver::new(&p.h, &f, &-inf, &inf, &p.a, &bl, &p.bu, Settings::default()).expect("problem");
            prop_assert_eq!(cold.solve(), Status::Solved);
            prop_assert!((warm.solution() - cold.solution()).amax() <= 1e-9 * (1.0 + cold.solution().amax()));
            ergo_tests::qp::assert_kkt(&warm, &p.h, &f, &-inf, &inf, &p.a, &bl, &p.bu, 1e-9);
        }
    }

    #[test]
    fn moved_rows_give_the_cold_solution(seed in 1u64..1_000_000, tilt in -0.2..0.2f64, bounded: bool) {
        // update_rows keeps H's factor (and the bound rows) and warm-starts;
        // the answer must be that of a new solver on the moved rows.
        let mut rng = Rng(seed);
        let p = generate::<20, 40>(&mut rng, 1e4, 10);
        let limit = if bounded { 10.0 } else { f64::INFINITY };
        let (lo, hi) = (SVector::<f64, 20>::repeat(-limit), SVector::<f64, 20>::repeat(limit));
        let bl = SVector::<f64, 40>::repeat(f64::NEG_INFINITY);
        let mut warm = QpSolver::new(&p.h, &p.f, &lo, &hi, &p.a, &bl, &p.bu, Settings::default()).expect("problem");
        prop_assert_eq!(warm.solve(), Status::Solved);
        let a = p.a.map_with_location(|i, j, x| x + tilt * ((i * 7 + j) as f64).sin());
        warm.update_rows(&a).expect("rows");
        let mut cold = QpSolver::new(&p.h, &p.f, &lo, &hi, &a, &bl, &p.bu, Settings::default()).expect("problem");
        let status = cold.solve();
        prop_assert_eq!(warm.solve(), status);
        if status == Status::Solved {
            prop_assert!((warm.solution() - cold.solution()).amax() <= 1e-9 * (1.0 + cold.solution().amax()));
            ergo_tests::qp::assert_kkt(&warm, &p.h, &p.f, &lo, &hi, &a, &bl, &p.bu, 1e-9);
        }
    }
}
