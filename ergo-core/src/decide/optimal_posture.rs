//! Ergonomic posture optimisation: the anticipation layer of kim2021 §3.1
//! (kim2019 eq. 11).
//!
//! **Problem** (kim2021 eq. 9-15, 19). Over the joint angles `q_h`,
//!
//! `min f(q_h) = ½ Σ_k w_k ΔΓ_k(q_h)²` (eq. 9), `w_k = |ΔΓ_k(q_start) / Γ_max,k|`
//!
//! subject to `q_L ≤ q_h ≤ q_U` (eq. 10); the CoP of the loaded body inside
//! the support polygon by a margin (eq. 11, 14); the part (the grip point of
//! the operating hand) inside the box between the human-side and robot-side
//! thresholds (eq. 12, 15); and the muscular manipulability capacity
//! `M̃(q_a) ≥ M̃_th` (eq. 13, 19), or — the variant of the paper's discussion
//! — `½ w_M (1 − M̃)²` added to the objective instead. ΔΓ is eq. 8
//! ([`overloading_torques`](crate::observe::overloading::overloading_torques)) for the tool in the operating hand; the weights
//! are fixed at the start of each optimisation, with `Γ_max` of the joint's
//! direction of load ([`TorqueLimits`]).
//!
//! **Standing body.** The supporting foot (the right one in double support)
//! keeps its world pose: the pelvis follows the legs ([`Kinematics::anchor`]).
//! In double support the other foot must keep its pose too, six equality
//! rows (position, and the rotation error `½ vee(R Rₜᵀ − Rₜ Rᵀ)`). The support
//! polygon is therefore fixed and taken from the start posture.
//!
//! **Method.** Sequential quadratic programming on ergo's active-set
//! [`QpSolver`]: at each iterate the Gauss–Newton model of the weighted
//! least squares, `H = Jᵀ W J + w_M ∇M̃ ∇M̃ᵀ + δI` (δ a Levenberg damping,
//! relative to the largest diagonal entry), with the constraints linearised,
//! and a step bound (trust radius) so the linearisation stays valid. The
//! step is accepted by a backtracking line search on the ℓ1 merit function
//! `φ = f + ρ Σ viol` (Nocedal & Wright §18.3), `ρ` kept above the largest
//! QP multiplier. If the linearised constraints have no solution, a
//! restoration step minimises the squared violation; if that makes no
//! progress, the problem is reported [`Status::Infeasible`] with the rows
//! still violated. The best feasible iterate is kept, so a solve cut short by
//! its iteration budget returns a usable posture (anytime mode).
//!
//! **Derivatives** are forward differences, `N` extra evaluations per
//! iteration, with step `h (1 + |q_j|)`, `h` = 1e-7 in f64 and 1e-3 in f32
//! ([`Settings::default`]). The analytic derivative of eq. 8 would need the
//! derivative of every contact Jacobian transpose (second-order kinematics)
//! and that of `M̃` the derivatives of `J⁺`, the moment arms, the Hill
//! curves and an eigenvalue ratio; differences of one evaluation routine
//! keep every constraint consistent with its value. The tests check the
//! optima they lead to against scipy's SLSQP on the same problem built with
//! Pinocchio (`tests/refgen/posture_ref.py`).
//!
//! **Validation** happens once per solve ([`Optimizer::solve_within`]): the
//! evaluations use the unchecked paths of eq. 8 and eq. 16-18, which skip
//! re-validating the SESC parameters and the muscle table.
//!
//! **Cost.** Each iteration: `N + 1` evaluations (forward kinematics, eq. 8,
//! the CoP; `M̃` on the four-joint arm only where an arm joint moved), one
//! QP, at most
//! [`Settings::max_backtracks`] more evaluations; at most
//! [`Settings::max_iterations`] iterations, plus as many restoration steps.
//!
//! ```
//! use ergo_core::body::anthropometry::{Anthropometry, Sex};
//! use ergo_core::observe::cop::Stance;
//! use ergo_core::body::kinematics::Posture;
//! use ergo_core::observe::load::Tool;
//! use ergo_core::body::Side;
//! use ergo_core::decide::optimal_posture::{Optimizer, Problem, Settings, Start, Status, TorqueLimits};
//! use ergo_core::body::presets::sagittal;
//! use ergo_core::observe::sesc::Sesc;
//! use nalgebra::{SVector, Vector3};
//!
//! let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80)?;
//! let model = sagittal::model(&a, Side::Right)?;
//! let sesc = Sesc::from_model(&model);
//! let deg = |d: [f64; 5]| SVector::from(d.map(f64::to_radians));
//! let mut problem = Problem::new(&model, &sesc, Side::Right, Tool::new(3.4, Vector3::zeros())?,
//!     Stance::Single(Side::Right), TorqueLimits::sagittal());
//! problem.lower = deg([-20.0, 0.0, -30.0, -30.0, 0.0]);
//! problem.upper = deg([90.0, 120.0, 30.0, 160.0, 140.0]);
//! let start = Posture::standing(&model, Side::Right, &deg([0.0, 0.0, 0.0, 90.0, 0.0]))?;
//! let mut opt = Optimizer::<f64, 5, 8>::new(Settings::default())?;
//! let s = opt.solve(&problem, &start, Start::Cold)?;
//! assert_eq!(s.status, Status::Converged);
//! assert!(s.after.objective < s.before.objective);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};

