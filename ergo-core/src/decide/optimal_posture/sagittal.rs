//! The sagittal workstation problem of kim2021 §4, built in one place: the
//! five-joint sagittal body of a worker who holds a tool in one hand and
//! works on a part the robot holds.
//!
//! ```
//! use ergo_core::body::Side;
//! use ergo_core::body::anthropometry::{Anthropometry, Sex};
//! use ergo_core::body::kinematics::Posture;
//! use ergo_core::decide::optimal_posture::{Optimizer, Settings, Start, Status};
//! use ergo_core::decide::optimal_posture::sagittal::SagittalWorkstation;
//!
//! let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80)?;
//! let w = SagittalWorkstation::new(&a, Side::Right)?;
//! let p = w.problem(SagittalWorkstation::polishing_tool()?, SagittalWorkstation::part_box());
//! let start = Posture::standing(&w.model, Side::Right, &w.seeds[0])?;
//! let s = Optimizer::<f64, 5, 8>::new(Settings::default())?.solve(&p, &start, Start::Cold)?;
//! assert_eq!(s.status, Status::Converged);
//! assert!(s.after.capacity.is_some_and(|m| m >= 0.8 - 1e-6));
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{SVector, Vector3};

use super::problem::{ArmCapacity, CapacityTerm, PartBox, Problem, TorqueLimits};
use crate::assess::muscle::ArmMuscles;
use crate::assess::workspace::{ArmRange, DEFAULT_GRID, scan};
use crate::body::Side;
use crate::body::anthropometry::Anthropometry;
use crate::body::kinematics::{Kinematics, Posture};
use crate::body::model::BodyModel;
use crate::body::presets::{arm, sagittal};
use crate::error::Error;
use crate::observe::cop::Stance;
use crate::observe::load::Tool;
use crate::observe::sesc::Sesc;
use crate::{Real, real};

/// kim2021's joint bounds `q_L` (eq. 10) of hip, knee, ankle, shoulder,
/// elbow (degrees).
const LOWER_DEG: [f64; sagittal::JOINTS] = [-20.0, 0.0, -30.0, 0.0, 10.0];
/// kim2021's joint bounds `q_U` (degrees).
const UPPER_DEG: [f64; sagittal::JOINTS] = [90.0, 120.0, 30.0, 90.0, 120.0];
/// Where the seeds lie along the diagonal of the joint box.
const SEEDS_AT: [f64; 3] = [0.25, 0.5, 0.75];
/// kim2021's capacity threshold `M̃_th` (eq. 19).
const CAPACITY_THRESHOLD: f64 = 0.8;

/// Everything the sagittal workstation problem of one operating side
/// borrows: the body, its SESC parameters, the arm with the MoBL muscles
/// and its `M_max`, kim2021's joint bounds and three seeds. The problem
/// ([`SagittalWorkstation::problem`]) is: the tool in the operating hand,
/// standing on the foot of that side, `Γ_max` of [`TorqueLimits::sagittal`],
/// joint bounds `q_L = (−20°, 0°, −30°, 0°, 10°)` to
/// `q_U = (90°, 120°, 30°, 90°, 120°)` (hip, knee, ankle, shoulder, elbow),
/// the CoP 2 cm inside the foot, the part in the given box (eq. 15) and
/// `M̃ ≥ 0.8` (eq. 19), seeded at 1/4, 1/2 and 3/4 of the joint box's
/// diagonal.
#[derive(Clone, Debug)]
pub struct SagittalWorkstation<T> {
    /// The operating side: the hand holding the tool, the supporting foot.
    pub side: Side,
    /// The sagittal body ([`sagittal::model`]).
    pub model: BodyModel<T, { sagittal::JOINTS }>,
    /// Its SESC parameters (from the model's own segments).
    pub sesc: Sesc<T, { sagittal::JOINTS }>,
    /// The operating arm ([`arm::model`]).
    pub arm: BodyModel<T, { arm::JOINTS }>,
    /// Its muscles ([`ArmMuscles::mobl`]).
    pub muscles: ArmMuscles<T>,
    /// `M_max`: the largest `M` of a [`DEFAULT_GRID`] [`scan`] of the arm
    /// over its sagittal range ([`ArmRange::sagittal`]).
    pub capacity_max: T,
    /// `q_L` (rad).
    pub lower: SVector<T, { sagittal::JOINTS }>,
    /// `q_U` (rad).
    pub upper: SVector<T, { sagittal::JOINTS }>,
    /// The seeds: `q_L + t (q_U − q_L)` for `t` = 1/4, 1/2, 3/4.
    pub seeds: [SVector<T, { sagittal::JOINTS }>; 3],
}

impl<T: Real> SagittalWorkstation<T> {
    /// kim2021's tool: a 3.4 kg polishing machine (kg).
    pub const TOOL_MASS: f64 = 3.4;

    /// The models of a worker of anthropometry `a` working with the hand
    /// on `side`; the arm's workspace scan (the costly part) gives
    /// `M_max`.
    pub fn new(a: &Anthropometry<T>, side: Side) -> Result<Self, Error> {
        let model = sagittal::model(a, side)?;
        let arm = arm::model(a, side)?;
        let muscles = ArmMuscles::mobl()?;
        let mut kin = Kinematics::new(&arm);
        let capacity_max = scan(
            &mut kin,
            &Posture::zero(),
            side,
            [0, 1, 2, 3],
            &muscles,
            &ArmRange::sagittal(),
            &DEFAULT_GRID,
            &mut [],
        )?
        .max;
        let degrees =
            |d: [f64; sagittal::JOINTS]| SVector::from(d.map(|x| real::<T>(x.to_radians())));
        let (lower, upper) = (degrees(LOWER_DEG), degrees(UPPER_DEG));
        Ok(Self {
            side,
            sesc: Sesc::from_model(&model),
            model,
            arm,
            muscles,
            capacity_max,
            lower,
            upper,
            seeds: SEEDS_AT.map(|t| lower + (upper - lower) * real::<T>(t)),
        })
    }

    /// The [`TOOL_MASS`](Self::TOOL_MASS) tool held at its centre of mass.
    pub fn polishing_tool() -> Result<Tool<T>, Error> {
        Tool::new(real(Self::TOOL_MASS), Vector3::zeros())
    }

    /// The examples' part box (world, m): x 0.25 to 0.70 in front of the
    /// feet, z 0.80 to 1.50 above the ground, y free (±1).
    pub fn part_box() -> PartBox<T> {
        PartBox {
            lower: Vector3::new(real(0.25), real(-1.0), real(0.8)),
            upper: Vector3::new(real(0.7), real(1.0), real(1.5)),
        }
    }

    /// The problem with `tool` in the operating hand and the part in
    /// `part_box`, seeded with [`SagittalWorkstation::seeds`] (set
    /// `seeds = &[]` for one start).
    pub fn problem(
        &self,
        tool: Tool<T>,
        part_box: PartBox<T>,
    ) -> Problem<'_, T, { sagittal::JOINTS }> {
        let mut p = Problem::new(
            &self.model,
            &self.sesc,
            self.side,
            tool,
            Stance::Single(self.side),
            TorqueLimits::sagittal(),
        );
        p.lower = self.lower;
        p.upper = self.upper;
        p.part_box = Some(part_box);
        p.capacity = Some(ArmCapacity {
            model: &self.arm,
            muscles: &self.muscles,
            joints: ArmCapacity::<T>::SAGITTAL,
            max: self.capacity_max,
            term: CapacityTerm::AtLeast(real(CAPACITY_THRESHOLD)),
        });
        p.seeds = &self.seeds;
        p
    }
}
