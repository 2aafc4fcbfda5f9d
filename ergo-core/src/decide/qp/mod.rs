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
//!    `f − ε x_k`, warm-started. Each step is a strictly convex QP whose
//!    optimality makes `ε (x_k − x_{k+1})` the exact stationarity residual
//!    of `x_{k+1}` on the original problem, so the loop stops when that
//!    residual is within [`Settings::proximal_tolerance`] (a KKT test, not a
//!    test on the steps' pattern: LPs take constant steps until a bound
//!    stops them). A step that is a recession direction of the feasible set
//!    along which the objective falls proves the problem **unbounded**
//!    ([`Status::Unbounded`], the direction reported).
//! 5. **Certificate**: before a solve returns [`Status::Solved`], the point
//!    and its multipliers are checked on the original data for primal
//!    feasibility, stationarity and complementarity, absolute plus relative
//!    to the data's norms ([`Settings::certificate_tolerance`]); a point that
//!    fails, or anything non-finite, is a [`Status::NumericalError`].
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
//!
//! # Files (for implementers)
//!
//! | file | what it holds |
//! |---|---|
//! | `mod.rs` | the solver type, its construction, accessors and [`QpSolver::solve`] |
//! | `settings.rs`, `info.rs` | [`Settings`]; [`Status`], [`Info`], [`QpError`] |
//! | `update.rs` | the data updates and their validation |
//! | `least_distance.rs` | step 1: the factor of `H`, the rows of `M`, `v0`, `x = R⁻¹ u` |
//! | `working_set.rs` | `W` and the `LDLᵀ` of `M_W M_Wᵀ`: push, remove, solves |
//! | `active_set.rs` | steps 2-4: the dual active-set iterations and the proximal loop |
//! | `termination.rs` | every test that ends a solve: optimality, unboundedness, the certificate and the residuals of [`Info`] |
//! | `dense.rs`, `pattern.rs` | vectorised dense products; the sparse rows' pattern |

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::math::Cholesky;

mod active_set;
mod dense;
mod info;
mod least_distance;
mod pattern;
mod scaling;
mod settings;
mod termination;
mod update;
mod working_set;

pub use info::{Info, QpData, QpError, Status};
pub use settings::Settings;

use pattern::RowPattern;
use scaling::{Linear, Scaling};

/// A constraint of the problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Constraint {
    /// The bounds of `x[i]`.
    Bound(usize),
    /// Row `i` of `A x`.
    Row(usize),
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
    /// The equilibration `D`, `E`, `c` (see `scaling.rs`); everything below
    /// but `solution` belongs to the scaled problem.
    scaling: Scaling<T, N, M>,
    /// The scaled `f` and bounds.
    scaled: Linear<T, N, M>,
    /// `H̃ (+ εI) = L Lᵀ`, `R = Lᵀ`.
    chol: Cholesky<T, N>,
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
    /// The scaled iterate `x̃`.
    x: SVector<T, N>,
    /// The last solve's `x = D x̃`.
    solution: SVector<T, N>,
    infeasible: [Constraint; N],
    infeasible_len: usize,
    /// The unboundedness certificate after [`Status::Unbounded`].
    ray: SVector<T, N>,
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
            scaling: Scaling::identity(),
            scaled: Scaling::identity().linear_data(f, (lower, upper), (row_lower, row_upper)),
            chol: Cholesky::identity(),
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
            solution: SVector::zeros(),
            infeasible: [Constraint::Bound(0); N],
            infeasible_len: 0,
            ray: SVector::zeros(),
            info: Info::default(),
        };
        s.update_matrices(h, a)?;
        s.update_linear(f, lower, upper, row_lower, row_upper)?;
        Ok(s)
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
        &self.solution
    }

    /// Statistics of the last solve.
    pub fn info(&self) -> &Info<T> {
        &self.info
    }

    /// The constraints that certify infeasibility after [`Status::Infeasible`].
    pub fn infeasible_set(&self) -> &[Constraint] {
        &self.infeasible[..self.infeasible_len]
    }

    /// After [`Status::Unbounded`], a direction `d` (`‖d‖∞ = 1`) with `H d =
    /// 0`, `fᵀ d < 0` and `x + t d` feasible for every `t ≥ 0` from the
    /// returned (feasible) `x`: the objective falls without bound along it.
    pub fn unbounded_direction(&self) -> &SVector<T, N> {
        &self.ray
    }

    /// The multipliers of the final working set: each constraint with its
    /// multiplier, positive at an upper bound, negative at a lower one, such
    /// that `H x + f + Σ λ_i a_i = 0`.
    pub fn multipliers(&self) -> impl Iterator<Item = (Constraint, T)> + '_ {
        (0..self.len).map(|i| {
            let (c, sign, _) = self.ws[i];
            let scaled = self.lambda[i] * sign / self.scaling.c;
            let l = match c {
                Constraint::Bound(k) => scaled / self.scaling.d[k],
                Constraint::Row(k) => scaled * self.scaling.e[k],
            };
            (c, l)
        })
    }

    /// Drops the working set and the last solution: the next solve is as
    /// cold as a new solver's (without it, a solve warm-starts from the
    /// working set, and a semidefinite `H`'s proximal iterations from the
    /// last `x`).
    pub fn reset(&mut self) {
        self.x = SVector::zeros();
        self.solution = SVector::zeros();
        self.len = 0;
        self.in_bound = [false; N];
        self.in_row = [false; M];
    }

    /// The scaled bounds of `c`, which the iterations use.
    fn bounds(&self, c: Constraint) -> (T, T) {
        let s = &self.scaled;
        match c {
            Constraint::Bound(i) => (s.lower[i], s.upper[i]),
            Constraint::Row(i) => (s.row_lower[i], s.row_upper[i]),
        }
    }

    /// The bounds of `c` as given.
    fn original_bounds(&self, c: Constraint) -> (T, T) {
        match c {
            Constraint::Bound(i) => (self.lower[i], self.upper[i]),
            Constraint::Row(i) => (self.row_lower[i], self.row_upper[i]),
        }
    }

    /// Solves the problem, warm-starting from the previous working set. A
    /// warm start that breaks down numerically (a working set left
    /// ill-conditioned by new data) is retried once from an empty one.
    #[must_use = "the status says whether the solution is valid"]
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
}