use crate::Real;
use crate::assess::muscle::{ARM_JOINTS, ArmMuscles, manipulability_of_valid};
use crate::body::Side;
use crate::body::environment::Environment;
use crate::body::kinematics::{Kinematics, Posture};
use crate::body::model::{BodyModel, LinkId};
use crate::body::presets::{sagittal, whole_body};
use crate::decide::qp::{self, Constraint, QpSolver};
use crate::error::{Error, Input, finite_all};
use crate::observe::cop::Stance;
use crate::observe::load::{HandLoads, Tool};
use crate::observe::overloading::overloading_of_valid;
use crate::observe::polygon::SupportPolygon;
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

    fn tolerance(&self) -> T {
        match self {
            HandOrientation::Axis { tolerance, .. }
            | HandOrientation::Rotation { tolerance, .. } => *tolerance,
        }
    }

    /// The cosine of the row: `dᵀ R a`, or `(tr(Rₜᵀ R) − 1) / 2`.
    fn cosine(&self, r: &Matrix3<T>) -> T {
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

    fn validate(&self) -> Result<(), Error> {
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

/// Optimiser settings; [`Settings::default`] picks values for the scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings<T> {
    /// Cap on SQP iterations per solve (the anytime budget).
    pub max_iterations: usize,
    /// Converged when the QP step is at most this (rad, ∞-norm), or…
    pub step_tolerance: T,
    /// …the change of `f` it predicts, `|∇fᵀd|`, is at most this times
    /// `1 + |f|` (the step then only moves along directions `f` hardly
    /// depends on, e.g. the free arm), and…
    pub optimality_tolerance: T,
    /// …and no constraint is violated by more than this.
    pub feasibility_tolerance: T,
    /// Largest change of a joint angle per iteration (rad).
    pub trust_radius: T,
    /// Relative step of the forward differences.
    pub difference_step: T,
    /// Levenberg damping δ of the Gauss–Newton Hessian, relative to its
    /// largest diagonal entry.
    pub damping: T,
    /// Cap on halvings of the step in the line search.
    pub max_backtracks: usize,
    /// Cap on the penalty ρ of the merit function. ρ follows the largest QP
    /// multiplier; a multiplier blown up by a nearly flat constraint
    /// gradient (e.g. `M̃` at an eigenvalue crossing) would otherwise freeze
    /// the iterates.
    pub max_penalty: T,
    /// Settings of the QP subproblems.
    pub qp: qp::Settings<T>,
}

impl<T: Real> Default for Settings<T> {
    /// f64: 50 iterations, step 1e-6 rad, optimality 1e-7, feasibility
    /// 1e-6, differences 1e-7, damping 1e-6. f32: 50 iterations, step
    /// 1e-3, optimality 1e-4, feasibility 1e-4, differences 1e-3, damping
    /// 1e-4. Both: trust radius 0.3 rad, 8 backtracks, penalty cap 1e4.
    ///
    /// The damping bounds the condition number of the QP's Hessian by about
    /// its inverse: 1e4 in f32 keeps its Cholesky factor accurate (1e4 ε ≈
    /// 1e-3). With 1e-6 in f32, joints the objective hardly depends on (the
    /// free arm) leave the Hessian singular to f32 rounding, the QP falls
    /// back to its proximal iterations, and its steps and multipliers lose
    /// their accuracy.
    fn default() -> Self {
        let double = T::default_epsilon() < real(1e-10);
        let pick = |a: f64, b: f64| real::<T>(if double { a } else { b });
        Self {
            max_iterations: 50,
            step_tolerance: pick(1e-6, 1e-3),
            optimality_tolerance: pick(1e-7, 1e-4),
            feasibility_tolerance: pick(1e-6, 1e-4),
            trust_radius: real(0.3),
            difference_step: pick(1e-7, 1e-3),
            damping: pick(1e-6, 1e-4),
            max_backtracks: 8,
            max_penalty: real(1e4),
            qp: qp::Settings::default(),
        }
    }
}

impl<T: Real> Settings<T> {
    /// Checks that tolerances are finite and positive and caps non-zero.
    pub fn validate(&self) -> Result<(), Error> {
        let checks = [
            (self.step_tolerance, "step_tolerance"),
            (self.optimality_tolerance, "optimality_tolerance"),
            (self.feasibility_tolerance, "feasibility_tolerance"),
            (self.trust_radius, "trust_radius"),
            (self.difference_step, "difference_step"),
            (self.damping, "damping"),
            (self.max_penalty, "max_penalty"),
        ];
        for (v, name) in checks {
            if !(v > T::zero()) || !v.is_finite() {
                return Err(Error::OutOfRange(Input::Optimiser(name)));
            }
        }
        if self.max_iterations == 0 {
            return Err(Error::OutOfRange(Input::Optimiser("max_iterations")));
        }
        self.qp
            .validate()
            .map_err(|_| Error::OutOfRange(Input::Optimiser("qp")))
    }
}

/// How an optimisation ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// A KKT point: the QP step vanished at a feasible iterate.
    Converged,
    /// The iteration budget ran out; the posture is the best feasible
    /// iterate if [`Info::feasible`], else the last iterate of the least
    /// violating start.
    BudgetExhausted,
    /// No step reduced the merit function at a feasible point that is not
    /// yet stationary to the tolerance: stationary to rounding.
    Stalled,
    /// The constraints cannot be met; [`Optimizer::violated`] names them.
    Infeasible,
    /// A QP subproblem failed (iteration cap or breakdown).
    NumericalError,
}

/// Statistics of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Info<T> {
    /// SQP iterations (each one QP).
    pub iterations: usize,
    /// Model evaluations, differences and line search included.
    pub evaluations: usize,
    /// Active-set iterations over all QPs.
    pub qp_iterations: usize,
    /// Whether the returned posture meets every constraint.
    pub feasible: bool,
    /// Largest constraint violation of the returned posture.
    pub violation: T,
}

/// The ergonomic quantities of one posture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Assessment<T, const N: usize> {
    /// ΔΓ (eq. 8), N·m.
    pub torques: SVector<T, N>,
    /// `f` of eq. 9 with this solve's weights (plus the capacity term).
    pub objective: T,
    /// `M̃`, if the problem has an arm capacity (0 at a singular arm).
    pub capacity: Option<T>,
    /// CoP of the loaded body (world).
    pub cop: Vector2<T>,
    /// The part: grip point of the operating hand (world).
    pub part: Vector3<T>,
}

