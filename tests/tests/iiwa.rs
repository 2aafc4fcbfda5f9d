//! `ergo_core::robot::iiwa` against Pinocchio (`tests/data/iiwa/reference.json`,
//! written by `tests/refgen/iiwa_ref.py`, which builds the same arm through
//! Pinocchio's API): TCP pose, Jacobian (LOCAL_WORLD_ALIGNED), CRBA mass
//! matrix, gravity and Coriolis torques for 40 random configurations of the
//! bare arm and of the arm with a tool, in f64 (≤ 1e-9 norm-wise relative)
//! and f32 (≤ 1e-4 norm-wise relative: rounding of a few f32 ulp per link,
//! accumulated over the seven links).
//!
//! Then the inverse kinematics (reachable targets from perturbed seeds,
//! unreachable targets), properties (M symmetric positive definite, the
//! Jacobian equal to finite differences of the forward kinematics) and bad
//! input.

use std::collections::BTreeMap;

use ergo_core::robot::iiwa::{Iiwa14, IkSettings, IkStatus, JOINTS};
use ergo_core::{Error, Input, Real, real};
use ergo_tests::oracle::{assert_close, f64_of, load};
use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use serde::Deserialize;

#[derive(Deserialize)]
struct Tool {
    xyz: [f64; 3],
    rpy: [f64; 3],
    payload_mass: f64,
    payload_com: [f64; 3],
}

#[derive(Deserialize)]
struct Case {
    q: Vec<f64>,
    qd: Vec<f64>,
    tcp_position: Vec<f64>,
    tcp_rotation: Vec<f64>,
    jacobian: Vec<f64>,
    mass_matrix: Vec<f64>,
    gravity: Vec<f64>,
    coriolis: Vec<f64>,
}

#[derive(Deserialize)]
struct Reference {
    gravity: [f64; 3],
    tool: Tool,
    cases: BTreeMap<String, Vec<Case>>,
}

fn vector<T: Real>(v: &[f64]) -> SVector<T, JOINTS> {
    SVector::from_iterator(v.iter().map(|x| real::<T>(*x)))
}

fn flat<T: Real>(it: impl IntoIterator<Item = T>) -> Vec<f64> {
    it.into_iter().map(f64_of).collect()
}

/// Row-major entries of a matrix.
fn rows<T: Real, const R: usize, const C: usize>(m: &nalgebra::SMatrix<T, R, C>) -> Vec<f64> {
    flat(m.transpose().iter().copied())
}

fn robot<T: Real>(tool: Option<&Tool>) -> Iiwa14<T> {
    let arm = Iiwa14::<T>::new();
    let Some(t) = tool else { return arm };
    let v = |a: [f64; 3]| Vector3::new(real::<T>(a[0]), real(a[1]), real(a[2]));
    let r = v(t.rpy);
    let tcp = Isometry3::from_parts(
        Translation3::from(v(t.xyz)),
        UnitQuaternion::from_euler_angles(r.x, r.y, r.z),
    );
    arm.with_tool(tcp, real(t.payload_mass), v(t.payload_com))
        .expect("tool")
}

fn check<T: Real>(tol: f64) {
    let data: Reference = load("iiwa/reference.json");
    let g = Vector3::new(
        real::<T>(data.gravity[0]),
        real(data.gravity[1]),
        real(data.gravity[2]),
    );
    for (name, cases) in &data.cases {
        let arm = robot::<T>((name == "tool").then_some(&data.tool));
        assert!(cases.len() >= 20);
        for (k, c) in cases.iter().enumerate() {
            let (q, qd) = (vector::<T>(&c.q), vector::<T>(&c.qd));
            let what = |s: &str| format!("{name} {k} {s}");
            let pose = arm.forward_kinematics(&q).expect("fk");
            let p = flat(pose.translation.vector.iter().copied());
            assert_close(&what("tcp position"), &p, &c.tcp_position, tol);
            let r = pose.rotation.to_rotation_matrix();
            assert_close(
                &what("tcp rotation"),
                &rows(r.matrix()),
                &c.tcp_rotation,
                tol,
            );
            let j = arm.jacobian(&q).expect("jacobian");
            assert_close(&what("jacobian"), &rows(&j), &c.jacobian, tol);
            let m = arm.mass_matrix(&q).expect("mass");
            assert_close(&what("mass matrix"), &rows(&m), &c.mass_matrix, tol);
            let gq = arm.gravity_torques(&q, &g).expect("gravity");
            assert_close(&what("gravity"), &flat(gq.iter().copied()), &c.gravity, tol);
            let cq = arm.coriolis_torques(&q, &qd).expect("coriolis");
            assert_close(
                &what("coriolis"),
                &flat(cq.iter().copied()),
                &c.coriolis,
                tol,
            );
        }
    }
}

