//! The small Maros–Meszaros problems (`tests/data/qp/maros-meszaros-small/`,
//! a copy of the project's `shared/data/qp/maros-meszaros-small/`):
//! every one solved to a relative objective error ≤ 1e-8 with primal and
//! dual residuals ≤ 1e-9, singular-H ones included, KKT checked.

use ergo_core::decide::qp::{QpSolver, Settings, Status};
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
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(move || solve_on_this_thread::<N, M>(name))
        .expect("thread")
        .join()
        .expect("solve");
}

fn solve_on_this_thread<const N: usize, const M: usize>(name: &str) {
    let p = load(name);
    assert_eq!(p.n, N);
    assert_eq!(p.a.len(), M + N, "{name}: the last n rows are the bounds");
    let inf = |v: Option<f64>, s: f64| v.unwrap_or(s * f64::INFINITY);
    let h = SMatrix::<f64, N, N>::from_fn(|i, j| p.p[i][j]);
    let f = SVector::<f64, N>::from_fn(|i, _| p.q[i]);
    let a = SMatrix::<f64, M, N>::from_fn(|i, j| p.a[i][j]);
    let bl = SVector::<f64, M>::from_fn(|i, _| inf(p.l[i], -1.0));
    let bu = SVector::<f64, M>::from_fn(|i, _| inf(p.u[i], 1.0));
    for i in 0..N {
        for j in 0..N {
            let identity = if i == j { 1.0 } else { 0.0 };
            assert!(
                (p.a[M + i][j] - identity).abs() < f64::EPSILON,
                "{name}: bound rows"
            );
        }
    }
    let lower = SVector::<f64, N>::from_fn(|i, _| inf(p.l[M + i], -1.0));
    let upper = SVector::<f64, N>::from_fn(|i, _| inf(p.u[M + i], 1.0));
    let mut qp =
        QpSolver::new(&h, &f, &lower, &upper, &a, &bl, &bu, Settings::default()).expect("problem");
    let status = qp.solve();
    let info = *qp.info();
    let objective = info.objective + p.r;
    let rel = (objective - p.f_star).abs() / p.f_star.abs().max(1.0);
    println!(
        "{name}: {status:?} objective {objective} vs {} (rel {rel:.1e}), {info:?}",
        p.f_star
    );
    assert_eq!(status, Status::Solved, "{name}");
    assert!(rel <= 1e-8, "{name}: objective {objective} vs {}", p.f_star);
    assert!(
        info.primal_residual <= 1e-9,
        "{name}: primal residual {}",
        info.primal_residual
    );
    assert!(
        info.dual_residual <= 1e-9,
        "{name}: dual residual {}",
        info.dual_residual
    );
    ergo_tests::qp::assert_kkt(&qp, &h, &f, &lower, &upper, &a, &bl, &bu, 1e-9);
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
