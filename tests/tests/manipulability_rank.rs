//! The velocity and force radii at exactly singular, nearly singular and
//! regular postures of the arm preset (issue 18, 1): against the issue's
//! independent values at the straight elbow, and against an independent
//! route everywhere — nalgebra's SVD (bidiagonalisation, not ergo's
//! one-sided Jacobi) with numpy's rank tolerance. The arm's Jacobian itself is checked against Pinocchio in
//! `tests/tests/capacity.rs`.

// The exact zeros and infinities at the singular posture are the point.
#![allow(clippy::float_cmp)]

use ergo_core::assess::manipulability::Manipulability;
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture};
use ergo_core::body::presets::arm;
use ergo_tests::subject;
use nalgebra::{SMatrix, SVector, Vector3, Vector4};

/// The positional hand Jacobian of the right arm preset of a 75 kg,
/// `stature` male at `q`.
fn jacobian_of(stature: f64, q: [f64; 4]) -> SMatrix<f64, 3, 4> {
    let body = Anthropometry::de_leva(Sex::Male, 75.0, stature).expect("anthropometry");
    let model = arm::model(&body, Side::Right).expect("model");
    let kin = Kinematics::compute(&model, &Posture::new(Vector3::zeros(), Vector4::from(q)))
        .expect("posture");
    let mut jac = Jacobian::zeros();
    kin.hand_jacobian(Side::Right, &mut jac).expect("jacobian");
    jac.joints.fixed_rows::<3>(0).into_owned()
}

/// [`jacobian_of`] the tests' reference subject (1.80 m).
fn jacobian(q: [f64; 4]) -> SMatrix<f64, 3, 4> {
    jacobian_of(subject::STATURE, q)
}

/// `(dᵀ (J Jᵀ)⁺ d)^(−1/2)` for a `d` in the range of `J` (the caller says
/// so): `(Σ (d·u_i)² / σ_i²)^(−1/2)` over nalgebra's SVD of `J`, the
/// singular values at or below numpy's rank tolerance left out.
fn reference_velocity_radius(j: &SMatrix<f64, 3, 4>, d: &SVector<f64, 3>) -> f64 {
    let svd = j.svd(true, false);
    let u = svd.u.expect("U");
    let tolerance = 4.0 * f64::EPSILON * svd.singular_values.max();
    let d = d.normalize();
    let sum: f64 = (0..3)
        .filter(|&i| svd.singular_values[i] > tolerance)
        .map(|i| (u.column(i).dot(&d) / svd.singular_values[i]).powi(2))
        .sum();
    1.0 / sum.sqrt()
}

/// `(dᵀ J Jᵀ d)^(−1/2)`: the force radius needs no inverse.
fn reference_force_radius(j: &SMatrix<f64, 3, 4>, d: &SVector<f64, 3>) -> f64 {
    let d = d.normalize();
    1.0 / d.dot(&(j * j.transpose() * d)).sqrt()
}

const DEG: f64 = core::f64::consts::PI / 180.0;

#[test]
fn straight_elbow_gives_the_flat_ellipses_radius() {
    // q = (90°, 0, 0, 0): the elbow straight, the arm's positional
    // Jacobian of rank 2. d = J (1, −0.5, 0.3, 0.8) lies in its range. The
    // issue's subject is 1.75 m tall (every length, so every σ and radius,
    // scales with stature: 1.80 m gives 0.7466 and 0.6681).
    let j = jacobian_of(1.75, [90.0 * DEG, 0.0, 0.0, 0.0]);
    let d = j * Vector4::new(1.0, -0.5, 0.3, 0.8);
    let m = Manipulability::of(&j).expect("svd");
    let sigma = m.singular_values();
    assert_eq!(sigma[2], 0.0, "rank 2: σ = {sigma}");
    // The flat ellipse's semi-axes and the radius (issue 18, 1).
    assert!((sigma[0] - 0.7258).abs() < 1e-4, "σ = {sigma}");
    assert!((sigma[1] - 0.6495).abs() < 1e-4, "σ = {sigma}");
    let r = m.velocity_radius(&d).expect("radius");
    assert!((r - 0.7158).abs() < 1e-4, "radius {r}");
    assert!(r >= sigma[1] && r <= sigma[0], "within the semi-axes: {r}");
    let want = reference_velocity_radius(&j, &d);
    assert!((r - want).abs() <= 1e-9 * want, "{r} against {want}");
    let f = m.force_radius(&d).expect("radius");
    let want = reference_force_radius(&j, &d);
    assert!((f - want).abs() <= 1e-9 * want, "{f} against {want}");
    // Along the lost direction: no velocity, any force.
    let lost = m.axes().column(2).into_owned();
    assert_eq!(m.velocity_radius(&lost).expect("radius"), 0.0);
    assert_eq!(m.force_radius(&lost).expect("radius"), f64::INFINITY);
    // A direction leaving the plane by more than rounding has radius 0.
    let tilted = d.normalize() + lost * 1e-6;
    assert_eq!(m.velocity_radius(&tilted).expect("radius"), 0.0);
    assert_eq!(m.scalar(), 0.0);
}

#[test]
fn nearly_singular_and_regular_postures_are_exact() {
    for (q, what) in [
        ([90.0 * DEG, 0.0, 0.0, 1e-4], "elbow 1e-4 rad from straight"),
        ([90.0 * DEG, 0.0, 0.0, 1e-2], "elbow 1e-2 rad from straight"),
        ([30.0 * DEG, 20.0 * DEG, -10.0 * DEG, 60.0 * DEG], "regular"),
    ] {
        let j = jacobian(q);
        let m = Manipulability::of(&j).expect("svd");
        assert!(m.singular_values()[2] > 0.0, "{what}: full rank");
        for qdot in [
            Vector4::new(1.0, -0.5, 0.3, 0.8),
            Vector4::new(0.0, 0.0, 0.0, 1.0),
            Vector4::new(-0.2, 1.0, 0.4, 0.0),
        ] {
            let d = j * qdot;
            let r = m.velocity_radius(&d).expect("radius");
            let want = reference_velocity_radius(&j, &d);
            assert!(
                (r - want).abs() <= 1e-8 * want,
                "{what}: {r} against {want}"
            );
            let f = m.force_radius(&d).expect("radius");
            let want = reference_force_radius(&j, &d);
            assert!(
                (f - want).abs() <= 1e-9 * want,
                "{what}: {f} against {want}"
            );
        }
        // Along the weakest axis the velocity radius is its σ.
        let weakest = m.axes().column(2).into_owned();
        let r = m.velocity_radius(&weakest).expect("radius");
        let s = m.singular_values()[2];
        assert!(
            (r - s).abs() <= 1e-9 * s.max(1e-300),
            "{what}: {r} against σ₃ = {s}"
        );
    }
}
