//! Workloads of the QP solver: a deterministic n = 20, m = 40 problem
//! (about half of its rows active at the solution), cold and warm, and the
//! hand-load QP.

use ergo_core::Real;
use ergo_core::decide::handload::{Contact, HandLoad4, HandLoad8};
use ergo_core::decide::qp::{QpSolver, Settings};
use ergo_core::real;
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};

pub const N: usize = 20;
pub const M: usize = 40;

/// The data of a random problem of the tests' generator (condition number
/// 1e3, 10 of 40 rows active): H, f, A, b_u (rows `A x ≤ b_u`, no bounds).
pub fn problem<T: Real>(
    seed: u64,
) -> (
    SMatrix<T, N, N>,
    SVector<T, N>,
    SMatrix<T, M, N>,
    SVector<T, M>,
) {
    let mut rng = ergo_tests::random_qp::Rng(4242 + seed);
    let p = ergo_tests::random_qp::generate::<N, M>(&mut rng, 1e3, N / 2);
    (p.h.map(real), p.f.map(real), p.a.map(real), p.bu.map(real))
}

/// A workspace holding `problem(0)`, solved once.
pub fn workspace<T: Real>() -> Box<QpSolver<T, N, M>> {
    let (h, f, a, bu) = problem::<T>(0);
    let inf = SVector::<T, N>::repeat(T::one() / T::zero());
    let bl = SVector::<T, M>::repeat(-(T::one() / T::zero()));
    let mut qp = Box::new(
        QpSolver::new(&h, &f, &-inf, &inf, &a, &bl, &bu, Settings::default()).expect("qp"),
    );
    let _ = qp.solve();
    qp
}

/// A cold solve of a new problem in an existing workspace.
pub fn cold<T: Real>(
    qp: &mut QpSolver<T, N, M>,
    data: &(
        SMatrix<T, N, N>,
        SVector<T, N>,
        SMatrix<T, M, N>,
        SVector<T, M>,
    ),
) -> usize {
    let inf = SVector::<T, N>::repeat(T::one() / T::zero());
    let bl = SVector::<T, M>::repeat(-(T::one() / T::zero()));
    qp.reset();
    qp.update_matrices(&data.0, &data.2).expect("matrices");
    qp.update_linear(&data.1, &-inf, &inf, &bl, &data.3)
        .expect("linear");
    let _ = qp.solve();
    qp.info().iterations
}

/// A warm re-solve with the linear term `f`.
pub fn warm<T: Real>(qp: &mut QpSolver<T, N, M>, f: &SVector<T, N>, bu: &SVector<T, M>) -> usize {
    let inf = SVector::<T, N>::repeat(T::one() / T::zero());
    let bl = SVector::<T, M>::repeat(-(T::one() / T::zero()));
    qp.update_linear(f, &-inf, &inf, &bl, bu).expect("linear");
    let _ = qp.solve();
    qp.info().iterations
}

fn contacts<T: Real>() -> [Contact<T>; 8] {
    let s = real::<T>(0.15);
    let v = |x: f64, y: f64, z: f64| Vector3::new(real(x), real(y), real(z));
    [
        Contact::human(v(0.0, 0.15, 0.05), v(0.0, -1.0, 0.0)),
        Contact::human(v(0.0, -0.15, 0.05), v(0.0, 1.0, 0.0)),
        Contact::robot(v(0.15, 0.0, -0.05), v(-1.0, 0.0, 0.0)),
        Contact::robot(v(-0.15, 0.0, -0.05), v(1.0, 0.0, 0.0)),
        Contact::human(v(0.1, 0.15, -0.1), v(0.0, -1.0, 0.0)),
        Contact::human(v(-0.1, -0.15, -0.1), v(0.0, 1.0, 0.0)),
        Contact::robot(Vector3::new(s, real(0.1), real(0.1)), v(-1.0, 0.0, 0.0)),
        Contact::robot(Vector3::new(-s, real(-0.1), real(0.1)), v(1.0, 0.0, 0.0)),
    ]
}

fn pose<T: Real>() -> Isometry3<T> {
    Isometry3::from_parts(
        Translation3::new(real(0.6), real(0.1), real(1.0)),
        UnitQuaternion::from_euler_angles(real(0.1), real(-0.05), real(0.3)),
    )
}

/// Builds and solves the hand-load QP of a 10 kg box held at 4 contacts.
pub fn hand_load_4<T: Real>() -> T {
    let c = contacts::<T>();
    let four = [c[0], c[1], c[2], c[3]];
    let mut p =
        HandLoad4::new(&pose(), &Vector3::zeros(), real(10.0), real(9.81), &four).expect("problem");
    p.solve().forces.expect("balanced")[0].normal
}

/// The 8-contact problem of a box of `mass` kg.
fn hand_load_8_of<T: Real>(mass: f64) -> HandLoad8<T> {
    HandLoad8::new(
        &pose(),
        &Vector3::zeros(),
        real(mass),
        real(9.81),
        &contacts::<T>(),
    )
    .expect("problem")
}

/// The same at 8 contacts.
pub fn hand_load_8<T: Real>() -> T {
    hand_load_8_of::<T>(10.0).solve().forces.expect("balanced")[0].normal
}

/// The 8-contact hand load built once, for a 5 kg box (the workspace that
/// [`hand_load_8_update`] rebuilds in place).
pub fn hand_load_8_workspace<T: Real>() -> HandLoad8<T> {
    let mut p = hand_load_8_of(5.0);
    p.solve().forces.expect("balanced");
    p
}

/// Rebuilds the 8-contact problem in place for the 10 kg box and solves it
/// cold: the working set dropped first, as if the contacts were new.
pub fn hand_load_8_cold<T: Real>(p: &mut HandLoad8<T>) -> T {
    p.reset();
    hand_load_8_update(p)
}

/// Rebuilds the 8-contact problem in place for the 10 kg box and solves it,
/// warm from the previous contact state.
pub fn hand_load_8_update<T: Real>(p: &mut HandLoad8<T>) -> T {
    p.update(
        &pose(),
        &Vector3::zeros(),
        real(10.0),
        real(9.81),
        &contacts::<T>(),
    )
    .expect("problem");
    p.solve().forces.expect("balanced")[0].normal
}
