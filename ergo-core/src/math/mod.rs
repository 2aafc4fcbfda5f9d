//! The numerics every layer shares: the scalar trait and the small dense
//! decompositions, all fixed-size, bounded and panic-free: the one Cholesky
//! factorisation with its solves ([`Cholesky`]), the one least-squares
//! routine ([`LeastSquares`]) and the one-sided Jacobi SVD ([`left_svd`]).
//!
//! Written over fixed-size nalgebra storage so that every loop has a fixed
//! trip count or an explicit cap, and no routine can hang on NaN input
//! (nalgebra's uncapped decompositions can; see `shared/reference/toolchain.md`).

mod cholesky;
mod least_squares;
mod real;
mod svd;

pub use cholesky::Cholesky;
pub use least_squares::{LeastSquares, LeastSquaresSolution, RankSettings};
pub use real::{Real, real};
pub use svd::{LeftSvd, left_svd};
