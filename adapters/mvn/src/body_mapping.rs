//! What a [`Session`](crate::session::Session) publishes per sample, as a
//! small trait: the posture from segment poses (type 02), joint angles from
//! type 20, and the CoM (type 24).
//!
//! The published data never depend on which hand the controller currently
//! serves, so the controller's hand choice never flows back into the
//! receiver: a body model that has a side is mapped for **both** sides at
//! once ([`SagittalPair`]: one sagittal posture per side, indexed by
//! `Side::index()`, left 0, right 1), and the controller picks the side of
//! the hand it serves from the same sample. A mapping without a side (the
//! whole body, [`Mapping`]) publishes one posture.

use ergo_core::Real;
use ergo_core::body::Side;
use ergo_core::body::kinematics::Posture;
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::sagittal;
use nalgebra::SVector;

use crate::com::CenterOfMass;
use crate::items::{Items, JointAngle};
use crate::mapping::{Alignment, ComState, MapError, Mapping, SegmentPoses};

/// The sagittal model's joint count.
const S: usize = sagittal::JOINTS;

/// Maps one sample's data onto what the session publishes.
pub trait BodyMapping<T: Real> {
    /// The posture of a type-02 sample.
    type Posture: Copy + core::fmt::Debug;
    /// The joint angles of a type-20 sample.
    type JointAngles: Copy + core::fmt::Debug;

    /// The posture from the sample's segment poses.
    fn posture(&self, poses: &SegmentPoses<T>) -> Result<Self::Posture, MapError>;

    /// The joint angles from a type-20 item list.
    fn joint_angles(&self, joints: Items<'_, JointAngle>) -> Result<Self::JointAngles, MapError>;

    /// The type-24 centre of mass in ergo's world.
    fn com(&self, com: &CenterOfMass) -> ComState<T>;
}

/// One model: one posture per sample.
impl<T: Real, const N: usize> BodyMapping<T> for Mapping<T, N> {
    type Posture = Posture<T, N>;
    type JointAngles = SVector<T, N>;

    fn posture(&self, poses: &SegmentPoses<T>) -> Result<Posture<T, N>, MapError> {
        Mapping::posture(self, poses)
    }

    fn joint_angles(&self, joints: Items<'_, JointAngle>) -> Result<SVector<T, N>, MapError> {
        Mapping::joint_angles(self, joints)
    }

    fn com(&self, com: &CenterOfMass) -> ComState<T> {
        Mapping::com(self, com)
    }
}

/// The sagittal model of both sides: each sample is mapped twice, each side
/// with its own model and joint groups, into `[left, right]`.
#[derive(Clone, Copy, Debug)]
pub struct SagittalPair<T: Real> {
    sides: [Mapping<T, S>; 2],
}

impl<T: Real> SagittalPair<T> {
    /// The mappings onto `presets::sagittal::model(_, Side::Left)` and
    /// `(_, Side::Right)`, in that order.
    pub fn new(left: &BodyModel<T, S>, right: &BodyModel<T, S>) -> Result<Self, MapError> {
        Ok(Self {
            sides: [
                Mapping::sagittal(left, Side::Left)?,
                Mapping::sagittal(right, Side::Right)?,
            ],
        })
    }

    /// The mapping of `side`.
    pub fn side(&self, side: Side) -> &Mapping<T, S> {
        let [left, right] = &self.sides;
        match side {
            Side::Left => left,
            Side::Right => right,
        }
    }

    /// Places MVN's frame in ergo's world for both sides.
    pub fn set_alignment(&mut self, alignment: Alignment<T>) {
        for m in &mut self.sides {
            m.alignment = alignment;
        }
    }
}

impl<T: Real> BodyMapping<T> for SagittalPair<T> {
    type Posture = [Posture<T, S>; 2];
    type JointAngles = [SVector<T, S>; 2];

    fn posture(&self, poses: &SegmentPoses<T>) -> Result<[Posture<T, S>; 2], MapError> {
        let [left, right] = &self.sides;
        Ok([left.posture(poses)?, right.posture(poses)?])
    }

    fn joint_angles(&self, joints: Items<'_, JointAngle>) -> Result<[SVector<T, S>; 2], MapError> {
        let [left, right] = &self.sides;
        Ok([
            left.joint_angles(joints.clone())?,
            right.joint_angles(joints)?,
        ])
    }

    /// The CoM has no side: the alignment both sides share.
    fn com(&self, com: &CenterOfMass) -> ComState<T> {
        let [left, _] = &self.sides;
        left.com(com)
    }
}
