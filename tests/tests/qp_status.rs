//! The QP's statuses are honest (issue 17): each reproduction of the issue
//! with the status and the answer it must give, and every `Solved` checked
//! by the tests' own KKT check (`ergo_tests::qp::assert_kkt`), independently
//! of the solver's `Info`.

use ergo_core::decide::qp::{QpSolver, Settings, Status};
use ergo_tests::qp::Problem as Qp;
use nalgebra::{SMatrix, SVector};

const INF: f64 = f64::INFINITY;

/// A problem with bounds on `x` only.
fn bounded<const N: usize>(
    h: SMatrix<f64, N, N>,
    f: SVector<f64, N>,
    lower: [f64; N],
    upper: [f64; N],
) -> Qp<N, 0> {
    Qp {
        h,
        f,
        lower: SVector::from(lower),
        upper: SVector::from(upper),
        a: SMatrix::zeros(),
        row_lower: SVector::zeros(),
        row_upper: SVector::zeros(),
    }
}

/// The independent certificate of optimality (`ergo_tests::qp::assert_kkt`:
/// feasibility, stationarity, signs, complementarity), and a finite `x`.
fn certify<const N: usize, const M: usize>(p: &Qp<N, M>, qp: &QpSolver<f64, N, M>, tol: f64) {
    assert!(
        qp.solution().iter().all(|v| v.is_finite()),
        "x = {}",
        qp.solution()
    );
    p.assert_kkt(qp, tol);
}

#[test]
fn a_semidefinite_lp_like_problem_reaches_its_bound() {
    // H = [0], f = [−1e-6], 0 ≤ x ≤ 10: the optimum is x = 10 (issue 17, 1).
    let p = bounded::<1>(SMatrix::zeros(), SVector::from([-1e-6]), [0.0], [10.0]);
    let mut qp = p.solver(Settings::default());
    assert_eq!(qp.solve(), Status::Solved);
    assert!(
        (qp.solution()[0] - 10.0).abs() < 1e-9,
        "x = {}",
        qp.solution()[0]
    );
    certify(&p, &qp, 1e-9);
}

#[test]
fn a_semidefinite_problem_with_a_far_bound_reaches_it() {
    // f = −1 on [0, 1e7]: x = 1e7.
    let p = bounded::<1>(SMatrix::zeros(), SVector::from([-1.0]), [0.0], [1e7]);
    let mut qp = p.solver(Settings::default());
    assert_eq!(qp.solve(), Status::Solved);
    assert!(
        (qp.solution()[0] - 1e7).abs() < 1e-9 * 1e7,
        "x = {}",
        qp.solution()[0]
    );
    certify(&p, &qp, 1e-9);
}

#[test]
fn a_semidefinite_direction_beside_a_definite_one_reaches_its_bound() {
    // ½ x₀² − 1e-6 x₁ with 0 ≤ x₁ ≤ 10: x = (0, 10).
    let h = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 0.0);
    let p = bounded::<2>(h, SVector::from([0.0, -1e-6]), [-INF, 0.0], [INF, 10.0]);
    let mut qp = p.solver(Settings::default());
    assert_eq!(qp.solve(), Status::Solved);
    assert!(
        (qp.solution() - SVector::from([0.0, 10.0])).amax() < 1e-9,
        "x = {}",
        qp.solution()
    );
    certify(&p, &qp, 1e-9);
}

#[test]
fn an_unbounded_problem_is_unbounded_with_a_direction() {
    // H = 0, f = −1, x ≥ 0 (issue 17, 2).
    let p = bounded::<1>(SMatrix::zeros(), SVector::from([-1.0]), [0.0], [INF]);
    let mut qp = p.solver(Settings::default());
    assert_eq!(qp.solve(), Status::Unbounded);
    let d = qp.unbounded_direction();
    // The certificate: H d = 0, fᵀd < 0, d in the recession cone (d ≥ 0).
    assert!(d[0] > 0.0, "d = {d}");
    assert!((p.f.dot(d)) < 0.0);
}

#[test]
fn an_unbounded_row_direction_is_found_beside_bounded_variables() {
    // min −x₀ − x₁ + ½ x₂², 0 ≤ x₀ ≤ 1, x₁ − x₀ ≥ 0 (x₁ free upwards).
    let mut h = SMatrix::<f64, 3, 3>::zeros();
    h[(2, 2)] = 1.0;
    let p = Qp::<3, 1> {
        h,
        f: SVector::from([-1.0, -1.0, 0.0]),
        lower: SVector::from([0.0, -INF, -INF]),
        upper: SVector::from([1.0, INF, INF]),
        a: SMatrix::<f64, 1, 3>::new(-1.0, 1.0, 0.0),
        row_lower: SVector::from([0.0]),
        row_upper: SVector::from([INF]),
    };
    let mut qp = p.solver(Settings::default());
    assert_eq!(qp.solve(), Status::Unbounded);
    let d = *qp.unbounded_direction();
    let scale = d.amax();
    assert!(scale > 0.0);
    assert!((p.h * d).amax() <= 1e-9 * scale, "H d = {}", p.h * d);
    assert!(p.f.dot(&d) < 0.0, "fᵀd = {}", p.f.dot(&d));
    assert!(
        d[0].abs() <= 1e-9 * scale,
        "x₀ is bounded both ways: d = {d}"
    );
    assert!((p.a * d)[0] >= -1e-9 * scale, "A d = {}", p.a * d);
}

