//! Invariants of the capacity kernels (proptest).

use ergo_core::assess::fatigue::{FULL_FATIGUE, Fatigue, FatigueParams, calibrate};
use ergo_core::assess::manipulability::Manipulability;
use ergo_core::{Error, Input};
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;

fn matrix<const R: usize, const C: usize>() -> impl Strategy<Value = SMatrix<f64, R, C>> {
    prop::collection::vec(-1.0..1.0f64, R * C).prop_map(SMatrix::from_iterator)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn ellipsoid_axes_are_orthonormal_and_reciprocal(j in matrix::<6, 7>(), k in matrix::<3, 4>()) {
        check_ellipsoids(&j)?;
        check_ellipsoids(&k)?;
    }

    #[test]
    fn scalar_manipulability_is_the_root_of_det_j_jt(j in matrix::<6, 7>(), k in matrix::<3, 4>()) {
        let m = Manipulability::of(&j).expect("svd");
        let det = (j * j.transpose()).determinant().max(0.0);
        prop_assert!((m.scalar() - det.sqrt()).abs() <= 1e-9 * (1.0 + det.sqrt()));
        let m = Manipulability::of(&k).expect("svd");
        let det = (k * k.transpose()).determinant().max(0.0);
        prop_assert!((m.scalar() - det.sqrt()).abs() <= 1e-9 * (1.0 + det.sqrt()));
        prop_assert!((m.scalar() - m.singular_values().iter().product::<f64>()).abs() < 1e-12);
    }

    #[test]
    fn singular_postures_give_zero_not_nan(j in matrix::<3, 4>(), keep in 0usize..3) {
        // Make row `keep` a combination of the others: rank 2.
        let mut j = j;
        let (a, b) = ((keep + 1) % 3, (keep + 2) % 3);
        let row = j.row(a) * 0.3 - j.row(b) * 1.7;
        j.set_row(keep, &row);
        let m = Manipulability::of(&j).expect("svd");
        prop_assert!(m.scalar().abs() < 1e-9);
        let lost = m.axes().column(2).into_owned();
        prop_assert!(m.velocity_radius(&lost).expect("radius") < 1e-6);
        prop_assert!(m.force_radius(&lost).expect("radius") > 1e6);
        prop_assert!(!m.force_semi_axes().iter().any(|x| x.is_nan()));
    }

    #[test]
    fn fatigue_stays_in_unit_interval(u0 in 0.0..=1.0f64, torque in prop::collection::vec(-200.0..200.0f64, 20), dt in 0.0..1e4f64, lambda in 1.0..1e4f64, th in 0.0..50.0f64) {
        let params = FatigueParams::new(SVector::repeat(lambda), SVector::repeat(th)).expect("params");
        let mut f = Fatigue::<f64, 20>::new(SVector::repeat(u0)).expect("state");
        for _ in 0..5 {
            f.step(&params, &SVector::from_iterator(torque.iter().copied()), dt).expect("step");
            prop_assert!(f.u().iter().all(|u| (0.0..=1.0).contains(u)));
        }
    }

    #[test]
    fn exact_steps_compose_to_the_closed_form(u0 in 0.0..0.9f64, tau in 1.0..100.0f64, lambda in 10.0..1e4f64, steps in 1usize..50, dt in 0.01..20.0f64) {
        let params = FatigueParams::new(SVector::from([lambda, lambda]), SVector::from([0.5, 1e9])).expect("params");
        let mut f = Fatigue::<f64, 2>::new(SVector::from([u0, u0])).expect("state");
        for _ in 0..steps {
            f.step(&params, &SVector::from([tau, tau]), dt).expect("step");
        }
        let t = steps as f64 * dt;
        let working = 1.0 - (1.0 - u0) * (-tau * t / lambda).exp();
        let recovering = u0 * (-0.5 * t / lambda).exp();
        prop_assert!((f.u()[0] - working).abs() < 1e-12);
        prop_assert!((f.u()[1] - recovering).abs() < 1e-12);
    }

    #[test]
    fn endurance_time_inverts_the_ode(u0 in 0.0..0.5f64, u_end in 0.6..0.99f64, tau in 1.0..100.0f64, lambda in 10.0..1e4f64) {
        let params = FatigueParams::new(SVector::from([lambda]), SVector::from([0.5])).expect("params");
        let t = params.endurance(0, tau, u0, u_end).expect("T");
        let mut f = Fatigue::<f64, 1>::new(SVector::from([u0])).expect("state");
        f.step(&params, &SVector::from([tau]), t).expect("step");
        prop_assert!((f.u()[0] - u_end).abs() < 1e-9);
    }
}

