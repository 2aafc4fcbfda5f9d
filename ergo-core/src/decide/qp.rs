//! An allocation-free dual active-set solver for small dense convex QPs.
//!
//! ```text
//! minimise    ½ xᵀ H x + fᵀ x
//! subject to  l ≤ x ≤ u,   b_l ≤ A x ≤ b_u
//! ```
//!
//! with `H` symmetric positive semidefinite (N×N), `A` M×N, two-sided rows
//! (equalities as `b_l = b_u`) and infinite bounds allowed.
//!
//! # Method
//!
//! The method is DAQP's (Arnström, Bemporad & Axehill, "A dual active-set
//! solver for embedded quadratic programming using recursive LDLᵀ updates",
//! IEEE TAC 67(8), 2022), written anew for fixed sizes:
//!
//! 1. With `H = Rᵀ R` (Cholesky) and `v = R x + R⁻ᵀ f` the problem becomes
//!    the least-distance problem `min ½‖v‖²` subject to `d_l ≤ M v ≤ d_u`,
//!    `M = [R⁻¹; A R⁻¹]`, `d = b + M R⁻ᵀ f`.
//! 2. Its dual, `min ½ λᵀ M_W M_Wᵀ λ + dᵀλ` over the multipliers of a
//!    working set `W` with the right signs, is solved by a primal active-set
//!    method: the equality-constrained dual optimum `λ*` comes from an `LDLᵀ`
//!    factorisation of `M_W M_Wᵀ` that is updated, not rebuilt, when one
//!    constraint joins or leaves `W`. If `λ*` has the right signs, the
//!    primal point `v = −M_Wᵀ λ*` is checked and the most violated
//!    constraint joins `W`; otherwise the dual step stops at the first
//!    multiplier that reaches zero and that constraint leaves `W`.
//! 3. A constraint that joins linearly dependent on `W` gives a null
//!    direction of the dual: the step along it either frees a constraint of
//!    `W` or proves the problem **infeasible** (the dual is unbounded); the
//!    constraints of that certificate are reported.
//! 4. **Semidefinite `H`**: when `H` is not positive definite the solver runs
//!    proximal-point outer iterations, `H + εI` with the linear term
//!    `f − ε x_k`, warm-started, until `‖x_{k+1} − x_k‖∞ ≤ τ (1 + ‖x‖∞)`.
//!    or until a step no longer shrinks (the rounding floor: with ε small,
//!    `R⁻¹` is large and `x` carries its rounding). Each step is a strictly
//!    convex QP; the fixed point is a solution of the original problem, so ε
//!    affects the iteration count, not the accuracy (the stopping test does).
//!
//! # Setup
//!
//! `R⁻¹` is never formed: the rows `A R⁻¹` come from the triangular solve
//! `X Lᵀ = A` (`L = Rᵀ`), `R⁻ᵀ f` and `x = R⁻¹ (v − v0)` from
//! substitutions with `L`, and the constraint values of each iterate from
//! `M` (`A x = (A R⁻¹)(R x)`, one product by the columns of a stored
//! `A R⁻¹`), so that `x` is formed once per solve unless bounds on it need
//! checking. `M`'s rows are stored too (transposed), for the dot products of
//! the working set's factorisation. The bound rows `R⁻¹` (as
//! `L⁻¹`) are formed only when a bound on `x` is finite. A diagonal `H` is
//! detected once: `L` is its square roots and `A R⁻¹` a scaling of `A`'s
//! columns.
//!
//! **Sparse rows.** With a diagonal `H`, `A R⁻¹` has `A`'s non-zero pattern;
//! when at most a third of `A` is non-zero (the hand-load QP's friction rows
//! have two entries each), the pattern is kept and the dot products with
//! rows of a quarter of `N` non-zeros or fewer visit only those (in the
//! working set's factorisation and the row values of each iterate), and a
//! bound row is its one entry `1 / L_ii`. Denser rows keep the vectorised
//! dense products, and so do the sums over rows (the primal point, the
//! dual residual): scattering a sparse row's few entries into a sum, loads
//! and stores at addresses known only at run time, measured slower on
//! x86-64 than the dense axpy. See [`Settings::sparse_rows`].
//!
//! Updates: [`QpSolver::update_linear`] (new `f` and bounds, factors kept),
//! [`QpSolver::update_rows`] (new `A`, `H`'s factor kept),
//! [`QpSolver::edit_rows`] (the same, `A` edited in place),
//! [`QpSolver::update_row_values`] (new values on `A`'s pattern) and
//! [`QpSolver::update_matrices`] (new `H` and `A`). Each keeps the working
//! set, and a solve warm-starts from it; [`QpSolver::reset`] drops it for a
//! cold solve. Every loop has a cap; the solver never panics on bad data:
//! construction and updates validate the data ([`QpError`]), and
//! [`QpSolver::solve`] always ends in a [`Status`] with an [`Info`].
//!
//! ```
//! use ergo_core::decide::qp::{QpSolver, Settings, Status};
//! use nalgebra::{Matrix1x2, Matrix2, Vector1, Vector2};
//!
//! // min ½(x₀² + x₁²) − x₀ − x₁  s.t.  x₀ + x₁ ≤ 1,  0 ≤ x ≤ 10
//! let mut qp = QpSolver::<f64, 2, 1>::new(
//!     &Matrix2::identity(),
//!     &Vector2::new(-1.0, -1.0),
//!     &Vector2::zeros(),
//!     &Vector2::repeat(10.0),
//!     &Matrix1x2::new(1.0, 1.0),
//!     &Vector1::new(f64::NEG_INFINITY),
//!     &Vector1::new(1.0),
//!     Settings::default(),
//! )?;
//! assert_eq!(qp.solve(), Status::Solved);
//! assert!((qp.solution() - Vector2::new(0.5, 0.5)).norm() < 1e-12);
//! assert_eq!(qp.info().working_set, 1);
//! # Ok::<(), ergo_core::decide::qp::QpError>(())
//! ```