#[test]
fn a_badly_scaled_strictly_convex_problem_meets_its_tolerance() {
    // H = diag(1, 1e-10), f = (0, −1), x₁ ≤ 1 (issue 17, 3): x = (0, 1).
    // The equilibration makes it H̃ = I: the bound is met exactly.
    let h = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 1e-10);
    let p = bounded::<2>(h, SVector::from([0.0, -1.0]), [-INF, -INF], [INF, 1.0]);
    let mut qp = p.solver(Settings::default());
    assert_eq!(qp.solve(), Status::Solved);
    let x = qp.solution();
    assert!((x[1] - 1.0).abs() <= 1e-10, "x₁ − 1 = {:e}", x[1] - 1.0);
    assert!(qp.info().primal_residual <= 1e-10, "{:?}", qp.info());
    certify(&p, &qp, 1e-10);
    // Without it (0 passes) the same solve is not Solved wrongly.
    let mut unscaled = p.solver(Settings {
        equilibration_passes: 0,
        ..Settings::default()
    });
    if unscaled.solve() == Status::Solved {
        certify(&p, &unscaled, 1e-9);
    }
}

#[test]
fn a_badly_scaled_row_is_met_to_its_tolerance() {
    // The same with x₁ ≤ 1 as a row: no bound to hold exactly, so it is the
    // equilibration (Ã = E A D) that keeps the row's value accurate.
    let h = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 1e-10);
    let p = Qp::<2, 1> {
        h,
        f: SVector::from([0.0, -1.0]),
        lower: SVector::repeat(-INF),
        upper: SVector::repeat(INF),
        a: SMatrix::<f64, 1, 2>::new(0.0, 1.0),
        row_lower: SVector::from([-INF]),
        row_upper: SVector::from([1.0]),
    };
    let mut qp = p.solver(Settings::default());
    assert_eq!(qp.solve(), Status::Solved);
    let x = qp.solution();
    assert!((x[1] - 1.0).abs() <= 1e-10, "x₁ − 1 = {:e}", x[1] - 1.0);
    certify(&p, &qp, 1e-10);
}

#[test]
fn an_overflowing_solution_is_a_numerical_error() {
    // H = 1e-10 I, f = (1e308, 1e308), no constraints: x = −1e318 is not a
    // number the scalar holds (issue 17, 4).
    let h = SMatrix::<f64, 2, 2>::identity() * 1e-10;
    let p = bounded::<2>(h, SVector::from([1e308, 1e308]), [-INF; 2], [INF; 2]);
    let mut qp = p.solver(Settings::default());
    assert_eq!(qp.solve(), Status::NumericalError);
}

#[test]
fn every_solved_status_is_finite() {
    // No Solved with a non-finite solution, whatever the magnitudes.
    for (hd, fv) in [(1e-300, 1.0), (1e300, 1e300), (1e-10, 1e300), (1.0, 1e308)] {
        let h = SMatrix::<f64, 2, 2>::identity() * hd;
        let p = bounded::<2>(h, SVector::from([fv, -fv]), [-INF; 2], [INF; 2]);
        let mut qp = p.solver(Settings::default());
        if qp.solve() == Status::Solved {
            assert!(
                qp.solution().iter().all(|v| v.is_finite()),
                "H = {hd} I, f = ±{fv}: {}",
                qp.solution()
            );
            certify(&p, &qp, 1e-9);
        }
    }
}

#[test]
fn reset_makes_the_next_solve_as_cold_as_a_new_solver() {
    // A semidefinite problem: a new solver and a reset one take the same
    // iterations to the same point (issue 17, 6).
    let h = SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0);
    let p = Qp::<2, 1> {
        h,
        f: SVector::from([-1.0, 0.5]),
        lower: SVector::from([-2.0, -3.0]),
        upper: SVector::from([2.0, 3.0]),
        a: SMatrix::<f64, 1, 2>::new(1.0, -1.0),
        row_lower: SVector::from([-1.0]),
        row_upper: SVector::from([1.0]),
    };
    let mut fresh = p.solver(Settings::default());
    assert_eq!(fresh.solve(), Status::Solved);
    let mut reused = p.solver(Settings::default());
    for _ in 0..3 {
        assert_eq!(reused.solve(), Status::Solved);
    }
    reused.reset();
    assert_eq!(reused.solve(), Status::Solved);
    assert_eq!(reused.info(), fresh.info());
    assert_eq!(reused.solution(), fresh.solution());
    certify(&p, &fresh, 1e-9);
}
