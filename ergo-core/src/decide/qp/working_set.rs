//! The working set `W` and the `LDLᵀ` factorisation of its signed
//! `M_W M_Wᵀ`, updated (not rebuilt) when one constraint joins or leaves
//! (DAQP's recursive updates), with the solves over it.

use nalgebra::SVector;

use crate::{Real, real};

use super::dense::take_off_above;
use super::{Constraint, QpSolver};

impl<T: Real, const N: usize, const M: usize> QpSolver<T, N, M> {
    /// The signed shifted bound `b` of working-set entry `i`: `s m·v ≤ b`.
    fn signed_bound(&self, i: usize) -> T {
        self.ws_bound[i]
    }

    /// Computes `b = (u or −l) + s m_c·v0` for the constraint `c` with sign `s`.
    pub(super) fn bound_of(&self, c: Constraint, s: T) -> T {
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
    pub(super) fn push(&mut self, c: Constraint, s: T, eq: bool) -> Result<(), SVector<T, N>> {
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
    pub(super) fn remove(&mut self, i: usize) {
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
    pub(super) fn null_direction(&self, y: SVector<T, N>) -> SVector<T, N> {
        -self.back_solve(&y)
    }

    /// Entry `i` of `L⁻¹ b`, `b_i = −ws_bound[i]`, from the entries before it.
    pub(super) fn forward_entry(&self, i: usize) -> T {
        let mut v = -self.ws_bound[i];
        for k in 0..i {
            v -= self.l[(i, k)] * self.fwd[k];
        }
        v
    }

    /// Solves `L D Lᵀ x = b` over the working set.
    pub(super) fn ldl_solve(&self, b: &SVector<T, N>) -> SVector<T, N> {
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
    pub(super) fn back_solve(&self, y: &SVector<T, N>) -> SVector<T, N> {
        let n = self.len;
        let mut x = SVector::<T, N>::zeros();
        for i in 0..n {
            x[i] = y[i] * self.d_inv[i];
        }
        for k in (1..n).rev() {
            take_off_above(&mut x.data.0[0], &self.l, k);
        }
        x
    }

    /// Drops working-set entries whose bound has become infinite or whose
    /// equality status changed, and adds the equalities that are missing.
    /// Returns false if the equalities are inconsistent.
    pub(super) fn prepare_working_set(&mut self) -> bool {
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

    pub(super) fn record_infeasible(&mut self, c: Constraint, p: &SVector<T, N>) {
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
}