use core::fmt;

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::math::linalg::cholesky;
use crate::real;

mod pattern;

use pattern::{RowPattern, gather_dot};

/// Solver settings; [`Settings::default`] picks values for the scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings<T> {
    /// A constraint counts as satisfied when violated by at most this.
    pub primal_tolerance: T,
    /// A multiplier counts as having the right sign down to minus this.
    pub dual_tolerance: T,
    /// A new constraint is linearly dependent on the working set when its
    /// pivot is below this times its squared norm.
    pub pivot_tolerance: T,
    /// Cap on active-set iterations per solve (over all proximal steps).
    pub max_iterations: usize,
    /// Proximal weight ε, relative to the largest diagonal entry of `H`,
    /// used when `H` is only semidefinite.
    pub proximal_weight: T,
    /// Proximal iterations stop when a step moves x by at most this, relative.
    pub proximal_tolerance: T,
    /// Cap on proximal iterations.
    pub max_proximal_iterations: usize,
    /// Whether products with the rows of `A` visit only their non-zeros when
    /// that pays: `H` diagonal (so that `A R⁻¹` keeps `A`'s pattern) and at
    /// most a third of `A` non-zero. The results agree with the dense
    /// products to rounding.
    pub sparse_rows: bool,
}

impl<T: Real> Default for Settings<T> {
    /// f64: primal 1e-10, dual 1e-12, pivot 1e-12, proximal ε 1e-6 with
    /// step tolerance 1e-12. f32: 1e-5, 1e-6, 1e-6, ε 1e-3, 1e-6. Caps:
    /// 1000 iterations, 2000 proximal iterations.
    fn default() -> Self {
        let double = T::default_epsilon() < real(1e-10);
        let pick = |a: f64, b: f64| real::<T>(if double { a } else { b });
        Self {
            primal_tolerance: pick(1e-10, 1e-5),
            dual_tolerance: pick(1e-12, 1e-6),
            pivot_tolerance: pick(1e-12, 1e-6),
            max_iterations: 1000,
            proximal_weight: pick(1e-6, 1e-3),
            proximal_tolerance: pick(1e-12, 1e-6),
            max_proximal_iterations: 2000,
            sparse_rows: true,
        }
    }
}

impl<T: Real> Settings<T> {
    /// Checks that tolerances are finite and positive and caps non-zero.
    pub fn validate(&self) -> Result<(), QpError> {
        let checks = [
            (self.primal_tolerance, "primal_tolerance"),
            (self.dual_tolerance, "dual_tolerance"),
            (self.pivot_tolerance, "pivot_tolerance"),
            (self.proximal_weight, "proximal_weight"),
            (self.proximal_tolerance, "proximal_tolerance"),
        ];
        for (v, name) in checks {
            if !(v > T::zero() && v.is_finite()) {
                return Err(QpError::BadSetting(name));
            }
        }
        if self.max_iterations == 0 {
            return Err(QpError::BadSetting("max_iterations"));
        }
        if self.max_proximal_iterations == 0 {
            return Err(QpError::BadSetting("max_proximal_iterations"));
        }
        Ok(())
    }
}

/// The problem data a [`QpError`] refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpData {
    /// `H[(i, j)]`.
    Hessian(usize, usize),
    /// `f[i]`.
    Linear(usize),
    /// `A[(i, j)]`.
    Rows(usize, usize),
    /// The bounds of `x[i]`.
    Bound(usize),
    /// The bounds of row `i` of `A x`.
    RowBound(usize),
}

/// Why the solver refused problem data or settings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum QpError {
    /// NaN or an infinite value where a finite one is needed.
    NotFinite(QpData),
    /// A lower bound above its upper bound.
    InvertedBounds(QpData),
    /// `H` is not symmetric at this entry.
    NotSymmetric(QpData),
    /// `H` has a negative eigenvalue (Cholesky of `H + εI` failed).
    Indefinite,
    /// A setting is out of range.
    BadSetting(&'static str),
}

impl fmt::Display for QpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            QpError::NotFinite(d) => write!(f, "{d:?} is not finite"),
            QpError::InvertedBounds(d) => write!(f, "{d:?}: lower bound above upper bound"),
            QpError::NotSymmetric(d) => write!(f, "H is not symmetric at {d:?}"),
            QpError::Indefinite => f.write_str("H is indefinite"),
            QpError::BadSetting(s) => write!(f, "setting `{s}` is out of range"),
        }
    }
}

impl core::error::Error for QpError {}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum Status {
    /// Not solved yet.
    #[default]
    Unsolved,
    /// Optimal to the tolerances (after proximal iterations, the final primal
    /// residual is checked too).
    Solved,
    /// No point satisfies the constraints; see [`QpSolver::infeasible_set`].
    Infeasible,
    /// The iteration cap was reached.
    MaxIterations,
    /// The proximal iterations did not settle within their cap.
    MaxProximalIterations,
    /// A factorisation broke down (e.g. rounding made a pivot negative).
    NumericalError,
    /// The last [`QpSolver::edit_rows`] or [`QpSolver::update_row_values`]
    /// left a non-finite entry in `A`: there is no problem to solve until
    /// the rows are set again.
    InvalidData,
}

/// A constraint of the problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Constraint {
    /// The bounds of `x[i]`.
    Bound(usize),
    /// Row `i` of `A x`.
    Row(usize),
}

/// Statistics of the last solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Info<T> {
    /// How it ended.
    pub status: Status,
    /// Active-set iterations.
    pub iterations: usize,
    /// Proximal iterations (1 when `H` is positive definite).
    pub proximal_iterations: usize,
    /// Constraints in the final working set.
    pub working_set: usize,
    /// Largest constraint violation of the solution.
    pub primal_residual: T,
    /// `‖H x + f + Σ λ a‖∞`, the stationarity residual.
    pub dual_residual: T,
    /// `½ xᵀ H x + fᵀ x`.
    pub objective: T,
}

