//! The Cholesky factorisation `A = L Lᵀ` of a symmetric positive-definite
//! matrix and the solves with it: the one factorisation every layer uses
//! (the QP's `H`, the impedance controller's mass matrix and `Λ`, the damped
//! least-squares steps of the IK and the wrench estimate, the pose
//! selection of the SESC identification, the simulators' dynamics and IK).

use nalgebra::{SMatrix, SVector};

use crate::{Real, real};

/// A pivot `lᵢᵢ²` below `SINGULAR_PIVOT · ε · max aᵢᵢ` makes
/// [`Cholesky::nonsingular`] refuse the matrix (relative condition about
/// `1/(100 ε)`).
const SINGULAR_PIVOT: f64 = 100.0;

/// The largest size whose forward substitution runs along the rows of `L`
/// (see [`Cholesky::forward`]): up to it the fixed-length dot products
/// unroll and count fewer instructions than the column axpys, above it
/// the vectorised axpys count fewer (x86-64, f64 and f32; `BENCHMARKS.md`).
const BY_ROWS: usize = 16;

/// The lower factor `L` of `A = L Lᵀ` and the reciprocals of its diagonal,
/// so that every substitution multiplies instead of dividing.
///
/// `L` is stored with zeros above its diagonal; every loop has a fixed trip
/// count, and nothing panics.
///
/// ```
/// use ergo_core::math::Cholesky;
/// use nalgebra::{Matrix2, Vector2};
///
/// let a = Matrix2::new(4.0, 2.0, 2.0, 3.0);
/// let c = Cholesky::new(&a).expect("positive definite");
/// let x = c.solve(&Vector2::new(2.0, 1.0));
/// assert!((a * x - Vector2::new(2.0, 1.0)).norm() < 1e-12);
/// assert!((c.inverse() * a - Matrix2::identity()).norm() < 1e-12);
/// assert!(Cholesky::new(&Matrix2::new(1.0, 2.0, 2.0, 1.0)).is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cholesky<T, const P: usize> {
    l: SMatrix<T, P, P>,
    inv_diag: SVector<T, P>,
}

impl<T: Real, const P: usize> Cholesky<T, P> {
    /// The factor of `A` (its lower triangle is read), or `None` if a pivot
    /// is not positive (or not finite). Left-looking and column-oriented:
    /// every update is an axpy on a contiguous column, and each column is
    /// scaled by the reciprocal of its pivot.
    pub fn new(a: &SMatrix<T, P, P>) -> Option<Self> {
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
        // The same reciprocals again: kept in the loop, they cost more
        // than they save (they stop its unrolling).
        let inv_diag = l.diagonal().map(|d| T::one() / d);
        Some(Self { l, inv_diag })
    }

    /// The factor of `A` if `A` is positive definite to working precision:
    /// every pivot `lᵢᵢ²` above `100 ε max aᵢᵢ`; `None` otherwise.
    pub fn nonsingular(a: &SMatrix<T, P, P>) -> Option<Self> {
        let floor = real::<T>(SINGULAR_PIVOT) * T::default_epsilon() * a.diagonal().max();
        Self::new(a).filter(|c| c.pivots_above(floor))
    }

    /// The factor of the diagonal matrix `diag(d)`, `L = diag(√dᵢ)`, or
    /// `None` if an entry is not positive (or not finite).
    pub fn diagonal(d: &SVector<T, P>) -> Option<Self> {
        d.iter().all(|&x| x > T::zero() && x.is_finite()).then(|| {
            let sqrt = d.map(|x| x.sqrt());
            Self {
                l: SMatrix::from_diagonal(&sqrt),
                inv_diag: sqrt.map(|x| T::one() / x),
            }
        })
    }

    /// The factor of the identity.
    pub fn identity() -> Self {
        Self {
            l: SMatrix::identity(),
            inv_diag: SVector::repeat(T::one()),
        }
    }

    /// Whether every pivot `lᵢᵢ²` is above `floor`.
    pub fn pivots_above(&self, floor: T) -> bool {
        self.l.diagonal().iter().all(|&d| d * d > floor)
    }

    /// The lower factor `L`.
    pub fn l(&self) -> &SMatrix<T, P, P> {
        &self.l
    }

    /// The reciprocals `1 / lᵢᵢ` of its diagonal.
    pub fn inv_diag(&self) -> &SVector<T, P> {
        &self.inv_diag
    }

    /// `Y = L⁻¹ B` (`L Y = B`), column by column by forward substitution,
    /// `y_i = (b_i − Σ_{k<i} l_ik y_k) / l_ii` with the terms taken in
    /// ascending `k` and the division a product with the kept reciprocal.
    /// Up to 16 unknowns the sums run along the rows of `L` (dot
    /// products of fixed length that unroll completely); above, each final
    /// `y_k` is taken off the entries below it by an axpy on the contiguous
    /// column `k` of `L` (full fixed-length columns, whose zeros above the
    /// diagonal change nothing: vectorised). Both orders give the same
    /// result, doing the same operations in the same order (the column
    /// order skips the products with a zero `y_k`).
    pub fn forward<const C: usize>(&self, b: &SMatrix<T, P, C>) -> SMatrix<T, P, C> {
        let mut y = *b;
        for column in &mut y.data.0 {
            if P <= BY_ROWS {
                self.forward_by_rows(column);
            } else {
                self.forward_by_columns(column);
            }
        }
        y
    }

