//! The tests that end a solve, in one place: the constraint an iterate
//! violates most (primal feasibility: none left means optimal, the
//! multipliers having the right signs), the proximal stopping and
//! unboundedness tests, and the certificate of the final point that fills
//! [`Info`]'s residuals and may refuse a `Solved`.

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
                    self.scaled.lower[i],
                    self.scaled.upper[i],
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
                    self.scaled.row_lower[i],
                    self.scaled.row_upper[i],
                );
            }
        }
        worst.map(|w| (w.0, w.1))
    }

    /// How proximal step `step = x_{k+1} − x_k` ends the outer loop, if it
    /// does. The inner solve's optimality, `(H + εI) x_{k+1} + f − ε x_k +
    /// Σ λ a = 0`, makes `ε (x_k − x_{k+1})` the exact stationarity residual
    /// of `x_{k+1}` on the original problem, so the loop has converged when
    /// `ε ‖step‖∞ ≤ τ_prox (1 + max(‖H x‖∞, ‖f‖∞))` (the final point is
    /// certified again by [`QpSolver::checked`]). A step that is a recession
    /// direction of the feasible set along which the objective falls for
    /// ever ([`QpSolver::is_ray`]) ends it [`Status::Unbounded`]; a
    /// non-finite step ends it [`Status::NumericalError`].
    pub(super) fn proximal_outcome(&mut self, step: &SVector<T, N>) -> Option<Status> {
        let size = step.amax();
        if !size.is_finite() {
            return Some(Status::NumericalError);
        }
        // H̃ x̃ = c D H x, in the scaled problem the iterations solve.
        let hx = self
            .scaling
            .linear(&self.hessian_times(&self.scaling.unscale(&self.x)));
        let scale = T::one() + hx.amax().max(self.scaled.f.amax());
        if self.eps * size <= self.settings.proximal_tolerance * scale {
            return Some(Status::Solved);
        }
        let d = step / size;
        if self.is_ray(&d) {
            let ray = self.scaling.unscale(&d);
            self.ray = ray / ray.amax();
            return Some(Status::Unbounded);
        }
        None
    }

    /// Whether the scaled step `d̃` (`‖d̃‖∞ = 1`) certifies an unbounded
    /// objective: `H̃ d̃ = 0`, `f̃ᵀ d̃ < 0` and `d̃` in the recession cone of
    /// the constraints (`d̃_i ≥ 0` where `x_i` has a finite lower bound, `≤ 0`
    /// where it has a finite upper one, and likewise `ã_iᵀ d̃` for the rows),
    /// each to `τ = certificate_tolerance` in the equilibrated problem, whose
    /// norms are about one (so the test does not depend on the units of
    /// the variables and rows). With a feasible point (the iterate), `x + t
    /// D d̃` is then feasible for every `t ≥ 0` and the objective falls
    /// without bound along it.
    fn is_ray(&self, d: &SVector<T, N>) -> bool {
        let tol = self.settings.certificate_tolerance;
        let dx = self.scaling.unscale(d);
        let descent = self.scaled.f.dot(d) < -tol * self.scaled.f.amax();
        let flat = self.scaling.linear(&self.hessian_times(&dx)).amax() <= tol;
        let ad = columns_times(&self.a, &dx).component_mul(&self.scaling.e);
        let s = &self.scaled;
        let recedes = |value: T, lo: T, hi: T| {
            (!lo.is_finite() || value >= -tol) && (!hi.is_finite() || value <= tol)
        };
        let bounds_recede = (0..N).all(|i| recedes(d[i], s.lower[i], s.upper[i]));
        let rows_recede = (0..M).all(|i| recedes(ad[i], s.row_lower[i], s.row_upper[i]));
        descent && flat && bounds_recede && rows_recede
    }

    /// `H v` (a scaling when `H` is diagonal).
    fn hessian_times(&self, v: &SVector<T, N>) -> SVector<T, N> {
        if self.diagonal {
            self.h.diagonal().component_mul(v)
        } else {
            columns_times(&self.h, v)
        }
    }

    /// Fills the residuals and objective of `x` into `info` and returns the
    /// status they confirm: `status`, except that a `Solved` whose point
    /// the certificate ([`QpSolver::certified`]) does not confirm is a
    /// [`Status::NumericalError`]. An `Unbounded` keeps its last iterate.
    pub(super) fn checked(&self, status: Status, info: &mut Info<T>) -> Status {
        let scales = self.finish(info);
        if status == Status::Solved && !self.certified(info, &scales) {
            Status::NumericalError
        } else {
            status
        }
    }

    /// The certificate of optimality, on the original data, each measure
    /// within `τ = certificate_tolerance` absolute plus `τ` relative to the
    /// data it is made of (OSQP's and Clarabel's form):
    /// - primal: `max violation ≤ τ (1 + max(‖x‖∞, ‖A x‖∞))`;
    /// - dual: `‖H x + f + Σ λ_i a_i‖∞ ≤ τ (1 + max(‖H x‖∞, ‖f‖∞, ‖Σ λ_i a_i‖∞))`,
    ///   and no multiplier larger than that on a side without a bound;
    /// - complementarity: `max |λ_i| |a_iᵀ x − b_i| ≤ τ (1 + max(|xᵀ H x|, |fᵀ x|))`,
    ///   `b_i` the bound the sign of `λ_i` names, and each such constraint
    ///   tight on its own scale, `|a_iᵀ x − b_i| ≤ τ (1 + max(|a_iᵀ x|, |b_i|))`.
    ///
    /// Every value must be finite.
    fn certified(&self, info: &Info<T>, s: &Scales<T>) -> bool {
        let tol = self.settings.certificate_tolerance;
        let finite = self.solution.iter().all(|v| v.is_finite())
            && info.dual_residual.is_finite()
            && info.complementarity.is_finite()
            && info.primal_residual.is_finite();
        finite
            && s.wrong_sign <= tol * (T::one() + s.dual)
            && info.primal_residual <= tol * (T::one() + s.primal)
            && info.dual_residual <= tol * (T::one() + s.dual)
            && info.complementarity <= tol * (T::one() + s.objective)
            && s.slack <= tol
    }

    /// Residuals, complementarity and objective of `x` on the original
    /// problem into `info`; returns the scales the certificate measures them
    /// against.
    fn finish(&self, info: &mut Info<T>) -> Scales<T> {
        let x = &self.solution;
        let ax = columns_times(&self.a, x);
        let primal = largest_violation(&self.lower, x, &self.upper).max(largest_violation(
            &self.row_lower,
            &ax,
            &self.row_upper,
        ));
        let hx = self.hessian_times(x);
        let mut pull = SVector::<T, N>::zeros();
        let mut complementarity = T::zero();
        let mut slack = T::zero();
        let mut wrong_sign = T::zero();
        for (c, l) in self.multipliers() {
            let ((lo, hi), value) = match c {
                Constraint::Bound(i) => {
                    pull[i] += l;
                    (self.original_bounds(c), x[i])
                }
                Constraint::Row(i) => {
                    pull += self.a.row(i).transpose() * l;
                    (self.original_bounds(c), ax[i])
                }
            };
            let side = if l > T::zero() { hi } else { lo };
            if l != T::zero() && !side.is_finite() {
                // A multiplier pushing on a side without a bound: a dual
                // infeasibility, tolerated only at rounding level.
                wrong_sign = wrong_sign.max(l.abs());
            } else if l != T::zero() {
                let gap = (value - side).abs();
                complementarity = complementarity.max((l * gap).abs());
                slack = slack.max(gap / (T::one() + value.abs().max(side.abs())));
            }
        }
        let g = hx + self.f + pull;
        let xhx = x.dot(&hx);
        let fx = self.f.dot(x);
        info.primal_residual = primal;
        info.dual_residual = g.amax();
        info.complementarity = complementarity;
        info.objective = (xhx * real(0.5)) + fx;
        Scales {
            primal: x.amax().max(ax.amax()),
            dual: hx.amax().max(self.f.amax()).max(pull.amax()),
            objective: xhx.abs().max(fx.abs()),
            slack,
            wrong_sign,
        }
    }
}

/// What the certificate's measures are relative to (see
/// [`QpSolver::certified`]), and the two measures of the multipliers that
/// [`Info`] does not carry.
struct Scales<T> {
    primal: T,
    dual: T,
    objective: T,
    /// The largest relative gap `|a_iᵀx − b_i| / (1 + max(|a_iᵀx|, |b_i|))`
    /// of a constraint with a multiplier.
    slack: T,
    /// The largest multiplier on a side without a bound.
    wrong_sign: T,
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
