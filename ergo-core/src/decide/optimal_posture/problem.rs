//! The posture problem (kim2021 eq. 9-19): what is optimised, over which
//! body, under which constraints.

use nalgebra::{Matrix3, SVector, Vector3};

use crate::Real;
use crate::assess::muscle::{ARM_JOINTS, ArmMuscles};
use crate::body::Side;
use crate::body::environment::Environment;
use crate::body::model::BodyModel;
use crate::body::presets::{sagittal, whole_body};
use crate::error::{Error, Input, finite_all};
use crate::observe::cop::Stance;
use crate::observe::load::Tool;
use crate::observe::sesc::Sesc;
use crate::real;

/// `Γ_max` per joint and direction (N·m), the normalisers of the weights of
/// kim2021 eq. 9. `positive` bounds torque in the joint's positive direction
/// (flexion, dorsiflexion, adduction, internal rotation; see
/// [`crate::body::presets`]), `negative` the opposite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueLimits<T, const N: usize> {
    /// Limit of positive torques.
    pub positive: SVector<T, N>,
    /// Limit of negative torques (a positive number).
    pub negative: SVector<T, N>,
}

/// Lower ends of the typical male peak isometric torques of
/// `reference/biomech.md` §4 (N·m): the paper's "safest choice".
mod table {
    pub(super) const HIP: (f64, f64) = (150.0, 200.0); // flexion, extension
    pub(super) const KNEE: (f64, f64) = (100.0, 200.0); // flexion, extension
    pub(super) const ANKLE: (f64, f64) = (40.0, 150.0); // dorsiflexion, plantarflexion
    pub(super) const TRUNK: (f64, f64) = (130.0, 200.0); // flexion, extension
    pub(super) const SHOULDER: (f64, f64) = (60.0, 70.0); // flexion, extension
    pub(super) const ABDUCTION: f64 = 50.0;
    pub(super) const ELBOW: (f64, f64) = (60.0, 45.0); // flexion, extension
}

impl<T: Real, const N: usize> TorqueLimits<T, N> {
    fn from_pairs(pairs: [(f64, f64); N]) -> Self {
        Self {
            positive: SVector::from(pairs.map(|p| real(p.0))),
            negative: SVector::from(pairs.map(|p| real(p.1))),
        }
    }

    /// Checks that every limit is finite and positive.
    pub fn validate(&self) -> Result<(), Error> {
        for i in 0..N {
            for v in [self.positive[i], self.negative[i]] {
                finite_all(&SVector::<T, 1>::new(v), Input::Torque(i))?;
                if !(v > T::zero()) {
                    return Err(Error::NotPositive(Input::Torque(i)));
                }
            }
        }
        Ok(())
    }

    /// `w_k = |ΔΓ_k / Γ_max,k|` with the limit of ΔΓ_k's direction.
    pub fn weights(&self, torques: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|k, _| {
            let t = torques[k];
            let limit = if t >= T::zero() {
                self.positive[k]
            } else {
                self.negative[k]
            };
            (t / limit).abs()
        })
    }
}

impl<T: Real> TorqueLimits<T, { sagittal::JOINTS }> {
    /// The five joints of [`sagittal`] (hip, knee, ankle, shoulder, elbow).
    pub fn sagittal() -> Self {
        use table::*;
        Self::from_pairs([HIP, KNEE, ANKLE, SHOULDER, ELBOW])
    }
}