impl<T: Real> Default for Info<T> {
    fn default() -> Self {
        Self {
            status: Status::Unsolved,
            iterations: 0,
            proximal_iterations: 0,
            working_set: 0,
            primal_residual: T::zero(),
            dual_residual: T::zero(),
            objective: T::zero(),
        }
    }
}

/// The solver and its workspace: problem data, factorisations, working set.
///
/// Everything is fixed-size; no field borrows or allocates, so the solver
/// can live in a `static` (e.g. through `static_cell`).
#[derive(Clone, Debug)]
pub struct QpSolver<T, const N: usize, const M: usize> {
    settings: Settings<T>,
    h: SMatrix<T, N, N>,
    f: SVector<T, N>,
    a: SMatrix<T, M, N>,
    lower: SVector<T, N>,
    upper: SVector<T, N>,
    row_lower: SVector<T, M>,
    row_upper: SVector<T, M>,
    /// `H (+ εI) = L Lᵀ`, `R = Lᵀ`: the lower Cholesky factor, and the
    /// reciprocals of its diagonal (the substitutions multiply by them).
    chol: SMatrix<T, N, N>,
    chol_inv_diag: SVector<T, N>,
    /// The rows of `M = [R⁻¹; A R⁻¹]` stored as columns, for contiguous
    /// access: `R⁻ᵀ = L⁻¹` (formed only when some bound on `x` is finite,
    /// see `bound_rows_ready`) and `(A R⁻¹)ᵀ`.
    bound_rows: SMatrix<T, N, N>,
    general_rows: SMatrix<T, N, M>,
    /// `A R⁻¹` itself, so that the values of all rows at an iterate,
    /// `(A R⁻¹) u`, are one product by contiguous columns.
    general_columns: SMatrix<T, M, N>,
    /// Whether some bound on `x` is finite.
    bounded: bool,
    /// Whether the last [`QpSolver::edit_rows`] or
    /// [`QpSolver::update_row_values`] was refused (`A` then holds the
    /// refused values, and nothing is solved until they are replaced).
    rows_refused: bool,
    /// Whether `bound_rows` holds `L⁻¹` of the current factor.
    bound_rows_ready: bool,
    /// Proximal weight ε, zero when `H` is positive definite.
    eps: T,
    /// Whether `H` is diagonal (then so are `R` and `R⁻¹`).
    diagonal: bool,
    /// The non-zeros of `A`'s rows, kept while `H` is diagonal and
    /// `settings.sparse_rows` is set.
    pattern: RowPattern<M, N>,
    /// Whether the products with `M`'s rows follow `pattern` (each bound row
    /// is then one entry, `1 / L_ii`); `general_columns` is not formed.
    sparse: bool,
    /// `v0 = R⁻ᵀ f` of the current solve.
    v0: SVector<T, N>,
    /// The signed shifted bound `b_i` of each working-set entry (see
    /// `signed_bound`), cached when the entry joins or `v0` changes.
    ws_bound: SVector<T, N>,
    /// `L⁻¹ b` for `b_i = −ws_bound[i]`: the forward half of the dual
    /// solve, extended by each push instead of recomputed each iteration.
    fwd: SVector<T, N>,
    /// Whether each constraint is in the working set.
    in_bound: [bool; N],
    in_row: [bool; M],
    /// The working set: constraint, sign (+1 upper, −1 lower), equality.
    ws: [(Constraint, T, bool); N],
    len: usize,
    /// `LDLᵀ` of the signed `M_W M_Wᵀ`: the unit lower `L` and `D⁻¹` (the
    /// reciprocal pivots, so that each solve multiplies).
    l: SMatrix<T, N, N>,
    d_inv: SVector<T, N>,
    lambda: SVector<T, N>,
    x: SVector<T, N>,
    infeasible: [Constraint; N],
    infeasible_len: usize,
    info: Info<T>,
}

