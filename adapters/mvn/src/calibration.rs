//! SESC calibration poses from the stream (kim2021 eq. 3): a posture from
//! the suit paired with a centre of pressure recorded by a force plate, kept
//! only if MVN's own CoM (type 24, fact sheet §4.11) shows the pose is
//! static, which eq. 3 assumes (the CoP is then the ground projection of the
//! CoM).
//!
//! The streamed CoM is MVN's estimate from its own body model, not ergo's;
//! it serves as the static check and, through [`CalibrationPose::cop_offset`],
//! as a plausibility check of the recorded CoP. The identification itself
//! uses the recorded CoP, as in the paper.

use core::fmt;

use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_core::observe::identification::SescIdentification;
use ergo_core::{Real, real};
use nalgebra::{Vector2, Vector3};

use crate::mapping::ComState;

/// When a pose counts as static.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticLimits<T> {
    /// Largest CoM speed (m/s).
    pub max_speed: T,
    /// Largest CoM acceleration (m/s²).
    pub max_acceleration: T,
}

impl<T: Real> Default for StaticLimits<T> {
    /// 2 cm/s and 0.1 m/s²: at 0.1 m/s² and a CoM 1 m high, eq. 1 moves the
    /// CoP by 1 cm, the order of a force plate's CoP accuracy.
    fn default() -> Self {
        Self {
            max_speed: real(0.02),
            max_acceleration: real(0.1),
        }
    }
}

/// Why a pose was not taken.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum CalibrationError<T> {
    /// The CoM came in the 12-byte form, without velocity and acceleration.
    NoComMotion,
    /// The CoM moved too fast or accelerated too much.
    NotStatic {
        /// CoM speed (m/s).
        speed: T,
        /// CoM acceleration (m/s²).
        acceleration: T,
    },
    /// The recorded CoP is not finite.
    BadCop,
}

impl<T: fmt::Display> fmt::Display for CalibrationError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CalibrationError::NoComMotion => f.write_str("CoM without velocity and acceleration"),
            CalibrationError::NotStatic {
                speed,
                acceleration,
            } => {
                write!(
                    f,
                    "pose not static: CoM at {speed} m/s, {acceleration} m/s²"
                )
            }
            CalibrationError::BadCop => f.write_str("recorded CoP is not finite"),
        }
    }
}

impl<T: fmt::Debug + fmt::Display> core::error::Error for CalibrationError<T> {}

/// A static pose with its recorded CoP.
#[derive(Clone, Copy, Debug)]
pub struct CalibrationPose<T: Real, const N: usize> {
    /// The posture from the suit.
    pub posture: Posture<T, N>,
    /// The recorded CoP (world x, y).
    pub cop: Vector2<T>,
    /// MVN's CoM at the same sample.
    pub mvn_com: Vector3<T>,
}

impl<T: Real, const N: usize> CalibrationPose<T, N> {
    /// Pairs a posture and MVN's CoM of the same sample with a recorded CoP;
    /// refuses a pose that is not static within `limits`.
    pub fn new(
        posture: Posture<T, N>,
        com: &ComState<T>,
        cop: Vector2<T>,
        limits: &StaticLimits<T>,
    ) -> Result<Self, CalibrationError<T>> {
        if !cop.iter().all(|c| c.is_finite()) {
            return Err(CalibrationError::BadCop);
        }
        let (Some(v), Some(a)) = (com.velocity, com.acceleration) else {
            return Err(CalibrationError::NoComMotion);
        };
        let (speed, acceleration) = (v.norm(), a.norm());
        if !(speed <= limits.max_speed && acceleration <= limits.max_acceleration) {
            return Err(CalibrationError::NotStatic {
                speed,
                acceleration,
            });
        }
        Ok(Self {
            posture,
            cop,
            mvn_com: com.position,
        })
    }

    /// Horizontal distance between the recorded CoP and MVN's CoM: small in
    /// a static pose when both systems agree on the ground frame.
    pub fn cop_offset(&self) -> T {
        (self.cop - self.mvn_com.xy()).norm()
    }

    /// Adds the pose to an identification (eq. 3 rows from ergo's kinematics
    /// of the posture and the recorded CoP).
    pub fn add_to<const P: usize>(
        &self,
        id: &mut SescIdentification<T, N, P>,
        model: &BodyModel<T, N>,
    ) -> Result<(), ergo_core::Error> {
        let kin = Kinematics::compute(model, &self.posture)?;
        id.add_pose(&kin, &self.cop)
    }
}
