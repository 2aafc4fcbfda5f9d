//! Gravity and the ground plane.

use crate::Real;
use crate::error::{Error, Input, finite, positive};
use crate::real;

/// Gravity along −z of the world frame and a flat, level ground plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment<T> {
    gravity: T,
    ground_height: T,
}

impl<T: Real> Environment<T> {
    /// Gravity magnitude `gravity` (m/s², > 0) and ground height `C_Pz` (m).
    pub fn new(gravity: T, ground_height: T) -> Result<Self, Error> {
        Ok(Self {
            gravity: positive(gravity, Input::Gravity)?,
            ground_height: finite(ground_height, Input::GroundHeight)?,
        })
    }

    /// Gravity magnitude g (m/s²).
    pub fn gravity(&self) -> T {
        self.gravity
    }

    /// Height of the ground plane in the world frame, `C_Pz` of kim2021 eq. 1.
    pub fn ground_height(&self) -> T {
        self.ground_height
    }
}

impl<T: Real> Default for Environment<T> {
    /// g = 9.81 m/s², ground at z = 0.
    fn default() -> Self {
        Self {
            gravity: real(9.81),
            ground_height: T::zero(),
        }
    }
}
