//! The least-distance form of the problem (DAQP step 1): `H = L Lᵀ`,
//! `R = Lᵀ`, the rows of `M = [R⁻¹; A R⁻¹]` and the products with them,
//! the shift `v0 = R⁻ᵀ f` and the way back, `x = R⁻¹ u`.

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::math::Cholesky;

use super::dense::{add_combination, dot};
use super::pattern::{RowPattern, gather_dot};
use super::{Constraint, QpSolver};

impl<T: Real, const N: usize, const M: usize> QpSolver<T, N, M> {
    /// `v0 = R⁻ᵀ f`: `L v0 = f` by forward substitution
    /// ([`Cholesky::forward`]; a scaling when `H` is diagonal).
    pub(super) fn shift_of(&self, f: &SVector<T, N>) -> SVector<T, N> {
        if self.diagonal {
            f.component_mul(self.chol.inv_diag())
        } else {
            self.chol.forward(f)
        }
    }

    /// `x = R⁻¹ u`: `Lᵀ x = u` by back substitution
    /// ([`Cholesky::backward`]; a scaling when `H` is diagonal).
    pub(super) fn primal(&self, u: &SVector<T, N>) -> SVector<T, N> {
        if self.diagonal {
            u.component_mul(self.chol.inv_diag())
        } else {
            self.chol.backward(u)
        }
    }

    /// `m_c · v0`: how far the change of variables moves constraint `c`.
    pub(super) fn shift(&self, c: Constraint) -> T {
        self.row_dot(c, &self.v0.data.0[0])
    }

    /// The indices of the non-zeros of `m_c` if the products with it follow
    /// them (sparse rows, and few non-zeros in this one).
    fn support(&self, c: Constraint) -> Option<&[u16]> {
        if !self.sparse {
            return None;
        }
        match c {
            Constraint::Bound(i) => Some(self.pattern.diagonal(i)),
            Constraint::Row(i) => self.pattern.sparse_row(i),
        }
    }

    /// `m_c · b`, over `m_c`'s non-zeros when it is sparse.
    pub(super) fn row_dot(&self, c: Constraint, b: &[T; N]) -> T {
        match self.support(c) {
            Some(index) => gather_dot(index, self.row(c), b),
            None => dot(self.row(c), b),
        }
    }

    /// `m_a · m_b`, over the non-zeros of the sparser of the two.
    pub(super) fn pair_dot(&self, a: Constraint, b: Constraint) -> T {
        let (ra, rb) = (self.row(a), self.row(b));
        match (self.support(a), self.support(b)) {
            (Some(ia), Some(ib)) if ib.len() < ia.len() => gather_dot(ib, rb, ra),
            (Some(index), _) => gather_dot(index, ra, rb),
            (None, Some(index)) => gather_dot(index, rb, ra),
            (None, None) => dot(ra, rb),
        }
    }

    /// A row of `M = [R⁻¹; A R⁻¹]`: a contiguous column of the stored rows.
    pub(super) fn row(&self, c: Constraint) -> &[T; N] {
        match c {
            Constraint::Bound(i) => &self.bound_rows.data.0[i],
            Constraint::Row(i) => &self.general_rows.data.0[i],
        }
    }
}

/// The Cholesky factor of `H` ([`Cholesky::new`]), or of its diagonal
/// ([`Cholesky::diagonal`]) when `H` is diagonal.
pub(super) fn factor<T: Real, const N: usize>(
    h: &SMatrix<T, N, N>,
    diagonal: bool,
) -> Option<Cholesky<T, N>> {
    if diagonal {
        Cholesky::diagonal(&h.diagonal())
    } else {
        Cholesky::new(h)
    }
}

/// The rows of `Ã R̃⁻¹` for a diagonal `R̃`, `a_ik e_i (d_k / L_kk)` with
/// `columns[k] = d_k / L_kk`, on `A`'s pattern (into `rows`, transposed;
/// the other entries are left as they are). Returns how many of the
/// pattern's entries of `A` are non-zero, and whether they are all finite.
pub(super) fn pattern_rows<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, M, N>,
    columns: &SVector<T, N>,
    e: &SVector<T, M>,
    pattern: &RowPattern<M, N>,
    rows: &mut SMatrix<T, N, M>,
) -> (usize, bool) {
    let mut nonzeros = 0;
    let mut check = T::zero();
    for (i, row) in rows.data.0.iter_mut().enumerate() {
        for &k in pattern.row(i) {
            let k = usize::from(k);
            let x = a.data.0[k][i];
            nonzeros += usize::from(x != T::zero());
            check += x * T::zero();
            row[k] = x * e[i] * columns[k];
        }
    }
    (nonzeros, check == T::zero())
}

/// `A R⁻¹ = A L⁻ᵀ` into `columns` and its transpose into `rows`, without
/// forming the inverse (multiplying by the kept `1 / L_kk`). For a diagonal `L` it
/// is `A` with column `k` scaled by `1 / L_kk`. Otherwise `X Lᵀ = A` is
/// solved column by column, `x_j = (a_j − Σ_{k<j} L_jk x_k) / L_jj`, in
/// place on a copy of `A`, four columns per pass ([`add_combination`]).
pub(super) fn general_rows<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, M, N>,
    chol: &Cholesky<T, N>,
    diagonal: bool,
    columns: &mut SMatrix<T, M, N>,
    rows: &mut SMatrix<T, N, M>,
) {
    let (l, inv_diag) = (chol.l(), chol.inv_diag());
    if diagonal {
        for (j, (column, source)) in columns.data.0.iter_mut().zip(&a.data.0).enumerate() {
            let scale = inv_diag[j];
            for (c, &x) in column.iter_mut().zip(source) {
                *c = x * scale;
            }
        }
    } else {
        *columns = *a;
        let solved = &mut columns.data.0;
        for j in 0..N {
            // Row j of L left of the diagonal, negated: x_j += Σ_k (−L_jk) x_k.
            let weights: [T; N] =
                core::array::from_fn(|k| if k < j { -l[(j, k)] } else { T::zero() });
            let (done, rest) = solved.split_at_mut(j);
            let xj = &mut rest[0];
            add_combination(xj, done, &weights[..j]);
            let scale = inv_diag[j];
            for x in xj.iter_mut() {
                *x *= scale;
            }
        }
    }
    rows.tr_copy_from(columns);
}
