#![no_std]
#![forbid(unsafe_code)]
//! The control cycle of a human-robot co-manipulation cell (kim2019 with
//! the ergonomic posture optimisation of kim2021 §3) as library code:
//! `no_std`, no allocator, no clock, bounded work per step.
//!
//! A firmware author owns one [`Cell`] (it can live in a `static`) and calls
//! [`Cell::step`] once per FRI message, with the message's arrival time, the
//! robot's measurement, the latest body state of the worker (whatever its
//! age: the cell judges it), the gripper's state and the recognised tool
//! hand. The step runs the four layers of ergo in order:
//!
//! | stage | what | kernels |
//! |---|---|---|
//! | observe | ΔΓ of the tool in the hand holding it, the worker's place on the floor | `ergo_core::observe` (kim2021 eq. 8) |
//! | decide | retargeting (dead zone + delay), the push detector, the task state machine, a bounded slice of the posture optimisation and the robot target of its optimum | `ergo_core::robot::{retarget, contact_force, task, handover}`, `ergo_core::decide::optimal_posture` (kim2019 Fig. 4, kim2021 §3.1-3.2) |
//! | act | the TCP from the measurement, the quintic trajectory, the Cartesian impedance torques | `ergo_core::robot::{iiwa, trajectory, impedance}` (kim2019 eq. 8-10) |
//!
//! and answers with an [`Output`]: a [`Command`] — finite torques, or an
//! explicit [`Command::Hold`] with its [`HoldReason`], never a NaN — the
//! gripper command, the task's state change, a finished [`Plan`], and
//! [`Diagnostics`] (state, ΔΓ per joint, `M̃`, the target, the optimiser's
//! work and the cost of each stage in the unit of the caller's [`Meter`]).
//!
//! # Time is data
//! Every decision that depends on time is made from the [`Instant`]s in
//! the inputs: the body state's age (`Timing::body_max_age`), the retry of
//! an infeasible optimisation (`Timing::retry`), the retargeting delay, the
//! push duration, the trajectory clock and the velocity filter. A recorded
//! input sequence therefore replays to the same outputs.
//!
//! # Safety
//! - A non-finite robot measurement: [`HoldReason::Invalid`], naming it.
//! - Before the link first reaches COMMANDING_ACTIVE:
//!   [`HoldReason::NotCommanding`]; once it leaves COMMANDING_ACTIVE the task
//!   stops and every later step answers [`HoldReason::Stopped`] until
//!   [`Cell::reset`].
//! - A stale, missing, other-character or wrong-side body state in the
//!   phases that work with the worker: the task holds the part where it is
//!   (torques that keep the TCP at the frozen trajectory pose) and takes no
//!   target computed from old data ([`ergo_core::robot::task`] lists every
//!   fault and its reaction).
//! - A kernel that refuses its input: [`HoldReason::Kernel`].
//!
//! # Bounded work per step
//! Per step: one forward kinematics, Jacobian and mass matrix of the arm,
//! the impedance torques (two 6×6 double diagonalisations), the pseudo-
//! inverse wrench, one sagittal forward kinematics and ΔΓ, the task update,
//! at most one inverse kinematics (when a trajectory starts) and at most
//! [`PlanSettings::iterations_per_step`](config::PlanSettings::iterations_per_step)
//! SQP iterations of the posture optimisation (each a bounded number of
//! model evaluations and QPs; see `Optimizer::resume`). Only [`Cell::new`]
//! is unbounded in this sense: it scans the arm's workspace once.
//!
//! # Why a crate of its own
//! `ergo-core` holds kernels that assume no particular cell; this crate is
//! one composition of them with its policy (the sagittal model of the
//! operating side, one tool, the task of kim2019 Fig. 4, its thresholds), so
//! another cell (a planner's, another robot's) can be its sibling without
//! touching the kernels, and a firmware author links exactly the cycle.

mod act;
mod cell;
pub mod config;
mod io;
mod meter;
mod observe;
mod plan;
pub mod record;
mod setup;

pub use cell::Cell;
pub use config::CellConfig;
pub use ergo_core::time::{Duration, Instant};
pub use io::{
    BODY_JOINTS, BodyInput, BodyStatus, Command, Costs, Diagnostics, HoldReason, Inputs, Link,
    Output, Plan, ROBOT_JOINTS, RobotInput,
};
pub use meter::Meter;
