//! The human body: anthropometric tables, kinematic trees on a floating base
//! and their presets, and forward kinematics (kim2021 §2.2).
//!
//! | what | module |
//! |---|---|
//! | segment masses, lengths and CoMs from body mass, stature and sex (de Leva 1996, Drillis–Contini) | [`anthropometry`] |
//! | kinematic trees of revolute joints on a floating base | [`model`] |
//! | the five-joint sagittal, four-joint arm and 23-joint whole-body presets | [`presets`] |
//! | forward kinematics, Jacobians, CoM and CoM Jacobian, gravity and static torques | [`kinematics`] |
//! | gravity and the ground plane | [`environment`] |
//! | the two sides of the body | [`Side`] |

pub mod anthropometry;
pub mod environment;
pub mod kinematics;
pub mod model;
pub mod presets;
mod side;

pub use side::Side;
