//! The robot side of kim2019: the arm, its control, and the task.
//!
//! | what | paper | module |
//! |---|---|---|
//! | LBR iiwa 14 R820 kinematics, dynamics and inverse kinematics | kim2019 (the torque-controlled arm) | [`iiwa`] |
//! | Cartesian impedance with double-diagonalisation damping and a null-space posture task | kim2019 eq. 8-10 | [`impedance`] |
//! | quintic rest-to-rest pose trajectories | kim2019 | [`trajectory`] |
//! | retargeting after a worker displacement (dead zone, delay) | kim2019 | [`retarget`] |
//! | external end-effector wrench through the pseudo-inverse of Jᵀ, and the push detector | kim2019 | [`contact_force`] |
//! | the robot's part target from the optimised posture | kim2021 §3.2 | [`handover`] |
//! | the task state machine, with its reaction to each fault | kim2019 Fig. 4 | [`task`] |

pub mod contact_force;
pub mod handover;
pub mod iiwa;
pub mod impedance;
pub mod retarget;
pub mod task;
pub mod trajectory;
