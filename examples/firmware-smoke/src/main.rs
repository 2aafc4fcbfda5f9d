//! Links and runs ergo-core's observation kernels on a Cortex-M4F with no
//! std and no allocator: the five-joint model of the polishing task in f32,
//! its kinematics, SESC CoM, CoP, overloading torques and a Kalman step.
//!
//! `cargo build --release` proves the link; `cargo run --release` runs it
//! in QEMU (mps2-an386) and exits with status 0 when the shoulder's
//! overloading torque matches the host's f64 value.

#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use ergo_core::anthropometry::{Anthropometry, Sex};
use ergo_core::cop::{Stance, cop};
use ergo_core::environment::Environment;
use ergo_core::kalman::{ComFilter, KalmanSettings};
use ergo_core::kinematics::{Kinematics, Posture};
use ergo_core::load::{HandLoads, Tool};
use ergo_core::model::Side;
use ergo_core::overloading::overloading_torques;
use ergo_core::presets::sagittal;
use ergo_core::sesc::Sesc;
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

#[entry]
fn main() -> ! {
    let result = core::hint::black_box(shoulder_overloading());
    let ok = match result {
        Ok(t) => {
            hprintln!("shoulder overloading torque: {} N·m", t);
            (t - EXPECTED).abs() < 1e-3
        }
        Err(e) => {
            hprintln!("error: {}", e);
            false
        }
    };
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// The tool's weight times its lever, the forearm plus the wrist-to-grip
/// distance of the 1.80 m subject: 3.4 × 9.81 × (0.146 + 0.3624 × 0.108) × 1.80,
/// as the host prints it in f64 (`cargo run -p ergo-examples --bin polishing`).
const EXPECTED: f32 = 11.115_239;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
