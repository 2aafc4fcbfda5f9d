//! The tests that end a solve, in one place: the constraint an iterate
//! violates most (primal feasibility: none left means optimal, the
//! multipliers having the right signs), the proximal stopping test, and the
//! check of the final point that fills [`Info`]'s residuals and may refuse
//! a `Solved`.

use nalgebra::SVector;

use crate::{Real, real};

use super::dense::columns_times;
use super::{Constraint, Info, QpSolver, Status};

impl<T: Real, const N: usize, const M: usize> QpSolver<T, N, M> {
    /// The constraint outside `W` violated most (by more than `tol`) at the
    /// primal point `u = R x` (and `x`, current when bounds are finite), with
    /// the sign of its violated side. `A x = (A R⁻¹) u` is one product by the
    /// stored columns of `A R⁻¹` (every row's value at once, four columns
    /// per pass), so `x` itself is not needed for the rows; with the sparse
    /// rows, a product over the non-zeros of each row outside `W`.
    pub(super) fn most_violated(&self, u: &SVector<T, N>, tol: T) -> Option<(Constraint, T)> {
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

    /// Whether proximal iteration `k` (from 0), which moved `x` by `step =
    /// ‖x_{k+1} − x_k‖∞` after a step of `last_step`, ends the outer loop:
    /// converged, `step ≤ τ (1 + ‖x‖∞)`, or stalled at the rounding floor
    /// (the steps shrink geometrically until rounding stops them; a step
    /// from the third on that does not shrink is that floor).
    pub(super) fn proximal_settled(&self, k: usize, step: T, last_step: T) -> bool {
        let stalled = k >= 2 && step >= last_step;
        step <= self.settings.proximal_tolerance * (T::one() + self.x.amax()) || stalled
    }

    /// Fills the residuals and objective of `x` into `info` and returns the
    /// status they confirm: `status`, except that a proximal `Solved` whose
    /// point misses its constraints ([`QpSolver::within_tolerance`]) is a
    /// [`Status::NumericalError`].
    pub(super) fn checked(&self, status: Status, info: &mut Info<T>) -> Status {
        let ax = self.finish(info);
        if status == Status::Solved && self.eps > T::zero() && !self.within_tolerance(info, &ax) {
            Status::NumericalError
        } else {
            status
        }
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
