#![no_std]
#![forbid(unsafe_code)]
#![doc = "ergo-core: allocation-free kernels for human ergonomics in human-robot collaboration."]

pub mod anthropometry;
pub mod environment;
pub mod error;
pub mod kinematics;
pub mod model;
pub mod presets;
mod real;

pub use error::{Error, Input};
pub use real::{Real, real};
