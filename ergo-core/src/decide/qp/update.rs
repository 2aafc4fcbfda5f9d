//! Data updates between solves: new `f` and bounds, new `A` (whole, edited
//! in place, or new values on its pattern), new `H` and `A`. Each validates
//! its data, refactorises what depends on it and keeps the working set.

use nalgebra::{SMatrix, SVector};

use crate::{Real, real};

use super::least_distance::{factor, general_rows, pattern_rows};
use super::scaling::Scaling;
use super::{Info, QpData, QpError, QpSolver};

impl<T: Real, const N: usize, const M: usize> QpSolver<T, N, M> {
    /// Replaces `f` and the bounds, keeping the factorisation and the
    /// working set for a warm start.
    pub fn update_linear(
        &mut self,
        f: &SVector<T, N>,
        lower: &SVector<T, N>,
        upper: &SVector<T, N>,
        row_lower: &SVector<T, M>,
        row_upper: &SVector<T, M>,
    ) -> Result<(), QpError> {
        for i in 0..N {
            if !f[i].is_finite() {
                return Err(QpError::NotFinite(QpData::Linear(i)));
            }
            check_bounds(lower[i], upper[i], QpData::Bound(i))?;
        }
        for i in 0..M {
            check_bounds(row_lower[i], row_upper[i], QpData::RowBound(i))?;
        }
        self.f = *f;
        self.lower = *lower;
        self.upper = *upper;
        self.row_lower = *row_lower;
        self.row_upper = *row_upper;
        self.rescale_linear();
        self.bounded = (0..N).any(|i| lower[i].is_finite() || upper[i].is_finite());
        self.refresh_bound_rows();
        self.info = Info::default();
        Ok(())
    }

    /// The scaled `f` and bounds of the stored ones.
    fn rescale_linear(&mut self) {
        self.scaled = self.scaling.linear_data(
            &self.f,
            (&self.lower, &self.upper),
            (&self.row_lower, &self.row_upper),
        );
    }

    /// Forms `R⁻ᵀ = L⁻¹`, the bound rows of `M`, if a bound on `x` is finite
    /// and they are not formed yet: a problem without bounds never needs
    /// them. For a diagonal `H` they are the kept reciprocals `1 / L_kk`.
    fn refresh_bound_rows(&mut self) {
        if self.bounded && !self.bound_rows_ready {
            if self.diagonal {
                self.bound_rows = SMatrix::from_diagonal(self.chol.inv_diag());
            } else {
                self.bound_rows = self.chol.lower_inverse();
            }
            self.bound_rows_ready = true;
        }
    }

    /// Replaces `H` and `A` and factorises again; the working set is kept
    /// (its factorisation is rebuilt at the next solve).
    pub fn update_matrices(
        &mut self,
        h: &SMatrix<T, N, N>,
        a: &SMatrix<T, M, N>,
    ) -> Result<(), QpError> {
        if let Some((i, j)) = first_not_finite(h) {
            return Err(QpError::NotFinite(QpData::Hessian(i, j)));
        }
        if let Some((i, j)) = first_not_finite(a) {
            return Err(QpError::NotFinite(QpData::Rows(i, j)));
        }
        let scale = h.as_slice().iter().fold(T::zero(), |m, x| m.max(x.abs()));
        let sym_tol = T::default_epsilon() * real(64.0) * scale.max(T::one());
        for i in 0..N {
            for j in i + 1..N {
                if (h[(i, j)] - h[(j, i)]).abs() > sym_tol {
                    return Err(QpError::NotSymmetric(QpData::Hessian(i, j)));
                }
            }
        }
        let sym = SMatrix::<T, N, N>::from_fn(|i, j| (h[(i, j)] + h[(j, i)]) * real(0.5));
        let diagonal = (0..N).all(|j| (0..N).all(|i| i == j || sym[(i, j)] == T::zero()));
        let (scaling, scaled) =
            Scaling::equilibrate(&sym, a, &self.f, self.settings.equilibration_passes);
        let diag = (0..N).fold(T::zero(), |m, i| m.max(scaled[(i, i)].abs()));
        // Positive definite "enough": every Cholesky pivot above the pivot
        // tolerance times the largest diagonal entry; otherwise proximal.
        let definite = factor(&scaled, diagonal)
            .filter(|c| c.pivots_above(self.settings.pivot_tolerance * diag));
        let (chol, eps) = match definite {
            Some(c) => (c, T::zero()),
            None => {
                let eps = self.settings.proximal_weight * diag.max(T::one());
                let shifted = scaled + SMatrix::<T, N, N>::identity() * eps;
                (factor(&shifted, diagonal).ok_or(QpError::Indefinite)?, eps)
            }
        };
        self.scaling = scaling;
        self.rescale_linear();
        self.h = sym;
        self.eps = eps;
        self.diagonal = diagonal;
        self.chol = chol;
        self.bound_rows_ready = false;
        self.refresh_bound_rows();
        self.set_rows(a);
        Ok(())
    }

