//! What the SQP is told and what it reports: [`Settings`], [`Status`],
//! [`Info`].

use crate::decide::qp;
use crate::error::{Error, Input};
use crate::{Real, real};

/// Which model of the objective's Hessian the QP subproblems use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hessian {
    /// The problem's model ([`Nlp::linearise`](super::Nlp::linearise), e.g.
    /// Gauss–Newton) at every iterate: for rows that are linear or absent,
    /// where it is the Lagrangian's Hessian too (a curved row's curvature
    /// is missing from it, and the iterates can circle the solution).
    Model,
    /// The problem's model at the first iterate, then the damped BFGS
    /// approximation of the Lagrangian's Hessian (Nocedal & Wright,
    /// Procedure 18.2): it adds the curvature of the constraints, which a
    /// Gauss–Newton model lacks.
    Bfgs,
}

/// SQP settings. A run's iteration cap is given to
/// [`Sqp::begin`](super::Sqp::begin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings<T> {
    /// Converged when the QP step is at most this (∞-norm), or…
    pub step_tolerance: T,
    /// …the change of `f` it predicts, `|∇fᵀd|`, is at most this times
    /// `1 + |f|`, and…
    pub optimality_tolerance: T,
    /// …and no constraint is violated by more than this.
    pub feasibility_tolerance: T,
    /// Largest change of a variable per iteration (the trust radius, ∞-norm).
    pub trust_radius: T,
    /// Levenberg damping δ of the Hessian model, relative to its largest
    /// diagonal entry (at least 1): `H + δ max(1, max Hᵢᵢ) I`.
    pub damping: T,
    /// Cap on halvings of the step in the line search.
    pub max_backtracks: usize,
    /// Cap on the penalty ρ of the merit function. ρ follows the largest QP
    /// multiplier; a multiplier blown up by a nearly flat constraint
    /// gradient would otherwise freeze the iterates.
    pub max_penalty: T,
    /// The Hessian model.
    pub hessian: Hessian,
    /// Settings of the QP subproblems.
    pub qp: qp::Settings<T>,
}

impl<T: Real> Settings<T> {
    /// Checks that tolerances are finite and positive; fails naming the
    /// setting ([`Input::Optimiser`]).
    pub fn validate(&self) -> Result<(), Error> {
        let checks = [
            (self.step_tolerance, "step_tolerance"),
            (self.optimality_tolerance, "optimality_tolerance"),
            (self.feasibility_tolerance, "feasibility_tolerance"),
            (self.trust_radius, "trust_radius"),
            (self.damping, "damping"),
            (self.max_penalty, "max_penalty"),
        ];
        for (v, name) in checks {
            if !(v > T::zero()) || !v.is_finite() {
                return Err(Error::OutOfRange(Input::Optimiser(name)));
            }
        }
        self.qp
            .validate()
            .map_err(|_| Error::OutOfRange(Input::Optimiser("qp")))
    }
}

/// How a run ended.
#[must_use]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// A KKT point: the QP step vanished at a feasible iterate (or the
    /// problem's own acceptance test, [`Nlp::solved`](super::Nlp::solved),
    /// held).
    Converged,
    /// The iteration budget ran out; the result is the best feasible
    /// iterate if [`Info::feasible`], else the last iterate.
    BudgetExhausted,
    /// No step reduced the merit function at a feasible point that is not
    /// yet stationary to the tolerance: stationary to rounding.
    Stalled,
    /// The linearised constraints have no solution and a restoration step
    /// makes no progress: the constraints cannot be met from here.
    Infeasible,
    /// A QP subproblem failed (iteration cap or breakdown).
    NumericalError,
}

/// Statistics of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Info<T> {
    /// SQP iterations (each one QP, more with restoration and corrections).
    pub iterations: usize,
    /// Model evaluations ([`Nlp::evaluations`](super::Nlp::evaluations)),
    /// differences and line search included.
    pub evaluations: usize,
    /// Active-set iterations over all QPs.
    pub qp_iterations: usize,
    /// Whether the result meets every constraint.
    pub feasible: bool,
    /// Largest constraint violation of the result.
    pub violation: T,
}

impl<T: Real> Info<T> {
    /// No iterations yet.
    pub(crate) fn new() -> Self {
        Self {
            iterations: 0,
            evaluations: 0,
            qp_iterations: 0,
            feasible: false,
            violation: T::zero(),
        }
    }
}

/// Second-order corrections per line search. One correction can leave a
/// residual of a curved equality (the posture's foot closure) that still
/// outweighs the decrease of `f` in the merit function; each costs one
/// evaluation and one QP with unchanged matrices.
pub const CORRECTIONS: usize = 3;

/// Growth of the trust radius after a full step.
const GROWTH: f64 = 4.0;

/// Floor of the trust radius after a shortened step, relative to the QP
/// step.
const SHRINK: f64 = 0.25;

/// The trust radius for the next iteration after a step of ∞-norm `step`
/// accepted at `alpha`: grown by [`GROWTH`] after a full step; after a
/// shortened one, the accepted length but at least [`SHRINK`] of the step
/// tried. A rejected trial costs one evaluation, regrowing a collapsed radius
/// whole iterations, so the radius errs on the large side.
pub(super) fn next_radius<T: Real>(radius: T, step: T, alpha: T, s: &Settings<T>) -> T {
    let next = if alpha < T::one() {
        (step * alpha).max(step * real(SHRINK))
    } else {
        radius * real(GROWTH)
    };
    next.clamp(s.step_tolerance, s.trust_radius)
}
