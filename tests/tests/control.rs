//! The robot-side control kernels against numpy/scipy
//! (`tests/data/control/reference.json`, written by
//! `tests/refgen/control_ref.py`): the Cartesian inertia, the
//! double-diagonalisation damping for the kim2019 stiffness and a random SPD
//! stiffness, the full impedance torques, the pseudo-inverse wrench and the
//! quintic, in f64 (≤ 1e-9 norm-wise relative; the quintic 1e-12) and f32
//! (Λ, D, w ≤ 1e-4; wrenches and torques ≤ 1e-3; the quintic 1e-6).

use ergo_core::Real;
use ergo_core::robot::contact_force::external_wrench;
use ergo_core::robot::impedance::{
    Impedance, ImpedanceGains, ImpedanceInput, cartesian_inertia, damping_matrix,
    double_diagonalisation, pose_error,
};
use ergo_core::robot::trajectory::Quintic;
use ergo_tests::oracle::{assert_close, f64_of, load};
use nalgebra::{Isometry3, Quaternion, SMatrix, SVector, Translation3, UnitQuaternion};
use serde::Deserialize;

#[derive(Deserialize)]
struct Reference {
    zeta: f64,
    k_kim_diagonal: Vec<f64>,
    arms: Vec<Arm>,
    quintic_duration: f64,
    quintic: Vec<QuinticPoint>,
}

#[derive(Deserialize)]
struct Arm {
    jacobian: Vec<Vec<f64>>,
    mass_matrix: Vec<Vec<f64>>,
    lambda: Vec<Vec<f64>>,
    k_random: Vec<Vec<f64>>,
    damping_kim: Vec<Vec<f64>>,
    w_kim: Vec<f64>,
    damping_random: Vec<Vec<f64>>,
    w_random: Vec<f64>,
    tau_ext: Vec<f64>,
    wrench_exact: Vec<f64>,
    wrench_damped_0_1: Vec<f64>,
    impedance: ImpedanceCase,
}

