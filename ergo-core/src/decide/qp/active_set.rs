//! The iterations: proximal outer steps for a semidefinite `H` around the
//! dual active-set method for the strictly convex least-distance problem
//! (DAQP steps 2-4).

use nalgebra::SVector;

use crate::{Real, real};

use super::dense::columns_times;
use super::{Constraint, Info, QpSolver, Status};

impl<T: Real, const N: usize, const M: usize> QpSolver<T, N, M> {
    /// One solve from the current working set; `spent` iterations count
    /// against the cap already.
    pub(super) fn solve_from_working_set(&mut self, spent: usize) -> Status {
        self.infeasible_len = 0;
        let mut info = Info {
            iterations: spent,
            ..Info::default()
        };
        let mut x_prev = self.x;
        let mut last_step: Option<SVector<T, N>> = None;
        let mut status = Status::MaxProximalIterations;
        let outer = if self.eps > T::zero() {
            self.settings.max_proximal_iterations
        } else {
            1
        };
        for k in 0..outer {
            info.proximal_iterations = k + 1;
            let f = self.scaled.f - x_prev * self.eps;
            let inner = self.solve_inner(&f, &mut info.iterations);
            if inner != Status::Solved {
                status = inner;
                break;
            }
            if self.eps == T::zero() {
                status = Status::Solved;
                break;
            }
            let step = self.x - x_prev;
            x_prev = self.x;
            if let Some(end) = self.proximal_outcome(&step) {
                status = end;
                break;
            }
            if let Some(last) = last_step {
                x_prev += step * self.extrapolation(&last, &step);
            }
            last_step = Some(step);
        }
        info.working_set = self.len;
        self.solution = self.held_at_bounds(self.scaling.unscale(&self.x));
        info.status = self.checked(status, &mut info);
        self.info = info;
        info.status
    }

    /// How far beyond `x_{k+1}` the next proximal step may start, in units
    /// of `step`, when the last two steps are parallel (the iterates then
    /// walk one line, the slowest mode of the proximal map on the current
    /// face): shrinking by `r < 1`, their limit is `r / (1 − r)` steps on
    /// (Aitken's extrapolation of a geometric sequence); not shrinking (an
    /// LP's constant steps of `f/ε`), the line is walked to the first
    /// constraint outside the working set ([`QpSolver::run_to_constraint`]);
    /// zero when the steps are not parallel. The proximal map converges from any starting point, so
    /// the jump changes how many steps are taken, not where they end.
    fn extrapolation(&self, last: &SVector<T, N>, step: &SVector<T, N>) -> T {
        let (a, b) = (last.norm(), step.norm());
        let parallel = last.dot(step) >= (T::one() - real(1e-6)) * a * b;
        if !(parallel && b > T::zero() && a > T::zero()) {
            return T::zero();
        }
        let r = b / a;
        if r < T::one() {
            r / (T::one() - r)
        } else {
            self.run_to_constraint(step)
        }
    }

    /// The largest `t ≥ 0` such that `x̃ + t d̃` still meets every
    /// constraint outside the working set (the ratio test, in the scaled
    /// problem); zero when none limits it (an unbounded line is the
    /// unboundedness test's).
    fn run_to_constraint(&self, d: &SVector<T, N>) -> T {
        let mut t: Option<T> = None;
        let mut limit = |value: T, slope: T, lo: T, hi: T| {
            let room = if slope > T::zero() {
                (hi - value) / slope
            } else if slope < T::zero() {
                (lo - value) / slope
            } else {
                return;
            };
            if room.is_finite() && t.is_none_or(|t| room < t) {
                t = Some(room.max(T::zero()));
            }
        };
        let s = &self.scaled;
        for i in 0..N {
            if !self.in_bound[i] {
                limit(self.x[i], d[i], s.lower[i], s.upper[i]);
            }
        }
        let (x, dx) = (self.scaling.unscale(&self.x), self.scaling.unscale(d));
        let values = columns_times(&self.a, &x).component_mul(&self.scaling.e);
        let slopes = columns_times(&self.a, &dx).component_mul(&self.scaling.e);
        for i in 0..M {
            if !self.in_row[i] {
                limit(values[i], slopes[i], s.row_lower[i], s.row_upper[i]);
            }
        }
        t.unwrap_or_else(T::zero)
    }

    /// `x` with every bound of the working set exactly at its value: the
    /// working set holds them as equalities, which `x = R⁻¹ u` meets only to
    /// rounding (2e-6 at a 2e10 condition number).
    fn held_at_bounds(&self, mut x: SVector<T, N>) -> SVector<T, N> {
        for &(c, sign, _) in self.ws.iter().take(self.len) {
            if let Constraint::Bound(i) = c {
                x[i] = if sign > T::zero() {
                    self.upper[i]
                } else {
                    self.lower[i]
                };
            }
        }
        x
    }

    /// One step of iterative refinement of the optimum `u` on the working
    /// set: `u = v − v0` cancels when `v0 = R⁻ᵀ f` is large against `u` (a
    /// far unconstrained minimum pulled back by a constraint loses 1e-6 of
    /// `u` at `‖v0‖ / ‖u‖ = 1e10`). With the signed residuals `r_i = s_i (b_i
    /// − m_i·u)` and `(S M_W M_Wᵀ S) y = r` (the kept `LDLᵀ`), `u + Σ y_i
    /// s_i m_i` meets every working-set constraint again and `λ − y` keeps
    /// `v = −Σ λ_i s_i m_i`. A non-finite correction is not applied.
    fn refined(&mut self, u: SVector<T, N>) -> SVector<T, N> {
        let n = self.len;
        if n == 0 {
            return u;
        }
        let mut r = SVector::<T, N>::zeros();
        for i in 0..n {
            let (c, s, _) = self.ws[i];
            let (lo, hi) = self.bounds(c);
            let b = if s > T::zero() { hi } else { lo };
            r[i] = s * (b - self.row_dot(c, &u.data.0[0]));
        }
        let y = self.ldl_solve(&r);
        if !y.iter().all(|v| v.is_finite()) {
            return u;
        }
        let mut refined = u;
        for i in 0..n {
            let (c, s, _) = self.ws[i];
            let w = y[i] * s;
            for (uk, &mk) in refined.as_mut_slice().iter_mut().zip(self.row(c)) {
                *uk += w * mk;
            }
            self.lambda[i] -= y[i];
        }
        refined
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
        // A violation below the rounding of `u = v − v0` is noise: counting
        // it makes the working set cycle (f32, a large `v0`).
        let noise = T::default_epsilon() * real(8.0) * v0.amax();
        let tol_p = self.settings.primal_tolerance.max(noise);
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
                let u = self.refined(u);
                self.x = self.primal(&u);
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
}
