//! Workloads of the posture optimiser: the problems of
//! [`ergo_tests::posture`] (the sagittal problem of the reference data and
//! the whole body on both feet), cold and warm.

use ergo_core::Real;
use ergo_core::body::kinematics::Posture;
use ergo_core::decide::optimal_posture::{Optimizer, Problem, Settings, Solution, Start};

// Not every bench that includes the workloads uses these.
#[allow(unused_imports)]
pub use ergo_tests::posture::{SAGITTAL_ROWS, Sagittal, WHOLE_BODY_ROWS, WholeBody};

/// A fresh optimiser with default settings.
pub fn optimizer<T: Real, const N: usize, const M: usize>() -> Optimizer<T, N, M> {
    Optimizer::new(Settings::default()).expect("optimiser")
}

/// A cold optimisation.
pub fn cold<T: Real, const N: usize, const M: usize>(
    opt: &mut Optimizer<T, N, M>,
    p: &Problem<'_, T, N>,
    start: &Posture<T, N>,
) -> Solution<T, N> {
    opt.solve(p, start, Start::Cold).expect("solve")
}

/// A warm re-optimisation after the worker moved from `from` to `to`.
pub fn warm<T: Real, const N: usize, const M: usize>(
    opt: &mut Optimizer<T, N, M>,
    p: &Problem<'_, T, N>,
    to: &Posture<T, N>,
) -> Solution<T, N> {
    opt.solve(p, to, Start::Warm).expect("solve")
}
