//! Observe: the overloading joint torques of the tool in the hand holding
//! it (kim2021 eq. 8) and where the worker stands.

use ergo_core::body::Side;
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_core::observe::cop::Stance;
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::overloading_torques;
use ergo_core::observe::sesc::Sesc;
use ergo_core::{Error, Real};
use nalgebra::{SVector, Vector3};

use crate::io::BODY_JOINTS;

/// What one body posture tells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Observation<T: Real> {
    /// ΔΓ per joint (N·m).
    pub(crate) overloading: SVector<T, BODY_JOINTS>,
    /// The worker's place on the floor: the midpoint of heel and toe of the
    /// supporting foot (world, z = 0). Bending the knees or leaning is not
    /// moving.
    pub(crate) place: Vector3<T>,
}

/// ΔΓ of `tool` held in the hand on `side`, the worker standing on that
/// side's foot (kim2021 eq. 8, single support), from the sagittal `model`
/// of that side and its SESC.
pub(crate) fn observe<T: Real>(
    model: &BodyModel<T, BODY_JOINTS>,
    sesc: &Sesc<T, BODY_JOINTS>,
    side: Side,
    tool: &Tool<T>,
    posture: &Posture<T, BODY_JOINTS>,
) -> Result<Observation<T>, Error> {
    let kin = Kinematics::compute(model, posture)?;
    let env = Environment::default();
    let loads = HandLoads::tool(&kin, side, tool, &env)?;
    let stance = Stance::Single(side);
    let ov = overloading_torques(&kin, sesc, &loads, stance, &Vector3::zeros(), &env)?;
    let (heel, toe) = kin.heel_toe(side)?;
    let half: T = ergo_core::real(0.5);
    Ok(Observation {
        overloading: ov.torques,
        place: Vector3::new(heel.x + toe.x, heel.y + toe.y, T::zero()) * half,
    })
}