/// The result of [`Optimizer::solve`].
#[derive(Clone, Copy, Debug)]
pub struct Solution<T, const N: usize> {
    /// How it ended.
    pub status: Status,
    /// The optimised posture, its base placed so the feet stay put.
    pub posture: Posture<T, N>,
    /// The start posture's quantities.
    pub before: Assessment<T, N>,
    /// The optimised posture's quantities.
    pub after: Assessment<T, N>,
    /// The part target in the start posture's base frame Σ0 (kim2021 §3.2:
    /// the robot moves the part by `after.part − before.part`).
    pub part_in_base: Vector3<T>,
    /// The weights `w_k` of eq. 9.
    pub weights: SVector<T, N>,
    /// Statistics.
    pub info: Info<T>,
}

/// Whether to start from the posture given or from the last solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// From the given posture, with an empty QP working set.
    Cold,
    /// From the previous solution (if any) and the QP's last working set;
    /// weights and feet still come from the given posture.
    Warm,
}

/// Second-order corrections per line search. One correction leaves a
/// residual of the foot closure's curvature that can still outweigh the
/// decrease of `f` in the merit function on the whole body; each costs one
/// evaluation and one QP with unchanged matrices.
const CORRECTIONS: usize = 3;

/// Growth of the trust radius after a full step.
const GROWTH: f64 = 4.0;

/// Floor of the trust radius after a shortened step, relative to the QP
/// step.
const SHRINK: f64 = 0.25;

/// The trust radius for the next iteration after a step of ∞-norm `step`
/// accepted at `alpha`: grown by [`GROWTH`] after a full step; after a
/// shortened one, the accepted length but at least [`SHRINK`] of the step
/// tried. A rejected trial costs one evaluation, regrowing a collapsed radius
/// whole iterations (`N + 1` evaluations each), so the radius errs on the
/// large side.
fn next_radius<T: Real>(radius: T, step: T, alpha: T, s: &Settings<T>) -> T {
    let next = if alpha < T::one() {
        (step * alpha).max(step * real(SHRINK))
    } else {
        radius * real(GROWTH)
    };
    next.clamp(s.step_tolerance, s.trust_radius)
}

/// +∞ in `T`.
fn inf<T: Real>() -> T {
    real(f64::INFINITY)
}

/// One model evaluation.
#[derive(Clone, Copy, Debug)]
struct Point<T, const N: usize, const M: usize> {
    q: SVector<T, N>,
    torques: SVector<T, N>,
    rows: SVector<T, M>,
    capacity: T,
    cop: Vector2<T>,
    part: Vector3<T>,
}

/// The constraint rows of one solve: what each stands for and its bounds.
#[derive(Clone, Copy, Debug)]
struct Rows<T, const M: usize> {
    kind: [Kind; M],
    lower: SVector<T, M>,
    upper: SVector<T, M>,
    len: usize,
}

impl<T: Real, const M: usize> Rows<T, M> {
    fn push(&mut self, kind: Kind, lower: T, upper: T) -> Result<(), Error> {
        if self.len == M {
            return Err(Error::Capacity { capacity: M });
        }
        self.kind[self.len] = kind;
        self.lower[self.len] = lower;
        self.upper[self.len] = upper;
        self.len += 1;
        Ok(())
    }

    /// `Σ max(0, l − g, g − u)` and the largest term.
    fn violation(&self, g: &SVector<T, M>) -> (T, T) {
        let (mut sum, mut max) = (T::zero(), T::zero());
        for i in 0..self.len {
            let v = (self.lower[i] - g[i])
                .max(g[i] - self.upper[i])
                .max(T::zero());
            sum += v;
            max = max.max(v);
        }
        (sum, max)
    }
}

/// The model of one solve: kinematics, the fixed feet, the rows.
struct Evaluator<'p, 'm, T, const N: usize, const M: usize> {
    problem: &'p Problem<'m, T, N>,
    kin: Kinematics<'m, T, N>,
    arm: Option<Kinematics<'m, T, ARM_JOINTS>>,
    /// The supporting foot's link and its world pose.
    anchor: (LinkId, Matrix3<T>, Vector3<T>),
    /// In double support, the other foot's link and its world pose.
    closure: Option<(LinkId, Matrix3<T>, Vector3<T>)>,
    polygon: SupportPolygon<T>,
    rows: Rows<T, M>,
    weights: SVector<T, N>,
    evaluations: usize,
}

fn foot_pose<T: Real, const N: usize>(
    kin: &Kinematics<'_, T, N>,
    side: Side,
) -> Result<(LinkId, Matrix3<T>, Vector3<T>), Error> {
    let link = kin.model().foot(side)?.link;
    match (kin.rotation(link), kin.origin(link)) {
        (Some(r), Some(o)) => Ok((link, r, o)),
        _ => Err(Error::MissingFoot(side)),
    }
}

/// `½ vee(R Rₜᵀ − Rₜ Rᵀ)`: the rotation vector from `Rₜ` to `R` for small angles.
fn rotation_error<T: Real>(r: &Matrix3<T>, target: &Matrix3<T>) -> Vector3<T> {
    let s = r * target.transpose();
    let half: T = real(0.5);
    Vector3::new(
        s[(2, 1)] - s[(1, 2)],
        s[(0, 2)] - s[(2, 0)],
        s[(1, 0)] - s[(0, 1)],
    ) * half
}

