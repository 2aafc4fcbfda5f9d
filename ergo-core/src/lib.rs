#![no_std]
#![forbid(unsafe_code)]
//! Allocation-free kernels for human ergonomics in human-robot collaboration.
//!
//! `ergo-core` is `#![no_std]`, uses no allocator and no unsafe code, and
//! builds for `thumbv7em-none-eabihf`. Every kernel is generic over the
//! scalar ([`Real`]: `f32` for Cortex-M4F boards, `f64` elsewhere) and sized
//! by const generics. Kernels do no I/O and read no clock.
//!
//! # Layers
//!
//! The folders are the layers of the data flow, in the order a control cycle
//! runs them; an equation is found in the layer of what it computes, under the
//! name of the quantity.
//!
//! | layer | what it holds | papers |
//! |---|---|---|
//! | [`body`] | anthropometric tables, kinematic trees and their two presets, forward kinematics, Jacobians, CoM, gravity | de Leva 1996, kim2021 §2.2 |
//! | [`observe`] | SESC CoM and its identification, CoP and its Kalman filter, support polygon, hand loads, overloading torques ΔΓ | kim2021 eq. 1-8 |
//! | [`assess`] | manipulability ellipsoids, the Hill-muscle arm and muscular manipulability, the workspace scan, fatigue and endurance | peternel2021 eq. 7-12, kim2021 eq. 16-18 |
//! | [`decide`] | the active-set QP, the hand-load QP, the ergonomic posture optimiser | vanderspaa2020 eq. 1, kim2021 eq. 9-15, 19 |
//! | [`robot`] | LBR iiwa 14 kinematics and dynamics, Cartesian impedance, trajectories, retargeting, the push detector, the hand-over target, the task state machine | kim2019 eq. 8-10, Fig. 4; kim2021 §3.2 |
//! | [`time`] | the caller's timestamps ([`time::Instant`]) and spans: time comes in as data | |
//! | [`math`] | the scalar trait and what every layer shares: the Cholesky factorisation with its solves, least squares, the one-sided Jacobi SVD | |
//!
//! The crate root re-exports the types every layer uses: [`Error`], [`Input`],
//! [`Real`], [`real`] and [`Side`].
//!
//! # Conventions
//!
//! SI units; world and base frames right-handed with x forward, y left, z up;
//! gravity along −z ([`body::environment::Environment`]). Generalised velocities
//! are `[ẋ0, ω0, q̇]` with the base velocities in world axes.
//!
//! # Errors and statuses
//!
//! One rule for every outcome, in every layer:
//!
//! - **Bad input is an `Err` naming the input.** NaN or infinity, a
//!   negative mass, a wrong size, an out-of-range setting: constructors,
//!   data updates and kernels return an [`Error`] naming the offending
//!   [`Input`] (the QP's [`QpError`](decide::qp::QpError) names the entry
//!   of `H`, `f`, `A` or the bounds, the hand load's
//!   [`HandLoadError`](decide::handload::HandLoadError) the contact).
//!   Nothing panics on bad input.
//! - **A solver's result is a status, never an `Err`.** Infeasible, not
//!   converged, budget spent: a solver that accepted its data always
//!   answers with a `#[must_use]` status and its statistics —
//!   [`QpSolver::solve`](decide::qp::QpSolver::solve) a
//!   [`Status`](decide::qp::Status) with an [`Info`](decide::qp::Info),
//!   [`HandLoad::solve`](decide::handload::HandLoad::solve) a
//!   [`HandLoadSolution`](decide::handload::HandLoadSolution), the inverse
//!   kinematics an [`IkStatus`](robot::iiwa::IkStatus), the posture
//!   optimiser a [`Status`](decide::optimal_posture::Status) in its
//!   solution.
//! - **`Solved` is a certificate.** It is returned only after the result was
//!   checked against the stated tolerances, and what it vouches for is
//!   finite; under any other status the output is not to be used (the hand
//!   load then gives no forces at all).
//! - **Every iteration has a cap**, the decompositions' included, so every
//!   call ends. A Jacobi SVD inside a direct kernel (manipulability, the
//!   double diagonalisation of the damping design, least squares) that
//!   spends its sweeps is an [`Error::NotConverged`]: for finite input it
//!   converges in a few sweeps, so the cap guards against a numerical
//!   breakdown, not an outcome to plan for.
//!
//! # Example: the overloading torques of a hand-held tool
//!
//! ```
//! use ergo_core::body::anthropometry::{Anthropometry, Sex};
//! use ergo_core::observe::cop::Stance;
//! use ergo_core::body::environment::Environment;
//! use ergo_core::body::kinematics::{Kinematics, Posture};
//! use ergo_core::observe::load::{HandLoads, Tool};
//! use ergo_core::body::Side;
//! use ergo_core::observe::overloading::overloading_torques;
//! use ergo_core::body::presets::sagittal;
//! use ergo_core::observe::sesc::Sesc;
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

pub mod assess;
pub mod body;
pub mod decide;
pub mod error;
pub mod math;
pub mod observe;
pub mod robot;
pub mod time;

pub use body::Side;
pub use error::{Error, Input};
pub use math::{Real, real};
