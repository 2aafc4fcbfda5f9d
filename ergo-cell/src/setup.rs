//! The worker's models for one side: what observe and decide share.

use ergo_core::assess::muscle::ArmMuscles;
use ergo_core::assess::workspace::{ArmRange, DEFAULT_GRID, scan};
use ergo_core::body::Side;
use ergo_core::body::anthropometry::Anthropometry;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::{arm, sagittal};
use ergo_core::decide::optimal_posture::{
    ArmCapacity, CapacityTerm, PartBox, Problem, TorqueLimits,
};
use ergo_core::observe::cop::Stance;
use ergo_core::observe::load::Tool;
use ergo_core::observe::sesc::Sesc;
use ergo_core::{Error, Real, real};
use nalgebra::SVector;

use crate::io::BODY_JOINTS as J;

/// The sagittal model of one side, its SESC, its arm and muscles, and the
/// posture problem built on them.
#[derive(Clone, Debug)]
pub(crate) struct SideSetup<T: Real> {
    side: Side,
    pub(crate) model: BodyModel<T, J>,
    pub(crate) sesc: Sesc<T, J>,
    arm: BodyModel<T, 4>,
    muscles: ArmMuscles<T>,
    capacity_max: T,
    threshold: T,
    tool: Tool<T>,
    part_box: PartBox<T>,
    lower: SVector<T, J>,
    upper: SVector<T, J>,
    seeds: [SVector<T, J>; 3],
    shoulder_y: T,
}

fn degrees<T: Real>(d: [f64; J]) -> SVector<T, J> {
    SVector::from(d.map(|x| real(x.to_radians())))
}

impl<T: Real> SideSetup<T> {
    pub(crate) fn new(
        a: &Anthropometry<T>,
        side: Side,
        tool: Tool<T>,
        part_box: PartBox<T>,
        threshold: T,
    ) -> Result<Self, Error> {
        let model = sagittal::model(a, side)?;
        let arm = arm::model(a, side)?;
        let muscles = ArmMuscles::mobl()?;
        let mut kin = Kinematics::new(&arm);
        let range = ArmRange::sagittal();
        let joints = [0, 1, 2, 3];
        let scanned = scan(&mut kin, &Posture::zero(), side, joints, &muscles, &range, &DEFAULT_GRID, &mut [])?;
        let lower = degrees([-20.0, 0.0, -30.0, 0.0, 10.0]);
        let upper = degrees([90.0, 120.0, 30.0, 90.0, 120.0]);
        Ok(Self {
            side,
            sesc: Sesc::from_model(&model),
            model,
            arm,
            muscles,
            capacity_max: scanned.max,
            threshold,
            tool,
            part_box,
            seeds: [0.25, 0.5, 0.75].map(|t| lower + (upper - lower) * real::<T>(t)),
            lower,
            upper,
            shoulder_y: side.sign::<T>() * a.shoulder_half_spacing,
        })
    }

    /// The shoulder's lateral offset from the pelvis (m, world y when facing +x).
    pub(crate) fn shoulder_y(&self) -> T {
        self.shoulder_y
    }

    /// The posture problem of kim2021 §3.1 for this side.
    pub(crate) fn problem(&self) -> Problem<'_, T, J> {
        let side = self.side;
        let mut p = Problem::new(
            &self.model,
            &self.sesc,
            side,
            self.tool,
            Stance::Single(side),
            TorqueLimits::sagittal(),
        );
        p.lower = self.lower;
        p.upper = self.upper;
        p.part_box = Some(self.part_box);
        p.capacity = Some(ArmCapacity {
            model: &self.arm,
            muscles: &self.muscles,
            joints: ArmCapacity::<T>::SAGITTAL,
            max: self.capacity_max,
            term: CapacityTerm::AtLeast(self.threshold),
        });
        p.seeds = &self.seeds;
        p
    }
}