    /// Replaces `A` only, keeping `H` and its factorisation (cheaper than
    /// [`QpSolver::update_matrices`] when only the constraints moved); the
    /// working set is kept.
    pub fn update_rows(&mut self, a: &SMatrix<T, M, N>) -> Result<(), QpError> {
        if let Some((i, j)) = first_not_finite(a) {
            return Err(QpError::NotFinite(QpData::Rows(i, j)));
        }
        self.set_rows(a);
        Ok(())
    }

    /// Edits `A` in place, then proceeds as [`QpSolver::update_rows`]: for a
    /// caller that rewrites some entries each cycle (the hand load rewrites
    /// its contact columns), this saves building and copying a whole
    /// matrix. `edit` gets the current `A`; the working set is kept.
    ///
    /// An edit that leaves a non-finite entry is refused, naming the entry;
    /// as the previous `A` is gone, [`QpSolver::solve`] then answers
    /// [`Status::InvalidData`](super::Status::InvalidData) until the rows are set again. An edit that
    /// keeps `A`'s non-zeros within their pattern keeps the pattern (see
    /// [`Settings::sparse_rows`](super::Settings::sparse_rows)) and rewrites only those entries of `M`.
    ///
    /// ```
    /// use ergo_core::decide::qp::{QpSolver, Settings, Status};
    /// use nalgebra::{Matrix1x2, Matrix2, Vector1, Vector2};
    ///
    /// // min ½‖x‖² − x₀ − x₁  s.t.  x₀ + x₁ ≤ 1, then 2 x₀ + x₁ ≤ 1.
    /// let inf = Vector2::repeat(f64::INFINITY);
    /// let mut qp = QpSolver::<f64, 2, 1>::new(
    ///     &Matrix2::identity(),
    ///     &Vector2::new(-1.0, -1.0),
    ///     &-inf,
    ///     &inf,
    ///     &Matrix1x2::new(1.0, 1.0),
    ///     &Vector1::new(f64::NEG_INFINITY),
    ///     &Vector1::new(1.0),
    ///     Settings::default(),
    /// )?;
    /// qp.edit_rows(|a| a[(0, 0)] = 2.0)?;
    /// assert_eq!(qp.solve(), Status::Solved);
    /// assert!((qp.solution() - Vector2::new(0.2, 0.6)).norm() < 1e-12);
    /// assert!(qp.edit_rows(|a| a[(0, 1)] = f64::NAN).is_err());
    /// assert_eq!(qp.solve(), Status::InvalidData);
    /// # Ok::<(), ergo_core::decide::qp::QpError>(())
    /// ```
    pub fn edit_rows(&mut self, edit: impl FnOnce(&mut SMatrix<T, M, N>)) -> Result<(), QpError> {
        edit(&mut self.a);
        // The common edit keeps the pattern: every non-zero of `A` (a NaN or
        // an infinity counts as one) lies on it when as many of the
        // pattern's entries are non-zero as in all of `A`; the rows of `M`
        // are rewritten on it and those entries checked finite.
        if self.sparse {
            let (inside, finite) = pattern_rows(
                &self.a,
                &self.column_factors(),
                &self.scaling.e,
                &self.pattern,
                &mut self.general_rows,
            );
            if finite && inside == nonzeros(&self.a) {
                self.rows_changed();
                return Ok(());
            }
        }
        if let Some((i, j)) = first_not_finite(&self.a) {
            self.rows_refused = true;
            return Err(QpError::NotFinite(QpData::Rows(i, j)));
        }
        // The pattern grew (or there is none): it is found again.
        if self.sparse {
            self.analyse_rows();
        }
        self.form_rows();
        self.rows_changed();
        Ok(())
    }