#[test]
fn matches_pinocchio_f64() {
    check::<f64>(1e-9);
}

#[test]
fn matches_pinocchio_f32() {
    check::<f32>(1e-4);
}

/// A deterministic generator of configurations inside the limits.
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn config(&mut self, arm: &Iiwa14<f64>, margin: f64) -> SVector<f64, JOINTS> {
        SVector::from_fn(|i, _| {
            let (lo, hi) = (arm.q_min[i] + margin, arm.q_max[i] - margin);
            lo + (hi - lo) * self.uniform()
        })
    }
}

#[test]
fn ik_reaches_reachable_targets() {
    let arm = robot::<f64>(None);
    let settings = IkSettings::default();
    let mut rng = Lcg(7);
    let trials = 200;
    let mut converged = 0;
    for _ in 0..trials {
        let q = rng.config(&arm, 0.1);
        let target = arm.forward_kinematics(&q).expect("fk");
        let perturbation = SVector::from_fn(|_, _| 0.2 * (rng.uniform() - 0.5));
        let ik = arm
            .inverse_kinematics(&target, &(q + perturbation), &settings)
            .expect("ik");
        assert!(ik.q.iter().zip(arm.q_min.iter()).all(|(x, lo)| x >= lo));
        assert!(ik.q.iter().zip(arm.q_max.iter()).all(|(x, hi)| x <= hi));
        assert!(ik.iterations <= settings.max_iterations);
        if ik.status == IkStatus::Converged {
            converged += 1;
            assert!(ik.position_error <= settings.position_tolerance);
            assert!(ik.orientation_error <= settings.orientation_tolerance);
            let reached = arm.forward_kinematics(&ik.q).expect("fk");
            let dp = (reached.translation.vector - target.translation.vector).norm();
            assert!((dp - ik.position_error).abs() < 1e-12);
        }
    }
    assert!(
        converged * 100 >= trials * 95,
        "{converged} of {trials} converged"
    );
}

#[test]
fn ik_converges_in_f32() {
    let arm64 = robot::<f64>(None);
    let arm = robot::<f32>(None);
    let mut rng = Lcg(11);
    let settings = IkSettings::<f32>::default();
    let trials = 50;
    let mut converged = 0;
    for _ in 0..trials {
        let q = rng.config(&arm64, 0.1).cast::<f32>();
        let target = arm.forward_kinematics(&q).expect("fk");
        let seed = q.add_scalar(0.05);
        let ik = arm
            .inverse_kinematics(&target, &seed, &settings)
            .expect("ik");
        converged += usize::from(ik.status == IkStatus::Converged);
    }
    assert!(converged * 100 >= trials * 95, "{converged} of {trials}");
}

#[test]
fn ik_on_unreachable_targets_ends_in_a_status() {
    let arm = robot::<f64>(None);
    let settings = IkSettings::default();
    for target in [
        Isometry3::translation(2.0, 0.0, 0.5),
        Isometry3::translation(0.0, 0.0, 3.0),
        Isometry3::translation(0.0, 0.0, 0.0),
    ] {
        let ik = arm
            .inverse_kinematics(&target, &SVector::repeat(0.3), &settings)
            .expect("ik");
        assert!(
            matches!(ik.status, IkStatus::MaxIterations | IkStatus::Stalled),
            "{:?}",
            ik.status
        );
        assert!(ik.q.iter().all(|x| x.is_finite()));
        assert!(ik.position_error > settings.position_tolerance);
    }
}