fn check_ellipsoids<const R: usize, const C: usize>(
    j: &SMatrix<f64, R, C>,
) -> Result<(), TestCaseError> {
    let m = Manipulability::of(j).expect("svd");
    let u = m.axes();
    prop_assert!((u.transpose() * u - SMatrix::<f64, R, R>::identity()).norm() < 1e-10);
    let sigma = m.singular_values();
    prop_assert!(sigma.iter().zip(sigma.iter().skip(1)).all(|(a, b)| a >= b));
    // U Σ² Uᵀ = J Jᵀ.
    let jjt = u * SMatrix::<f64, R, R>::from_diagonal(&sigma.map(|s| s * s)) * u.transpose();
    prop_assert!((jjt - j * j.transpose()).norm() < 1e-10);
    let force = m.force_semi_axes();
    for i in 0..R {
        let axis = u.column(i).into_owned();
        if sigma[i] > 1e-6 {
            prop_assert!(
                (m.velocity_radius(&axis).expect("radius") - sigma[i]).abs()
                    < 1e-9 * (1.0 + sigma[i])
            );
            prop_assert!((m.force_radius(&axis).expect("radius") * sigma[i] - 1.0).abs() < 1e-9);
            prop_assert!((force[i] * sigma[i] - 1.0).abs() < 1e-12);
        }
    }
    Ok(())
}

/// Varying torque: exact piecewise-constant steps converge, as the step
/// shrinks, to a fine explicit-Euler integration of eq. 7 with the true torque.
#[test]
fn exact_steps_converge_to_fine_euler_for_varying_torque() {
    let params =
        FatigueParams::new(SVector::from([300.0f64]), SVector::from([5.0])).expect("params");
    let torque = |t: f64| 12.0 * (0.2 * t).sin().abs() + 2.0 * (1.3 * t).cos();
    let horizon = 120.0;
    let fine = 1e-4;
    let mut euler = 0.0f64;
    for k in 0..(horizon / fine) as usize {
        let tau = torque(k as f64 * fine).abs();
        let du = if tau >= 5.0 {
            (1.0 - euler) * tau / 300.0
        } else {
            -euler * 0.5 / 300.0
        };
        euler += du * fine;
    }
    let exact = |dt: f64| {
        let mut f = Fatigue::<f64, 1>::rested();
        for k in 0..(horizon / dt).round() as usize {
            f.step(&params, &SVector::from([torque(k as f64 * dt)]), dt)
                .expect("step");
        }
        f.u()[0]
    };
    let (coarse, finer) = ((exact(0.1) - euler).abs(), (exact(0.01) - euler).abs());
    assert!(
        finer < coarse / 5.0,
        "error {finer} at 0.01 s vs {coarse} at 0.1 s"
    );
    assert!(finer < 1e-3, "error {finer}");
    assert!(euler > 0.5, "the test exercises fatigue: u = {euler}");
}