impl<'p, 'm, T: Real, const N: usize, const M: usize> Evaluator<'p, 'm, T, N, M> {
    fn new(problem: &'p Problem<'m, T, N>, start: &Posture<T, N>) -> Result<Self, Error> {
        problem.validate()?;
        let kin = Kinematics::compute(problem.model, start)?;
        let (anchor_side, other) = match problem.stance {
            Stance::Single(s) => (s, None),
            Stance::Double => (Side::Right, Some(Side::Left)),
        };
        let anchor = foot_pose(&kin, anchor_side)?;
        let closure = other.map(|s| foot_pose(&kin, s)).transpose()?;
        let polygon = SupportPolygon::of_feet(&kin, problem.stance)?;
        let mut rows = Rows {
            kind: [Kind::Capacity; M],
            lower: SVector::repeat(T::zero()),
            upper: SVector::repeat(T::zero()),
            len: 0,
        };
        if closure.is_some() {
            for i in 0..6 {
                rows.push(Kind::FootClosure(i), T::zero(), T::zero())?;
            }
        }
        for (i, h) in polygon.half_planes().iter().enumerate() {
            rows.push(Kind::Support(i), -inf::<T>(), h.offset - problem.cop_margin)?;
        }
        if let Some(b) = &problem.part_box {
            for i in 0..3 {
                rows.push(Kind::PartBox(i), b.lower[i], b.upper[i])?;
            }
        }
        let arm = problem.capacity.map(|c| Kinematics::new(c.model));
        if let Some(CapacityTerm::AtLeast(t)) = problem.capacity.map(|c| c.term) {
            rows.push(Kind::Capacity, t, inf::<T>())?;
        }
        if let Some(o) = &problem.orientation {
            rows.push(Kind::Orientation, o.tolerance().cos(), inf::<T>())?;
        }
        for i in rows.len..M {
            rows.lower[i] = -inf::<T>();
            rows.upper[i] = inf::<T>();
        }
        Ok(Self {
            problem,
            kin,
            arm,
            anchor,
            closure,
            polygon,
            rows,
            weights: SVector::zeros(),
            evaluations: 0,
        })
    }

    /// Everything at `q`, the supporting foot kept in place.
    fn eval(&mut self, q: &SVector<T, N>) -> Result<Point<T, N, M>, Error> {
        let capacity = self.capacity(q)?;
        self.eval_with(q, capacity)
    }

    /// [`Evaluator::eval`] with `M̃` given (it depends only on the arm joints).
    fn eval_with(&mut self, q: &SVector<T, N>, capacity: T) -> Result<Point<T, N, M>, Error> {
        self.evaluations += 1;
        let p = self.problem;
        self.kin.update(&Posture {
            q: *q,
            ..Posture::zero()
        })?;
        let (link, r, o) = self.anchor;
        self.kin.anchor(link, &r, &o)?;
        let loads = HandLoads::tool(&self.kin, p.hand, &p.tool, &p.env)?;
        let zero = Vector3::zeros();
        let o = overloading_of_valid(&self.kin, p.sesc, &loads, p.stance, &zero, &p.env)?;
        let cop = Vector2::new(o.with.cop.x, o.with.cop.y);
        let part = self.kin.hand(p.hand)?;
        let mut rows = SVector::zeros();
        let mut n = 0;
        if let Some((link, r_t, o_t)) = &self.closure {
            let (r, o) = match (self.kin.rotation(*link), self.kin.origin(*link)) {
                (Some(r), Some(o)) => (r, o),
                _ => return Err(Error::MissingFoot(Side::Left)),
            };
            let e = rotation_error(&r, r_t);
            let d = o - o_t;
            for i in 0..3 {
                rows[i] = d[i];
                rows[3 + i] = e[i];
            }
            n = 6;
        }
        for h in self.polygon.half_planes().iter() {
            rows[n] = h.normal.dot(&cop);
            n += 1;
        }
        if p.part_box.is_some() {
            for i in 0..3 {
                rows[n + i] = part[i];
            }
            n += 3;
        }
        if let Some(CapacityTerm::AtLeast(_)) = p.capacity.map(|c| c.term) {
            rows[n] = capacity;
            n += 1;
        }
        if let Some(o) = &p.orientation {
            let link = p.model.hand(p.hand)?.link;
            let r = self.kin.rotation(link).ok_or(Error::MissingHand(p.hand))?;
            rows[n] = o.cosine(&r);
        }
        Ok(Point {
            q: *q,
            torques: o.torques,
            rows,
            capacity,
            cop,
            part,
        })
    }

    /// [`Evaluator::eval`] at `q + d`, clamped into the joint bounds (the QP
    /// meets them only to its tolerance).
    fn eval_step(&mut self, q: &SVector<T, N>, d: &SVector<T, N>) -> Result<Point<T, N, M>, Error> {
        let p = self.problem;
        let next = SVector::from_fn(|i, _| (q[i] + d[i]).clamp(p.lower[i], p.upper[i]));
        self.eval(&next)
    }

    /// `M̃ = M / M_max` of the arm at the body's angles; 0 when singular.
    fn capacity(&mut self, q: &SVector<T, N>) -> Result<T, Error> {
        let (Some(c), Some(arm)) = (&self.problem.capacity, &mut self.arm) else {
            return Ok(T::zero());
        };
        let qa = SVector::from(c.joints.map(|j| j.map_or(T::zero(), |j| q[j])));
        arm.update(&Posture {
            q: qa,
            ..Posture::zero()
        })?;
        let all = core::array::from_fn(|i| i);
        match manipulability_of_valid(arm, self.problem.hand, all, c.muscles) {
            Ok(m) => Ok(m.normalized(c.max)),
            Err(Error::Singular(_)) => Ok(T::zero()),
            Err(e) => Err(e),
        }
    }

    /// The objective weight of the capacity term, 0 if there is none.
    fn capacity_weight(&self) -> T {
        match self.problem.capacity.map(|c| c.term) {
            Some(CapacityTerm::Objective(w)) => w,
            _ => T::zero(),
        }
    }

