//! The posture optimisation spread over calls (`Optimizer::begin` and
//! `resume`): resumed with any budget per call it takes the same iterates
//! as one `solve`; no call costs more than the bound stated on `resume`;
//! misuse is an `Err` that keeps the optimisation.

use ergo_core::body::Side;
use ergo_core::body::kinematics::Posture;
use ergo_core::body::presets::sagittal;
use ergo_core::decide::optimal_posture::{Optimizer, Problem, Progress, Settings, Solution, Start};
use ergo_core::observe::load::Tool;
use ergo_core::{Error, Input, Real, real};
use ergo_tests::posture::{SAGITTAL_ROWS, Sagittal, WHOLE_BODY_ROWS, WholeBody};
use nalgebra::{SVector, Vector3};
use proptest::prelude::*;

/// Cap on `resume` calls of one optimisation (the whole-body budget is 50
/// iterations; the seeded sagittal one 200).
const CALLS: usize = 1000;

/// `begin`, then `resume(budget)` until done: the solution and the calls.
fn resumed<T: Real, const N: usize, const M: usize>(
    opt: &mut Optimizer<T, N, M>,
    p: &Problem<'_, T, N>,
    start: &Posture<T, N>,
    mode: Start,
    budget: usize,
) -> (Solution<T, N>, usize) {
    opt.begin(p, start, mode).expect("begin");
    for call in 1..=CALLS {
        assert!(opt.running());
        match opt.resume(p, budget).expect("resume") {
            Progress::Done(s) => {
                assert!(!opt.running());
                return (s, call);
            }
            Progress::Running => {}
        }
    }
    panic!("not done after {CALLS} calls");
}

/// Every field of a solution, bit for bit (`{:?}` prints floats exactly).
fn bits<T: Real, const N: usize>(s: &Solution<T, N>) -> String {
    format!("{s:?}")
}

/// Cold, seeded and warm optimisations of `p`, resumed with budgets 1, 2
/// and 5 per call, against the same optimisations solved in one call.
fn same_iterates<T: Real, const N: usize, const M: usize>(
    plain: &Problem<'_, T, N>,
    seeded: &Problem<'_, T, N>,
    start: &Posture<T, N>,
    moved: &Posture<T, N>,
) {
    let mut one = Optimizer::<T, N, M>::new(Settings::default()).expect("optimiser");
    let mut spread = one.clone();
    for budget in [1, 2, 5] {
        for (p, pose, mode) in [
            (plain, start, Start::Cold),
            (plain, moved, Start::Warm),
            (seeded, start, Start::Cold),
        ] {
            let whole = one.solve(p, pose, mode).expect("solve");
            let (s, calls) = resumed(&mut spread, p, pose, mode, budget);
            assert_eq!(bits(&s), bits(&whole), "budget {budget}, {mode:?}");
            assert_eq!(calls, whole.info.iterations.div_ceil(budget).max(1));
            assert_eq!(
                spread.active().collect::<Vec<_>>(),
                one.active().collect::<Vec<_>>()
            );
        }
    }
}

#[test]
fn resumed_sagittal_optimisations_take_the_same_iterates() {
    fn check<T: Real>() {
        let s = Sagittal::<T>::new();
        let (plain, seeded) = (s.problem(false), s.problem(true));
        same_iterates::<T, 5, SAGITTAL_ROWS>(&plain, &seeded, &s.start, &s.moved);
    }
    check::<f64>();
    check::<f32>();
}

#[test]
fn resumed_whole_body_optimisations_take_the_same_iterates() {
    fn check<T: Real>() {
        let w = WholeBody::<T>::new();
        let p = w.problem(false);
        let mut one =
            Optimizer::<T, 23, WHOLE_BODY_ROWS>::new(Settings::default()).expect("optimiser");
        let mut spread = one.clone();
        let whole = one.solve(&p, &w.start, Start::Cold).expect("solve");
        let (s, _) = resumed(&mut spread, &p, &w.start, Start::Cold, 1);
        assert_eq!(bits(&s), bits(&whole));
    }
    check::<f64>();
    check::<f32>();
}

