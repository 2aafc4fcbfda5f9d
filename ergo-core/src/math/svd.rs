//! The singular value decomposition by one-sided Jacobi, keeping the left
//! factor (manipulability, muscular manipulability, the double
//! diagonalisation, the rank of a least-squares problem).

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::error::Error;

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