    fn objective(&self, x: &Point<T, N, M>) -> T {
        let half: T = real(0.5);
        let torque: T = (0..N)
            .map(|k| self.weights[k] * x.torques[k] * x.torques[k])
            .fold(T::zero(), |a, b| a + b);
        let miss = T::one() - x.capacity;
        half * (torque + self.capacity_weight() * miss * miss)
    }

    fn assess(&self, x: &Point<T, N, M>) -> Assessment<T, N> {
        Assessment {
            torques: x.torques,
            objective: self.objective(x),
            capacity: self.problem.capacity.map(|_| x.capacity),
            cop: x.cop,
            part: x.part,
        }
    }

    /// Whether `M̃` depends on joint `j` (one of [`ArmCapacity::joints`]).
    fn moves_arm(&self, j: usize) -> bool {
        self.problem
            .capacity
            .is_some_and(|c| c.joints.contains(&Some(j)))
    }

    /// Forward-difference Jacobians of ΔΓ, the rows and `M̃` at `x`. `M̃` is
    /// re-evaluated only for the arm joints: its column is exactly zero
    /// elsewhere.
    #[allow(clippy::type_complexity)]
    fn differences(
        &mut self,
        x: &Point<T, N, M>,
        step: T,
    ) -> Result<(SMatrix<T, N, N>, SMatrix<T, M, N>, SVector<T, N>), Error> {
        let mut jt = SMatrix::<T, N, N>::zeros();
        let mut jr = SMatrix::<T, M, N>::zeros();
        let mut jc = SVector::zeros();
        for j in 0..N {
            let h = step * (T::one() + x.q[j].abs());
            let mut q = x.q;
            q[j] += h;
            let y = if self.moves_arm(j) {
                self.eval(&q)?
            } else {
                self.eval_with(&q, x.capacity)?
            };
            jt.set_column(j, &((y.torques - x.torques) / h));
            jr.set_column(j, &((y.rows - x.rows) / h));
            jc[j] = (y.capacity - x.capacity) / h;
        }
        Ok((jt, jr, jc))
    }
}

/// The Gauss–Newton matrix of the objective, `Jᵀ W J + w_M ∇M̃ ∇M̃ᵀ`.
fn gauss_newton<T: Real, const N: usize>(
    jt: &SMatrix<T, N, N>,
    weights: &SVector<T, N>,
    jc: &SVector<T, N>,
    wm: T,
) -> SMatrix<T, N, N> {
    let mut wj = *jt;
    for (k, mut row) in wj.row_iter_mut().enumerate() {
        row *= weights[k];
    }
    jt.tr_mul(&wj) + jc * jc.transpose() * wm
}

/// `H + δ max(1, max Hᵢᵢ) I`: the Levenberg damping of [`Settings::damping`].
fn damped<T: Real, const N: usize>(h: &SMatrix<T, N, N>, damping: T) -> SMatrix<T, N, N> {
    h + SMatrix::<T, N, N>::identity() * (damping * h.diagonal().max().max(T::one()))
}

/// The damped BFGS approximation of the Lagrangian's Hessian (Nocedal &
/// Wright, Procedure 18.2), started from the Gauss–Newton matrix of the
/// first iteration: it adds the curvature of the constraints (the foot
/// closure, `M̃`), which the Gauss–Newton model lacks.
#[derive(Clone, Copy, Debug)]
struct Curvature<T, const N: usize, const M: usize> {
    b: SMatrix<T, N, N>,
    step: SVector<T, N>,
    grad: SVector<T, N>,
    rows: SMatrix<T, M, N>,
    lambda: SVector<T, M>,
}

impl<T: Real, const N: usize, const M: usize> Curvature<T, N, M> {
    fn new() -> Self {
        Self {
            b: SMatrix::identity(),
            step: SVector::zeros(),
            grad: SVector::zeros(),
            rows: SMatrix::zeros(),
            lambda: SVector::zeros(),
        }
    }

    /// Keeps the accepted step and the derivatives it started from.
    fn remember(
        &mut self,
        step: SVector<T, N>,
        grad: SVector<T, N>,
        rows: SMatrix<T, M, N>,
        lambda: SVector<T, M>,
    ) {
        self.step = step;
        self.grad = grad;
        self.rows = rows;
        self.lambda = lambda;
    }

    /// `y = ∇L(x⁺, λ) − ∇L(x, λ)` with `∇L = ∇f + Aᵀλ`; Powell's damping
    /// keeps `B` positive definite.
    fn update(&mut self, grad: &SVector<T, N>, rows: &SMatrix<T, M, N>) {
        let s = self.step;
        let y = (grad - self.grad) + (rows - self.rows).transpose() * self.lambda;
        let bs = self.b * s;
        let sbs = s.dot(&bs);
        let sy = s.dot(&y);
        if !(sbs > T::zero()) {
            return;
        }
        let theta = if sy >= sbs * real(0.2) {
            T::one()
        } else {
            sbs * real(0.8) / (sbs - sy)
        };
        let r = y * theta + bs * (T::one() - theta);
        let sr = s.dot(&r);
        if !(sr > T::zero()) {
            return;
        }
        let next = self.b - bs * bs.transpose() / sbs + r * r.transpose() / sr;
        if next.iter().all(|v| v.is_finite()) {
            self.b = next;
        }
    }
}

/// Whether `x` beats `best`: feasible before infeasible, then the lower
/// objective (feasible) or the lower violation (infeasible).
fn better<T: Real, const N: usize, const M: usize>(
    ev: &Evaluator<'_, '_, T, N, M>,
    x: &Point<T, N, M>,
    best: Option<&Point<T, N, M>>,
    tol: T,
) -> bool {
    let Some(b) = best else { return true };
    let (vx, vb) = (ev.rows.violation(&x.rows).1, ev.rows.violation(&b.rows).1);
    match (vx <= tol, vb <= tol) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => ev.objective(x) < ev.objective(b),
        (false, false) => vx < vb,
    }
}