#[derive(Deserialize)]
struct ImpedanceCase {
    actual_translation: [f64; 3],
    actual_quaternion_xyzw: [f64; 4],
    desired_translation: [f64; 3],
    desired_quaternion_xyzw: [f64; 4],
    desired_twist: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    q_null: Vec<f64>,
    pose_error: Vec<f64>,
    wrench: Vec<f64>,
    null_torque: Vec<f64>,
    torque: Vec<f64>,
    damping: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
struct QuinticPoint {
    t: f64,
    s: f64,
    rate: f64,
    acceleration: f64,
}

fn matrix<T: Real, const R: usize, const C: usize>(rows: &[Vec<f64>]) -> SMatrix<T, R, C> {
    SMatrix::from_fn(|r, c| ergo_core::real(rows[r][c]))
}

fn vector<T: Real, const N: usize>(v: &[f64]) -> SVector<T, N> {
    SVector::from_fn(|i, _| ergo_core::real(v[i]))
}

fn pose<T: Real>(t: &[f64; 3], q: &[f64; 4]) -> Isometry3<T> {
    let r = |x: f64| ergo_core::real::<T>(x);
    Isometry3::from_parts(
        Translation3::new(r(t[0]), r(t[1]), r(t[2])),
        UnitQuaternion::new_normalize(Quaternion::new(r(q[3]), r(q[0]), r(q[1]), r(q[2]))),
    )
}

fn rows<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> Vec<f64> {
    (0..R)
        .flat_map(|r| (0..C).map(move |c| f64_of(m[(r, c)])))
        .collect()
}

fn flat(rows: &[Vec<f64>]) -> Vec<f64> {
    rows.iter().flatten().copied().collect()
}

fn values<T: Real>(v: impl IntoIterator<Item = T>) -> Vec<f64> {
    v.into_iter().map(f64_of).collect()
}

/// Tolerances of one scalar type: Λ and D, the torques, the quintic.
struct Tol {
    matrices: f64,
    torques: f64,
    quintic: f64,
}

fn check_arms<T: Real>(tol: &Tol) {
    let data: Reference = load("control/reference.json");
    assert!(data.arms.len() >= 20);
    let zeta = ergo_core::real::<T>(data.zeta);
    let k_kim = SMatrix::<T, 6, 6>::from_diagonal(&vector(&data.k_kim_diagonal));
    for (i, a) in data.arms.iter().enumerate() {
        let j: SMatrix<T, 6, 7> = matrix(&a.jacobian);
        let m: SMatrix<T, 7, 7> = matrix(&a.mass_matrix);
        let lambda = cartesian_inertia(&j, &m).expect("Λ");
        assert_close(
            &format!("arm {i} Λ"),
            &rows(&lambda),
            &flat(&a.lambda),
            tol.matrices,
        );
        // The damping against the reference Λ, so that it is tested alone.
        let lambda_ref: SMatrix<T, 6, 6> = matrix(&a.lambda);
        let d = damping_matrix(&k_kim, &lambda_ref, zeta).expect("D");
        assert_close(
            &format!("arm {i} D kim"),
            &rows(&d),
            &flat(&a.damping_kim),
            tol.matrices,
        );
        let w = double_diagonalisation(&k_kim, &lambda_ref).expect("w").w;
        assert_close(
            &format!("arm {i} w kim"),
            &values(w.iter().copied()),
            &a.w_kim,
            tol.matrices,
        );
        let k_rand: SMatrix<T, 6, 6> = matrix(&a.k_random);
        let d = damping_matrix(&k_rand, &lambda_ref, zeta).expect("D");
        assert_close(
            &format!("arm {i} D random"),
            &rows(&d),
            &flat(&a.damping_random),
            tol.matrices,
        );
        let w = double_diagonalisation(&k_rand, &lambda_ref).expect("w").w;
        assert_close(
            &format!("arm {i} w random"),
            &values(w.iter().copied()),
            &a.w_random,
            tol.matrices,
        );

        let tau: SVector<T, 7> = vector(&a.tau_ext);
        let f = external_wrench(&j, &tau, T::zero()).expect("F");
        assert_close(
            &format!("arm {i} F exact"),
            &values(f.iter().copied()),
            &a.wrench_exact,
            tol.torques,
        );
        let f = external_wrench(&j, &tau, ergo_core::real(0.1)).expect("F");
        assert_close(
            &format!("arm {i} F damped"),
            &values(f.iter().copied()),
            &a.wrench_damped_0_1,
            tol.torques,
        );

        check_impedance(i, &j, &m, &a.impedance, tol);
    }
}

fn check_impedance<T: Real>(
    i: usize,
    j: &SMatrix<T, 6, 7>,
    m: &SMatrix<T, 7, 7>,
    c: &ImpedanceCase,
    tol: &Tol,
) {
    let actual = pose::<T>(&c.actual_translation, &c.actual_quaternion_xyzw);
    let desired = pose::<T>(&c.desired_translation, &c.desired_quaternion_xyzw);
    let (twist, q, qd, q_null) = (
        vector(&c.desired_twist),
        vector(&c.q),
        vector(&c.qd),
        vector(&c.q_null),
    );
    let e = pose_error(&desired, &actual);
    assert_close(
        &format!("arm {i} pose error"),
        &values(e.iter().copied()),
        &c.pose_error,
        tol.torques,
    );
    let imp = Impedance::<T, 7>::new(ImpedanceGains::default()).expect("gains");
    let out = imp
        .torques(&ImpedanceInput {
            jacobian: j,
            mass_matrix: m,
            actual: &actual,
            desired: &desired,
            desired_twist: &twist,
            q: &q,
            qd: &qd,
            q_null: &q_null,
        })
        .expect("torques");
    assert_close(
        &format!("arm {i} D"),
        &rows(&out.damping),
        &flat(&c.damping),
        tol.torques,
    );
    assert_close(
        &format!("arm {i} wrench"),
        &values(out.wrench.iter().copied()),
        &c.wrench,
        tol.torques,
    );
    assert_close(
        &format!("arm {i} τ_null"),
        &values(out.null_torque.iter().copied()),
        &c.null_torque,
        tol.torques,
    );
    assert_close(
        &format!("arm {i} τ"),
        &values(out.torque.iter().copied()),
        &c.torque,
        tol.torques,
    );
}

fn check_quintic<T: Real>(tol: f64) {
    let data: Reference = load("control/reference.json");
    let quintic = Quintic::new(ergo_core::real::<T>(data.quintic_duration)).expect("T");
    for p in &data.quintic {
        let s = quintic.sample(ergo_core::real(p.t));
        assert_close(
            &format!("quintic at {}", p.t),
            &values([s.s, s.rate, s.acceleration]),
            &[p.s, p.rate, p.acceleration],
            tol,
        );
    }
}

#[test]
fn f64_matches_scipy() {
    let tol = Tol {
        matrices: 1e-9,
        torques: 1e-9,
        quintic: 1e-12,
    };
    check_arms::<f64>(&tol);
    check_quintic::<f64>(tol.quintic);
}

#[test]
fn f32_error_is_bounded() {
    let tol = Tol {
        matrices: 1e-4,
        torques: 1e-3,
        quintic: 1e-6,
    };
    check_arms::<f32>(&tol);
    check_quintic::<f32>(tol.quintic);
}
