//! Invariants of the robot-side control kernels (proptest), and a closed-loop
//! run of the impedance law on a simulated 7-joint arm.

use ergo_core::math::Cholesky;
use ergo_core::robot::contact_force::{PushDetector, PushSign, external_wrench};
use ergo_core::robot::impedance::{
    Impedance, ImpedanceGains, ImpedanceInput, damping_matrix, double_diagonalisation,
};
use ergo_core::robot::retarget::Retarget;
use ergo_core::robot::trajectory::PoseTrajectory;
use nalgebra::{
    Isometry3, Matrix1, SMatrix, SVector, Translation3, UnitQuaternion, Vector3, Vector6,
};
use proptest::prelude::*;

/// A symmetric positive-definite matrix `A Aᵀ + floor I` from random entries.
fn spd<const D: usize>(entries: &[f64], floor: f64, scale: f64) -> SMatrix<f64, D, D> {
    let a = SMatrix::<f64, D, D>::from_fn(|r, c| entries[r * D + c]);
    (a * a.transpose() + SMatrix::identity() * floor) * scale
}

fn entries(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0..1.0f64, n)
}

/// A 6×7 Jacobian `[I | 0] + noise`, safely of full row rank.
fn jacobian(e: &[f64]) -> SMatrix<f64, 6, 7> {
    SMatrix::from_fn(|r, c| if r == c { 1.0 } else { 0.0 } + 0.3 * e[r * 7 + c])
}

fn pose(v: &[f64]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from_scaled_axis(Vector3::new(v[3], v[4], v[5]) * 2.0),
    )
}

fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn damping_is_symmetric_positive_definite(k in entries(36), l in entries(36), zeta in 0.1..2.0f64) {
        let (k, lambda) = (spd::<6>(&k, 0.1, 1000.0), spd::<6>(&l, 0.05, 5.0));
        let d = damping_matrix(&k, &lambda, zeta).expect("D");
        prop_assert!((d - d.transpose()).norm() <= 1e-9 * d.norm());
        prop_assert!(Cholesky::new(&d).is_some());
    }

    #[test]
    fn one_dof_critical_damping_is_two_root_k_lambda(k in 1.0..5000.0f64, lambda in 0.1..20.0f64, zeta in 0.1..2.0f64) {
        let d = damping_matrix(&Matrix1::new(k), &Matrix1::new(lambda), 1.0).expect("D")[(0, 0)];
        prop_assert!(rel_err(d, 2.0 * (k * lambda).sqrt()) < 1e-12);
        let d = damping_matrix(&Matrix1::new(k), &Matrix1::new(lambda), zeta).expect("D")[(0, 0)];
        prop_assert!(rel_err(d, 2.0 * zeta * (k * lambda).sqrt()) < 1e-12);
    }

    #[test]
    fn q_diagonalises_inertia_stiffness_and_damping(k in entries(36), l in entries(36), zeta in 0.1..2.0f64) {
        let (k, lambda) = (spd::<6>(&k, 0.1, 1000.0), spd::<6>(&l, 0.05, 5.0));
        let dd = double_diagonalisation(&k, &lambda).expect("Q");
        let q = dd.q;
        prop_assert!((q * q.transpose() - lambda).norm() <= 1e-9 * lambda.norm());
        prop_assert!((q * SMatrix::from_diagonal(&dd.w) * q.transpose() - k).norm() <= 1e-9 * k.norm());
        // Q⁻¹ D Q⁻ᵀ = diag(2ζ√w): each mode is damped with ratio ζ.
        let d = damping_matrix(&k, &lambda, zeta).expect("D");
        let qi = q.try_inverse().expect("Q invertible");
        let modal = qi * d * qi.transpose();
        let want = SMatrix::from_diagonal(&dd.w.map(|w| 2.0 * zeta * w.sqrt()));
        prop_assert!((modal - want).norm() <= 1e-8 * want.norm());
        prop_assert!(dd.w.iter().all(|&w| w > 0.0));
    }

    #[test]
    fn external_wrench_inverts_jacobian_transpose(e in entries(42), f in entries(6)) {
        let j = jacobian(&e);
        let f = Vector6::from_column_slice(&f) * 50.0;
        let got = external_wrench(&j, &(j.transpose() * f), 0.0).expect("F");
        prop_assert!((got - f).norm() <= 1e-9 * f.norm().max(1.0));
    }

    #[test]
    fn null_torque_causes_no_task_acceleration(e in entries(42), m in entries(49), v in entries(12), q in entries(21)) {
        let j = jacobian(&e);
        let m = spd::<7>(&m, 0.1, 1.0);
        let (actual, desired) = (pose(&v[..6]), pose(&v[6..]));
        let qv = |k: usize| SVector::<f64, 7>::from_column_slice(&q[7 * k..7 * k + 7]);
        let twist = Vector6::zeros();
        let imp = Impedance::<f64, 7>::new(ImpedanceGains::default()).expect("gains");
        let out = imp.torques(&ImpedanceInput {
            jacobian: &j, mass_matrix: &m, actual: &actual, desired: &desired,
            desired_twist: &twist, q: &qv(0), qd: &qv(1), q_null: &qv(2),
        }).expect("τ");
        let m_inv = m.try_inverse().expect("M⁻¹");
        let acc = j * m_inv * out.null_torque;
        prop_assert!(acc.norm() <= 1e-9 * (j * m_inv).norm() * out.null_torque.norm().max(1.0));
        prop_assert!((out.torque - j.transpose() * out.wrench - out.null_torque).norm() <= 1e-9 * out.torque.norm().max(1.0));
    }

    #[test]
    fn trajectory_boundary_conditions(a in entries(6), b in entries(6), duration in 0.2..10.0f64) {
        let (start, goal) = (pose(&a), pose(&b));
        let traj = PoseTrajectory::new(start, goal, duration).expect("trajectory");
        let s0 = traj.sample(0.0);
        let s1 = traj.sample(duration);
        prop_assert!((s0.pose.translation.vector - start.translation.vector).norm() < 1e-12);
        prop_assert!(s0.pose.rotation.angle_to(&start.rotation) < 1e-9);
        prop_assert_eq!(s1.pose, goal);
        prop_assert!(!s0.done && s1.done);
        for s in [s0, s1] {
            prop_assert!(s.twist.norm() < 1e-12 && s.acceleration.norm() < 1e-12);
        }
        let mid = traj.sample(duration / 2.0);
        let dp = (goal.translation.vector - start.translation.vector).norm();
        let angle = start.rotation.angle_to(&goal.rotation);
        prop_assert!((mid.twist.fixed_rows::<3>(0).norm() - 1.875 * dp / duration).abs() < 1e-9);
        prop_assert!((mid.twist.fixed_rows::<3>(3).norm() - 1.875 * angle / duration).abs() < 1e-9);
        prop_assert!(mid.acceleration.norm() < 1e-9);
    }

    #[test]
    fn trajectory_twist_is_the_derivative_of_the_pose(a in entries(6), b in entries(6), frac in 0.05..0.95f64) {
        let traj = PoseTrajectory::new(pose(&a), pose(&b), 2.0).expect("trajectory");
        let (t, h) = (2.0 * frac, 1e-6);
        let (p, m) = (traj.sample(t + h).pose, traj.sample(t - h).pose);
        let v = (p.translation.vector - m.translation.vector) / (2.0 * h);
        let w = (p.rotation * m.rotation.inverse()).scaled_axis() / (2.0 * h);
        let twist = traj.sample(t).twist;
        prop_assert!((v - twist.fixed_rows::<3>(0)).norm() < 1e-6);
        prop_assert!((w - twist.fixed_rows::<3>(3)).norm() < 1e-6);
    }

    #[test]
    fn speed_limited_trajectory_respects_the_limits(a in entries(6), b in entries(6), v in 0.05..1.0f64, w in 0.1..2.0f64) {
        let traj = PoseTrajectory::with_speed_limits(pose(&a), pose(&b), v, w, 0.5).expect("trajectory");
        prop_assert!(traj.duration() >= 0.5);
        let mid = traj.sample(traj.duration() / 2.0).twist;
        prop_assert!(mid.fixed_rows::<3>(0).norm() <= v * (1.0 + 1e-12));
        prop_assert!(mid.fixed_rows::<3>(3).norm() <= w * (1.0 + 1e-12));
    }

    #[test]
    fn small_motions_never_retarget(steps in prop::collection::vec((0.0..0.1f64, entries(3)), 1..200)) {
        let mut r = Retarget::new(0.05, 3.0).expect("settings");
        r.reset(Vector3::zeros());
        let mut t = 0.0;
        for (dt, p) in steps {
            t += dt * 100.0;
            let p = Vector3::from_column_slice(&p);
            let p = p * (0.049 / p.norm().max(1.0));
            prop_assert_eq!(r.update(t, p), None);
        }
    }

    #[test]
    fn a_step_beyond_the_dead_zone_retargets_after_the_delay(t0 in -100.0..100.0f64, delay in 0.1..5.0f64, d in 0.051..1.0f64, dip in any::<bool>()) {
        let dt = 0.002;
        let mut r = Retarget::new(0.05, delay).expect("settings");
        r.reset(Vector3::zeros());
        let target = Vector3::new(0.0, d, 0.0);
        let mut t = t0;
        let mut start = t0;
        let mut fired = None;
        for k in 0..((2.0 * delay + 1.0) / dt) as usize {
            // Optionally come back once, half-way: the timer restarts after it.
            let back = dip && k == (delay / dt / 2.0) as usize;
            let p = if back { Vector3::zeros() } else { target };
            if back {
                start = t0 + (k + 1) as f64 * dt;
            }
            if let Some(new) = r.update(t, p) {
                fired = Some((t, new));
                break;
            }
            t = t0 + (k + 1) as f64 * dt;
        }
        let (at, new) = fired.expect("retargeted");
        prop_assert_eq!(new, target);
        prop_assert!(at - start >= delay && at - start < delay + dt * 1.01);
        prop_assert_eq!(r.reference(), Some(target));
    }

    #[test]
    fn push_fires_once_after_the_hold_time(force in -60.0..60.0f64, duration in 0.0..1.0f64, threshold in 5.0..30.0f64, positive in any::<bool>()) {
        let sign = if positive { PushSign::Positive } else { PushSign::Either };
        let mut p = PushDetector::new(Vector3::y() * 2.0, threshold, duration).expect("settings").with_sign(sign);
        let w = Vector6::new(3.0, force, -4.0, 1.0, 1.0, 1.0);
        let counts = if positive { force >= threshold } else { force.abs() >= threshold };
        let dt = 0.002;
        let fires: Vec<usize> = (0..((duration + 0.5) / dt) as usize).filter(|&k| p.update(k as f64 * dt, &w)).collect();
        if counts {
            prop_assert_eq!(fires.len(), 1);
            let at = fires[0] as f64 * dt;
            prop_assert!(at >= duration && at < duration + dt * 1.01);
        } else {
            prop_assert!(fires.is_empty());
        }
    }
}

