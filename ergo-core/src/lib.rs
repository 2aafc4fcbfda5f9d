#![no_std]
#![forbid(unsafe_code)]
//! Allocation-free kernels for human ergonomics in human-robot collaboration.
//!
//! `ergo-core` is `#![no_std]`, uses no allocator and no unsafe code, and
//! builds for `thumbv7em-none-eabihf`. Every kernel is generic over the
//! scalar ([`Real`]: `f32` for Cortex-M4F boards, `f64` elsewhere) and sized
//! by const generics. Kernels do no I/O and read no clock.
//!
//! # The observation layer (kim2021 §2, kim2019 eq. 2-7)
//!
//! | step | module |
//! |---|---|
//! | segment masses, lengths and CoMs from body mass, stature and sex (de Leva 1996, Drillis–Contini) | [`anthropometry`] |
//! | kinematic trees on a floating base, and two presets (five-joint sagittal, 23-joint whole body) | [`model`], [`presets`] |
//! | forward kinematics, Jacobians, CoM and CoM Jacobian, gravity and static torques | [`kinematics`] |
//! | SESC CoM (eq. 2) and its tool extension (eq. 4) | [`sesc`] |
//! | SESC identification from calibration poses (eq. 3) and pose selection | [`identification`] |
//! | CoP (eq. 1), the balancing ground reaction and its split between the feet | [`cop`] |
//! | Kalman filter of the CoM velocity and acceleration | [`kalman`] |
//! | support polygon, its signed distance and half-planes (eq. 14) | [`polygon`] |
//! | tools and interaction wrenches at the hands | [`load`] |
//! | overloading joint torques ΔΓ (eq. 6-8) | [`overloading`] |
//!
//! # Capacity, decision and anticipation
//!
//! | step | module |
//! |---|---|
//! | manipulability and its velocity and force ellipsoids (peternel2021 eq. 10-12) | [`manipulability`] |
//! | the ten-muscle Hill arm and muscular manipulability (kim2021 eq. 16-18) | [`muscle`] |
//! | the workspace scan of the capacity ratio and its lookup map | [`workspace`] |
//! | arm joint fatigue and endurance time (peternel2021 eq. 7-9) | [`fatigue`] |
//! | the allocation-free dual active-set QP | [`qp`] |
//! | the hand-load QP (vanderspaa2020 eq. 1, Table II) | [`handload`] |
//! | ergonomic posture optimisation, SQP over the QP (kim2021 eq. 9-15, 19) | [`optimal_posture`] |
//!
//! # Robot-side control (kim2019)
//!
//! | step | module |
//! |---|---|
//! | LBR iiwa 14 R820 kinematics, dynamics and inverse kinematics (kim2019's torque-controlled arm) | [`iiwa`] |
//! | Cartesian impedance with double-diagonalisation damping and a null-space posture task (kim2019 eq. 8-10) | [`impedance`] |
//! | quintic rest-to-rest pose trajectories | [`trajectory`] |
//! | retargeting after a worker displacement (dead zone, delay) | [`retarget`] |
//! | external end-effector wrench through the pseudo-inverse of Jᵀ, and the push detector | [`contact_force`] |
//! | the robot's part target from the optimised posture (kim2021 §3.2) | [`handover`] |
//! | the task state machine of kim2019 Fig. 4, with its reaction to each fault | [`task`] |
//!
//! # Conventions
//!
//! SI units; world and base frames right-handed with x forward, y left, z up;
//! gravity along −z ([`environment::Environment`]). Generalised velocities
//! are `[ẋ0, ω0, q̇]` with the base velocities in world axes.
//!
//! Bad input never panics: constructors and kernels return an [`Error`]
//! naming the offending [`Input`]. Iterative routines have explicit caps.
//!
//! # Example: the overloading torques of a hand-held tool
//!
//! ```
//! use ergo_core::anthropometry::{Anthropometry, Sex};
//! use ergo_core::cop::Stance;
//! use ergo_core::environment::Environment;
//! use ergo_core::kinematics::{Kinematics, Posture};
//! use ergo_core::load::{HandLoads, Tool};
//! use ergo_core::model::Side;
//! use ergo_core::overloading::overloading_torques;
//! use ergo_core::presets::sagittal;
//! use ergo_core::sesc::Sesc;
//! use nalgebra::{SVector, Vector3};
//!
//! // The polishing task of kim2021 §4: 75 kg, 1.80 m, a 3.4 kg tool in the right hand.
//! let a = Anthropometry::<f64>::de_leva(Sex::Male, 75.0, 1.80)?;
//! let model = sagittal::model(&a, Side::Right)?;
//! let mut q = SVector::zeros();
//! q[sagittal::ELBOW] = core::f64::consts::FRAC_PI_2; // forearm horizontal
//! let kin = Kinematics::compute(&model, &Posture::new(Vector3::z() * a.hip_height(), q))?;
//! let env = Environment::default();
//! let tool = Tool::new(3.4, Vector3::zeros())?;
//! let loads = HandLoads::tool(&kin, Side::Right, &tool, &env)?;
//! let sesc = Sesc::from_model(&model);
//! let ov = overloading_torques(&kin, &sesc, &loads, Stance::Single(Side::Right), &Vector3::zeros(), &env)?;
//! // The elbow holds the tool's weight at the forearm-plus-grip lever (0.333 m).
//! let lever = a.forearm.length + a.hand.com * a.hand.length;
//! assert!((ov.torques[sagittal::ELBOW] - 3.4 * 9.81 * lever).abs() < 1e-9);
//! # Ok::<(), ergo_core::Error>(())
//! ```

pub mod anthropometry;
pub mod contact_force;
pub mod cop;
pub mod environment;
pub mod error;
pub mod fatigue;
pub mod handload;
pub mod handover;
pub mod identification;
pub mod iiwa;
pub mod impedance;
pub mod kalman;
pub mod kinematics;
pub mod linalg;
pub mod load;
pub mod manipulability;
pub mod model;
pub mod muscle;
pub mod optimal_posture;
pub mod overloading;
pub mod polygon;
pub mod presets;
pub mod qp;
mod real;
pub mod retarget;
pub mod sesc;
pub mod task;
pub mod trajectory;
pub mod workspace;

pub use error::{Error, Input};
pub use real::{Real, real};
