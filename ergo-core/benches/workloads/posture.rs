//! Workloads of the posture optimiser: the sagittal problem of
//! `tests/data/posture/` (3.4 kg tool, M̃ ≥ 80 %, part box, CoP margin) and
//! the whole-body problem of the tests (both feet planted), cold and warm.

use ergo_core::Real;
use ergo_core::anthropometry::{Anthropometry, Sex};
use ergo_core::cop::Stance;
use ergo_core::kinematics::{Kinematics, Posture};
use ergo_core::load::Tool;
use ergo_core::model::{BodyModel, Side};
use ergo_core::muscle::ArmMuscles;
use ergo_core::optimal_posture::{
    ArmCapacity, CapacityTerm, Optimizer, PartBox, Problem, Settings, Solution, Start, TorqueLimits,
};
use ergo_core::presets::{arm, sagittal, whole_body};
use ergo_core::real;
use ergo_core::sesc::Sesc;
use ergo_core::workspace::{ArmRange, DEFAULT_GRID, scan};
use nalgebra::{SVector, Vector3};

/// QP rows of the sagittal problem: 4 support edges, 3 box rows, capacity.
pub const SAGITTAL_ROWS: usize = 8;
/// QP rows of the whole-body problem: 6 closure rows, up to 8 support edges,
/// the capacity (no box).
pub const WHOLE_BODY_ROWS: usize = 20;

/// Everything a posture problem borrows.
pub struct Setup<T: Real, const N: usize> {
    model: BodyModel<T, N>,
    sesc: Sesc<T, N>,
    arm: BodyModel<T, 4>,
    muscles: ArmMuscles<T>,
    max: T,
    lower: SVector<T, N>,
    upper: SVector<T, N>,
    part_box: Option<PartBox<T>>,
    joints: [Option<usize>; 4],
    stance: Stance,
    limits: TorqueLimits<T, N>,
    seeds: Vec<SVector<T, N>>,
    /// The start posture (standing on the right foot's neutral placement).
    pub start: Posture<T, N>,
    /// A start a little further on, for warm re-optimisation.
    pub moved: Posture<T, N>,
}

fn anthropometry<T: Real>() -> Anthropometry<T> {
    Anthropometry::de_leva(Sex::Male, real(75.0), real(1.80)).expect("anthropometry")
}

fn capacity_max<T: Real>(arm: &BodyModel<T, 4>, muscles: &ArmMuscles<T>, planar: bool) -> T {
    let mut range = ArmRange::sampled();
    if planar {
        range.upper[1] = T::zero();
        range.lower[2] = T::zero();
        range.upper[2] = T::zero();
    }
    let mut kin = Kinematics::new(arm);
    scan(
        &mut kin,
        &Posture::zero(),
        Side::Right,
        [0, 1, 2, 3],
        muscles,
        &range,
        &DEFAULT_GRID,
        &mut [],
    )
    .expect("scan")
    .max
}

fn degrees<T: Real, const N: usize>(d: [f64; N]) -> SVector<T, N> {
    SVector::from(d.map(|x| real::<T>(x.to_radians())))
}

impl<T: Real> Setup<T, { sagittal::JOINTS }> {
    /// The sagittal problem of the reference data, from a stooped start with
    /// the forearm horizontal; seeds along the joint box's diagonal.
    pub fn sagittal() -> Self {
        let a = anthropometry::<T>();
        let model = sagittal::model(&a, Side::Right).expect("model");
        let arm = arm::model(&a, Side::Right).expect("arm");
        let muscles = ArmMuscles::mobl().expect("muscles");
        let max = capacity_max(&arm, &muscles, true);
        let lower = degrees([-20.0, 0.0, -30.0, 0.0, 10.0]);
        let upper = degrees([90.0, 120.0, 30.0, 90.0, 120.0]);
        let seeds = [0.25, 0.5, 0.75]
            .map(|t| lower + (upper - lower) * real::<T>(t))
            .to_vec();
        let q = degrees([10.0, 20.0, 10.0, 45.0, 90.0]);
        let start = Posture::standing(&model, Side::Right, &q).expect("start");
        let moved = Posture::standing(
            &model,
            Side::Right,
            &(q + degrees([0.5, 0.5, 0.0, 0.5, -0.5])),
        )
        .expect("moved");
        Self {
            sesc: Sesc::from_model(&model),
            model,
            arm,
            muscles,
            max,
            lower,
            upper,
            part_box: Some(PartBox {
                lower: Vector3::new(real(0.25), real(-1.0), real(0.8)),
                upper: Vector3::new(real(0.7), real(1.0), real(1.5)),
            }),
            joints: ArmCapacity::<T>::SAGITTAL,
            stance: Stance::Single(Side::Right),
            limits: TorqueLimits::sagittal(),
            seeds,
            start,
            moved,
        }
    }
}

