//! The robot's part target from the optimised posture (kim2021 §3.2).
//!
//! "Using the forward kinematics, the current human configuration and the
//! optimised one are expressed in Cartesian space. The difference between
//! the two is used to calculate the robot end-effector trajectory, which
//! brings the human from the current to the optimised configuration."
//!
//! The part is where the worker's operating hand grips it, so the robot must
//! move the part by the displacement of the grip point between the current
//! and the optimised posture. With both grip points in the world frame Σ_W
//! ([`Assessment::part`](crate::decide::optimal_posture::Assessment::part), feet
//! kept in place by the optimiser) and the robot base pose `ᵂT_R`,
//!
//! `Δ_R = ᵂR_Rᵀ (p_opt − p_now)`, `p_target = clamp(p_tcp + Δ_R, box)`,
//!
//! with the orientation of the TCP kept: the part is carried, not turned
//! (in kim2019 the robot moves the part in the sagittal plane). The box is
//! the robot side of the shared workspace (kim2021 eq. 12, 15, here as the
//! region the robot may take the part to), in the robot base frame; a target
//! outside it is moved to its nearest point and reported as clamped.
//!
//! ```
//! use ergo_core::robot::handover::{WorkspaceBox, robot_target};
//! use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
//!
//! // The robot 0.95 m in front of the worker, facing the worker.
//! let base = Isometry3::from_parts(
//!     Translation3::new(0.95, 0.0, 0.8),
//!     UnitQuaternion::from_axis_angle(&Vector3::z_axis(), core::f64::consts::PI),
//! );
//! let tcp = Isometry3::translation(0.6, 0.2, 0.3);
//! let workspace = WorkspaceBox::new(Vector3::new(0.35, -0.45, -0.05), Vector3::new(0.72, 0.45, 0.55))?;
//! // The optimum wants the grip 8 cm closer to the worker and 12 cm lower.
//! let (now, optimised) = (Vector3::new(0.35, -0.2, 1.1), Vector3::new(0.27, -0.2, 0.98));
//! let h = robot_target(&tcp, &now, &optimised, &base, &workspace)?;
//! assert!((h.target.translation.vector - Vector3::new(0.68, 0.2, 0.18)).norm() < 1e-12);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{Isometry3, Translation3, Vector3};

use crate::error::{Error, Input, finite_all};
use crate::{Real, real};

/// An axis-aligned box in the robot base frame (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkspaceBox<T: Real> {
    /// Lower corner.
    pub min: Vector3<T>,
    /// Upper corner.
    pub max: Vector3<T>,
}

impl<T: Real> WorkspaceBox<T> {
    /// The box between `min` and `max`; each `min` component must not exceed
    /// its `max`, and all must be finite.
    pub fn new(min: Vector3<T>, max: Vector3<T>) -> Result<Self, Error> {
        finite_all(&min, Input::Workspace)?;
        finite_all(&max, Input::Workspace)?;
        if (0..3).any(|i| min[i] > max[i]) {
            return Err(Error::OutOfRange(Input::Workspace));
        }
        Ok(Self { min, max })
    }

    /// The nearest point of the box to `p`.
    pub fn clamp(&self, p: &Vector3<T>) -> Vector3<T> {
        Vector3::from_fn(|i, _| p[i].max(self.min[i]).min(self.max[i]))
    }
}

/// A target moved by more than this (m) counts as clamped.
const CLAMP_TOLERANCE: f64 = 1e-3;

/// The robot's target for the part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Handover<T: Real> {
    /// TCP target pose in the robot base frame.
    pub target: Isometry3<T>,
    /// The grip displacement in the robot base frame, `Δ_R`.
    pub displacement: Vector3<T>,
    /// Whether the box moved the target by more than 1 mm.
    pub clamped: bool,
}

/// The TCP target that moves the part from the worker's current grip point
/// `grip_now` to the optimised one `grip_optimised` (both world, m), from the
/// current TCP pose `tcp` (robot base frame) and the robot base pose in the
/// world `robot_base`, clamped to `workspace` (kim2021 §3.2).
pub fn robot_target<T: Real>(
    tcp: &Isometry3<T>,
    grip_now: &Vector3<T>,
    grip_optimised: &Vector3<T>,
    robot_base: &Isometry3<T>,
    workspace: &WorkspaceBox<T>,
) -> Result<Handover<T>, Error> {
    finite_all(grip_now, Input::Part)?;
    finite_all(grip_optimised, Input::Part)?;
    for pose in [tcp, robot_base] {
        finite_all(&pose.translation.vector, Input::RobotPose)?;
        finite_all(&pose.rotation.coords, Input::RobotPose)?;
    }
    let displacement = robot_base
        .rotation
        .inverse_transform_vector(&(grip_optimised - grip_now));
    let wanted = tcp.translation.vector + displacement;
    let reached = workspace.clamp(&wanted);
    Ok(Handover {
        target: Isometry3::from_parts(Translation3::from(reached), tcp.rotation),
        displacement,
        clamped: (reached - wanted).norm() > real(CLAMP_TOLERANCE),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn displacement_is_expressed_in_the_robot_frame() {
        // Robot facing the worker: its base turned by π about z.
        let base = Isometry3::from_parts(
            Translation3::new(1.2, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, core::f64::consts::PI),
        );
        let tcp = Isometry3::translation(0.6, 0.0, 0.5);
        let wide = WorkspaceBox::new(Vector3::repeat(-2.0), Vector3::repeat(2.0)).expect("valid");
        let now = Vector3::new(0.5, 0.0, 1.0);
        let opt = Vector3::new(0.4, 0.1, 0.9);
        let h = robot_target(&tcp, &now, &opt, &base, &wide).expect("valid");
        // 10 cm towards the worker is +x for the robot; 10 cm to the world's left is −y.
        assert!((h.displacement - Vector3::new(0.1, -0.1, -0.1)).norm() < 1e-12);
        assert!((h.target.translation.vector - Vector3::new(0.7, -0.1, 0.4)).norm() < 1e-12);
        assert!(!h.clamped);
        let tight = WorkspaceBox::new(Vector3::new(0.3, -0.05, 0.45), Vector3::repeat(0.65))
            .expect("valid");
        let h = robot_target(&tcp, &now, &opt, &base, &tight).expect("valid");
        assert!(h.clamped);
        assert!((h.target.translation.vector - Vector3::new(0.65, -0.05, 0.45)).norm() < 1e-12);
    }

    #[test]
    fn bad_input_is_named() {
        let id = Isometry3::identity();
        let b = WorkspaceBox::new(Vector3::zeros(), Vector3::repeat(1.0)).expect("valid");
        let nan = Vector3::new(f64::NAN, 0.0, 0.0);
        assert_eq!(
            robot_target(&id, &nan, &Vector3::zeros(), &id, &b),
            Err(Error::NotFinite(Input::Part))
        );
        assert_eq!(
            WorkspaceBox::new(Vector3::repeat(1.0), Vector3::zeros()),
            Err(Error::OutOfRange(Input::Workspace))
        );
    }
}