#[test]
fn bad_input_is_refused() {
    let arm = robot::<f64>(None);
    let mut q = SVector::<f64, JOINTS>::zeros();
    q[3] = f64::NAN;
    let nan_q = Err(Error::NotFinite(Input::JointAngle(3)));
    assert_eq!(arm.forward_kinematics(&q).map(|_| ()), nan_q);
    assert_eq!(arm.jacobian(&q).map(|_| ()), nan_q);
    assert_eq!(arm.mass_matrix(&q).map(|_| ()), nan_q);
    assert_eq!(
        arm.gravity_torques(&q, &Vector3::zeros()).map(|_| ()),
        nan_q
    );
    let z = SVector::zeros();
    assert_eq!(
        arm.coriolis_torques(&z, &q).map(|_| ()),
        Err(Error::NotFinite(Input::JointVelocity(3)))
    );
    assert_eq!(
        arm.gravity_torques(&z, &Vector3::new(0.0, f64::INFINITY, 0.0))
            .map(|_| ()),
        Err(Error::NotFinite(Input::Gravity))
    );
    let settings = IkSettings::default();
    let nan_target = Isometry3::translation(f64::NAN, 0.0, 0.5);
    assert_eq!(
        arm.inverse_kinematics(&nan_target, &z, &settings)
            .map(|_| ()),
        Err(Error::NotFinite(Input::IkTarget))
    );
    assert_eq!(
        arm.inverse_kinematics(&Isometry3::identity(), &q, &settings)
            .map(|_| ()),
        nan_q
    );
    let bad = IkSettings {
        damping: -1.0,
        ..settings
    };
    assert_eq!(
        bad.validate(),
        Err(Error::NotPositive(Input::IkSetting("damping")))
    );
    let zero = IkSettings {
        max_iterations: 0,
        ..settings
    };
    assert!(zero.validate().is_err());
    assert_eq!(
        arm.with_tool(Isometry3::identity(), -1.0, Vector3::zeros())
            .map(|_| ()),
        Err(Error::Negative(Input::ToolMass))
    );
    assert_eq!(
        arm.with_tool(Isometry3::identity(), 1.0, Vector3::new(f64::NAN, 0.0, 0.0))
            .map(|_| ()),
        Err(Error::NotFinite(Input::ToolCom))
    );
}

fn config() -> impl Strategy<Value = SVector<f64, JOINTS>> {
    proptest::array::uniform7(-2.0f64..2.0).prop_map(SVector::from)
}

proptest! {
    #[test]
    fn mass_matrix_is_symmetric_positive_definite(q in config(), payload in 0.0f64..10.0) {
        let arm = Iiwa14::<f64>::new()
            .with_tool(Isometry3::translation(0.0, 0.0, 0.1), payload, Vector3::new(0.0, 0.02, 0.05))
            .expect("tool");
        let m = arm.mass_matrix(&q).expect("mass");
        prop_assert!((m - m.transpose()).amax() <= 1e-12 * m.amax());
        prop_assert!(ergo_core::math::Cholesky::new(&m).is_some());
        // Kinetic energy ½ q̇ᵀ M q̇ is positive for any non-zero q̇.
        let qd = SVector::<f64, JOINTS>::from_fn(|i, _| (i as f64 + 1.0).sin());
        prop_assert!(qd.dot(&(m * qd)) > 0.0);
    }

    #[test]
    fn jacobian_matches_finite_differences(q in config()) {
        let arm = Iiwa14::<f64>::new()
            .with_tool(Isometry3::translation(0.02, 0.0, 0.15), 0.0, Vector3::zeros())
            .expect("tool");
        let j = arm.jacobian(&q).expect("jacobian");
        let h = 1e-6;
        for i in 0..JOINTS {
            let mut dq = SVector::zeros();
            dq[i] = h;
            let (plus, minus) = (
                arm.forward_kinematics(&(q + dq)).expect("fk"),
                arm.forward_kinematics(&(q - dq)).expect("fk"),
            );
            let v = (plus.translation.vector - minus.translation.vector) / (2.0 * h);
            let w = (plus.rotation * minus.rotation.inverse()).scaled_axis() / (2.0 * h);
            prop_assert!((v - j.fixed_view::<3, 1>(0, i)).amax() < 1e-7);
            prop_assert!((w - j.fixed_view::<3, 1>(3, i)).amax() < 1e-7);
        }
    }
}
