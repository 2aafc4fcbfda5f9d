//! The kernels on their own, in f32: the five-joint model of the polishing
//! task (kinematics, SESC CoM, CoP, overloading torques, a Kalman step),
//! the arm's capacity (manipulability, the ten-muscle muscular
//! manipulability, a small workspace scan, a fatigue step and an endurance
//! time) and the hand-load QP.

use core::hint::black_box;

use cortex_m_semihosting::hprintln;
use ergo_core::assess::fatigue::{Fatigue, FatigueParams};
use ergo_core::assess::manipulability::Manipulability;
use ergo_core::assess::muscle::{ArmMuscles, muscular_manipulability};
use ergo_core::assess::workspace::{ArmRange, scan};
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture};
use ergo_core::body::presets::{arm, sagittal};
use ergo_core::decide::handload::{Contact, HandLoad4};
use ergo_core::decide::qp::Status;
use ergo_core::observe::cop::{Stance, cop};
use ergo_core::observe::kalman::{ComFilter, KalmanSettings};
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::overloading_torques;
use ergo_core::observe::sesc::Sesc;
use nalgebra::{SVector, Vector3};

/// Forearm horizontal: shoulder 0, elbow 90°; 3.4 kg tool in the right hand.
fn shoulder_overloading() -> Result<f32, ergo_core::Error> {
    let a = Anthropometry::<f32>::de_leva(Sex::Male, 75.0, 1.80)?;
    let model = sagittal::model(&a, Side::Right)?;
    let posture = Posture::new(
        Vector3::new(0.0, 0.0, 0.954),
        SVector::from([0.0, 0.0, 0.0, 0.0, core::f32::consts::FRAC_PI_2]),
    );
    let kin = Kinematics::compute(&model, &posture)?;
    let env = Environment::default();
    let sesc = Sesc::from_model(&model);
    let tool = Tool::new(3.4, Vector3::zeros())?;
    let loads = HandLoads::tool(&kin, Side::Right, &tool, &env)?;
    let zero = Vector3::zeros();
    let ov = overloading_torques(
        &kin,
        &sesc,
        &loads,
        Stance::Single(Side::Right),
        &zero,
        &env,
    )?;
    let mut filter = ComFilter::new(KalmanSettings::new(120.0))?;
    let estimate = filter.step(&sesc.com(&kin))?;
    let _ = cop(&estimate.position, &estimate.acceleration, &env)?;
    Ok(ov.torques[sagittal::SHOULDER])
}

/// The arm's muscular capacity ratio in one posture, the maximum of a coarse
/// workspace scan, and the fatigue after 10 s at 15 N·m with its endurance.
fn arm_capacity() -> Result<(f32, f32, f32, f32), ergo_core::Error> {
    let a = Anthropometry::<f32>::de_leva(Sex::Male, 75.0, 1.80)?;
    let model = arm::model(&a, Side::Right)?;
    let muscles = ArmMuscles::mobl()?;
    let q = SVector::from([0.9, 0.7, 0.2, 1.4]);
    let mut kin = Kinematics::compute(&model, &Posture::new(Vector3::zeros(), q))?;
    let mut j = Jacobian::zeros();
    kin.hand_jacobian(Side::Right, &mut j)?;
    let w = Manipulability::of(&j.joints.fixed_rows::<3>(0).into_owned())?.scalar();
    if !(w > 0.0) {
        return Err(ergo_core::Error::Singular(ergo_core::Input::Jacobian));
    }
    let m = muscular_manipulability(&kin, Side::Right, [0, 1, 2, 3], &muscles)?.ratio();
    let best = scan(
        &mut kin,
        &Posture::zero(),
        Side::Right,
        [0, 1, 2, 3],
        &muscles,
        &ArmRange::sampled(),
        &[3, 3, 3, 4],
        &mut [],
    )?;
    let params = FatigueParams::new(SVector::<f32, 4>::repeat(400.0), SVector::repeat(1.0))?;
    let mut fatigue = Fatigue::rested();
    fatigue.step(&params, &SVector::repeat(15.0), 10.0)?;
    let endurance = params.endurance(0, 15.0, fatigue.u()[0], 0.9)?;
    Ok((m, best.max, fatigue.u()[0], endurance))
}

/// The hand-load QP (vanderspaa2020 eq. 1) of a 10 kg box held by two
/// human and two robot hands, solved by the active-set QP: returns the QP's
/// status and, when solved, the total vertical force, which must equal the
/// weight.
fn hand_load() -> Result<(Status, Option<f32>), ergo_core::decide::handload::HandLoadError> {
    let side = |p: [f32; 3], n: [f32; 3], robot: bool| {
        let (p, n) = (Vector3::from(p), Vector3::from(n));
        if robot {
            Contact::robot(p, n)
        } else {
            Contact::human(p, n)
        }
    };
    let contacts = [
        side([0.0, 0.15, 0.05], [0.0, -1.0, 0.0], false),
        side([0.0, -0.15, 0.05], [0.0, 1.0, 0.0], false),
        side([0.15, 0.0, -0.05], [-1.0, 0.0, 0.0], true),
        side([-0.15, 0.0, -0.05], [1.0, 0.0, 0.0], true),
    ];
    let mut qp = HandLoad4::new(
        &nalgebra::Isometry3::identity(),
        &Vector3::zeros(),
        10.0,
        9.81,
        &contacts,
    )?;
    let solution = qp.solve();
    let lift = solution.forces.map(|f| f.iter().map(|f| f.force.z).sum());
    Ok((solution.status, lift))
}

/// Runs each kernel, prints its result and returns whether every one is
/// right: the shoulder's overloading torque equal to the host's f64 value,
/// the capacity figures in range, the hands lifting the box's weight.
pub(crate) fn run() -> bool {
    let observed = match black_box(shoulder_overloading()) {
        Ok(t) => {
            hprintln!("shoulder overloading torque: {} N·m", t);
            (t - SHOULDER_TORQUE).abs() < 1e-3
        }
        Err(e) => {
            hprintln!("error: {}", e);
            false
        }
    };
    let capacity = match black_box(arm_capacity()) {
        Ok((m, max, u, t)) => {
            hprintln!(
                "capacity ratio {} (scan max {}), fatigue {} after 10 s, endurance {} s",
                m,
                max,
                u,
                t
            );
            m > 0.0 && m <= max && max <= 1.0 && u > 0.0 && u < 1.0 && t > 0.0
        }
        Err(e) => {
            hprintln!("error: {}", e);
            false
        }
    };
    let balanced = match black_box(hand_load()) {
        Ok((_, Some(fz))) => {
            hprintln!("hand load: hands lift {} N of 98.1 N", fz);
            (fz - 98.1).abs() < 1e-2
        }
        Ok((status, None)) => {
            hprintln!("hand load: no distribution ({:?})", status);
            false
        }
        Err(e) => {
            hprintln!("hand load failed: {}", e);
            false
        }
    };
    observed && capacity && balanced
}

/// The tool's weight times its lever, the forearm plus the wrist-to-grip
/// distance of the 1.80 m subject: 3.4 × 9.81 × (0.146 + 0.3624 × 0.108) × 1.80,
/// as the host prints it in f64 (`cargo run -p ergo-examples --bin polishing`).
const SHOULDER_TORQUE: f32 = 11.115_239;