/// The bound of `Optimizer::resume`: at most `N + B + 5` evaluations per
/// SQP iteration, `B` the backtracks.
fn per_iteration(settings: &Settings<f64>) -> usize {
    sagittal::JOINTS + settings.max_backtracks + 5
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// From arbitrary starts, with a CoP margin that can make the problem
    /// infeasible (restoration steps): `solve_within(k)` is the first `k`
    /// iterations of one optimisation, so its evaluations count those of
    /// `begin` (one) and of `k` iterations, and their growth from `k − 1`
    /// to `k` is the cost of the `k`-th `resume(1)`.
    #[test]
    fn no_iteration_exceeds_the_stated_evaluations(
        q in proptest::array::uniform5(-0.5f64..2.0),
        margin in 0.0f64..0.12,
    ) {
        let s = Sagittal::<f64>::new();
        let mut p = s.problem(true);
        p.cop_margin = margin;
        let start = Posture::standing(&s.workstation.model, Side::Right, &SVector::from(q)).expect("start");
        let settings = Settings::default();
        let bound = per_iteration(&settings);
        let mut opt = Optimizer::<f64, 5, SAGITTAL_ROWS>::new(settings).expect("optimiser");
        let mut last = 1;
        for k in 1..=40 {
            let r = opt.solve_within(&p, &start, Start::Cold, k).expect("solve");
            let e = r.info.evaluations;
            prop_assert!(e <= 1 + k * bound, "{k} iterations, {e} evaluations");
            prop_assert!(e - last <= bound, "iteration {k}: {} evaluations", e - last);
            last = e;
            if r.info.iterations < k {
                break;
            }
        }
    }
}

#[test]
fn misuse_is_an_error_that_keeps_the_optimisation() {
    let s = Sagittal::<f64>::new();
    let p = s.problem(false);
    let mut opt = Optimizer::<f64, 5, SAGITTAL_ROWS>::new(Settings::default()).expect("optimiser");
    let whole = opt.clone().solve(&p, &s.start, Start::Cold).expect("solve");
    let refused = |e| Some(Error::OutOfRange(Input::Optimiser(e)));
    assert!(!opt.running());
    assert_eq!(opt.resume(&p, 1).err(), refused("no optimisation begun"));

    opt.begin(&p, &s.start, Start::Cold).expect("begin");
    assert_eq!(opt.resume(&p, 0).err(), refused("budget"));
    let mut other = p;
    other.tool = Tool::new(real(2.0), Vector3::zeros()).expect("tool");
    assert_eq!(opt.resume(&other, 1).err(), refused("problem"));
    let mut other = p;
    other.upper[1] = real(1.0);
    assert_eq!(opt.resume(&other, 1).err(), refused("problem"));
    assert!(opt.running());
    let mut done = None;
    for _ in 0..CALLS {
        if let Progress::Done(s) = opt.resume(&p, 3).expect("resume") {
            done = Some(s);
            break;
        }
        assert_eq!(opt.resume(&other, 1).err(), refused("problem"));
    }
    let done = done.expect("done");
    assert_eq!(bits(&done), bits(&whole));
    assert_eq!(opt.resume(&p, 1).err(), refused("no optimisation begun"));

    opt.begin(&p, &s.start, Start::Cold).expect("begin");
    assert!(matches!(opt.resume(&p, 1), Ok(Progress::Running)));
    opt.cancel();
    assert!(!opt.running());
    assert_eq!(opt.resume(&p, 1).err(), refused("no optimisation begun"));

    // A begin replaces the optimisation in progress; bad input leaves none.
    let seeded = s.problem(true);
    let cold = opt
        .clone()
        .solve(&seeded, &s.moved, Start::Cold)
        .expect("solve");
    opt.begin(&p, &s.start, Start::Cold).expect("begin");
    assert!(matches!(opt.resume(&p, 2), Ok(Progress::Running)));
    let (again, _) = resumed(&mut opt, &seeded, &s.moved, Start::Cold, 4);
    assert_eq!(bits(&again), bits(&cold));
    opt.begin(&p, &s.start, Start::Cold).expect("begin");
    let mut bad = p;
    bad.cop_margin = real(-1.0);
    assert_eq!(
        opt.begin(&bad, &s.start, Start::Cold).err(),
        refused("cop_margin")
    );
    assert!(!opt.running());
}
