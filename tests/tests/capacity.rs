//! Capacity kernels against independent references (`tests/data/capacity/`,
//! written by `tests/refgen/capacity_ref.py`): the arm's Jacobian and the
//! joint torques of peternel2021 eq. 6 against Pinocchio, manipulability
//! against numpy's SVD and inverse, the muscular manipulability K of kim2021
//! eq. 18 against numpy's own fit, pinv and eigh; f64 ≤ 1e-9, f32 ≤ 1e-4
//! (norm-wise).

use ergo_core::Real;
use ergo_core::assess::manipulability::Manipulability;
use ergo_core::assess::muscle::{ArmMuscles, muscular_manipulability};
use ergo_core::body::Side;
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_tests::oracle::{assert_close, f64_of, load, vec3};
use ergo_tests::subject;
use nalgebra::{SMatrix, SVector, Vector3};
use serde::Deserialize;

#[derive(Deserialize)]
struct SvdRecord {
    matrix: Vec<Vec<f64>>,
    sigma: Vec<f64>,
    u: Vec<Vec<f64>>,
    w: f64,
    direction: Vec<f64>,
    force_radius: f64,
    velocity_radius: Option<f64>,
}

#[derive(Deserialize)]
struct MuscularRecord {
    k: Vec<Vec<f64>>,
    eigenvalues: Vec<f64>,
    ratio: f64,
}

#[derive(Deserialize)]
struct ArmPosture {
    q: Vec<f64>,
    hand: [f64; 3],
    jacobian: Vec<Vec<f64>>,
    force: [f64; 3],
    torque: Vec<f64>,
    positional: SvdRecord,
    full: SvdRecord,
    muscular: MuscularRecord,
}

#[derive(Deserialize)]
struct CapacityFile {
    gravity: f64,
    postures: Vec<ArmPosture>,
    matrices_6x7: Vec<SvdRecord>,
}

fn matrix<T: Real, const R: usize, const C: usize>(rows: &[Vec<f64>]) -> SMatrix<T, R, C> {
    SMatrix::from_fn(|r, c| ergo_core::real(rows[r][c]))
}

fn check_svd<T: Real, const R: usize, const C: usize>(
    what: &str,
    m: &Manipulability<T, R>,
    rec: &SvdRecord,
    tol: f64,
) {
    let sigma: Vec<f64> = m.singular_values().iter().map(|s| f64_of(*s)).collect();
    assert_close(&format!("{what} σ"), &sigma, &rec.sigma, tol);
    assert_close(&format!("{what} w"), &[f64_of(m.scalar())], &[rec.w], tol);
    // Axes are unique up to sign where the singular values are distinct.
    let scale = rec.sigma[0].max(1.0);
    for i in 0..R {
        let distinct = (0..R).all(|k| k == i || (rec.sigma[k] - rec.sigma[i]).abs() > 1e-6 * scale);
        if distinct && rec.sigma[i] > 1e-6 * scale {
            let dot: f64 = (0..R).map(|r| f64_of(m.axes()[(r, i)]) * rec.u[r][i]).sum();
            assert!(
                (dot.abs() - 1.0).abs() < tol * 10.0,
                "{what} axis {i}: |u·u_ref| = {}",
                dot.abs()
            );
        }
    }
    let d = SVector::<T, R>::from_fn(|i, _| ergo_core::real(rec.direction[i]));
    let force = f64_of(m.force_radius(&d).expect("direction"));
    assert_close(
        &format!("{what} force radius"),
        &[force],
        &[rec.force_radius],
        tol,
    );
    let velocity = f64_of(m.velocity_radius(&d).expect("direction"));
    match rec.velocity_radius {
        Some(v) => assert_close(&format!("{what} velocity radius"), &[velocity], &[v], tol),
        // J Jᵀ is singular: the velocity ellipsoid is flat, and a generic direction has radius 0.
        None => assert!(
            velocity <= tol,
            "{what}: velocity radius {velocity} of a flat ellipsoid"
        ),
    }
}

fn check<T: Real>(model: &BodyModel<T, 4>, tol: f64) {
    let data: CapacityFile = load("capacity/arm.json");
    let env = Environment::new(ergo_core::real(data.gravity), T::zero()).expect("env");
    assert!(data.postures.len() >= 100);
    let muscles = ArmMuscles::<T>::mobl().expect("muscles");
    for (k, p) in data.postures.iter().enumerate() {
        let q = SVector::<T, 4>::from_iterator(p.q.iter().map(|v| ergo_core::real(*v)));
        let kin = Kinematics::compute(model, &Posture::new(Vector3::zeros(), q)).expect("posture");
        let hand = kin.hand(Side::Right).expect("hand");
        assert_close(
            &format!("posture {k} hand"),
            &hand.iter().map(|x| f64_of(*x)).collect::<Vec<_>>(),
            &p.hand,
            tol,
        );
        let mut jac = Jacobian::zeros();
        kin.hand_jacobian(Side::Right, &mut jac).expect("jacobian");
        let j = jac.joints;
        let rows: Vec<f64> = (0..6)
            .flat_map(|r| (0..4).map(move |c| j[(r, c)]))
            .map(f64_of)
            .collect();
        let want: Vec<f64> = p.jacobian.iter().flatten().copied().collect();
        assert_close(&format!("posture {k} jacobian"), &rows, &want, tol);
        let tau = kin
            .hand_force_torques(&env, Side::Right, &vec3(&p.force))
            .expect("eq. 6");
        assert_close(
            &format!("posture {k} eq. 6"),
            &tau.iter().map(|x| f64_of(*x)).collect::<Vec<_>>(),
            &p.torque,
            tol,
        );
        let positional = Manipulability::of(&j.fixed_rows::<3>(0).into_owned()).expect("svd");
        check_svd::<T, 3, 4>(
            &format!("posture {k} positional"),
            &positional,
            &p.positional,
            tol,
        );
        let full = Manipulability::of(&j).expect("svd");
        check_svd::<T, 6, 4>(&format!("posture {k} full"), &full, &p.full, tol);
        let mm =
            muscular_manipulability(&kin, Side::Right, [0, 1, 2, 3], &muscles).expect("eq. 18");
        let kk: Vec<f64> = mm.k.iter().map(|x| f64_of(*x)).collect();
        let want: Vec<f64> = p.muscular.k.iter().flatten().copied().collect();
        assert_close(&format!("posture {k} K"), &kk, &want, tol);
        let ev: Vec<f64> = mm.eigenvalues.iter().map(|x| f64_of(*x)).collect();
        assert_close(
            &format!("posture {k} eigenvalues of K"),
            &ev,
            &p.muscular.eigenvalues,
            tol,
        );
        assert_close(
            &format!("posture {k} M"),
            &[f64_of(mm.ratio())],
            &[p.muscular.ratio],
            tol,
        );
    }
    for (k, rec) in data.matrices_6x7.iter().enumerate() {
        let m = Manipulability::of(&matrix::<T, 6, 7>(&rec.matrix)).expect("svd");
        check_svd::<T, 6, 7>(&format!("6×7 matrix {k}"), &m, rec, tol);
    }
}

#[test]
fn arm_f64() {
    check(&subject::arm::<f64>().expect("model"), 1e-9);
}

#[test]
fn arm_f32() {
    check(&subject::arm::<f32>().expect("model"), 1e-4);
}