    /// New values for the entries of `A` on its kept pattern, `a_ij =
    /// value(i, j)`, the other entries staying zero (Clarabel's `update_A`
    /// on a fixed pattern): with the sparse rows (see
    /// [`QpSolver::sparse_rows`]) `value` is asked for the pattern's entries
    /// only, and nothing else has to be checked; otherwise (and after a
    /// refused edit, which may have left entries off the pattern) for every
    /// entry, as [`QpSolver::edit_rows`] writing all of `A`. The working set
    /// is kept.
    ///
    /// A non-finite value is refused, naming its entry; as `A` is then
    /// partly written, [`QpSolver::solve`] answers [`Status::InvalidData`](super::Status::InvalidData)
    /// until the rows are set again.
    ///
    /// ```
    /// use ergo_core::decide::qp::{QpSolver, Settings, Status};
    /// use nalgebra::{SMatrix, SVector};
    ///
    /// // min ½‖x‖² − Σ x  s.t.  x₀ + x₁ ≤ 1, x₂ ≤ 0.5, x₃ − x₄ ≤ 0.2, …
    /// let mut a = SMatrix::<f64, 3, 12>::zeros();
    /// a[(0, 0)] = 1.0;
    /// a[(0, 1)] = 1.0;
    /// a[(1, 2)] = 1.0;
    /// a[(2, 3)] = 1.0;
    /// a[(2, 4)] = -1.0;
    /// let inf = SVector::<f64, 12>::repeat(f64::INFINITY);
    /// let mut qp = QpSolver::new(
    ///     &SMatrix::identity(),
    ///     &SVector::repeat(-1.0),
    ///     &-inf,
    ///     &inf,
    ///     &a,
    ///     &SVector::repeat(f64::NEG_INFINITY),
    ///     &SVector::from([1.0, 0.5, 0.2]),
    ///     Settings::default(),
    /// )?;
    /// assert!(qp.sparse_rows());
    /// // Twice the first row's weights: 2 x₀ + 2 x₁ ≤ 1.
    /// qp.update_row_values(|i, j| if i == 0 { 2.0 } else { a[(i, j)] })?;
    /// assert_eq!(qp.solve(), Status::Solved);
    /// assert!((qp.solution()[0] - 0.25).abs() < 1e-12);
    /// # Ok::<(), ergo_core::decide::qp::QpError>(())
    /// ```
    pub fn update_row_values(
        &mut self,
        mut value: impl FnMut(usize, usize) -> T,
    ) -> Result<(), QpError> {
        if !self.sparse || self.rows_refused {
            return self.edit_rows(|a| *a = SMatrix::from_fn(&mut value));
        }
        let columns = self.column_factors();
        for (i, row) in self.general_rows.data.0.iter_mut().enumerate() {
            let e = self.scaling.e[i];
            for &k in self.pattern.row(i) {
                let k = usize::from(k);
                let x = value(i, k);
                if !x.is_finite() {
                    self.rows_refused = true;
                    return Err(QpError::NotFinite(QpData::Rows(i, k)));
                }
                self.a.data.0[k][i] = x;
                row[k] = x * e * columns[k];
            }
        }
        self.rows_changed();
        Ok(())
    }

    /// Stores `A`, finds its pattern, forms the rows of `M` and proceeds as
    /// [`QpSolver::rows_changed`].
    fn set_rows(&mut self, a: &SMatrix<T, M, N>) {
        self.a = *a;
        self.analyse_rows();
        self.form_rows();
        self.rows_changed();
    }

