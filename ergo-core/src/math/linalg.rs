//! Small bounded dense linear algebra: streaming least squares by Givens
//! rotations, the SVD by one-sided Jacobi, and Cholesky.
//!
//! Written over fixed-size nalgebra storage so that every loop has a fixed
//! trip count or an explicit cap, and no routine can hang on NaN input
//! (nalgebra's uncapped decompositions can; see `shared/reference/toolchain.md`).

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::error::Error;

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

/// The lower Cholesky factor `L` of a symmetric positive-definite `A = L Lᵀ`,
/// or `None` if a pivot is not positive (or not finite). Left-looking and
/// column-oriented: every update is an axpy on a contiguous column, and
/// each column is scaled by the reciprocal of its pivot.
pub fn cholesky<T: Real, const P: usize>(a: &SMatrix<T, P, P>) -> Option<SMatrix<T, P, P>> {
    let mut l = a.lower_triangle();
    let columns = &mut l.data.0;
    for j in 0..P {
        // Column j below the diagonal minus the contributions of columns k < j.
        let (done, rest) = columns.split_at_mut(j);
        let cj = &mut rest[0];
        for ck in done.iter() {
            let ljk = ck[j];
            if ljk != T::zero() {
                for (x, &y) in cj[j..].iter_mut().zip(&ck[j..]) {
                    *x -= ljk * y;
                }
            }
        }
        let d = cj[j];
        if !(d > T::zero()) || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        let scale = T::one() / d;
        cj[j] = d;
        for x in &mut cj[j + 1..] {
            *x *= scale;
        }
    }
    Some(l)
}

/// Solves `L y = b` for lower-triangular `L` with a non-zero diagonal.
pub fn forward_substitute<T: Real, const P: usize>(
    l: &SMatrix<T, P, P>,
    b: &SVector<T, P>,
) -> SVector<T, P> {
    let mut y = *b;
    for i in 0..P {
        let mut s = y[i];
        for k in 0..i {
            s -= l[(i, k)] * y[k];
        }
        y[i] = s / l[(i, i)];
    }
    y
}

/// The singular value decomposition `A = U Σ Wᵀ` of an R×C matrix, keeping
/// the left factor: `u` (R×R, orthogonal, columns are the left singular
/// vectors) and `sigma` (R values, non-negative, descending). With R > C at
/// least R − C singular values are zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeftSvd<T, const R: usize> {
    /// Left singular vectors, one per column.
    pub u: SMatrix<T, R, R>,
    /// Singular values, descending.
    pub sigma: SVector<T, R>,
}

/// [`LeftSvd`] by one-sided Jacobi on the rows: plane rotations `G` turn
/// pairs of rows of `B` (starting from `A`) until all rows are orthogonal to
/// within C·ε (the rounding of a C-term dot product), accumulating
/// `U ← U G` so that `U B = A` throughout; then `σ_i = ‖B_i‖`. Rows below
/// C·ε‖A‖_F count as zero. Relative accuracy is
/// high even for tiny singular values, and the cost is O(sweeps · R² C).
///
/// Fails with [`Error::NotConverged`] after `max_sweeps` sweeps or on
/// non-finite input.
pub fn left_svd<T: Real, const R: usize, const C: usize>(
    a: &SMatrix<T, R, C>,
    max_sweeps: usize,
) -> Result<LeftSvd<T, R>, Error> {
    if !a.iter().all(|x| x.is_finite()) {
        return Err(Error::NotConverged);
    }
    let mut b = *a;
    let mut u = SMatrix::<T, R, R>::identity();
    // A dot product of C terms carries rounding of about C ε: orthogonality
    // can only be asked to that level.
    let eps = T::default_epsilon() * nalgebra::convert::<f64, T>(C.max(2) as f64);
    let negligible = a.norm_squared() * eps * eps;
    let mut converged = false;
    for _ in 0..max_sweeps {
        let mut rotated = false;
        for i in 0..R {
            for k in i + 1..R {
                let (ri, rk) = (b.row(i), b.row(k));
                let (alpha, beta, gamma) = (ri.norm_squared(), rk.norm_squared(), ri.dot(&rk));
                if gamma.abs() <= eps * (alpha * beta).sqrt()
                    || alpha <= negligible
                    || beta <= negligible
                {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (gamma + gamma);
                let t = zeta.signum() / (zeta.abs() + (T::one() + zeta * zeta).sqrt());
                let c = T::one() / (T::one() + t * t).sqrt();
                let s = c * t;
                for col in 0..C {
                    let (x, y) = (b[(i, col)], b[(k, col)]);
                    b[(i, col)] = c * x - s * y;
                    b[(k, col)] = s * x + c * y;
                }
                for row in 0..R {
                    let (x, y) = (u[(row, i)], u[(row, k)]);
                    u[(row, i)] = c * x - s * y;
                    u[(row, k)] = s * x + c * y;
                }
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(Error::NotConverged);
    }
    let norms = SVector::<T, R>::from_fn(|i, _| b.row(i).norm());
    // Order by descending singular value (selection sort: R ≤ 6 in practice).
    let mut order: [usize; R] = core::array::from_fn(|i| i);
    for i in 0..R {
        let mut best = i;
        for k in i + 1..R {
            if norms[order[k]] > norms[order[best]] {
                best = k;
            }
        }
        order.swap(i, best);
    }
    Ok(LeftSvd {
        u: SMatrix::from_fn(|r, c| u[(r, order[c])]),
        sigma: SVector::from_fn(|i, _| norms[order[i]]),
    })
}