/// The posture optimiser and its warm-start state. `N` joints, `M` QP rows:
/// 6 for the foot closure in double support, one per edge of the support
/// polygon (4 for one foot, up to 8 for two), 3 for the part box, 1 for the
/// capacity constraint, 1 for the hand orientation.
#[derive(Clone, Debug)]
pub struct Optimizer<T, const N: usize, const M: usize> {
    settings: Settings<T>,
    qp: QpSolver<T, N, M>,
    previous: Option<SVector<T, N>>,
    kinds: [Kind; M],
    slack: SVector<T, M>,
    len: usize,
    bounds: [(T, T); N],
    q: SVector<T, N>,
}

impl<T: Real, const N: usize, const M: usize> Optimizer<T, N, M> {
    /// An optimiser with validated `settings`.
    pub fn new(settings: Settings<T>) -> Result<Self, Error> {
        settings.validate()?;
        let qp = QpSolver::new(
            &SMatrix::identity(),
            &SVector::zeros(),
            &SVector::repeat(-T::one()),
            &SVector::repeat(T::one()),
            &SMatrix::zeros(),
            &SVector::repeat(-inf::<T>()),
            &SVector::repeat(inf::<T>()),
            settings.qp,
        )
        .map_err(|_| Error::OutOfRange(Input::Optimiser("qp")))?;
        Ok(Self {
            settings,
            qp,
            previous: None,
            kinds: [Kind::Capacity; M],
            slack: SVector::zeros(),
            len: 0,
            bounds: [(T::zero(), T::zero()); N],
            q: SVector::zeros(),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &Settings<T> {
        &self.settings
    }

    /// Optimises the posture of `problem`'s worker, who stands as in
    /// `start` (the current posture, e.g. from the suit): the weights, the
    /// feet and the support polygon come from it. Joint angles outside the
    /// bounds are clamped to them first. The budget is
    /// [`Settings::max_iterations`] per start (the start or the previous
    /// solution, then each of [`Problem::seeds`] on a cold start).
    pub fn solve(
        &mut self,
        problem: &Problem<'_, T, N>,
        start: &Posture<T, N>,
        mode: Start,
    ) -> Result<Solution<T, N>, Error> {
        let budget = self.settings.max_iterations * (1 + problem.seeds.len());
        self.solve_within(problem, start, mode, budget)
    }

    /// [`Optimizer::solve`] within at most `budget` SQP iterations in all
    /// (anytime mode): when it runs out, the best feasible posture found so
    /// far is returned with [`Status::BudgetExhausted`].
    pub fn solve_within(
        &mut self,
        problem: &Problem<'_, T, N>,
        start: &Posture<T, N>,
        mode: Start,
        budget: usize,
    ) -> Result<Solution<T, N>, Error> {
        start.validate()?;
        let mut ev = Evaluator::<T, N, M>::new(problem, start)?;
        let current = ev.eval(&start.q)?;
        ev.weights = problem.limits.weights(&current.torques);
        let before = ev.assess(&current);
        let clamp = |q: &SVector<T, N>| {
            SVector::from_fn(|i, _| q[i].clamp(problem.lower[i], problem.upper[i]))
        };
        let (first, seeds) = match (mode, self.previous) {
            (Start::Warm, Some(q)) => (clamp(&q), &[][..]),
            _ => (clamp(&start.q), problem.seeds),
        };
        if mode == Start::Cold {
            self.qp.reset();
        }
        let mut best: Option<(Status, Point<T, N, M>)> = None;
        let mut info = Info {
            iterations: 0,
            evaluations: 0,
            qp_iterations: 0,
            feasible: false,
            violation: T::zero(),
        };
        for (k, q0) in core::iter::once(first)
            .chain(seeds.iter().map(clamp))
            .enumerate()
        {
            let cap = self.settings.max_iterations.min(budget - info.iterations);
            if cap == 0 {
                break;
            }
            if k > 0 {
                self.qp.reset();
            }
            let x0 = ev.eval(&q0)?;
            let (status, x, run) = self.iterate(&mut ev, x0, cap)?;
            info.iterations += run.iterations;
            info.qp_iterations += run.qp_iterations;
            if better(
                &ev,
                &x,
                best.as_ref().map(|b| &b.1),
                self.settings.feasibility_tolerance,
            ) {
                best = Some((status, x));
                info.feasible = run.feasible;
                info.violation = run.violation;
            }
        }
        let Some((mut status, x)) = best else {
            return Err(Error::OutOfRange(Input::Optimiser("budget")));
        };
        if status == Status::Converged && info.iterations >= budget && !seeds.is_empty() {
            status = Status::BudgetExhausted;
        }
        info.evaluations = ev.evaluations;
        self.previous = Some(x.q);
        self.record(&ev, &x);
        let mut kin = Kinematics::new(problem.model);
        kin.update(&Posture {
            q: x.q,
            ..Posture::zero()
        })?;
        kin.anchor(ev.anchor.0, &ev.anchor.1, &ev.anchor.2)?;
        let base = Kinematics::compute(problem.model, start)?;
        let part_in_base = base
            .base_rotation()
            .tr_mul(&(x.part - base.base_position()));
        Ok(Solution {
            status,
            posture: kin.posture(),
            before,
            after: ev.assess(&x),
            part_in_base,
            weights: ev.weights,
            info,
        })
    }

    /// The SQP iterations from `x`.
    fn iterate(
        &mut self,
        ev: &mut Evaluator<'_, '_, T, N, M>,
        mut x: Point<T, N, M>,
        cap: usize,
    ) -> Result<(Status, Point<T, N, M>, Info<T>), Error> {
        let s = self.settings;
        let p = ev.problem;
        let mut rho = T::one();
        let mut radius = s.trust_radius;
        let mut memory: Option<Curvature<T, N, M>> = None;
        let mut qp_iterations = 0;
        let mut best: Option<(T, Point<T, N, M>)> = None;
        let mut status = Status::BudgetExhausted;
        let mut iterations = 0;
        while iterations < cap {
            iterations += 1;
            let (viol, max_viol) = ev.rows.violation(&x.rows);
            let f = ev.objective(&x);
            let feasible = max_viol <= s.feasibility_tolerance;
            if feasible && best.is_none_or(|(b, _)| f < b) {
                best = Some((f, x));
            }
            let (jt, jr, jc) = ev.differences(&x, s.difference_step)?;
            let wm = ev.capacity_weight();
            let mut grad = jt.tr_mul(&ev.weights.component_mul(&x.torques));
            if wm > T::zero() {
                grad -= jc * (wm * (T::one() - x.capacity));
            }
            let step_lower = SVector::from_fn(|i, _| (p.lower[i] - x.q[i]).max(-radius));
            let step_upper = SVector::from_fn(|i, _| (p.upper[i] - x.q[i]).min(radius));
            let row_lower = ev.rows.lower - x.rows;
            let row_upper = ev.rows.upper - x.rows;
            let h = match &mut memory {
                Some(m) => {
                    m.update(&grad, &jr);
                    damped(&m.b, s.damping)
                }
                None => damped(&gauss_newton(&jt, &ev.weights, &jc, wm), s.damping),
            };
            let solved = self.subproblem(
                &h,
                &grad,
                &step_lower,
                &step_upper,
                &jr,
                &row_lower,
                &row_upper,
            );
            qp_iterations += self.qp.info().iterations;
            // At an infeasible iterate the subproblem may be infeasible, and
            // in f32 the dual active-set QP does not always detect it: it
            // cycles to its cap, or its proximal iterations stall far outside
            // the trust box (which it reports as `NumericalError`). There a
            // step is used only if the QP met its constraints to the
            // optimiser's feasibility tolerance; otherwise the iterate is
            // restored first.
            let met = feasible || self.qp.info().primal_residual <= s.feasibility_tolerance;
            let d = match solved {
                qp::Status::Solved if met => *self.qp.solution(),
                _ if solved == qp::Status::Infeasible || !feasible => {
                    match self.restore(ev, &x, &jr, &step_lower, &step_upper)? {
                        Some(y) => {
                            x = y;
                            continue;
                        }
                        None => {
                            status = Status::Infeasible;
                            break;
                        }
                    }
                }
                _ => {
                    status = Status::NumericalError;
                    break;
                }
            };
            let decrease = -grad.dot(&d);
            let flat = decrease.abs() <= s.optimality_tolerance * (T::one() + f.abs());
            if feasible && (d.amax() <= s.step_tolerance || flat) {
                status = Status::Converged;
                break;
            }
            let mut lambda = SVector::<T, M>::zeros();
            for (c, l) in self.qp.multipliers() {
                if let Constraint::Row(r) = c {
                    lambda[r] = l;
                    rho = rho.max((l.abs() * real(1.1)).min(s.max_penalty));
                }
            }
            let merit = f + rho * viol;
            let slope = grad.dot(&d) - rho * viol;
            match self.line_search(ev, &x, &d, &jr, merit, slope, rho)? {
                Some((y, alpha)) => {
                    let m = memory.get_or_insert(Curvature {
                        b: h,
                        ..Curvature::new()
                    });
                    m.remember(y.q - x.q, grad, jr, lambda);
                    radius = next_radius(radius, d.amax(), alpha, &s);
                    x = y;
                }
                None => {
                    status = Status::Stalled;
                    break;
                }
            }
        }
        let (_, max_viol) = ev.rows.violation(&x.rows);
        let feasible_now = max_viol <= s.feasibility_tolerance;
        if status == Status::BudgetExhausted || status == Status::Stalled {
            if feasible_now && best.is_none_or(|(b, _)| ev.objective(&x) < b) {
                best = Some((ev.objective(&x), x));
            }
            if let Some((_, b)) = best {
                x = b;
            }
        }
        let (_, violation) = ev.rows.violation(&x.rows);
        let info = Info {
            iterations,
            evaluations: ev.evaluations,
            qp_iterations,
            feasible: violation <= s.feasibility_tolerance,
            violation,
        };
        if status == Status::Converged && !info.feasible {
            status = Status::Stalled;
        }
        Ok((status, x, info))
    }

    #[allow(clippy::too_many_arguments)]
    fn subproblem(
        &mut self,
        h: &SMatrix<T, N, N>,
        f: &SVector<T, N>,
        lower: &SVector<T, N>,
        upper: &SVector<T, N>,
        a: &SMatrix<T, M, N>,
        row_lower: &SVector<T, M>,
        row_upper: &SVector<T, M>,
    ) -> qp::Status {
        let set = self
            .qp
            .update_matrices(h, a)
            .and_then(|_| self.qp.update_linear(f, lower, upper, row_lower, row_upper));
        match set {
            Ok(()) => self.qp.solve(),
            Err(_) => qp::Status::NumericalError,
        }
    }

    /// Armijo backtracking on the ℓ1 merit function. When the full step is
    /// rejected, second-order corrections are tried first (Nocedal & Wright
    /// §18.3): the QP again with its rows shifted by the linearisation error
    /// at `x + d`, against the Maratos effect near curved active constraints
    /// (the foot closure), repeated from each corrected step up to
    /// [`CORRECTIONS`] times.
    #[allow(clippy::too_many_arguments)]
    fn line_search(
        &mut self,
        ev: &mut Evaluator<'_, '_, T, N, M>,
        x: &Point<T, N, M>,
        d: &SVector<T, N>,
        jr: &SMatrix<T, M, N>,
        merit: T,
        slope: T,
        rho: T,
    ) -> Result<Option<(Point<T, N, M>, T)>, Error> {
        let c1: T = real(1e-4);
        let accepts = |ev: &Evaluator<'_, '_, T, N, M>, y: &Point<T, N, M>, alpha: T| {
            let (viol, _) = ev.rows.violation(&y.rows);
            ev.objective(y) + rho * viol <= merit + c1 * alpha * slope.min(T::zero())
        };
        let full = ev.eval_step(&x.q, d)?;
        if accepts(ev, &full, T::one()) {
            return Ok(Some((full, T::one())));
        }
        let (mut y, mut step) = (full, *d);
        for _ in 0..CORRECTIONS {
            let Some(d2) = self.correction(ev, &y, &step, jr) else {
                break;
            };
            y = ev.eval_step(&x.q, &d2)?;
            step = d2;
            if accepts(ev, &y, T::one()) {
                return Ok(Some((y, T::one())));
            }
        }
        let mut alpha = T::one();
        for _ in 0..self.settings.max_backtracks {
            alpha *= real(0.5);
            let y = ev.eval_step(&x.q, &(d * alpha))?;
            if accepts(ev, &y, alpha) {
                return Ok(Some((y, alpha)));
            }
        }
        Ok(None)
    }

    /// The second-order correction step: the last QP with row bounds
    /// `b − c(x + d) + G d`.
    fn correction(
        &mut self,
        ev: &Evaluator<'_, '_, T, N, M>,
        y: &Point<T, N, M>,
        d: &SVector<T, N>,
        jr: &SMatrix<T, M, N>,
    ) -> Option<SVector<T, N>> {
        let shift = jr * d - y.rows;
        let (_, f, lower, upper, ..) = self.qp.problem();
        let (f, lower, upper) = (*f, *lower, *upper);
        let row_lower = ev.rows.lower + shift;
        let row_upper = ev.rows.upper + shift;
        self.qp
            .update_linear(&f, &lower, &upper, &row_lower, &row_upper)
            .ok()?;
        (self.qp.solve() == qp::Status::Solved).then(|| *self.qp.solution())
    }

    /// A Gauss–Newton step on the squared violation, bounds only. `None` if
    /// it does not reduce the violation by at least 1 %.
    fn restore(
        &mut self,
        ev: &mut Evaluator<'_, '_, T, N, M>,
        x: &Point<T, N, M>,
        jr: &SMatrix<T, M, N>,
        lower: &SVector<T, N>,
        upper: &SVector<T, N>,
    ) -> Result<Option<Point<T, N, M>>, Error> {
        let rows = &ev.rows;
        let mut g = SMatrix::<T, M, N>::zeros();
        let mut r = SVector::<T, M>::zeros();
        for i in 0..rows.len {
            let below = rows.lower[i] - x.rows[i];
            let above = x.rows[i] - rows.upper[i];
            if below > T::zero() || above > T::zero() {
                g.set_row(i, &jr.row(i));
                r[i] = if below > T::zero() { -below } else { above };
            }
        }
        let (before, _) = rows.violation(&x.rows);
        let mut h = g.transpose() * g;
        let damp = self.settings.damping * h.diagonal().max().max(T::one());
        h += SMatrix::<T, N, N>::identity() * damp;
        let f = g.transpose() * r;
        let free = SVector::repeat(inf::<T>());
        self.qp.reset();
        let status = self.subproblem(&h, &f, lower, upper, &SMatrix::zeros(), &(-free), &free);
        self.qp.reset();
        if status != qp::Status::Solved {
            return Ok(None);
        }
        let d = *self.qp.solution();
        let mut alpha = T::one();
        for _ in 0..=self.settings.max_backtracks {
            let y = ev.eval_step(&x.q, &(d * alpha))?;
            let (after, _) = ev.rows.violation(&y.rows);
            if after < before * real(0.99) {
                return Ok(Some(y));
            }
            alpha *= real(0.5);
        }
        Ok(None)
    }

    /// Keeps the final rows for [`Optimizer::active`] and [`Optimizer::violated`].
    fn record(&mut self, ev: &Evaluator<'_, '_, T, N, M>, x: &Point<T, N, M>) {
        let rows = &ev.rows;
        self.len = rows.len;
        self.kinds = rows.kind;
        for i in 0..rows.len {
            self.slack[i] = (x.rows[i] - rows.lower[i]).min(rows.upper[i] - x.rows[i]);
        }
        self.q = x.q;
        for i in 0..N {
            self.bounds[i] = (ev.problem.lower[i], ev.problem.upper[i]);
        }
    }

    /// Each constraint of the last solve with its slack at the returned
    /// posture (negative when violated): rows first, then joint bounds.
    pub fn slacks(&self) -> impl Iterator<Item = (Kind, T)> + '_ {
        let rows = (0..self.len).map(|i| (self.kinds[i], self.slack[i]));
        let joints = (0..N).map(|i| {
            let (l, u) = self.bounds[i];
            (Kind::JointLimit(i), (self.q[i] - l).min(u - self.q[i]))
        });
        rows.chain(joints)
    }

    /// The constraints active at the returned posture (slack within the
    /// feasibility tolerance).
    pub fn active(&self) -> impl Iterator<Item = Kind> + '_ {
        let tol = self.settings.feasibility_tolerance * real(10.0);
        self.slacks()
            .filter(move |(k, s)| s.abs() <= tol && !matches!(k, Kind::FootClosure(_)))
            .map(|(k, _)| k)
    }

    /// The constraints the returned posture violates (after
    /// [`Status::Infeasible`]: those that block).
    pub fn violated(&self) -> impl Iterator<Item = Kind> + '_ {
        let tol = self.settings.feasibility_tolerance;
        self.slacks()
            .filter(move |(_, s)| *s < -tol)
            .map(|(k, _)| k)
    }
}