    fn forward_by_rows(&self, y: &mut [T; P]) {
        for i in 0..P {
            let mut s = y[i];
            for (column, &yk) in self.l.data.0.iter().zip(&y[..i]) {
                s -= column[i] * yk;
            }
            y[i] = s * self.inv_diag[i];
        }
    }

    fn forward_by_columns(&self, y: &mut [T; P]) {
        for (k, column) in self.l.data.0.iter().enumerate() {
            let yk = y[k] * self.inv_diag[k];
            if yk != T::zero() {
                for (yi, &lik) in y.iter_mut().zip(column) {
                    *yi -= yk * lik;
                }
            }
            y[k] = yk;
        }
    }

    /// `X = L⁻ᵀ Y` (`Lᵀ X = Y`), column by column by back substitution,
    /// `x_i = (y_i − Σ_{k>i} l_ki x_k) / l_ii` from the last unknown up,
    /// each sum a dot product with the contiguous column `i` of `L` below
    /// the diagonal, in descending `k`.
    pub fn backward<const C: usize>(&self, y: &SMatrix<T, P, C>) -> SMatrix<T, P, C> {
        let mut x = *y;
        for column in &mut x.data.0 {
            for i in (0..P).rev() {
                let li = &self.l.data.0[i];
                let mut s = column[i];
                for k in (i + 1..P).rev() {
                    s -= li[k] * column[k];
                }
                column[i] = s * self.inv_diag[i];
            }
        }
        x
    }

    /// `X = A⁻¹ B`: [`Cholesky::forward`], then [`Cholesky::backward`].
    pub fn solve<const C: usize>(&self, b: &SMatrix<T, P, C>) -> SMatrix<T, P, C> {
        self.backward(&self.forward(b))
    }

    /// `L⁻¹`, by column forward substitution of the identity: axpys on
    /// contiguous columns that start at the diagonal and skip zeros.
    pub fn lower_inverse(&self) -> SMatrix<T, P, P> {
        let l = &self.l;
        let mut inv = SMatrix::<T, P, P>::zeros();
        for j in 0..P {
            let mut b = inv.column_mut(j);
            b[j] = T::one();
            for k in j..P {
                let yk = b[k] / l[(k, k)];
                b[k] = yk;
                if yk != T::zero() && k + 1 < P {
                    b.rows_range_mut(k + 1..)
                        .axpy(-yk, &l.column(k).rows_range(k + 1..), T::one());
                }
            }
        }
        inv
    }

    /// `A⁻¹ = L⁻ᵀ L⁻¹`.
    pub fn inverse(&self) -> SMatrix<T, P, P> {
        let li = self.lower_inverse();
        li.transpose() * li
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic SPD matrix with condition number about 1e3.
    fn spd<const P: usize>() -> SMatrix<f64, P, P> {
        let g = SMatrix::<f64, P, P>::from_fn(|r, c| ((r * 7 + c * 3) as f64 * 0.37).sin());
        g * g.transpose() + SMatrix::identity() * 1e-2
    }

    fn solves<const P: usize>() {
        let a = spd::<P>();
        let c = Cholesky::new(&a).expect("SPD");
        let l = c.l();
        assert!((l * l.transpose() - a).amax() < 1e-12 * a.amax());
        assert_eq!(l.upper_triangle(), SMatrix::from_diagonal(&l.diagonal()));
        let b = SMatrix::<f64, P, 3>::from_fn(|r, k| (r + k) as f64 - 2.0);
        let y = c.forward(&b);
        assert!((l * y - b).amax() < 1e-9);
        let x = c.backward(&y);
        assert!((l.transpose() * x - y).amax() < 1e-9);
        assert_eq!(c.solve(&b), x);
        assert!((c.inverse() * a - SMatrix::<f64, P, P>::identity()).amax() < 1e-9);
        assert!((c.lower_inverse() * l - SMatrix::<f64, P, P>::identity()).amax() < 1e-9);
    }

    #[test]
    fn factor_solves_and_inverse_on_both_sides_of_by_rows() {
        solves::<5>();
        solves::<BY_ROWS>();
        solves::<20>();
    }

    #[test]
    fn the_two_forward_orders_agree_bit_for_bit() {
        let c = Cholesky::new(&spd::<20>()).expect("SPD");
        let b: [f64; 20] = core::array::from_fn(|i| (i as f64 * 1.3).cos());
        let (mut rows, mut columns) = (b, b);
        c.forward_by_rows(&mut rows);
        c.forward_by_columns(&mut columns);
        assert_eq!(rows.map(f64::to_bits), columns.map(f64::to_bits));
    }

    #[test]
    fn refuses_what_is_not_positive_definite() {
        let mut a = spd::<4>();
        a[(2, 2)] = -1.0;
        assert!(Cholesky::new(&a).is_none());
        a[(2, 2)] = f64::NAN;
        assert!(Cholesky::new(&a).is_none());
        // Rank one plus rounding: positive pivots, but singular to working precision.
        let v = SVector::<f64, 4>::from([1.0, 2.0, 3.0, 4.0]);
        let near = v * v.transpose() + SMatrix::identity() * 1e-15;
        assert!(Cholesky::new(&near).is_some());
        assert!(Cholesky::nonsingular(&near).is_none());
        assert!(Cholesky::nonsingular(&spd::<4>()).is_some());
        assert!(Cholesky::diagonal(&SVector::<f64, 3>::from([1.0, 0.0, 2.0])).is_none());
        let d = Cholesky::diagonal(&SVector::<f64, 2>::from([4.0, 9.0])).expect("positive");
        assert_eq!(d.inv_diag(), &SVector::<f64, 2>::from([0.5, 1.0 / 3.0]));
    }
}
