//! Workloads of the robot-side kernels: the impedance cycle, the damping
//! matrix, the external wrench (`control.rs`) and the LBR iiwa kernels
//! (`iiwa.rs`), also counted by `icount.rs`.

use ergo_core::robot::iiwa::{Iiwa14, IkSettings};
use ergo_core::robot::impedance::{Impedance, ImpedanceGains, ImpedanceInput, cartesian_inertia};
use ergo_core::{Real, real};
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};

/// A well-conditioned 6×7 Jacobian and an SPD 7×7 mass matrix of LBR-like
/// magnitude (deterministic).
pub fn arm<T: Real>() -> (SMatrix<T, 6, 7>, SMatrix<T, 7, 7>) {
    let j = SMatrix::from_fn(|r, c| {
        real::<T>(if r == c {
            0.8
        } else {
            0.1 * ((r * 7 + c) % 5) as f64 - 0.2
        })
    });
    let a = SMatrix::<T, 7, 7>::from_fn(|r, c| real(0.3 * ((r * 3 + c * 5) % 7) as f64 / 7.0));
    let m = a * a.transpose() + SMatrix::identity() * real::<T>(0.5);
    (j, m)
}

/// A pose `x` m ahead of (0.5, 0.1, 0.4) m, turned by `angle` rad.
pub fn pose<T: Real>(x: f64, angle: f64) -> Isometry3<T> {
    Isometry3::from_parts(
        Translation3::new(real(0.5 + x), real(0.1), real(0.4)),
        UnitQuaternion::from_scaled_axis(Vector3::new(real(angle), real(0.0), real(0.5 * angle))),
    )
}

/// The data of one impedance cycle: the arm, two poses 2 cm apart, a small
/// twist and joint state.
pub struct Cycle<T> {
    pub imp: Impedance<T, 7>,
    pub j: SMatrix<T, 6, 7>,
    pub m: SMatrix<T, 7, 7>,
    pub actual: Isometry3<T>,
    pub desired: Isometry3<T>,
    pub twist: SVector<T, 6>,
    pub q: SVector<T, 7>,
    pub qd: SVector<T, 7>,
    pub q_null: SVector<T, 7>,
    /// `Λ` of the arm and the default stiffness, for `damping_matrix`.
    pub lambda: SMatrix<T, 6, 6>,
    pub k: SMatrix<T, 6, 6>,
    /// External joint torques, for `external_wrench`.
    pub tau: SVector<T, 7>,
}

impl<T: Real> Cycle<T> {
    pub fn new() -> Self {
        let (j, m) = arm::<T>();
        Self {
            imp: Impedance::new(ImpedanceGains::default()).expect("gains"),
            j,
            m,
            actual: pose(0.0, 0.1),
            desired: pose(0.02, 0.15),
            twist: SVector::from_element(real(0.01)),
            q: SVector::from_fn(|i, _| real(0.1 * i as f64)),
            qd: SVector::from_element(real(0.05)),
            q_null: SVector::zeros(),
            lambda: cartesian_inertia(&j, &m).expect("Λ"),
            k: ImpedanceGains::<T>::default().stiffness(),
            tau: SVector::from_fn(|i, _| real(i as f64 - 3.0)),
        }
    }

    /// The impedance controller's input of this cycle.
    pub fn input(&self) -> ImpedanceInput<'_, T, 7> {
        ImpedanceInput {
            jacobian: &self.j,
            mass_matrix: &self.m,
            actual: &self.actual,
            desired: &self.desired,
            desired_twist: &self.twist,
            q: &self.q,
            qd: &self.qd,
            q_null: &self.q_null,
        }
    }
}

/// The LBR iiwa 14 with a 1 kg tool 0.1 m out, a posture, joint velocities
/// and an IK problem: the posture's flange pose from a seed 0.1 rad away.
pub struct Lbr<T: Real> {
    pub arm: Iiwa14<T>,
    pub q: SVector<T, 7>,
    pub qd: SVector<T, 7>,
    pub target: Isometry3<T>,
    pub seed: SVector<T, 7>,
    pub settings: IkSettings<T>,
}

impl<T: Real> Lbr<T> {
    pub fn new() -> Self {
        let arm = Iiwa14::<T>::new()
            .with_tool(
                Isometry3::translation(T::zero(), T::zero(), real(0.1)),
                real(1.0),
                Vector3::zeros(),
            )
            .expect("tool");
        let q = SVector::<T, 7>::from([0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1].map(real::<T>));
        Self {
            target: arm.forward_kinematics(&q).expect("fk"),
            arm,
            q,
            qd: SVector::from([0.5, -0.4, 0.3, 0.6, -0.2, 0.1, 0.4].map(real::<T>)),
            seed: q.add_scalar(real(0.1)),
            settings: IkSettings::default(),
        }
    }
}
