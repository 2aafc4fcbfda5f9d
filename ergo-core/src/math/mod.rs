//! The numerics every layer shares: the scalar trait and the small dense
//! decompositions (Cholesky, triangular solves, least squares, the one-sided
//! Jacobi SVD), all fixed-size, bounded and panic-free.

pub mod linalg;
mod real;

pub use real::{Real, real};