    /// Finds the pattern of the stored `A` and whether the products follow
    /// it: `H` diagonal (so that `A R⁻¹` has `A`'s pattern), sparse rows
    /// allowed, and at most a third of `A` non-zero.
    fn analyse_rows(&mut self) {
        self.sparse = false;
        if self.diagonal && self.settings.sparse_rows {
            self.pattern.set(&self.a);
            self.sparse = self.pattern.sparser_than(1, 3);
        }
    }

    /// Forms the rows of `M` of the stored `A`, `(A R⁻¹)ᵀ`: with the sparse
    /// rows on the pattern only (the other entries zero).
    fn form_rows(&mut self) {
        if self.sparse {
            self.general_rows = SMatrix::zeros();
            pattern_rows(
                &self.a,
                &self.column_factors(),
                &self.scaling.e,
                &self.pattern,
                &mut self.general_rows,
            );
        } else {
            general_rows(
                &self.scaling.rows(&self.a),
                &self.chol,
                self.diagonal,
                &mut self.general_columns,
                &mut self.general_rows,
            );
        }
    }

    /// `d_k / L_kk`: what a sparse row's entry `a_ik` is multiplied by
    /// (after `e_i`) to give `(Ã R̃⁻¹)_ik` when `H` is diagonal.
    fn column_factors(&self) -> SVector<T, N> {
        self.scaling.d.component_mul(self.chol.inv_diag())
    }

    /// Refactorises the working set, whose factorisation depends on the
    /// rows of `M`.
    fn rows_changed(&mut self) {
        self.rows_refused = false;
        let kept = self.len;
        self.len = 0;
        self.in_bound = [false; N];
        self.in_row = [false; M];
        let ws = self.ws;
        for &(c, s, eq) in ws.iter().take(kept) {
            let _ = self.push(c, s, eq);
        }
        self.info = Info::default();
    }
}

/// Infinity helpers for a generic scalar.
trait Infinite {
    fn infinity_or_max() -> Self;
    fn neg_infinity_or_min() -> Self;
}

impl<T: Real> Infinite for T {
    fn infinity_or_max() -> Self {
        T::one() / T::zero()
    }
    fn neg_infinity_or_min() -> Self {
        -(T::one() / T::zero())
    }
}

fn check_bounds<T: Real>(lo: T, hi: T, what: QpData) -> Result<(), QpError> {
    if lo.partial_cmp(&lo).is_none()
        || hi.partial_cmp(&hi).is_none()
        || lo == T::infinity_or_max()
        || hi == T::neg_infinity_or_min()
    {
        return Err(QpError::NotFinite(what));
    }
    if lo > hi {
        return Err(QpError::InvertedBounds(what));
    }
    Ok(())
}

/// The first non-finite entry of `m` (column by column), if any. The common
/// all-finite case is one vectorised pass: `x · 0` is zero for every finite
/// `x` and NaN otherwise.
fn first_not_finite<T: Real, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
) -> Option<(usize, usize)> {
    let entries = m.as_slice();
    let (head, tail) = entries.split_at(entries.len() - entries.len() % 4);
    let mut acc = [T::zero(); 4];
    for c in head.chunks_exact(4) {
        for k in 0..4 {
            acc[k] += c[k] * T::zero();
        }
    }
    let rest = tail.iter().fold(T::zero(), |s, &x| s + x * T::zero());
    if (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest == T::zero() {
        return None;
    }
    let k = entries.iter().position(|x| !x.is_finite())?;
    Some((k % R, k / R))
}

/// The number of entries of `m` that are not zero (NaN included), counted
/// in `T` (exact to 2^24 entries in f32) so that it vectorises.
fn nonzeros<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> usize {
    let entries = m.as_slice();
    let (head, tail) = entries.split_at(entries.len() - entries.len() % 4);
    let mut count = [T::zero(); 4];
    for c in head.chunks_exact(4) {
        for k in 0..4 {
            count[k] += if c[k] != T::zero() {
                T::one()
            } else {
                T::zero()
            };
        }
    }
    let head_count: f64 = ((count[0] + count[1]) + (count[2] + count[3]))
        .to_subset()
        .unwrap_or(0.0);
    head_count as usize + tail.iter().filter(|&&x| x != T::zero()).count()
}