#[test]
fn calibration_and_bad_input() {
    let lambda = calibrate(&[(10.0f64, 100.0), (20.0, 45.0)]).expect("λ");
    let expected = (10.0 * 100.0 + 20.0 * 45.0) / 2.0 / -(1.0f64 - FULL_FATIGUE).ln();
    assert!((lambda - expected).abs() < 1e-12);
    assert_eq!(
        calibrate(&[(10.0f64, -1.0)]).err(),
        Some(Error::NotPositive(Input::Calibration(0)))
    );
    assert_eq!(
        FatigueParams::new(SVector::from([1.0f64, 0.0]), SVector::zeros()).err(),
        Some(Error::NotPositive(Input::Fatigue("capacity", 1)))
    );
    assert_eq!(
        FatigueParams::new(SVector::from([1.0f64]), SVector::from([-1.0])).err(),
        Some(Error::Negative(Input::Fatigue("threshold", 0)))
    );
    assert_eq!(
        Fatigue::<f64, 1>::new(SVector::from([1.5])).err(),
        Some(Error::OutOfRange(Input::Fatigue("u", 0)))
    );
    let params =
        FatigueParams::new(SVector::from([10.0f64]), SVector::from([1.0])).expect("params");
    let mut f = Fatigue::<f64, 1>::rested();
    assert_eq!(
        f.step(&params, &SVector::from([f64::NAN]), 1.0).err(),
        Some(Error::NotFinite(Input::Torque(0)))
    );
    assert_eq!(
        f.step(&params, &SVector::from([1.0]), -1.0).err(),
        Some(Error::Negative(Input::Duration))
    );
    let relaxed = params.endurance(0, 0.5, 0.0, 0.9).expect("T");
    assert!(
        relaxed.is_infinite() && relaxed > 0.0,
        "relaxed joints never tire"
    );
    let j = SMatrix::<f64, 3, 4>::from_element(f64::NAN);
    assert_eq!(
        Manipulability::of(&j).err(),
        Some(Error::NotFinite(Input::Jacobian))
    );
    let m = Manipulability::of(&SMatrix::<f64, 3, 4>::identity()).expect("svd");
    assert_eq!(
        m.velocity_radius(&SVector::zeros()).err(),
        Some(Error::NotPositive(Input::TaskDirection))
    );
}

mod muscles {
    use ergo_core::assess::muscle::{ArmMuscles, muscular_manipulability};
    use ergo_core::body::Side;
    use ergo_core::body::kinematics::{Kinematics, Posture};
    use ergo_core::{Error, Input};
    use ergo_tests::subject;
    use nalgebra::{SVector, Vector3};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        #[test]
        fn capacity_ratio_is_invariant_to_scaling_all_forces(q in prop::array::uniform4(0.2..1.4f64), scale in 0.1..10.0f64) {
            let model = subject::arm::<f64>().expect("model");
            let kin = Kinematics::compute(&model, &Posture::new(Vector3::zeros(), SVector::from(q))).expect("posture");
            let muscles = ArmMuscles::mobl().expect("muscles");
            let mut scaled = muscles;
            scaled.muscles.iter_mut().for_each(|m| m.max_force *= scale);
            let a = muscular_manipulability(&kin, Side::Right, [0, 1, 2, 3], &muscles).expect("M");
            let b = muscular_manipulability(&kin, Side::Right, [0, 1, 2, 3], &scaled).expect("M");
            prop_assert!((a.ratio() - b.ratio()).abs() < 1e-12);
            prop_assert!((b.eigenvalues[0] / a.eigenvalues[0] - scale * scale).abs() < 1e-9 * scale * scale);
            prop_assert!(a.ratio() > 0.0 && a.ratio() <= 1.0);
        }
    }

    #[test]
    fn bad_muscle_input_is_named() {
        let model = subject::arm::<f64>().expect("model");
        let muscles = ArmMuscles::mobl().expect("muscles");
        let straight = Kinematics::compute(&model, &Posture::zero()).expect("posture");
        assert_eq!(
            muscular_manipulability(&straight, Side::Right, [0, 1, 2, 3], &muscles).err(),
            Some(Error::Singular(Input::Jacobian))
        );
        assert_eq!(
            muscular_manipulability(&straight, Side::Left, [0, 1, 2, 3], &muscles).err(),
            Some(Error::MissingHand(Side::Left))
        );
        let q = SVector::from([0.3, 0.4, 0.0, 1.0]);
        let mut a = SVector::repeat(0.5);
        a[7] = 1.5;
        assert_eq!(
            muscles.forces(&q, &a).err(),
            Some(Error::OutOfRange(Input::Activation(7)))
        );
        a[7] = f64::NAN;
        assert_eq!(
            muscles.forces(&q, &a).err(),
            Some(Error::NotFinite(Input::Activation(7)))
        );
        let mut bad = muscles;
        bad.muscles[3].max_force = -1.0;
        assert_eq!(
            bad.validate().err(),
            Some(Error::Negative(Input::Muscle("max_force", 3)))
        );
        let mut bad = muscles;
        bad.muscles[0].optimal_length = 0.0;
        assert_eq!(
            bad.validate().err(),
            Some(Error::NotPositive(Input::Muscle("optimal_length", 0)))
        );
    }
}
