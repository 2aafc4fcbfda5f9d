//! The Hessian of the QP subproblems: Levenberg damping and the damped BFGS
//! update.

use nalgebra::{SMatrix, SVector};

use crate::{Real, real};

/// `H + δ max(1, max Hᵢᵢ) I`: the Levenberg damping of
/// [`Settings::damping`](super::Settings::damping).
pub(super) fn damped<T: Real, const N: usize>(
    h: &SMatrix<T, N, N>,
    damping: T,
) -> SMatrix<T, N, N> {
    h + SMatrix::<T, N, N>::identity() * (damping * h.diagonal().max().max(T::one()))
}

/// The damped BFGS approximation of the Lagrangian's Hessian (Nocedal &
/// Wright, Procedure 18.2), started from the problem's model at the first
/// iterate ([`Hessian::Bfgs`](super::Hessian::Bfgs)).
#[derive(Clone, Copy, Debug)]
pub(super) struct Curvature<T, const N: usize, const M: usize> {
    pub(super) b: SMatrix<T, N, N>,
    step: SVector<T, N>,
    grad: SVector<T, N>,
    rows: SMatrix<T, M, N>,
    lambda: SVector<T, M>,
}

impl<T: Real, const N: usize, const M: usize> Curvature<T, N, M> {
    /// Starts from `b`.
    pub(super) fn new(b: SMatrix<T, N, N>) -> Self {
        Self {
            b,
            step: SVector::zeros(),
            grad: SVector::zeros(),
            rows: SMatrix::zeros(),
            lambda: SVector::zeros(),
        }
    }

    /// Keeps the accepted step and the derivatives it started from.
    pub(super) fn remember(
        &mut self,
        step: SVector<T, N>,
        grad: SVector<T, N>,
        rows: SMatrix<T, M, N>,
        lambda: SVector<T, M>,
    ) {
        self.step = step;
        self.grad = grad;
        self.rows = rows;
        self.lambda = lambda;
    }

    /// `y = ∇L(x⁺, λ) − ∇L(x, λ)` with `∇L = ∇f + Aᵀλ`; Powell's damping
    /// keeps `B` positive definite.
    pub(super) fn update(&mut self, grad: &SVector<T, N>, rows: &SMatrix<T, M, N>) {
        let s = self.step;
        let y = (grad - self.grad) + (rows - self.rows).transpose() * self.lambda;
        let bs = self.b * s;
        let sbs = s.dot(&bs);
        let sy = s.dot(&y);
        if !(sbs > T::zero()) {
            return;
        }
        let theta = if sy >= sbs * real(0.2) {
            T::one()
        } else {
            sbs * real(0.8) / (sbs - sy)
        };
        let r = y * theta + bs * (T::one() - theta);
        let sr = s.dot(&r);
        if !(sr > T::zero()) {
            return;
        }
        let next = self.b - bs * bs.transpose() / sbs + r * r.transpose() / sr;
        if next.iter().all(|v| v.is_finite()) {
            self.b = next;
        }
    }
}
