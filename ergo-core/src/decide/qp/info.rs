//! How a solve ended ([`Status`], [`Info`]) and why data was refused
//! ([`QpError`], [`QpData`]).

use core::fmt;

use crate::Real;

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
#[must_use]
pub enum Status {
    /// Not solved yet.
    #[default]
    Unsolved,
    /// Optimal: the returned point and multipliers passed the certificate
    /// (primal feasibility, stationarity, complementarity; see
    /// [`Settings::certificate_tolerance`](super::Settings::certificate_tolerance)),
    /// checked on the original data before returning.
    Solved,
    /// No point satisfies the constraints; see
    /// [`QpSolver::infeasible_set`](super::QpSolver::infeasible_set).
    Infeasible,
    /// The objective falls without bound on the feasible set (dual
    /// infeasible, possible only for a semidefinite `H`): see
    /// [`QpSolver::unbounded_direction`](super::QpSolver::unbounded_direction)
    /// for the certificate.
    Unbounded,
    /// The iteration cap was reached.
    MaxIterations,
    /// The proximal iterations did not settle within their cap.
    MaxProximalIterations,
    /// A factorisation broke down (e.g. rounding made a pivot negative), a
    /// value overflowed, or the final point failed its certificate.
    NumericalError,
    /// The last [`QpSolver::edit_rows`](super::QpSolver::edit_rows) or
    /// [`QpSolver::update_row_values`](super::QpSolver::update_row_values)
    /// left a non-finite entry in `A`: there is no problem to solve until
    /// the rows are set again.
    InvalidData,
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
    /// `max_i |λ_i| |a_iᵀ x − b_i|` over the multipliers, `b_i` the bound
    /// each one's sign names: complementarity.
    pub complementarity: T,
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
            complementarity: T::zero(),
            objective: T::zero(),
        }
    }
}
