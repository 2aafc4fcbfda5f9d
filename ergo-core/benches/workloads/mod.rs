//! The workloads measured by the criterion benches (time) and `icount.rs`
//! (instruction counts), shared so both measure the same thing.

#![allow(dead_code, unreachable_pub)]

pub mod capacity;
pub mod control;
pub mod posture;
pub mod qp;

use ergo_core::Real;
use ergo_core::body::Side;
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture, Wrench};
use ergo_core::body::model::BodyModel;
use ergo_core::math::RankSettings;
use ergo_core::observe::cop::Stance;
use ergo_core::observe::identification::{Selection, SescIdentification};
use ergo_core::observe::kalman::{ComFilter, KalmanSettings};
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::{Overloading, overloading_torques};
use ergo_core::observe::sesc::Sesc;
use ergo_core::real;
use std::hint::black_box;

use nalgebra::{SVector, UnitQuaternion, Vector2, Vector3};

/// The planar model is identified along x and z.
pub const SAGITTAL_AXES: [bool; 3] = [true, false, true];

/// A deterministic, generic posture (seed selects it).
pub fn posture<T: Real, const N: usize>(seed: usize) -> Posture<T, N> {
    let s = seed as f64;
    Posture {
        position: Vector3::new(real(0.1), real(-0.05), real(0.95)),
        orientation: UnitQuaternion::from_euler_angles(
            real(0.05 * (1.0 + s).sin()),
            real(0.3 * (0.7 * s).sin()),
            real(0.2 + 0.9 * s),
        ),
        q: SVector::from_fn(|i, _| real(0.9 * ((i as f64 + 1.0) * (0.37 + 0.61 * s)).sin())),
    }
}

/// The hand force of the bundle: 20 N down and forward.
fn hand_force<T: Real>() -> Wrench<T> {
    Wrench::force(Vector3::new(real(10.0), real(0.0), real(-20.0)))
}

/// Pinocchio's bundle: FK with all frames, the right hand's Jacobian, CoM,
/// CoM Jacobian, gravity, and static torques under a right-hand force. Each
/// result is handed to `black_box` where it is made, as a caller would use
/// it in place; the hand Jacobian goes into the caller's `jac`.
pub fn bundle<T: Real, const N: usize>(
    kin: &mut Kinematics<'_, T, N>,
    p: &Posture<T, N>,
    jac: &mut Jacobian<T, N>,
) {
    kin.update(p).expect("posture");
    let model = kin.model();
    // Every contact frame once, like Pinocchio's updateFramePlacements.
    let grip = kin.hand(Side::Right).expect("hand");
    black_box(grip);
    if let Ok(left) = kin.hand(Side::Left) {
        black_box(left);
    }
    for side in Side::BOTH {
        if let Ok(feet) = kin.heel_toe(side) {
            black_box(feet);
        }
    }
    let link = model.hand(Side::Right).expect("hand").link;
    kin.jacobian(link, &grip, jac).expect("hand");
    black_box(&*jac);
    black_box(kin.com());
    black_box(kin.com_jacobian());
    let env = Environment::default();
    let mut tau = kin.gravity(&env);
    black_box(&tau);
    kin.add_wrench(&mut tau, link, &grip, &hand_force(), -T::one())
        .expect("link");
    black_box(tau);
}

/// FK and the Jacobians of every contact frame (hands, heels, toes).
pub fn fk_all_jacobians<T: Real, const N: usize>(
    kin: &mut Kinematics<'_, T, N>,
    p: &Posture<T, N>,
    jac: &mut Jacobian<T, N>,
) -> T {
    kin.update(p).expect("posture");
    let model = kin.model();
    let mut acc = T::zero();
    for side in Side::BOTH {
        if kin.hand_jacobian(side, jac).is_ok() {
            acc += jac.joints[(0, 0)];
        }
        if let (Ok(foot), Ok((heel, toe))) = (model.foot(side), kin.heel_toe(side)) {
            for at in [heel, toe] {
                kin.jacobian(foot.link, &at, jac).expect("link");
                acc += jac.joints[(2, 0)];
            }
        }
    }
    acc
}

/// FK, the CoM and the CoM Jacobian.
pub fn com_with_jacobian<T: Real, const N: usize>(
    kin: &mut Kinematics<'_, T, N>,
    p: &Posture<T, N>,
) -> (Vector3<T>, T) {
    kin.update(p).expect("posture");
    let j = kin.com_jacobian();
    (kin.com(), j.joints[(0, 0)])
}

/// Overloading torques of the polishing tool (3.4 kg, right hand).
pub struct Overload<T, const N: usize> {
    sesc: Sesc<T, N>,
    loads: HandLoads<T>,
    stance: Stance,
}

impl<T: Real, const N: usize> Overload<T, N> {
    pub fn new(kin: &Kinematics<'_, T, N>, stance: Stance) -> Self {
        let tool =
            Tool::new(real(3.4), Vector3::new(real(0.02), real(0.0), real(-0.05))).expect("tool");
        Self {
            sesc: Sesc::from_model(kin.model()),
            loads: HandLoads::tool(kin, Side::Right, &tool, &Environment::default())
                .expect("loads"),
            stance,
        }
    }

    pub fn run(&self, kin: &Kinematics<'_, T, N>) -> Overloading<T, N> {
        let env = Environment::default();
        overloading_torques(
            kin,
            &self.sesc,
            &self.loads,
            self.stance,
            &Vector3::zeros(),
            &env,
        )
        .expect("overloading")
    }
}

/// A started Kalman filter at 120 Hz.
pub fn kalman<T: Real>() -> ComFilter<T> {
    let mut f = ComFilter::new(KalmanSettings::new(real(120.0))).expect("filter");
    f.step(&Vector3::new(real(0.0), real(0.0), real(1.0)))
        .expect("sample");
    f
}

/// SESC identification from 21 calibration poses: their kinematics are
/// precomputed (the suit streams them); the measured work is building each
/// pose's regressor rows, streaming them into the QR, and solving.
pub struct Identify<'m, T, const N: usize, const P: usize> {
    pub rows: Vec<(Kinematics<'m, T, N>, Vector2<T>)>,
    id: SescIdentification<T, N, P>,
}

impl<'m, T: Real, const N: usize, const P: usize> Identify<'m, T, N, P> {
    pub fn new(model: &'m BodyModel<T, N>, axes: [bool; 3]) -> Self {
        let selection = Selection::<P>::structural(model, axes).expect("selection");
        let prior = Sesc::from_model(model);
        let rows = (0..21)
            .map(|k| {
                let kin = Kinematics::compute(model, &posture(k + 1)).expect("posture");
                let cop = kin.com().xy();
                (kin, cop)
            })
            .collect();
        Self {
            rows,
            id: SescIdentification::new(selection, prior).expect("identification"),
        }
    }

    pub fn run(&self, poses: &[(Kinematics<'m, T, N>, Vector2<T>)]) -> T {
        let mut id = self.id;
        for (kin, cop) in poses {
            id.add_pose(kin, cop).expect("pose");
        }
        id.solve(&RankSettings::default())
            .expect("identified")
            .condition
    }
}
