#![no_std]
#![forbid(unsafe_code)]
#![doc = "ergo-core: allocation-free kernels for human ergonomics in human-robot collaboration."]

pub mod anthropometry;
pub mod cop;
pub mod environment;
pub mod error;
pub mod identification;
pub mod kalman;
pub mod kinematics;
pub mod linalg;
pub mod load;
pub mod model;
pub mod overloading;
pub mod polygon;
pub mod presets;
mod real;
pub mod sesc;

pub use error::{Error, Input};
pub use real::{Real, real};
