//! Loads at the hands: hand-held tools and interaction wrenches.

use nalgebra::Vector3;

use crate::body::Side;
use crate::body::environment::Environment;
use crate::body::kinematics::{Kinematics, Wrench};
use crate::error::{Error, Input, finite_all, non_negative};
use crate::{Real, real};

/// A hand-held tool (or object): its mass and its centre of mass in the
/// frame of the hand that holds it (origin at the grip point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tool<T> {
    mass: T,
    com: Vector3<T>,
}

/// The heaviest object a tool may be (kg): far beyond what hands can hold
/// (the NIOSH lifting equation's load constant is 23 kg), so that no
/// plausible tool is refused while a mass whose weight and moments would
/// overflow (1e308 kg gave NaN torques) is.
pub const MAX_TOOL_MASS: f64 = 1000.0;

/// The farthest a tool's CoM may be from the grip (m).
pub const MAX_TOOL_REACH: f64 = 10.0;

impl<T: Real> Tool<T> {
    /// A tool of `mass` (kg, in `[0, MAX_TOOL_MASS]`) with its CoM at `com`
    /// in the hand frame (m, each coordinate within `±MAX_TOOL_REACH`).
    /// Outside those ranges: [`Error::OutOfRange`] naming the input.
    pub fn new(mass: T, com: Vector3<T>) -> Result<Self, Error> {
        non_negative(mass, Input::ToolMass)?;
        if mass > real(MAX_TOOL_MASS) {
            return Err(Error::OutOfRange(Input::ToolMass));
        }
        finite_all(&com, Input::ToolCom)?;
        if com.amax() > real(MAX_TOOL_REACH) {
            return Err(Error::OutOfRange(Input::ToolCom));
        }
        Ok(Self { mass, com })
    }

    /// Mass `m_e` (kg).
    pub fn mass(&self) -> T {
        self.mass
    }

    /// Centre of mass in the hand frame (m).
    pub fn com(&self) -> Vector3<T> {
        self.com
    }
}

/// The wrenches the hands receive, in world axes at each grip point, acting
/// on the body: `F_h` of kim2021 eq. 7 (a tool's weight, an interaction force).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandLoads<T> {
    wrenches: [Option<Wrench<T>>; 2],
}

impl<T: Real> HandLoads<T> {
    /// No load on either hand.
    pub fn none() -> Self {
        Self {
            wrenches: [None; 2],
        }
    }

    /// A tool held in the hand on `side` alone (η = 1 for that hand).
    pub fn tool<const N: usize>(
        kin: &Kinematics<'_, T, N>,
        side: Side,
        tool: &Tool<T>,
        env: &Environment<T>,
    ) -> Result<Self, Error> {
        let mut eta = [T::zero(); 2];
        eta[side.index()] = T::one();
        Self::shared_tool(kin, side, tool, eta, env)
    }

    /// A tool whose CoM is given in the frame of the hand on `frame`, shared
    /// between the hands with gains `eta` (left, right; ≥ 0, Σ η_j = 1, kim2021
    /// eq. 8).
    ///
    /// The tool weighs `F = (0, 0, −m_e g)` at `p_t`. Hand `j` takes `η_j F`
    /// at its grip `p_j` and the couple `η_j (p_t − Σ_k η_k p_k) × F`, so the
    /// hands together carry exactly the tool's weight and its moment.
    pub fn shared_tool<const N: usize>(
        kin: &Kinematics<'_, T, N>,
        frame: Side,
        tool: &Tool<T>,
        eta: [T; 2],
        env: &Environment<T>,
    ) -> Result<Self, Error> {
        for e in eta {
            non_negative(e, Input::HandGains)?;
        }
        let sum = eta[0] + eta[1];
        if (sum - T::one()).abs() > T::default_epsilon().sqrt() {
            return Err(Error::OutOfRange(Input::HandGains));
        }
        let hand = kin.model().hand(frame)?;
        let rotation = kin.rotation(hand.link).ok_or(Error::MissingHand(frame))?;
        let tool_com = kin.hand(frame)? + rotation * tool.com;
        let weight = -Vector3::z() * (tool.mass * env.gravity());
        let mut grips = [Vector3::zeros(); 2];
        let mut mean = Vector3::zeros();
        for side in Side::BOTH {
            let e = eta[side.index()];
            if e > T::zero() {
                grips[side.index()] = kin.hand(side)?;
                mean += grips[side.index()] * e;
            }
        }
        let couple = (tool_com - mean).cross(&weight);
        let mut loads = Self::none();
        for side in Side::BOTH {
            let e = eta[side.index()];
            if e > T::zero() {
                loads.wrenches[side.index()] = Some(Wrench {
                    force: weight * e,
                    moment: couple * e,
                });
            }
        }
        Ok(loads)
    }

    /// Adds an interaction wrench (world axes, at the grip, on the body) to
    /// the hand on `side`.
    pub fn with_wrench<const N: usize>(
        mut self,
        kin: &Kinematics<'_, T, N>,
        side: Side,
        wrench: Wrench<T>,
    ) -> Result<Self, Error> {
        kin.model().hand(side)?;
        finite_all(&wrench.force, Input::HandForce)?;
        finite_all(&wrench.moment, Input::HandMoment)?;
        let slot = &mut self.wrenches[side.index()];
        *slot = Some(slot.map_or(wrench, |w| w + wrench));
        Ok(self)
    }

    /// The wrench on the hand on `side`, if any.
    pub fn get(&self, side: Side) -> Option<&Wrench<T>> {
        self.wrenches[side.index()].as_ref()
    }

    /// Each loaded hand with its wrench.
    pub fn iter(&self) -> impl Iterator<Item = (Side, &Wrench<T>)> {
        Side::BOTH
            .into_iter()
            .filter_map(|s| self.get(s).map(|w| (s, w)))
    }
}
