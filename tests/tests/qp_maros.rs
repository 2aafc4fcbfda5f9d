//! The small Maros–Meszaros problems (`tests/data/qp/maros-meszaros-small/`,
//! a copy of the project's `shared/data/qp/maros-meszaros-small/`, and
//! QAFIRO converted from qpbenchmark's `.mat` by
//! `tests/refgen/maros_convert.py`): every one solved in f64 to a relative
//! objective error ≤ 1e-8 with primal and dual residuals ≤ 1e-9,
//! singular-H ones included, KKT checked; QAFIRO also in f32, to 1e-5 in
//! the objective and 1e-4 in the residuals (issue 17, 5: it ended in
//! `MaxIterations` there).

use ergo_core::decide::qp::{QpSolver, Settings, Status};
use ergo_core::{Real, real};
use nalgebra::{SMatrix, SVector};
use serde::Deserialize;

#[derive(Deserialize)]
struct Problem {
    n: usize,
    #[serde(rename = "P")]
    p: Vec<Vec<f64>>,
    q: Vec<f64>,
    r: f64,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    l: Vec<Option<f64>>,
    u: Vec<Option<f64>>,
    f_star: f64,
}

fn load(name: &str) -> Problem {
    let path =
        ergo_tests::oracle::data_path("qp/maros-meszaros-small").join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("json")
}

/// Runs on a thread with a large stack: the workspace of the 75-variable
/// problem holds several 75×75 matrices by value.
fn solve<const N: usize, const M: usize>(name: &'static str) {
    solve_in::<f64, N, M>(name, 1e-8, 1e-9);
}

/// [`solve`] in scalar `T`, to a relative objective error of `objective`
/// and residuals (and the KKT check) of `residual`.
fn solve_in<T: Real, const N: usize, const M: usize>(
    name: &'static str,
    objective: f64,
    residual: f64,
) {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(move || solve_on_this_thread::<T, N, M>(name, objective, residual))
        .expect("thread")
        .join()
        .expect("solve");
}

fn solve_on_this_thread<T: Real, const N: usize, const M: usize>(
    name: &str,
    tolerance: f64,
    residual: f64,
) {
    let p = load(name);
    assert_eq!(p.n, N);
    assert_eq!(p.a.len(), M + N, "{name}: the last n rows are the bounds");
    let inf = |v: Option<f64>, s: f64| real::<T>(v.unwrap_or(s * f64::INFINITY));
    let h = SMatrix::<T, N, N>::from_fn(|i, j| real(p.p[i][j]));
    let f = SVector::<T, N>::from_fn(|i, _| real(p.q[i]));
    let a = SMatrix::<T, M, N>::from_fn(|i, j| real(p.a[i][j]));
    let bl = SVector::<T, M>::from_fn(|i, _| inf(p.l[i], -1.0));
    let bu = SVector::<T, M>::from_fn(|i, _| inf(p.u[i], 1.0));
    for i in 0..N {
        for j in 0..N {
            let identity = if i == j { 1.0 } else { 0.0 };
            assert!(
                (p.a[M + i][j] - identity).abs() < f64::EPSILON,
                "{name}: bound rows"
            );
        }
    }
    let lower = SVector::<T, N>::from_fn(|i, _| inf(p.l[M + i], -1.0));
    let upper = SVector::<T, N>::from_fn(|i, _| inf(p.u[M + i], 1.0));
    let mut qp =
        QpSolver::new(&h, &f, &lower, &upper, &a, &bl, &bu, Settings::default()).expect("problem");
    let status = qp.solve();
    let info = *qp.info();
    let objective = ergo_tests::oracle::f64_of(info.objective) + p.r;
    let rel = (objective - p.f_star).abs() / p.f_star.abs().max(1.0);
    println!(
        "{name}: {status:?} objective {objective} vs {} (rel {rel:.1e}), {info:?}",
        p.f_star
    );
    assert_eq!(status, Status::Solved, "{name}");
    assert!(
        rel <= tolerance,
        "{name}: objective {objective} vs {}",
        p.f_star
    );
    assert!(
        info.primal_residual <= real(residual),
        "{name}: primal residual {}",
        info.primal_residual
    );
    assert!(
        info.dual_residual <= real(residual),
        "{name}: dual residual {}",
        info.dual_residual
    );
    ergo_tests::qp::assert_kkt(&qp, &h, &f, &lower, &upper, &a, &bl, &bu, residual);
}

#[test]
fn hs21() {
    solve::<2, 1>("HS21");
}
#[test]
fn hs35() {
    solve::<3, 1>("HS35");
}
#[test]
fn hs35mod() {
    solve::<3, 1>("HS35MOD");
}
#[test]
fn hs76() {
    solve::<4, 3>("HS76");
}
#[test]
fn qptest() {
    solve::<2, 2>("QPTEST");
}
#[test]
fn hs118() {
    solve::<15, 17>("HS118");
}
#[test]
fn hs51() {
    solve::<5, 3>("HS51");
}
#[test]
fn hs52() {
    solve::<5, 3>("HS52");
}
#[test]
fn genhs28() {
    solve::<10, 8>("GENHS28");
}
#[test]
fn tame() {
    solve::<2, 1>("TAME");
}
#[test]
fn zecevic2() {
    solve::<2, 2>("ZECEVIC2");
}
#[test]
fn dualc1() {
    solve::<9, 215>("DUALC1");
}
#[test]
fn dual4() {
    solve::<75, 1>("DUAL4");
}
#[test]
fn qafiro() {
    solve::<32, 27>("QAFIRO");
}
#[test]
fn qafiro_f32() {
    // Issue 17, 5: a new f32 solver ended in MaxIterations here.
    solve_in::<f32, 32, 27>("QAFIRO", 1e-5, 1e-4);
}
