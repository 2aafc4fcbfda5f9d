//! Scale invariance of the QP (issue 17): multiplying the objective by a
//! constant, rescaling the variables (`x = S y`) or the rows (`R A x ≤ R b`)
//! by powers of ten changes neither the status nor the (rescaled)
//! solution, on random strictly convex problems with a known solution
//! (`ergo_tests::random_qp`); on their semidefinite variants (`H` with a
//! null space, where the proximal iterations run) every `Solved` passes
//! the tests' own KKT check on the data it was given, two `Solved` agree
//! on the objective, and a problem solved unscaled is never `Unbounded`
//! scaled.

use ergo_core::decide::qp::{QpSolver, Settings, Status};
use ergo_tests::random_qp::{RandomQp, Rng, generate};
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;

const N: usize = 8;
const M: usize = 12;

/// `min ½yᵀ(αSHS)y + (αSf)ᵀy` s.t. `R A S y ≤ R b`: the problem in `y = S⁻¹x`
/// with the objective times `alpha` and the rows times `r`.
fn transformed(
    p: &RandomQp<N, M>,
    alpha: f64,
    s: &SVector<f64, N>,
    r: &SVector<f64, M>,
) -> (
    SMatrix<f64, N, N>,
    SVector<f64, N>,
    SMatrix<f64, M, N>,
    SVector<f64, M>,
) {
    let sm = SMatrix::from_diagonal(s);
    let rm = SMatrix::from_diagonal(r);
    (
        sm * p.h * sm * alpha,
        (sm * p.f) * alpha,
        rm * p.a * sm,
        p.bu.component_mul(r),
    )
}

/// Solves `min ½yᵀHy + fᵀy` s.t. `A y ≤ b`; the status and `y`, with every
/// `Solved` KKT-checked on exactly these data.
fn solve(
    h: &SMatrix<f64, N, N>,
    f: &SVector<f64, N>,
    a: &SMatrix<f64, M, N>,
    b: &SVector<f64, M>,
) -> (Status, SVector<f64, N>) {
    let inf = SVector::<f64, N>::repeat(f64::INFINITY);
    let low = SVector::<f64, M>::repeat(f64::NEG_INFINITY);
    let mut qp = QpSolver::new(h, f, &-inf, &inf, a, &low, b, Settings::default()).expect("valid");
    let status = qp.solve();
    if status == Status::Solved {
        ergo_tests::qp::assert_kkt(&qp, h, f, &-inf, &inf, a, &low, b, 1e-7);
    }
    (status, *qp.solution())
}

/// Powers of ten from the exponents.
fn powers<const K: usize>(e: &[i32]) -> SVector<f64, K> {
    SVector::from_fn(|i, _| 10f64.powi(e[i % e.len()]))
}

/// The random problem of `seed`; `semidefinite` zeroes `H`'s two smallest
/// eigenvalues' worth by projecting out two directions (the solution moves,
/// so it is compared with the untransformed solve instead of `x*`).
fn problem(seed: u64, semidefinite: bool) -> RandomQp<N, M> {
    let mut rng = Rng(seed);
    let mut p = generate::<N, M>(&mut rng, 1e3, N / 2);
    if semidefinite {
        let mut q = SMatrix::<f64, N, 2>::from_fn(|_, _| rng.normal());
        q = q.qr().q();
        let proj = SMatrix::<f64, N, N>::identity() - q * q.transpose();
        p.h = proj * p.h * proj;
        p.h = (p.h + p.h.transpose()) * 0.5;
    }
    p
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn scaling_changes_neither_status_nor_solution(
        seed in 1u64..u64::MAX,
        semidefinite in any::<bool>(),
        alpha_exp in -6i32..=6,
        var_exp in proptest::collection::vec(-4i32..=4, N),
        row_exp in proptest::collection::vec(-4i32..=4, M),
    ) {
        let p = problem(seed, semidefinite);
        let (base_status, base) = solve(&p.h, &p.f, &p.a, &p.bu);
        if !semidefinite {
            prop_assert_eq!(base_status, Status::Solved);
            prop_assert!((base - p.x).amax() <= 1e-8 * (1.0 + p.x.amax()), "x = {base}, x* = {}", p.x);
        }
        let (s, r) = (powers::<N>(&var_exp), powers::<M>(&row_exp));
        let (h, f, a, b) = transformed(&p, 10f64.powi(alpha_exp), &s, &r);
        let (status, y) = solve(&h, &f, &a, &b);
        let x = y.component_mul(&s);
        if semidefinite {
            // The proximal iterations can run out of their cap on some of
            // these (MaxIterations, honest, but not yet scale invariant:
            // issue 17 left open); both answers are KKT-checked on their
            // own data, and two Solved ones have the same objective.
            if status == Status::Solved && base_status == Status::Solved {
                let objective = |x: &SVector<f64, N>| 0.5 * x.dot(&(p.h * x)) + p.f.dot(x);
                let (o, ob) = (objective(&x), objective(&base));
                prop_assert!((o - ob).abs() <= 1e-6 * (1.0 + ob.abs()), "objective {o} against {ob}");
            }
            prop_assert!(status != Status::Unbounded || base_status != Status::Solved, "Unbounded, but solved unscaled");
        } else {
            prop_assert_eq!(status, base_status, "scaled by α = 1e{}, S = {:?}, R = {:?}", alpha_exp, var_exp, row_exp);
            prop_assert!((x - base).amax() <= 1e-6 * (1.0 + base.amax()), "x = {x}, unscaled {base}");
        }
    }
}