/// An interruption of the push (below threshold for one cycle) restarts the hold.
#[test]
fn push_interrupted_restarts_the_hold() {
    let mut p = PushDetector::<f64>::default();
    let push = Vector6::new(0.0, -20.0, 0.0, 0.0, 0.0, 0.0);
    assert!(!p.update(0.0, &push));
    assert!(!p.update(0.2, &push));
    assert!(!p.update(0.21, &Vector6::zeros()));
    assert!(!p.update(0.3, &push));
    assert!(!p.update(0.5, &push));
    assert!(p.update(0.6, &push));
    assert!(!p.update(0.6, &Vector6::from_element(f64::NAN)));
}

/// A linear 7-joint arm `M q̈ = τ`, `p = p₀ + J_v q`, `R = Exp(J_ω q)` with
/// constant `J` and `M`, driven by the impedance law along a quintic to a
/// pose 12 cm and 0.2 rad away: it converges without overshooting by more
/// than 10 % of the step.
#[test]
fn closed_loop_converges_without_overshoot() {
    let e: Vec<f64> = (0..42)
        .map(|i| ((i * 37 % 19) as f64 / 19.0) - 0.5)
        .collect();
    let j = jacobian(&e);
    let m_entries: Vec<f64> = (0..49)
        .map(|i| ((i * 23 % 17) as f64 / 17.0) - 0.5)
        .collect();
    let m = spd::<7>(&m_entries, 0.2, 1.5);
    let m_inv = m.try_inverse().expect("M⁻¹");
    let p0 = Vector3::new(0.5, 0.0, 0.4);
    let pose_of = |q: &SVector<f64, 7>| {
        let x = j * q;
        Isometry3::from_parts(
            Translation3::from(p0 + x.fixed_rows::<3>(0)),
            UnitQuaternion::from_scaled_axis(x.fixed_rows::<3>(3).into_owned()),
        )
    };
    let (mut q, mut qd) = (SVector::<f64, 7>::zeros(), SVector::<f64, 7>::zeros());
    let start = pose_of(&q);
    let step = Vector3::new(0.08, -0.06, 0.06);
    let goal = Isometry3::from_parts(
        Translation3::from(p0 + step),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, 0.2)),
    );
    let traj = PoseTrajectory::new(start, goal, 1.0).expect("trajectory");
    let imp = Impedance::<f64, 7>::new(ImpedanceGains::default()).expect("gains");
    let q_null = SVector::zeros();
    let dt = 1e-3;
    let mut worst_overshoot: f64 = 0.0;
    for k in 0..4000 {
        let desired = traj.sample(k as f64 * dt);
        let actual = pose_of(&q);
        let out = imp
            .torques(&ImpedanceInput {
                jacobian: &j,
                mass_matrix: &m,
                actual: &actual,
                desired: &desired.pose,
                desired_twist: &desired.twist,
                q: &q,
                qd: &qd,
                q_null: &q_null,
            })
            .expect("τ");
        qd += m_inv * out.torque * dt;
        q += qd * dt;
        let progress = (actual.translation.vector - p0).dot(&step) / step.norm_squared();
        worst_overshoot = worst_overshoot.max(progress - 1.0);
    }
    let end = pose_of(&q);
    assert!((end.translation.vector - goal.translation.vector).norm() < 1e-3);
    assert!(end.rotation.angle_to(&goal.rotation) < 1e-3);
    assert!(worst_overshoot < 0.1, "overshoot {worst_overshoot}");
    assert!(qd.norm() < 1e-3);
}

