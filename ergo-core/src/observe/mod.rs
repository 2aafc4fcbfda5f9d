//! The observation layer of kim2021 §2: what the worker's body does now.
//!
//! | what | paper | module |
//! |---|---|---|
//! | SESC CoM and its tool extension | kim2021 eq. 2, 4 | [`sesc`] |
//! | SESC identification from calibration poses, and pose selection | kim2021 eq. 3 | [`identification`] |
//! | CoP, the balancing ground reaction and its split between the feet | kim2021 eq. 1 | [`cop`] |
//! | Kalman filter of the CoM velocity and acceleration | kim2019 | [`kalman`] |
//! | support polygon, its signed distance and half-planes | kim2021 eq. 14 | [`polygon`] |
//! | tools and interaction wrenches at the hands | kim2021 eq. 5 | [`load`] |
//! | overloading joint torques ΔΓ | kim2021 eq. 6-8 | [`overloading`] |

pub mod cop;
pub mod identification;
pub mod kalman;
pub mod load;
pub mod overloading;
pub mod polygon;
pub mod sesc;