impl<T: Real> TorqueLimits<T, { whole_body::JOINTS }> {
    /// The 23 joints of [`whole_body`]. Directions the table has no entry
    /// for (hip adduction and rotation, ankle inversion, lumbar bending and
    /// rotation, shoulder rotation) take the smallest value tabulated for the
    /// same region: 40 N·m in the legs, 130 N·m in the trunk, 50 N·m at the
    /// shoulder. Configurable like every field.
    pub fn whole_body() -> Self {
        use table::*;
        let leg = [
            HIP,
            (ANKLE.0, ANKLE.0),
            (ANKLE.0, ANKLE.0),
            KNEE,
            ANKLE,
            (ANKLE.0, ANKLE.0),
        ];
        let arm = [
            SHOULDER,
            (ABDUCTION, ABDUCTION),
            (ABDUCTION, ABDUCTION),
            ELBOW,
        ];
        let trunk = [TRUNK, (TRUNK.0, TRUNK.0), (TRUNK.0, TRUNK.0)];
        let mut pairs = [(0.0, 0.0); whole_body::JOINTS];
        pairs[whole_body::RIGHT_LEG..][..6].copy_from_slice(&leg);
        pairs[whole_body::LEFT_LEG..][..6].copy_from_slice(&leg);
        pairs[whole_body::LUMBAR..][..3].copy_from_slice(&trunk);
        pairs[whole_body::RIGHT_ARM..][..4].copy_from_slice(&arm);
        pairs[whole_body::LEFT_ARM..][..4].copy_from_slice(&arm);
        Self::from_pairs(pairs)
    }
}

/// How the muscular manipulability capacity `M̃` enters the problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CapacityTerm<T> {
    /// kim2021 eq. 13, 19: `M̃ ≥ threshold` (0.8 in the paper).
    AtLeast(T),
    /// The discussion's variant: `½ weight (1 − M̃)²` added to the objective.
    Objective(T),
}

/// The operating arm's muscular manipulability (kim2021 eq. 16-19),
/// evaluated on the four-joint [`arm`](crate::body::presets::arm) model: `M`
/// depends only on the arm's own angles (a rotation of the shoulder frame
/// rotates `K` and keeps its eigenvalues).
#[derive(Clone, Copy, Debug)]
pub struct ArmCapacity<'a, T> {
    /// The arm on the operating side ([`crate::body::presets::arm::model`]).
    pub model: &'a BodyModel<T, ARM_JOINTS>,
    /// Its muscles.
    pub muscles: &'a ArmMuscles<T>,
    /// The body joints that are the arm's flexion, abduction, rotation and
    /// elbow; `None` holds that arm joint at zero (the sagittal model has
    /// no abduction or rotation).
    pub joints: [Option<usize>; ARM_JOINTS],
    /// `M_max`, the workspace maximum of a [`scan`](crate::assess::workspace::scan).
    pub max: T,
    /// Constraint or objective term.
    pub term: CapacityTerm<T>,
}

impl<T> ArmCapacity<'_, T> {
    /// The arm joints of the [`sagittal`] model: shoulder and elbow.
    pub const SAGITTAL: [Option<usize>; ARM_JOINTS] =
        [Some(sagittal::SHOULDER), None, None, Some(sagittal::ELBOW)];

    /// The arm joints of the [`whole_body`] model on `side`.
    pub fn whole_body(side: Side) -> [Option<usize>; ARM_JOINTS] {
        let first = match side {
            Side::Right => whole_body::RIGHT_ARM,
            Side::Left => whole_body::LEFT_ARM,
        };
        core::array::from_fn(|i| Some(first + i))
    }
}

/// The box, in world coordinates, the part must stay in (kim2021 eq. 15:
/// `p_R|th ≤ p_obj ≤ p_H|th` componentwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartBox<T> {
    /// Lower corner (m).
    pub lower: Vector3<T>,
    /// Upper corner (m).
    pub upper: Vector3<T>,
}

/// A constraint on the operating hand's orientation (the "fixed hand
/// orientation or tool axis" of kim2021 §5), as one smooth row each so it
/// holds on the planar and the 3D model alike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HandOrientation<T> {
    /// The tool axis `axis` (hand link frame, unit) within `tolerance` (rad)
    /// of the world direction `direction` (unit): `dᵀ R a ≥ cos tol`.
    Axis {
        /// Tool axis in the hand link's frame.
        axis: Vector3<T>,
        /// Wanted world direction.
        direction: Vector3<T>,
        /// Largest angle between them (rad, > 0).
        tolerance: T,
    },
    /// The hand link's rotation within `tolerance` (rad) of `rotation`
    /// (world): `(tr(Rₜᵀ R) − 1) / 2 ≥ cos tol`.
    Rotation {
        /// Wanted hand link rotation (link to world).
        rotation: Matrix3<T>,
        /// Largest rotation angle from it (rad, > 0).
        tolerance: T,
    },
}

