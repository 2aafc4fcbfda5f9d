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
//! keeps its world pose: the pelvis follows the legs
//! ([`Kinematics::anchor`](crate::body::kinematics::Kinematics::anchor)).
//! In double support the other foot must keep its pose too, six equality
//! rows (position, and the rotation error `½ vee(R Rₜᵀ − Rₜ Rᵀ)`). The support
//! polygon is therefore fixed and taken from the start posture.
//!
//! **Method.** Sequential quadratic programming on ergo's active-set QP,
//! the generic [`Sqp`](crate::decide::sqp::Sqp): at the first iterate the
//! Gauss–Newton model of the weighted least squares,
//! `H = Jᵀ W J + w_M ∇M̃ ∇M̃ᵀ + δI` (δ a Levenberg damping, relative to the
//! largest diagonal entry), then its damped BFGS update, with the
//! constraints linearised and a step bound (trust radius) so the
//! linearisation stays valid. The step is accepted by a backtracking line
//! search on the ℓ1 merit function `φ = f + ρ Σ viol` (Nocedal & Wright
//! §18.3), `ρ` kept above the largest QP multiplier. If the linearised
//! constraints have no solution, a restoration step minimises the squared
//! violation; if that makes no progress, the problem is reported
//! [`Status::Infeasible`] with the rows still violated. The best feasible
//! iterate is kept, so a solve cut short by its iteration budget returns a
//! usable posture (anytime mode).
//!
//! **Spread over calls.** [`Optimizer::begin`] fixes the problem's start
//! (one evaluation), [`Optimizer::resume`] does a bounded number of SQP
//! iterations and returns [`Progress::Running`] or [`Progress::Done`], so a
//! control cycle runs the optimisation over its periods with a stated
//! worst-case cost per call (see [`Optimizer::resume`]). The iterates do
//! not depend on how the run is split; [`Optimizer::solve`] is `begin` and
//! one `resume` of the whole budget.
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
//! **Validation** happens once per optimisation ([`Optimizer::begin`]): the
//! evaluations use the unchecked paths of eq. 8 and eq. 16-18, which skip
//! re-validating the SESC parameters and the muscle table.
//!
//! **Cost.** Each iteration: `N + 1` evaluations (forward kinematics, eq. 8,
//! the CoP; `M̃` on the four-joint arm only where an arm joint moved), one
//! QP, at most [`Settings::max_backtracks`] + 3 more evaluations and 3 more
//! QPs (the bound of [`Optimizer::resume`]); at most
//! [`Settings::max_iterations`] iterations per start.
//!
//! **Files.** `problem.rs` (the problem and its parts), `evaluator.rs` (the
//! model at one posture and its differences), `optimizer.rs` (settings,
//! results, the starts spread over calls), [`sagittal`] (the sagittal
//! workstation problem of the examples and tests, built in one place:
//! [`SagittalWorkstation`]).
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

mod evaluator;
mod optimizer;
mod problem;
pub mod sagittal;

pub use crate::decide::sqp::{Info, Status};
pub use optimizer::{Assessment, Optimizer, Progress, Settings, Solution, Start};
pub use problem::{
    ArmCapacity, CapacityTerm, HandOrientation, Kind, PartBox, Problem, TorqueLimits,
};
pub use sagittal::SagittalWorkstation;
