//! Workloads of the capacity kernels.

use ergo_core::Real;
use ergo_core::assess::fatigue::{Fatigue, FatigueParams};
use ergo_core::assess::manipulability::Manipulability;
use ergo_core::assess::muscle::{ArmMuscles, MuscularManipulability, muscular_manipulability};
use ergo_core::assess::workspace::{ArmRange, DEFAULT_GRID, Scan, scan};
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::arm;
use ergo_core::real;
use nalgebra::{SMatrix, SVector, Vector3};

/// A deterministic, well-conditioned 6×7 Jacobian.
pub fn jacobian_6x7<T: Real>() -> SMatrix<T, 6, 7> {
    SMatrix::from_fn(|r, c| {
        real(0.3 * ((r * 7 + c) as f64 * 0.77 + 0.1).sin() + if r == c { 0.5 } else { 0.0 })
    })
}

/// A deterministic 3×4 Jacobian.
pub fn jacobian_3x4<T: Real>() -> SMatrix<T, 3, 4> {
    SMatrix::from_fn(|r, c| {
        real(0.2 * ((r * 4 + c) as f64 * 1.3 + 0.4).cos() + if r == c { 0.3 } else { 0.0 })
    })
}

/// Scalar manipulability and both ellipsoids' radii along a direction.
pub fn manipulability<T: Real, const R: usize, const C: usize>(j: &SMatrix<T, R, C>) -> (T, T, T) {
    let m = Manipulability::of(j).expect("svd");
    let d = SVector::<T, R>::from_fn(|i, _| real(1.0 + i as f64));
    (
        m.scalar(),
        m.velocity_radius(&d).expect("radius"),
        m.force_radius(&d).expect("radius"),
    )
}

/// The right arm of the 75 kg, 1.80 m subject with the MoBL muscles.
pub struct Arm<T> {
    model: BodyModel<T, 4>,
    muscles: ArmMuscles<T>,
    pub posture: Posture<T, 4>,
}

impl<T: Real> Arm<T> {
    pub fn new() -> Self {
        let a = Anthropometry::de_leva(Sex::Male, real(75.0), real(1.80)).expect("anthropometry");
        let q = [50.0f64, 40.0, 10.0, 80.0].map(|d| real::<T>(d.to_radians()));
        Self {
            model: arm::model(&a, Side::Right).expect("model"),
            muscles: ArmMuscles::mobl().expect("muscles"),
            posture: Posture::new(Vector3::zeros(), SVector::from(q)),
        }
    }

    pub fn kinematics(&self) -> Kinematics<'_, T, 4> {
        Kinematics::new(&self.model)
    }

    /// FK of the arm and its muscular manipulability (eq. 16-18).
    pub fn muscular(
        &self,
        kin: &mut Kinematics<'_, T, 4>,
        p: &Posture<T, 4>,
    ) -> MuscularManipulability<T> {
        kin.update(p).expect("posture");
        muscular_manipulability(kin, Side::Right, [0, 1, 2, 3], &self.muscles).expect("eq. 18")
    }

    /// The workspace scan on the default grid.
    pub fn scan(&self, kin: &mut Kinematics<'_, T, 4>) -> Scan<T> {
        scan(
            kin,
            &Posture::zero(),
            Side::Right,
            [0, 1, 2, 3],
            &self.muscles,
            &ArmRange::sampled(),
            &DEFAULT_GRID,
            &mut [],
        )
        .expect("scan")
    }
}

/// A fatigue model of 20 joints under varied torques.
pub struct Fatigue20<T> {
    params: FatigueParams<T, 20>,
    state: Fatigue<T, 20>,
    torque: SVector<T, 20>,
}

impl<T: Real> Fatigue20<T> {
    pub fn new() -> Self {
        Self {
            params: FatigueParams::new(
                SVector::from_fn(|i, _| real(300.0 + 20.0 * i as f64)),
                SVector::repeat(real(2.0)),
            )
            .expect("params"),
            state: Fatigue::rested(),
            torque: SVector::from_fn(|i, _| real(8.0 * ((i as f64) * 0.9).sin())),
        }
    }

    pub fn step(&mut self, dt: T) -> T {
        self.state
            .step(&self.params, &self.torque, dt)
            .expect("step");
        self.state.u()[0]
    }
}