impl<T: Real> HandOrientation<T> {
    fn validate(&self) -> Result<(), Error> {
        let bad = Error::OutOfRange(Input::Optimiser("hand orientation"));
        let unit = |v: &Vector3<T>| (v.norm() - T::one()).abs() <= real(1e-6);
        let tol = match self {
            HandOrientation::Axis {
                axis,
                direction,
                tolerance,
            } => {
                finite_all(axis, Input::Optimiser("hand orientation"))?;
                finite_all(direction, Input::Optimiser("hand orientation"))?;
                if !unit(axis) || !unit(direction) {
                    return Err(bad);
                }
                *tolerance
            }
            HandOrientation::Rotation {
                rotation,
                tolerance,
            } => {
                finite_all(rotation, Input::Optimiser("hand orientation"))?;
                let orthogonal =
                    (rotation.transpose() * rotation - Matrix3::identity()).amax() <= real(1e-6);
                if !orthogonal || !(rotation.determinant() > T::zero()) {
                    return Err(bad);
                }
                *tolerance
            }
        };
        if !(tol > T::zero()) || !(tol < T::pi()) {
            return Err(bad);
        }
        Ok(())
    }

    pub(super) fn tolerance(&self) -> T {
        match self {
            HandOrientation::Axis { tolerance, .. }
            | HandOrientation::Rotation { tolerance, .. } => *tolerance,
        }
    }

    /// The cosine of the row: `dᵀ R a`, or `(tr(Rₜᵀ R) − 1) / 2`.
    pub(super) fn cosine(&self, r: &Matrix3<T>) -> T {
        match self {
            HandOrientation::Axis {
                axis, direction, ..
            } => direction.dot(&(r * axis)),
            HandOrientation::Rotation { rotation, .. } => {
                ((rotation.transpose() * r).trace() - T::one()) * real(0.5)
            }
        }
    }
}

/// One posture optimisation problem.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a, T, const N: usize> {
    /// The body.
    pub model: &'a BodyModel<T, N>,
    /// Its SESC parameters (eq. 2), for the CoM and the CoP.
    pub sesc: &'a Sesc<T, N>,
    /// The operating hand: it holds the tool and is the part's position.
    pub hand: Side,
    /// The tool in that hand (kim2021: a 3.4 kg polishing machine).
    pub tool: Tool<T>,
    /// The supporting feet.
    pub stance: Stance,
    /// Gravity and ground.
    pub env: Environment<T>,
    /// `q_L` (rad); default −π.
    pub lower: SVector<T, N>,
    /// `q_U` (rad); default π.
    pub upper: SVector<T, N>,
    /// `Γ_max` for the weights.
    pub limits: TorqueLimits<T, N>,
    /// Distance the CoP keeps from every edge of the support polygon (m).
    pub cop_margin: T,
    /// The shared workspace, if constrained.
    pub part_box: Option<PartBox<T>>,
    /// The manipulability constraint or term, if any.
    pub capacity: Option<ArmCapacity<'a, T>>,
    /// A constraint on the hand's orientation, if any.
    pub orientation: Option<HandOrientation<T>>,
    /// Further start postures for a cold solve (joint angles). The method is
    /// local: the problem has several local optima (for the sagittal model
    /// e.g. a squat, a stoop and an upright stance), and the result is the
    /// best one reached from the start and these.
    pub seeds: &'a [SVector<T, N>],
}

impl<'a, T: Real, const N: usize> Problem<'a, T, N> {
    /// A problem with joint bounds ±π, a 2 cm CoP margin, no part box and no
    /// manipulability term; set the public fields for the rest.
    pub fn new(
        model: &'a BodyModel<T, N>,
        sesc: &'a Sesc<T, N>,
        hand: Side,
        tool: Tool<T>,
        stance: Stance,
        limits: TorqueLimits<T, N>,
    ) -> Self {
        Self {
            model,
            sesc,
            hand,
            tool,
            stance,
            env: Environment::default(),
            lower: SVector::repeat(-T::pi()),
            upper: SVector::repeat(T::pi()),
            limits,
            cop_margin: real(0.02),
            part_box: None,
            capacity: None,
            orientation: None,
            seeds: &[],
        }
    }