impl<T: Real, const N: usize, const M: usize> QpSolver<T, N, M> {
    /// Validates and factorises a problem. `N` variables, `M` general rows.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        h: &SMatrix<T, N, N>,
        f: &SVector<T, N>,
        lower: &SVector<T, N>,
        upper: &SVector<T, N>,
        a: &SMatrix<T, M, N>,
        row_lower: &SVector<T, M>,
        row_upper: &SVector<T, M>,
        settings: Settings<T>,
    ) -> Result<Self, QpError> {
        settings.validate()?;
        let mut s = Self {
            settings,
            h: *h,
            f: *f,
            a: *a,
            lower: *lower,
            upper: *upper,
            row_lower: *row_lower,
            row_upper: *row_upper,
            chol: SMatrix::zeros(),
            chol_inv_diag: SVector::zeros(),
            bound_rows: SMatrix::zeros(),
            general_rows: SMatrix::zeros(),
            general_columns: SMatrix::zeros(),
            bounded: false,
            rows_refused: false,
            bound_rows_ready: false,
            eps: T::zero(),
            diagonal: false,
            pattern: RowPattern::empty(),
            sparse: false,
            v0: SVector::zeros(),
            ws_bound: SVector::zeros(),
            fwd: SVector::zeros(),
            in_bound: [false; N],
            in_row: [false; M],
            ws: [(Constraint::Bound(0), T::one(), false); N],
            len: 0,
            l: SMatrix::identity(),
            d_inv: SVector::zeros(),
            lambda: SVector::zeros(),
            x: SVector::zeros(),
            infeasible: [Constraint::Bound(0); N],
            infeasible_len: 0,
            info: Info::default(),
        };
        s.update_matrices(h, a)?;
        s.update_linear(f, lower, upper, row_lower, row_upper)?;
        Ok(s)
    }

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
        self.bounded = (0..N).any(|i| lower[i].is_finite() || upper[i].is_finite());
        self.refresh_bound_rows();
        self.info = Info::default();
        Ok(())
    }

    /// Forms `R⁻ᵀ = L⁻¹`, the bound rows of `M`, if a bound on `x` is finite
    /// and they are not formed yet: a problem without bounds never needs
    /// them. For a diagonal `H` they are the kept reciprocals `1 / L_kk`.
    fn refresh_bound_rows(&mut self) {
        if self.bounded && !self.bound_rows_ready {
            if self.diagonal {
                self.bound_rows = SMatrix::from_diagonal(&self.chol_inv_diag);
            } else {
                lower_inverse(&self.chol, &mut self.bound_rows);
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
        let diag = (0..N).fold(T::zero(), |m, i| m.max(sym[(i, i)].abs()));
        // Positive definite "enough": every Cholesky pivot above the pivot
        // tolerance times the largest diagonal entry; otherwise proximal.
        let definite = factor(&sym, diagonal).filter(|l| {
            (0..N).all(|i| l[(i, i)] * l[(i, i)] > self.settings.pivot_tolerance * diag)
        });
        let (chol, eps) = match definite {
            Some(l) => (l, T::zero()),
            None => {
                let eps = self.settings.proximal_weight * diag.max(T::one());
                let shifted = sym + SMatrix::<T, N, N>::identity() * eps;
                (factor(&shifted, diagonal).ok_or(QpError::Indefinite)?, eps)
            }
        };
        self.h = sym;
        self.eps = eps;
        self.diagonal = diagonal;
        self.chol = chol;
        self.chol_inv_diag = chol.diagonal().map(|d| T::one() / d);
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
    /// [`Status::InvalidData`] until the rows are set again. An edit that
    /// keeps `A`'s non-zeros within their pattern keeps the pattern (see
    /// [`Settings::sparse_rows`]) and rewrites only those entries of `M`.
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
                &self.chol_inv_diag,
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
    /// partly written, [`QpSolver::solve`] answers [`Status::InvalidData`]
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
        let inv_diag = &self.chol_inv_diag;
        for (i, row) in self.general_rows.data.0.iter_mut().enumerate() {
            for &k in self.pattern.row(i) {
                let k = usize::from(k);
                let x = value(i, k);
                if !x.is_finite() {
                    self.rows_refused = true;
                    return Err(QpError::NotFinite(QpData::Rows(i, k)));
                }
                self.a.data.0[k][i] = x;
                row[k] = x * inv_diag[k];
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
                &self.chol_inv_diag,
                &self.pattern,
                &mut self.general_rows,
            );
        } else {
            general_rows(
                &self.a,
                &self.chol,
                &self.chol_inv_diag,
                self.diagonal,
                &mut self.general_columns,
                &mut self.general_rows,
            );
        }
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

    /// Whether the products with the rows of `A` visit only their non-zeros
    /// (see [`Settings::sparse_rows`]). Decided when `A` is set; an
    /// [`QpSolver::edit_rows`] that leaves the pattern decides again.
    pub fn sparse_rows(&self) -> bool {
        self.sparse
    }

    /// The settings.
    pub fn settings(&self) -> &Settings<T> {
        &self.settings
    }

    /// The problem data: `H`, `f`, `l`, `u`, `A`, `b_l`, `b_u`.
    #[allow(clippy::type_complexity)]
    pub fn problem(
        &self,
    ) -> (
        &SMatrix<T, N, N>,
        &SVector<T, N>,
        &SVector<T, N>,
        &SVector<T, N>,
        &SMatrix<T, M, N>,
        &SVector<T, M>,
        &SVector<T, M>,
    ) {
        (
            &self.h,
            &self.f,
            &self.lower,
            &self.upper,
            &self.a,
            &self.row_lower,
            &self.row_upper,
        )
    }

    /// The solution of the last solve.
    pub fn solution(&self) -> &SVector<T, N> {
        &self.x
    }

    /// Statistics of the last solve.
    pub fn info(&self) -> &Info<T> {
        &self.info
    }

    /// The constraints that certify infeasibility after [`Status::Infeasible`].
    pub fn infeasible_set(&self) -> &[Constraint] {
        &self.infeasible[..self.infeasible_len]
    }

    /// The multipliers of the final working set: each constraint with its
    /// multiplier, positive at an upper bound, negative at a lower one, such
    /// that `H x + f + Σ λ_i a_i = 0`.
    pub fn multipliers(&self) -> impl Iterator<Item = (Constraint, T)> + '_ {
        (0..self.len).map(|i| (self.ws[i].0, self.lambda[i] * self.ws[i].1))
    }

    /// Drops the working set: the next solve starts cold.
    pub fn reset(&mut self) {
        self.len = 0;
        self.in_bound = [false; N];
        self.in_row = [false; M];
    }

    fn bounds(&self, c: Constraint) -> (T, T) {
        match c {
            Constraint::Bound(i) => (self.lower[i], self.upper[i]),
            Constraint::Row(i) => (self.row_lower[i], self.row_upper[i]),
        }
    }

    /// `v0 = R⁻ᵀ f`: `L v0 = f` by forward substitution (a scaling when `H`
    /// is diagonal).
    fn shift_of(&self, f: &SVector<T, N>) -> SVector<T, N> {
        let (l, inv) = (&self.chol, &self.chol_inv_diag);
        if self.diagonal {
            return f.component_mul(inv);
        }
        // Full fixed-length columns (their zeros above the diagonal change
        // nothing), with the diagonal entry restored after each axpy.
        let mut y = *f;
        for k in 0..N {
            let yk = y[k] * inv[k];
            if yk != T::zero() {
                y.axpy(-yk, &l.column(k), T::one());
            }
            y[k] = yk;
        }
        y
    }

    /// `x = R⁻¹ u`: `Lᵀ x = u` by back substitution ([`take_off_above`]; a
    /// scaling when `H` is diagonal).
    fn primal(&self, u: &SVector<T, N>) -> SVector<T, N> {
        let (l, inv) = (&self.chol, &self.chol_inv_diag);
        if self.diagonal {
            return u.component_mul(inv);
        }
        let mut x = *u;
        for k in (0..N).rev() {
            x[k] *= inv[k];
            take_off_above(&mut x, l, k);
        }
        x
    }

    /// `m_c · v0`: how far the change of variables moves constraint `c`.
    fn shift(&self, c: Constraint) -> T {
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
    fn row_dot(&self, c: Constraint, b: &[T; N]) -> T {
        match self.support(c) {
            Some(index) => gather_dot(index, self.row(c), b),
            None => dot(self.row(c), b),
        }
    }

    /// `m_a · m_b`, over the non-zeros of the sparser of the two.
    fn pair_dot(&self, a: Constraint, b: Constraint) -> T {
        let (ra, rb) = (self.row(a), self.row(b));
        match (self.support(a), self.support(b)) {
            (Some(ia), Some(ib)) if ib.len() < ia.len() => gather_dot(ib, rb, ra),
            (Some(index), _) => gather_dot(index, ra, rb),
            (None, Some(index)) => gather_dot(index, rb, ra),
            (None, None) => dot(ra, rb),
        }
    }

    /// A row of `M = [R⁻¹; A R⁻¹]`: a contiguous column of the stored rows.
    fn row(&self, c: Constraint) -> &[T; N] {
        match c {
            Constraint::Bound(i) => &self.bound_rows.data.0[i],
            Constraint::Row(i) => &self.general_rows.data.0[i],
        }
    }

    /// The signed shifted bound `b` of working-set entry `i`: `s m·v ≤ b`.
    fn signed_bound(&self, i: usize) -> T {
        self.ws_bound[i]
    }

    /// Computes `b = (u or −l) + s m_c·v0` for the constraint `c` with sign `s`.
    fn bound_of(&self, c: Constraint, s: T) -> T {
        let (lo, hi) = self.bounds(c);
        let b = if s > T::zero() { hi } else { -lo };
        b + s * self.shift(c)
    }

    fn in_working_set(&self, c: Constraint) -> bool {
        match c {
            Constraint::Bound(i) => self.in_bound[i],
            Constraint::Row(i) => self.in_row[i],
        }
    }

    fn mark(&mut self, c: Constraint, member: bool) {
        match c {
            Constraint::Bound(i) => self.in_bound[i] = member,
            Constraint::Row(i) => self.in_row[i] = member,
        }
    }

    /// Appends a constraint to the working set and its factorisation; returns
    /// `Err(y)` with `y = L⁻¹ c` (and leaves `W` unchanged) if it is
    /// linearly dependent on `W`.
    fn push(&mut self, c: Constraint, s: T, eq: bool) -> Result<(), SVector<T, N>> {
        let n = self.len;
        let mut y = SVector::<T, N>::zeros();
        for i in 0..n {
            let (ci, si, _) = self.ws[i];
            y[i] = self.pair_dot(ci, c) * (si * s);
        }
        self.forward_solve(&mut y);
        if n >= N {
            return Err(y);
        }
        // The new row of L, `y_i / d_i`, stored ahead: row n is outside the
        // factorisation until `len` grows, so a refusal leaves it unused.
        let norm = self.pair_dot(c, c);
        let mut d = norm;
        for i in 0..n {
            let lni = y[i] * self.d_inv[i];
            d -= y[i] * lni;
            self.l[(n, i)] = lni;
        }
        if !(d > self.settings.pivot_tolerance * norm) {
            return Err(y);
        }
        self.l[(n, n)] = T::one();
        self.d_inv[n] = T::one() / d;
        self.ws[n] = (c, s, eq);
        self.ws_bound[n] = self.bound_of(c, s);
        self.fwd[n] = self.forward_entry(n);
        self.lambda[n] = T::zero();
        self.len = n + 1;
        self.mark(c, true);
        Ok(())
    }

    /// Removes working-set entry `i` and refactorises the entries after it.
    fn remove(&mut self, i: usize) {
        let n = self.len;
        self.mark(self.ws[i].0, false);
        for k in i..n - 1 {
            self.ws[k] = self.ws[k + 1];
            self.lambda[k] = self.lambda[k + 1];
        }
        self.len = i;
        let ws = self.ws;
        let lambda = self.lambda;
        for w in &ws[i..n - 1] {
            self.mark(w.0, false);
        }
        for k in i..n - 1 {
            let (c, s, eq) = ws[k];
            if self.push(c, s, eq).is_err() {
                // A subset of an independent set is independent; only
                // rounding can bring us here.
                self.len = k;
                return;
            }
            self.lambda[k] = lambda[k];
        }
    }

    /// `p = −L⁻ᵀ D⁻¹ y` for `y = L⁻¹ m_c` of a dependent constraint: minus
    /// the coefficients of `m_c` in the working set's rows.
    fn null_direction(&self, y: SVector<T, N>) -> SVector<T, N> {
        -self.back_solve(&y)
    }

    /// Entry `i` of `L⁻¹ b`, `b_i = −ws_bound[i]`, from the entries before it.
    fn forward_entry(&self, i: usize) -> T {
        let mut v = -self.ws_bound[i];
        for k in 0..i {
            v -= self.l[(i, k)] * self.fwd[k];
        }
        v
    }

    /// Solves `L D Lᵀ x = b` over the working set.
    fn ldl_solve(&self, b: &SVector<T, N>) -> SVector<T, N> {
        let mut y = *b;
        self.forward_solve(&mut y);
        self.back_solve(&y)
    }

    /// Solves `L y = b` in place over the working set (`L` unit lower), by
    /// columns: once `y_k` is final it is taken off the entries below it
    /// (the same operations, in the same order, as by rows, on contiguous
    /// memory, skipping zeros).
    fn forward_solve(&self, y: &mut SVector<T, N>) {
        let n = self.len;
        for k in 0..n {
            let yk = y[k];
            if yk != T::zero() {
                let below = &self.l.data.0[k][k + 1..n];
                for (yi, &lik) in y.as_mut_slice()[k + 1..n].iter_mut().zip(below) {
                    *yi -= lik * yk;
                }
            }
        }
    }

    /// Solves `D Lᵀ x = y` over the working set (zero beyond it).
    fn back_solve(&self, y: &SVector<T, N>) -> SVector<T, N> {
        let n = self.len;
        let mut x = SVector::<T, N>::zeros();
        for i in 0..n {
            x[i] = y[i] * self.d_inv[i];
        }
        for k in (1..n).rev() {
            take_off_above(&mut x, &self.l, k);
        }
        x
    }

    /// Solves the problem, warm-starting from the previous working set. A
    /// warm start that breaks down numerically (a working set left
    /// ill-conditioned by new data) is retried once from an empty one.
    pub fn solve(&mut self) -> Status {
        if self.rows_refused {
            self.info = Info {
                status: Status::InvalidData,
                ..Info::default()
            };
            return Status::InvalidData;
        }
        let warm = self.len > 0;
        let status = self.solve_from_working_set(0);
        if warm && status == Status::NumericalError {
            let spent = self.info.iterations;
            self.reset();
            return self.solve_from_working_set(spent);
        }
        status
    }

    /// One solve from the current working set; `spent` iterations count
    /// against the cap already.
    fn solve_from_working_set(&mut self, spent: usize) -> Status {
        self.infeasible_len = 0;
        let mut info = Info {
            iterations: spent,
            ..Info::default()
        };
        let mut x_prev = self.x;
        let mut status = Status::MaxProximalIterations;
        let mut last_step = T::zero();
        let outer = if self.eps > T::zero() {
            self.settings.max_proximal_iterations
        } else {
            1
        };
        for k in 0..outer {
            info.proximal_iterations = k + 1;
            let f = self.f - x_prev * self.eps;
            let inner = self.solve_inner(&f, &mut info.iterations);
            if inner != Status::Solved {
                status = inner;
                break;
            }
            if self.eps == T::zero() {
                status = Status::Solved;
                break;
            }
            let step = (self.x - x_prev).amax();
            x_prev = self.x;
            // Converged, or stalled at the rounding floor: the steps of the
            // proximal iteration shrink geometrically until rounding.
            let stalled = k >= 2 && step >= last_step;
            if step <= self.settings.proximal_tolerance * (T::one() + self.x.amax()) || stalled {
                status = Status::Solved;
                break;
            }
            last_step = step;
        }
        info.working_set = self.len;
        let ax = self.finish(&mut info);
        if status == Status::Solved && self.eps > T::zero() && !self.within_tolerance(&info, &ax) {
            status = Status::NumericalError;
        }
        info.status = status;
        self.info = info;
        status
    }

    /// One strictly convex solve with linear term `f`.
    fn solve_inner(&mut self, f: &SVector<T, N>, iterations: &mut usize) -> Status {
        // v0 = R⁻ᵀ f; the shifts m_c · v0 are needed only for the working set.
        let v0 = self.shift_of(f);
        self.v0 = v0;
        for i in 0..self.len {
            let (c, s, _) = self.ws[i];
            self.ws_bound[i] = self.bound_of(c, s);
        }
        for i in 0..self.len {
            self.fwd[i] = self.forward_entry(i);
        }
        if !self.prepare_working_set() {
            return Status::Infeasible;
        }
        let tol_p = self.settings.primal_tolerance;
        let tol_d = self.settings.dual_tolerance;
        // The last primal point in the LDP variables, `u = R x = v − v0`:
        // `x` itself is formed only when bounds on it need checking.
        let mut last = None;
        loop {
            if *iterations >= self.settings.max_iterations {
                if let Some(u) = last {
                    self.x = self.primal(&u);
                }
                return Status::MaxIterations;
            }
            *iterations += 1;
            let n = self.len;
            let star = self.back_solve(&self.fwd);
            if !star.iter().all(|x| x.is_finite()) {
                return Status::NumericalError;
            }
            let blocking = (0..n)
                .filter(|&i| !self.ws[i].2 && star[i] < -tol_d)
                .map(|i| (i, self.lambda[i] / (self.lambda[i] - star[i])))
                .fold(None, |best: Option<(usize, T)>, (i, t)| match best {
                    Some((_, bt)) if bt <= t => best,
                    _ => Some((i, t)),
                });
            if let Some((i, t)) = blocking {
                for k in 0..n {
                    let l = self.lambda[k];
                    self.lambda[k] = l + (star[k] - l) * t;
                }
                self.remove(i);
                continue;
            }
            self.lambda = star;
            // Primal point v = −Σ λ_i s_i m_i, by dense axpys even for the
            // sparse rows (see the module's notes on sparse rows).
            let mut v = SVector::<T, N>::zeros();
            for i in 0..n {
                let (c, s, _) = self.ws[i];
                let coefficient = self.lambda[i] * s;
                for (vk, &mk) in v.as_mut_slice().iter_mut().zip(self.row(c)) {
                    *vk -= coefficient * mk;
                }
            }
            let u = v - v0;
            last = Some(u);
            if self.bounded {
                self.x = self.primal(&u);
            }
            let Some((c, s)) = self.most_violated(&u, tol_p) else {
                if !self.bounded {
                    self.x = self.primal(&u);
                }
                return Status::Solved;
            };
            // A dependent constraint gives the dual null direction p (p_j = 1
            // for c): step along it until a working-set multiplier reaches
            // zero and drop that constraint, until c is independent (at most
            // N rounds; more than one only when rounding hides which
            // constraint the dependency needs), or prove infeasibility.
            let mut added = T::zero();
            let mut rounds = 0;
            while let Err(y) = self.push(c, s, false) {
                rounds += 1;
                if rounds > N {
                    return Status::NumericalError;
                }
                let n = self.len;
                let p = self.null_direction(y);
                // Entries at rounding level are zero: a certificate whose
                // other entries are all non-negative proves infeasibility.
                let noise = tol_d * p.amax().max(T::one());
                let block = (0..n)
                    .filter(|&i| !self.ws[i].2 && p[i] < -noise)
                    .map(|i| (i, -self.lambda[i] / p[i]))
                    .fold(None, |best: Option<(usize, T)>, (i, t)| match best {
                        Some((_, bt)) if bt <= t => best,
                        _ => Some((i, t)),
                    });
                let Some((i, t)) = block else {
                    self.record_infeasible(c, &p);
                    return Status::Infeasible;
                };
                for k in 0..n {
                    self.lambda[k] += p[k] * t;
                }
                added += t;
                self.remove(i);
            }
            let last = self.len - 1;
            self.lambda[last] = added;
        }
    }

    /// Drops working-set entries whose bound has become infinite or whose
    /// equality status changed, and adds the equalities that are missing.
    /// Returns false if the equalities are inconsistent.
    fn prepare_working_set(&mut self) -> bool {
        let mut i = 0;
        while i < self.len {
            let (c, s, eq) = self.ws[i];
            let (lo, hi) = self.bounds(c);
            let bound = if s > T::zero() { hi } else { lo };
            if !bound.is_finite() || eq != (lo == hi) {
                self.remove(i);
            } else {
                i += 1;
            }
        }
        for k in 0..self.len {
            self.lambda[k] = T::zero();
        }
        let constraints = (0..N)
            .map(Constraint::Bound)
            .chain((0..M).map(Constraint::Row));
        for c in constraints {
            let (lo, hi) = self.bounds(c);
            if lo == hi && !self.in_working_set(c) && self.push(c, T::one(), true).is_err() {
                // Dependent equality: consistent (redundant) or infeasible.
                if !self.equality_consistent(c) {
                    self.infeasible[0] = c;
                    self.infeasible_len = 1;
                    return false;
                }
            }
        }
        true
    }

    /// Whether a dependent equality agrees with the equalities of `W`:
    /// solving for the combination `m_c = Σ α_i s_i m_i`, its bound must be
    /// `Σ α_i b_i`.
    fn equality_consistent(&self, c: Constraint) -> bool {
        let n = self.len;
        let mut g = SVector::<T, N>::zeros();
        for i in 0..n {
            let (ci, si, _) = self.ws[i];
            g[i] = self.pair_dot(ci, c) * si;
        }
        let alpha = self.ldl_solve(&g);
        let mut b = T::zero();
        for i in 0..n {
            b += alpha[i] * self.signed_bound(i);
        }
        let (_, hi) = self.bounds(c);
        let target = hi + self.shift(c);
        (b - target).abs() <= self.settings.primal_tolerance * (T::one() + target.abs()) * real(1e3)
    }

    fn record_infeasible(&mut self, c: Constraint, p: &SVector<T, N>) {
        let mut k = 0;
        for i in 0..self.len {
            if p[i] != T::zero() && k < N - 1 {
                self.infeasible[k] = self.ws[i].0;
                k += 1;
            }
        }
        if k < N {
            self.infeasible[k] = c;
            k += 1;
        }
        self.infeasible_len = k;
    }

    /// The constraint outside `W` violated most (by more than `tol`) at the
    /// primal point `u = R x` (and `x`, current when bounds are finite), with
    /// the sign of its violated side. `A x = (A R⁻¹) u` is one product by the
    /// stored columns of `A R⁻¹` (every row's value at once, four columns
    /// per pass), so `x` itself is not needed for the rows; with the sparse
    /// rows, a product over the non-zeros of each row outside `W`.
    fn most_violated(&self, u: &SVector<T, N>, tol: T) -> Option<(Constraint, T)> {
        let mut worst: Option<(Constraint, T, T)> = None;
        let mut consider = |c: Constraint, value: T, lo: T, hi: T| {
            let (excess, sign) = if value - hi > lo - value {
                (value - hi, T::one())
            } else {
                (lo - value, -T::one())
            };
            if excess > tol && worst.is_none_or(|w| excess > w.2) {
                worst = Some((c, sign, excess));
            }
        };
        for i in (0..N).filter(|_| self.bounded) {
            if !self.in_bound[i] {
                consider(
                    Constraint::Bound(i),
                    self.x[i],
                    self.lower[i],
                    self.upper[i],
                );
            }
        }
        let values = if self.sparse {
            SVector::from_fn(|i, _| {
                if self.in_row[i] {
                    T::zero()
                } else {
                    self.row_dot(Constraint::Row(i), &u.data.0[0])
                }
            })
        } else {
            columns_times(&self.general_columns, u)
        };
        for i in 0..M {
            if !self.in_row[i] {
                consider(
                    Constraint::Row(i),
                    values[i],
                    self.row_lower[i],
                    self.row_upper[i],
                );
            }
        }
        worst.map(|w| (w.0, w.1))
    }

    /// Whether the primal residual is within `1e3 · primal_tolerance ·
    /// (1 + max(‖x‖∞, ‖A x‖∞))`, the working set's own allowance. A strictly
    /// convex solve ends only when every constraint meets the tolerance; a
    /// proximal iteration can stop on a stall, and must not then report
    /// `Solved` for a point that misses its constraints (seen in f32 on an
    /// infeasible subproblem: a residual of 8.67). `ax` is `A x`, from
    /// [`QpSolver::finish`].
    fn within_tolerance(&self, info: &Info<T>, ax: &SVector<T, M>) -> bool {
        let scale = T::one() + self.x.amax().max(ax.amax());
        info.primal_residual <= self.settings.primal_tolerance * real(1e3) * scale
    }

    /// Residuals and objective of `x` on the original problem; returns
    /// `A x`.
    fn finish(&self, info: &mut Info<T>) -> SVector<T, M> {
        let x = &self.x;
        let ax = columns_times(&self.a, x);
        let primal = largest_violation(&self.lower, x, &self.upper).max(largest_violation(
            &self.row_lower,
            &ax,
            &self.row_upper,
        ));
        let hx = if self.diagonal {
            self.h.diagonal().component_mul(x)
        } else {
            columns_times(&self.h, x)
        };
        let mut g = hx + self.f;
        for (c, l) in self.multipliers() {
            match c {
                Constraint::Bound(i) => g[i] += l,
                Constraint::Row(i) => g += self.a.row(i).transpose() * l,
            }
        }
        info.primal_residual = primal;
        info.dual_residual = g.amax();
        info.objective = (x.dot(&hx) * real(0.5)) + self.f.dot(x);
        ax
    }
}

/// `max_i max(l_i − v_i, v_i − u_i, 0)`, in four interleaved maxima (one
/// running maximum would chain every comparison on the one before).
fn largest_violation<T: Real, const K: usize>(
    lower: &SVector<T, K>,
    value: &SVector<T, K>,
    upper: &SVector<T, K>,
) -> T {
    let mut worst = [T::zero(); 4];
    for i in 0..K {
        let excess = (lower[i] - value[i]).max(value[i] - upper[i]);
        worst[i % 4] = worst[i % 4].max(excess);
    }
    (worst[0].max(worst[1])).max(worst[2].max(worst[3]))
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

/// The lower Cholesky factor of `H` (see [`cholesky`]); for a diagonal `H`
/// the square roots of its diagonal, with the same failure on a pivot that
/// is not positive.
fn factor<T: Real, const N: usize>(
    h: &SMatrix<T, N, N>,
    diagonal: bool,
) -> Option<SMatrix<T, N, N>> {
    if !diagonal {
        return cholesky(h);
    }
    let d = h.diagonal();
    d.iter()
        .all(|&x| x > T::zero() && x.is_finite())
        .then(|| SMatrix::from_diagonal(&d.map(|x| x.sqrt())))
}

/// The inverse of a lower-triangular `L` with a non-zero diagonal, written
/// into `inv`, by column forward substitution: axpys on contiguous columns
/// that skip zeros.
fn lower_inverse<T: Real, const N: usize>(l: &SMatrix<T, N, N>, inv: &mut SMatrix<T, N, N>) {
    *inv = SMatrix::zeros();
    for j in 0..N {
        let mut b = inv.column_mut(j);
        b[j] = T::one();
        for k in j..N {
            let yk = b[k] / l[(k, k)];
            b[k] = yk;
            if yk != T::zero() && k + 1 < N {
                b.rows_range_mut(k + 1..)
                    .axpy(-yk, &l.column(k).rows_range(k + 1..), T::one());
            }
        }
    }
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

/// The rows of `A R⁻¹` for a diagonal `R`, `a_ik / L_kk`, on `A`'s pattern
/// (into `rows`, transposed; the other entries are left as they are).
/// Returns how many of the pattern's entries of `A` are non-zero, and
/// whether they are all finite.
fn pattern_rows<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, M, N>,
    inv_diag: &SVector<T, N>,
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
            row[k] = x * inv_diag[k];
        }
    }
    (nonzeros, check == T::zero())
}

/// `A R⁻¹ = A L⁻ᵀ` into `columns` and its transpose into `rows`, without
/// forming the inverse (`inv_diag` holds `1 / L_kk`). For a diagonal `L` it
/// is `A` with column `k` scaled by `1 / L_kk`. Otherwise `X Lᵀ = A` is
/// solved column by column, `x_j = (a_j − Σ_{k<j} L_jk x_k) / L_jj`, in
/// place on a copy of `A`, four columns per pass ([`add_combination`]).
fn general_rows<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, M, N>,
    l: &SMatrix<T, N, N>,
    inv_diag: &SVector<T, N>,
    diagonal: bool,
    columns: &mut SMatrix<T, M, N>,
    rows: &mut SMatrix<T, N, M>,
) {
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

/// One step of back substitution with a lower-triangular `L` (`Lᵀ x = b`),
/// by rows of `L`: `x_k` is final and is taken off every entry above it,
/// `x_i −= L_ki x_k` for `i < k`. The updates of one step are independent,
/// unlike the chain of dependent sums of the dot-product form.
fn take_off_above<T: Real, const N: usize>(x: &mut SVector<T, N>, l: &SMatrix<T, N, N>, k: usize) {
    let xk = x[k];
    if xk != T::zero() {
        for (xi, column) in x.as_mut_slice()[..k].iter_mut().zip(&l.data.0) {
            *xi -= column[k] * xk;
        }
    }
}

/// `a · b` for fixed-length arrays, summed in four interleaved partial sums
/// so that it vectorises (a plain running sum cannot be reordered by the
/// compiler) and unrolls.
fn dot<T: Real, const K: usize>(a: &[T; K], b: &[T; K]) -> T {
    let split = K - K % 4;
    let mut acc = [T::zero(); 4];
    for (x, y) in a[..split].chunks_exact(4).zip(b[..split].chunks_exact(4)) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let rest = a[split..]
        .iter()
        .zip(&b[split..])
        .fold(T::zero(), |s, (&x, &y)| s + x * y);
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest
}

/// `B v` from the contiguous fixed-length columns of `B` (see
/// [`add_combination`]): `A x` and `H x` of the solution, and the row values
/// of each iterate.
fn columns_times<T: Real, const R: usize, const C: usize>(
    b: &SMatrix<T, R, C>,
    v: &SVector<T, C>,
) -> SVector<T, R> {
    let mut out = [T::zero(); R];
    add_combination(&mut out, &b.data.0, v.as_slice());
    SVector::from(out)
}

/// `target += Σ_k w_k c_k` over fixed-length columns `c_k`, four columns at
/// a time (one pass over `target` per four columns, which vectorises).
fn add_combination<T: Real, const R: usize>(target: &mut [T; R], columns: &[[T; R]], w: &[T]) {
    let mut blocks = columns.chunks_exact(4);
    let mut weights = w.chunks_exact(4);
    for (c, w) in (&mut blocks).zip(&mut weights) {
        for i in 0..R {
            target[i] += (c[0][i] * w[0] + c[1][i] * w[1]) + (c[2][i] * w[2] + c[3][i] * w[3]);
        }
    }
    for (c, &w) in blocks.remainder().iter().zip(weights.remainder()) {
        for i in 0..R {
            target[i] += c[i] * w;
        }
    }
}