/// Bad input gives an error naming it, never a panic.
#[test]
fn bad_input_is_refused() {
    use ergo_core::{Error, Input};
    let e: Vec<f64> = (0..42)
        .map(|i| ((i * 37 % 19) as f64 / 19.0) - 0.5)
        .collect();
    let j = jacobian(&e);
    let m = SMatrix::<f64, 7, 7>::identity();
    let (x, z6, z7) = (
        Isometry3::identity(),
        Vector6::zeros(),
        SVector::<f64, 7>::zeros(),
    );
    let imp = Impedance::<f64, 7>::new(ImpedanceGains::default()).expect("gains");
    let run = |j: &SMatrix<f64, 6, 7>, m: &SMatrix<f64, 7, 7>, qd: &SVector<f64, 7>| {
        imp.torques(&ImpedanceInput {
            jacobian: j,
            mass_matrix: m,
            actual: &x,
            desired: &x,
            desired_twist: &z6,
            q: &z7,
            qd,
            q_null: &z7,
        })
    };
    assert!(run(&j, &m, &z7).is_ok());
    let mut nan_j = j;
    nan_j[(2, 3)] = f64::NAN;
    assert_eq!(run(&nan_j, &m, &z7), Err(Error::NotFinite(Input::Jacobian)));
    assert_eq!(
        run(&j, &-m, &z7),
        Err(Error::NotPositive(Input::Control("mass matrix")))
    );
    let mut rank5 = j;
    rank5.set_row(4, &SMatrix::<f64, 1, 7>::zeros());
    assert_eq!(run(&rank5, &m, &z7), Err(Error::Singular(Input::Jacobian)));
    assert_eq!(
        run(&j, &m, &SVector::from_element(f64::INFINITY)),
        Err(Error::NotFinite(Input::Control("qd")))
    );
    let bad_gains = ImpedanceGains {
        damping_ratio: -0.7,
        ..ImpedanceGains::default()
    };
    assert_eq!(
        Impedance::<f64, 7>::new(bad_gains),
        Err(Error::NotPositive(Input::Control("damping ratio")))
    );

    assert_eq!(
        external_wrench(&rank5, &z7, 0.0),
        Err(Error::Singular(Input::Jacobian))
    );
    assert!(external_wrench(&rank5, &z7, 0.1).is_ok());
    assert_eq!(
        external_wrench(&j, &z7, -0.1),
        Err(Error::Negative(Input::Control("wrench damping")))
    );
    let indefinite =
        SMatrix::<f64, 6, 6>::from_diagonal(&Vector6::new(1.0, 1.0, -1.0, 1.0, 1.0, 1.0));
    assert_eq!(
        damping_matrix(&indefinite, &SMatrix::identity(), 0.7),
        Err(Error::NotPositive(Input::Control("stiffness")))
    );
    assert!(
        damping_matrix(
            &SMatrix::<f64, 6, 6>::from_element(f64::NAN),
            &SMatrix::identity(),
            0.7
        )
        .is_err()
    );

    assert_eq!(
        PoseTrajectory::new(x, x, 0.0).err(),
        Some(Error::NotPositive(Input::Duration))
    );
    assert_eq!(
        PoseTrajectory::new(x, x, f64::NAN).err(),
        Some(Error::NotFinite(Input::Duration))
    );
    let traj = PoseTrajectory::new(x, x, 1.0).expect("trajectory");
    assert!(!traj.sample(f64::NAN).done && traj.sample(f64::INFINITY).done);
    assert!(Retarget::new(-0.05, 3.0).is_err() && Retarget::new(0.05, f64::NAN).is_err());
    let mut r = Retarget::<f64>::default();
    assert_eq!(r.update(f64::NAN, Vector3::zeros()), None);
    assert_eq!(r.update(0.0, Vector3::zeros()), Some(Vector3::zeros()));
    assert!(PushDetector::new(Vector3::zeros(), 15.0, 0.3).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Arbitrary floats (NaN, infinities, huge values, non-unit quaternions)
    /// give results or errors, never a panic or a hang
    /// (`ergo_tests::fuzz::control`, also the `control` fuzz target).
    #[test]
    fn arbitrary_floats_never_panic(v in prop::collection::vec(any::<f64>(), 42 + 49 + 14 + 21 + 6 + 4)) {
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        ergo_tests::fuzz::control(&bytes);
    }
}