    pub(super) fn validate(&self) -> Result<(), Error> {
        self.sesc.validate()?;
        self.limits.validate()?;
        self.model.hand(self.hand)?;
        for i in 0..N {
            finite_all(
                &SVector::<T, 2>::new(self.lower[i], self.upper[i]),
                Input::JointAngle(i),
            )?;
            if self.lower[i] > self.upper[i] {
                return Err(Error::OutOfRange(Input::JointAngle(i)));
            }
        }
        for seed in self.seeds {
            if let Some(i) = seed.iter().position(|q| !q.is_finite()) {
                return Err(Error::NotFinite(Input::JointAngle(i)));
            }
        }
        if !(self.cop_margin >= T::zero()) {
            return Err(Error::OutOfRange(Input::Optimiser("cop_margin")));
        }
        if let Some(b) = &self.part_box {
            finite_all(&b.lower, Input::Optimiser("part_box"))?;
            finite_all(&b.upper, Input::Optimiser("part_box"))?;
            if (0..3).any(|i| b.lower[i] > b.upper[i]) {
                return Err(Error::OutOfRange(Input::Optimiser("part_box")));
            }
        }
        if let Some(o) = &self.orientation {
            o.validate()?;
        }
        if let Some(c) = &self.capacity {
            c.muscles.validate()?;
            if !(c.max > T::zero()) || !c.max.is_finite() {
                return Err(Error::NotPositive(Input::Optimiser("capacity max")));
            }
            if c.joints.iter().flatten().any(|&j| j >= N) {
                return Err(Error::OutOfRange(Input::Optimiser("capacity joints")));
            }
            let w = match c.term {
                CapacityTerm::AtLeast(t) | CapacityTerm::Objective(t) => t,
            };
            if !(w >= T::zero()) || !w.is_finite() {
                return Err(Error::OutOfRange(Input::Optimiser("capacity term")));
            }
        }
        Ok(())
    }
}

/// What a constraint row or bound stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// The bounds of joint `i` (eq. 10).
    JointLimit(usize),
    /// The other foot's pose in double support: position x, y, z, then
    /// rotation about x, y, z.
    FootClosure(usize),
    /// Edge `i` of the support polygon (eq. 14).
    Support(usize),
    /// The part box along axis `i` (eq. 15).
    PartBox(usize),
    /// The manipulability capacity (eq. 19).
    Capacity,
    /// The hand orientation.
    Orientation,
}

/// The values of a [`Problem`] (all but what it borrows, and the seeds'
/// count), compared by [`Optimizer::resume`](super::Optimizer::resume) to
/// catch a changed problem. The per-joint values are plain arrays, which
/// compare in a simple loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Signature<T, const N: usize> {
    hand: Side,
    tool: Tool<T>,
    stance: Stance,
    env: Environment<T>,
    /// `q_L`, `q_U`, and `Γ_max` of positive and of negative torques.
    joints: [[T; N]; 4],
    cop_margin: T,
    part_box: Option<PartBox<T>>,
    orientation: Option<HandOrientation<T>>,
    capacity: Option<([Option<usize>; ARM_JOINTS], T, CapacityTerm<T>)>,
    seeds: usize,
}

impl<T: Real, const N: usize> Problem<'_, T, N> {
    pub(super) fn signature(&self) -> Signature<T, N> {
        Signature {
            hand: self.hand,
            tool: self.tool,
            stance: self.stance,
            env: self.env,
            joints: [
                self.lower.into(),
                self.upper.into(),
                self.limits.positive.into(),
                self.limits.negative.into(),
            ],
            cop_margin: self.cop_margin,
            part_box: self.part_box,
            orientation: self.orientation,
            capacity: self.capacity.map(|c| (c.joints, c.max, c.term)),
            seeds: self.seeds.len(),
        }
    }
}
