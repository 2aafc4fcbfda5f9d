//! Random problems with a known solution over a conditioning sweep
//! (`ergo_tests::random_qp`): success is `‖x − x*‖∞ / (1 + ‖x*‖∞) ≤ 1e-6`.
//! Target: 100 % up to κ = 1e11 with `H`'s eigenvalues over `[1, κ]` and
//! over `[1/κ, 1]` (issue 17: the solver solved 19/50 at 1e10 and 0/50 at
//! 1e11 over `[1/κ, 1]` before its equilibration and refinement; DAQP's
//! own target is ≥ 94 % at 1e11); every `Solved` up to 1e6, and every one
//! over `[1/κ, 1]`, is a point the test's own KKT check accepts.

use ergo_core::decide::qp::{QpSolver, Settings, Status};
use ergo_tests::random_qp::{Rng, generate};
use nalgebra::SVector;

const N: usize = 20;
const M: usize = 40;

/// Solved and accurate out of 50; `low` puts `H`'s eigenvalues in `[1/κ, 1]`.
fn success_rate(kappa: f64, seed: u64, low: bool) -> (usize, usize) {
    let mut rng = Rng(seed);
    let mut ok = 0;
    let trials = 50;
    for _ in 0..trials {
        let p = generate::<N, M>(&mut rng, kappa, N / 2);
        let p = if low { p.scaled(1.0 / kappa) } else { p };
        let inf = SVector::<f64, N>::repeat(f64::INFINITY);
        let Ok(mut qp) = QpSolver::new(
            &p.h,
            &p.f,
            &-inf,
            &inf,
            &p.a,
            &SVector::repeat(f64::NEG_INFINITY),
            &p.bu,
            Settings::default(),
        ) else {
            continue;
        };
        if qp.solve() == Status::Solved {
            if kappa <= 1e6 || low {
                let (inf, ninf) = (
                    SVector::<f64, N>::repeat(f64::INFINITY),
                    SVector::<f64, M>::repeat(f64::NEG_INFINITY),
                );
                ergo_tests::qp::assert_kkt(&qp, &p.h, &p.f, &-inf, &inf, &p.a, &ninf, &p.bu, 1e-8);
            }
            let err = (qp.solution() - p.x).amax() / (1.0 + p.x.amax());
            if err <= 1e-6 {
                ok += 1;
            }
        }
    }
    (ok, trials)
}

#[test]
fn conditioning_sweep() {
    for low in [false, true] {
        for e in 1..=11 {
            let kappa = 10f64.powi(e);
            let (ok, n) = success_rate(kappa, 1000 + e as u64, low);
            println!(
                "κ = 1e{e}, eigenvalues {}: {ok}/{n}",
                if low { "[1/κ, 1]" } else { "[1, κ]" }
            );
            assert_eq!(ok, n, "κ = 1e{e} (low {low}): {ok}/{n} solved");
        }
    }
}