impl<T: Real> Setup<T, { whole_body::JOINTS }> {
    /// The whole-body problem of the tests: both feet planted, the right arm
    /// raised forward, the trunk bent a little.
    pub fn whole_body() -> Self {
        let a = anthropometry::<T>();
        let model = whole_body::model(&a).expect("model");
        let arm = arm::model(&a, Side::Right).expect("arm");
        let muscles = ArmMuscles::mobl().expect("muscles");
        let max = capacity_max(&arm, &muscles, false);
        let mut lower = SVector::<T, { whole_body::JOINTS }>::repeat(real(-0.5));
        let mut upper = SVector::<T, { whole_body::JOINTS }>::repeat(real(0.5));
        for leg in [whole_body::RIGHT_LEG, whole_body::LEFT_LEG] {
            lower[leg + 3] = T::zero();
            upper[leg + 3] = real(2.0);
            upper[leg] = real(1.5);
        }
        for (i, (l, u)) in [(0.0, 1.57), (0.0, 1.57), (-0.78, 0.78), (0.17, 2.09)]
            .into_iter()
            .enumerate()
        {
            lower[whole_body::RIGHT_ARM + i] = real(l);
            upper[whole_body::RIGHT_ARM + i] = real(u);
        }
        let mut q = SVector::<T, { whole_body::JOINTS }>::zeros();
        q[whole_body::RIGHT_ARM] = real(1.2);
        q[whole_body::RIGHT_ARM + 1] = real(0.3);
        q[whole_body::RIGHT_ARM + 3] = real(0.5);
        q[whole_body::LUMBAR] = real(0.3);
        let start = Posture::standing(&model, Side::Right, &q).expect("start");
        let mut q2 = q;
        q2[whole_body::RIGHT_ARM + 3] += real(0.01);
        q2[whole_body::LUMBAR] += real(0.01);
        let moved = Posture::standing(&model, Side::Right, &q2).expect("moved");
        Self {
            sesc: Sesc::from_model(&model),
            model,
            arm,
            muscles,
            max,
            lower,
            upper,
            part_box: None,
            joints: ArmCapacity::<T>::whole_body(Side::Right),
            stance: Stance::Double,
            limits: TorqueLimits::whole_body(),
            seeds: Vec::new(),
            start,
            moved,
        }
    }
}

impl<T: Real, const N: usize> Setup<T, N> {
    /// The problem; `seeded` adds the seeds.
    pub fn problem(&self, seeded: bool) -> Problem<'_, T, N> {
        let tool = Tool::new(real(3.4), Vector3::zeros()).expect("tool");
        let mut p = Problem::new(
            &self.model,
            &self.sesc,
            Side::Right,
            tool,
            self.stance,
            self.limits,
        );
        p.lower = self.lower;
        p.upper = self.upper;
        p.part_box = self.part_box;
        p.capacity = Some(ArmCapacity {
            model: &self.arm,
            muscles: &self.muscles,
            joints: self.joints,
            max: self.max,
            term: CapacityTerm::AtLeast(real(0.8)),
        });
        if seeded {
            p.seeds = &self.seeds;
        }
        p
    }
}

/// A fresh optimiser with default settings.
pub fn optimizer<T: Real, const N: usize, const M: usize>() -> Optimizer<T, N, M> {
    Optimizer::new(Settings::default()).expect("optimiser")
}

/// A cold optimisation.
pub fn cold<T: Real, const N: usize, const M: usize>(
    opt: &mut Optimizer<T, N, M>,
    p: &Problem<'_, T, N>,
    start: &Posture<T, N>,
) -> Solution<T, N> {
    opt.solve(p, start, Start::Cold).expect("solve")
}

/// A warm re-optimisation after the worker moved from `from` to `to`.
pub fn warm<T: Real, const N: usize, const M: usize>(
    opt: &mut Optimizer<T, N, M>,
    p: &Problem<'_, T, N>,
    to: &Posture<T, N>,
) -> Solution<T, N> {
    opt.solve(p, to, Start::Warm).expect("solve")
}
