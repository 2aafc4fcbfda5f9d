//! Overloading joint torques (kim2021 eq. 5-8; kim2019 eq. 4-7).
//!
//! The overloading torque ΔΓ is the change of the static joint torques that
//! a load at the hands causes: `ΔΓ = Γ_wt − Γ_wo`, where (eq. 6, 7)
//!
//! `Sᵀ Γ_wo = Γ_b − Σ_i J_{CP_wo,i}ᵀ F_{i|wo}`,
//! `Sᵀ Γ_wt = Γ_b − Σ_i J_{CP_wt,i}ᵀ F_{i|wt} − Σ_j J_{a_h,j}ᵀ F_{j|h}`,
//!
//! with `Γ_b = G(q)` in the quasi-static case, `F_{i|·}` the reaction of the
//! ground on foot `i` at its centre of pressure, and `F_{j|h}` the load on
//! hand `j`. The gravity term cancels, which gives eq. 8:
//!
//! `Sᵀ ΔΓ = Σ_i (J_{CP_wo,i}ᵀ F_{i|wo} − J_{CP_wt,i}ᵀ F_{i|wt}) − Σ_j J_{a_h,j}ᵀ F_{j|h}`
//!
//! — the paper's form, with `F_{i|wt} = F_{i|wo} + ζ_i ΔF` and `η_j ΔF = −F_{j|h}`,
//! is the same sum regrouped. The reactions come from
//! [`GroundReaction::balancing`] with the CoM of the SESC model (eq. 2); the
//! feet's shares ζ_i follow its double-support rule, the hands' gains η_j are
//! in the [`HandLoads`].

use nalgebra::{SVector, Vector3};

use crate::Real;
use crate::body::environment::Environment;
use crate::body::kinematics::{GeneralizedForce, Kinematics};
use crate::error::{Error, Input, finite_all};
use crate::observe::cop::{GroundReaction, Stance};
use crate::observe::load::HandLoads;
use crate::observe::sesc::Sesc;

/// Overloading torques and the ground reactions they were computed from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overloading<T, const N: usize> {
    /// ΔΓ, one per joint (N·m).
    pub torques: SVector<T, N>,
    /// The ground reaction without the hand loads (CoP_wo, F_wo).
    pub without: GroundReaction<T>,
    /// The ground reaction with the hand loads (CoP_wt, F_wt).
    pub with: GroundReaction<T>,
}

/// ΔΓ of eq. 8 for `loads` at the hands, with the CoM of the SESC model
/// `sesc` accelerating at `com_acc` (zero for the quasi-static case).
pub fn overloading_torques<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    sesc: &Sesc<T, N>,
    loads: &HandLoads<T>,
    stance: Stance,
    com_acc: &Vector3<T>,
    env: &Environment<T>,
) -> Result<Overloading<T, N>, Error> {
    sesc.validate()?;
    finite_all(com_acc, Input::ComAcceleration)?;
    overloading_of_valid(kin, sesc, loads, stance, com_acc, env)
}

/// [`overloading_torques`] for a `sesc` already validated and a finite
/// `com_acc`: the optimiser checks them once per solve, not per evaluation.
pub(crate) fn overloading_of_valid<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    sesc: &Sesc<T, N>,
    loads: &HandLoads<T>,
    stance: Stance,
    com_acc: &Vector3<T>,
    env: &Environment<T>,
) -> Result<Overloading<T, N>, Error> {
    let com = sesc.com(kin);
    let without = GroundReaction::balancing(kin, &com, com_acc, &HandLoads::none(), stance, env)?;
    let with = GroundReaction::balancing(kin, &com, com_acc, loads, stance, env)?;
    let mut delta = GeneralizedForce::zero();
    add_feet(kin, &mut delta, &without, T::one())?;
    add_feet(kin, &mut delta, &with, -T::one())?;
    add_hands(kin, &mut delta, loads)?;
    Ok(Overloading {
        torques: delta.joints,
        without,
        with,
    })
}

/// The static joint torques of eq. 6 (`loads` = none, `reaction` = CoP_wo)
/// or eq. 7: `G(q) − Σ_i J_iᵀ F_i − Σ_j J_jᵀ F_{j|h}`. The base rows are the
/// balance residual, zero when `reaction` balances `loads`.
pub fn joint_torques<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    reaction: &GroundReaction<T>,
    loads: &HandLoads<T>,
    env: &Environment<T>,
) -> Result<GeneralizedForce<T, N>, Error> {
    let mut out = kin.gravity(env);
    add_feet(kin, &mut out, reaction, -T::one())?;
    add_hands(kin, &mut out, loads)?;
    Ok(out)
}

/// Adds `k Σ_i J_iᵀ F_i` of the feet's reactions.
fn add_feet<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    out: &mut GeneralizedForce<T, N>,
    reaction: &GroundReaction<T>,
    k: T,
) -> Result<(), Error> {
    for foot in reaction.contacts() {
        let link = kin.model().foot(foot.side)?.link;
        kin.add_wrench(out, link, &foot.point, &foot.wrench, k)
            .ok_or(Error::MissingFoot(foot.side))?;
    }
    Ok(())
}

/// Subtracts `Σ_j J_jᵀ F_{j|h}` of the hand loads.
fn add_hands<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    out: &mut GeneralizedForce<T, N>,
    loads: &HandLoads<T>,
) -> Result<(), Error> {
    for (side, w) in loads.iter() {
        let link = kin.model().hand(side)?.link;
        kin.add_wrench(out, link, &kin.hand(side)?, w, -T::one())
            .ok_or(Error::MissingHand(side))?;
    }
    Ok(())
}
