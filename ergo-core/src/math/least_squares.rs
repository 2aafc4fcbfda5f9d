//! Streaming least squares by Givens rotations: the one least-squares
//! routine (the SESC identification, the muscles' moment-arm fits).

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::error::Error;

use super::left_svd;

/// Rank tolerance and iteration cap of [`LeastSquares::solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RankSettings<T> {
    /// A singular value below `rank_tolerance · σ_max` counts as zero.
    pub rank_tolerance: T,
    /// Cap on the sweeps of the Jacobi SVD.
    pub max_sweeps: usize,
}

impl<T: Real> Default for RankSettings<T> {
    /// `rank_tolerance = √ε` of the scalar (1.5e-8 in f64, 3.5e-4 in f32),
    /// 60 sweeps.
    fn default() -> Self {
        Self {
            rank_tolerance: T::default_epsilon().sqrt(),
            max_sweeps: 60,
        }
    }
}

/// The solution of a least-squares problem with its diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeastSquaresSolution<T, const P: usize> {
    /// The minimiser `x = W⁺ Ω`.
    pub x: SVector<T, P>,
    /// Numerical rank of `W` (equal to `P`, or `solve` fails).
    pub rank: usize,
    /// Condition number `σ_max / σ_min` of `W`.
    pub condition: T,
    /// Residual norm `‖W x − Ω‖`.
    pub residual: T,
    /// Number of rows added.
    pub rows: usize,
}

/// `min ‖W x − Ω‖` over rows added one at a time, in O(P²) memory.
///
/// Each row is rotated into an upper-triangular `R` with Givens rotations, so
/// that `Wᵀ W = Rᵀ R` without forming the normal equations (whose condition
/// number is the square of `W`'s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeastSquares<T, const P: usize> {
    r: SMatrix<T, P, P>,
    qtb: SVector<T, P>,
    residual_sq: T,
    rows: usize,
}

impl<T: Real, const P: usize> Default for LeastSquares<T, P> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const P: usize> LeastSquares<T, P> {
    /// No rows yet.
    pub fn new() -> Self {
        Self {
            r: SMatrix::zeros(),
            qtb: SVector::zeros(),
            residual_sq: T::zero(),
            rows: 0,
        }
    }

    /// Number of rows added.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Adds the row `w · x = b` (the caller checks finiteness).
    pub fn add_row(&mut self, w: &SVector<T, P>, b: T) {
        let mut a = *w;
        let mut b = b;
        for k in 0..P {
            if a[k] == T::zero() {
                continue;
            }
            let rkk = self.r[(k, k)];
            let rho = rkk.hypot(a[k]);
            let (c, s) = (rkk / rho, a[k] / rho);
            for j in k..P {
                let (rkj, aj) = (self.r[(k, j)], a[j]);
                self.r[(k, j)] = c * rkj + s * aj;
                a[j] = c * aj - s * rkj;
            }
            let qk = self.qtb[k];
            self.qtb[k] = c * qk + s * b;
            b = c * b - s * qk;
        }
        self.residual_sq += b * b;
        self.rows += 1;
    }

    /// The least-squares solution, or [`Error::RankDeficient`] when the rows
    /// do not determine every unknown.
    pub fn solve(&self, settings: &RankSettings<T>) -> Result<LeastSquaresSolution<T, P>, Error> {
        // σ(W) = σ(R) = σ(Rᵀ): the rows of Rᵀ are its columns.
        let sigma = left_svd(&self.r.transpose(), settings.max_sweeps)?.sigma;
        let max = sigma.max();
        let min = sigma.min();
        let rank = sigma
            .iter()
            .filter(|&&s| s > settings.rank_tolerance * max)
            .count();
        if rank < P || !(max > T::zero()) {
            return Err(Error::RankDeficient { rank, needed: P });
        }
        let mut x = self.qtb;
        for k in (0..P).rev() {
            let mut acc = x[k];
            for j in k + 1..P {
                acc -= self.r[(k, j)] * x[j];
            }
            x[k] = acc / self.r[(k, k)];
        }
        Ok(LeastSquaresSolution {
            x,
            rank,
            condition: max / min,
            residual: self.residual_sq.sqrt(),
            rows: self.rows,
        })
    }
}
