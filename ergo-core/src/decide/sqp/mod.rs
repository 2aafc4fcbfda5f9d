//! A generic, resumable SQP for small dense nonlinear programs over ergo's
//! active-set [`QpSolver`]: the posture optimiser
//! ([`optimal_posture`](crate::decide::optimal_posture)), the LBR's inverse
//! kinematics ([`Iiwa14::inverse_kinematics`](crate::robot::iiwa::Iiwa14::inverse_kinematics))
//! and the simulated worker's posture solve are problems for it.
//!
//! **Problem** ([`Nlp`]). Over `q ∈ ℝᴺ`,
//!
//! `min f(q)  subject to  q_L ≤ q ≤ q_U,  c_L ≤ c(q) ≤ c_U`
//!
//! with at most `M` rows `c` (equalities as `c_L = c_U`). The problem
//! evaluates `f` and `c` at a point and linearises them there: `∇f`, the
//! row Jacobian `G = ∂c/∂q` and, when asked, a positive semidefinite model
//! `H` of `∇²f` (Gauss–Newton `Jᵀ W J` for a weighted least-squares `f`),
//! from forward differences or analytic derivatives, as it chooses.
//!
//! **Method** (Nocedal & Wright 2006, ch. 18). At each iterate `x` the QP
//!
//! `min ½ dᵀ B d + ∇fᵀ d  subject to  max(q_L − q, −r) ≤ d ≤ min(q_U − q, r),
//! c_L − c ≤ G d ≤ c_U − c`
//!
//! with `B` the damped model `H + δ max(1, max Hᵢᵢ) I` ([`Settings::damping`])
//! or its damped BFGS update ([`Hessian`]) and `r` a trust radius so the
//! linearisation stays valid. The step is accepted by a backtracking line
//! search on the ℓ1 merit function `φ = f + ρ Σ viol` (§18.3), `ρ` kept
//! above the largest QP multiplier, after up to [`CORRECTIONS`]
//! second-order corrections of a rejected full step (against the Maratos
//! effect near curved active constraints). If the linearised constraints
//! have no solution, a restoration step minimises the squared violation;
//! if that makes no progress the run ends [`Status::Infeasible`]. The best
//! feasible iterate is kept, so a run cut short by its iteration budget
//! returns a usable point (anytime mode).
//!
//! **Without rows** (the IKs) the subproblem has bounds only: its Newton
//! step `−B⁻¹ ∇f` (a Cholesky solve) is taken when it lies within the
//! bounds and the trust box, the active-set QP is built and solved only
//! when it does not, and there are no second-order corrections.
//!
//! **Resumable.** A run is a plain value ([`Run`]) the caller keeps:
//! [`Sqp::begin`] starts one from an evaluated point, [`Sqp::step`] does at
//! most a given number of iterations of it and says whether it ended, so a
//! control cycle can spread a run over its periods. The iterates do not
//! depend on how the run is split.
//!
//! **Cost of one iteration**, worst case, with `B` = [`Settings::max_backtracks`]:
//! the problem's [`Nlp::linearise`], one QP; then either the line search
//! (one evaluation of the full step, up to [`CORRECTIONS`] corrections of
//! one QP and one evaluation each, then up to `B` evaluations: `4 + B`
//! evaluations and 3 QPs), or a restoration (one QP and up to `B + 1`
//! evaluations). So at most `4 + B` evaluations and 4 QPs besides the
//! linearisation (`N` evaluations for forward differences).

mod curvature;
mod settings;

use nalgebra::{SMatrix, SVector};

pub use settings::{CORRECTIONS, Hessian, Info, Settings, Status};

use crate::Real;
use crate::decide::qp::{self, Constraint, QpSolver};
use crate::error::{Error, Input};
use crate::math::Cholesky;
use crate::real;
use curvature::{Curvature, damped};
use settings::next_radius;

/// The variables and row values of one evaluation.
pub trait Iterate<T, const N: usize, const M: usize> {
    /// The variables `q`.
    fn q(&self) -> &SVector<T, N>;
    /// The row values `c(q)`; entries past [`Rows::len`] are zero.
    fn rows(&self) -> &SVector<T, M>;
}

/// A nonlinear program for the [`Sqp`].
pub trait Nlp<T: Real, const N: usize, const M: usize> {
    /// One evaluation: the variables, the row values and whatever the
    /// problem needs for `f` and its derivatives.
    type Point: Iterate<T, N, M> + Copy;

    /// Evaluates at `q` (within the bounds).
    fn evaluate(&mut self, q: &SVector<T, N>) -> Result<Self::Point, Error>;

    /// `f` at an evaluated point.
    fn objective(&self, x: &Self::Point) -> T;

    /// `(∇f, G)` at `x`; with `hessian`, also writes the model `H` of
    /// `∇²f` into it (symmetric positive semidefinite, undamped).
    fn linearise(
        &mut self,
        x: &Self::Point,
        hessian: Option<&mut SMatrix<T, N, N>>,
    ) -> Result<(SVector<T, N>, SMatrix<T, M, N>), Error>;

    /// `q_L`.
    fn lower(&self) -> &SVector<T, N>;

    /// `q_U`.
    fn upper(&self) -> &SVector<T, N>;

    /// The rows' bounds.
    fn rows(&self) -> &Rows<T, M>;

    /// Evaluations so far (for [`Info::evaluations`]).
    fn evaluations(&self) -> usize;

    /// The problem's own acceptance test, checked before each iteration and
    /// at the budget's end: `true` ends the run [`Status::Converged`] at `x`
    /// (e.g. an IK within its tolerances). None by default.
    fn solved(&self, _x: &Self::Point) -> bool {
        false
    }
}

/// The bounds of the constraint rows: the first `len` of `M`, the rest free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rows<T, const M: usize> {
    /// `c_L` (−∞ for none).
    pub lower: SVector<T, M>,
    /// `c_U` (+∞ for none).
    pub upper: SVector<T, M>,
    /// Rows in use.
    pub len: usize,
}

impl<T: Real, const M: usize> Rows<T, M> {
    /// No rows.
    pub fn new() -> Self {
        Self {
            lower: SVector::repeat(-inf::<T>()),
            upper: SVector::repeat(inf::<T>()),
            len: 0,
        }
    }

    /// Appends a row `lower ≤ c ≤ upper`; fails when all `M` are in use.
    pub fn push(&mut self, lower: T, upper: T) -> Result<(), Error> {
        if self.len == M {
            return Err(Error::Capacity { capacity: M });
        }
        self.lower[self.len] = lower;
        self.upper[self.len] = upper;
        self.len += 1;
        Ok(())
    }

    /// `Σ max(0, c_L − c, c − c_U)` and the largest term.
    pub fn violation(&self, c: &SVector<T, M>) -> (T, T) {
        let (mut sum, mut max) = (T::zero(), T::zero());
        for i in 0..self.len {
            let v = (self.lower[i] - c[i])
                .max(c[i] - self.upper[i])
                .max(T::zero());
            sum += v;
            max = max.max(v);
        }
        (sum, max)
    }
}

impl<T: Real, const M: usize> Default for Rows<T, M> {
    fn default() -> Self {
        Self::new()
    }
}

/// +∞ in `T`.
fn inf<T: Real>() -> T {
    real(f64::INFINITY)
}

/// A run in progress: the iterate and what the method carries between
/// iterations. `X` is the problem's [`Nlp::Point`].
#[derive(Clone, Copy, Debug)]
pub struct Run<T, X, const N: usize, const M: usize> {
    x: X,
    rho: T,
    radius: T,
    memory: Option<Curvature<T, N, M>>,
    best: Option<(T, X)>,
    iterations: usize,
    cap: usize,
    qp_iterations: usize,
}

impl<T, X, const N: usize, const M: usize> Run<T, X, N, M> {
    /// Iterations done.
    pub fn iterations(&self) -> usize {
        self.iterations
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug)]
pub struct Outcome<T, X> {
    /// The status.
    pub status: Status,
    /// The result: the final iterate, or the best feasible one when the
    /// budget ran out or the run stalled.
    pub x: X,
    /// Statistics.
    pub info: Info<T>,
}

/// The solver: its settings, the buffer of the problem's Hessian model and
/// the QP workspace, whose working set carries over from one QP to the next
/// (warm starts) until [`Sqp::reset`]. With rows (`M > 0`) the QP workspace
/// is built with the solver, so a run never builds one; without, at the
/// first QP (a problem with bounds only may never need one).
#[derive(Clone, Debug)]
pub struct Sqp<T, const N: usize, const M: usize> {
    settings: Settings<T>,
    model: SMatrix<T, N, N>,
    qp: Option<QpSolver<T, N, M>>,
}

impl<T: Real, const N: usize, const M: usize> Sqp<T, N, M> {
    /// A solver with validated `settings`.
    pub fn new(settings: Settings<T>) -> Result<Self, Error> {
        settings.validate()?;
        let qp = if M == 0 {
            None
        } else {
            let unit = SVector::repeat(T::one());
            let free = SVector::repeat(inf::<T>());
            let qp = QpSolver::new(
                &SMatrix::identity(),
                &SVector::zeros(),
                &(-unit),
                &unit,
                &SMatrix::zeros(),
                &(-free),
                &free,
                settings.qp,
            );
            Some(qp.map_err(|_| Error::OutOfRange(Input::Optimiser("qp")))?)
        };
        Ok(Self {
            settings,
            model: SMatrix::zeros(),
            qp,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &Settings<T> {
        &self.settings
    }

    /// Drops the QP's working set: the next QP starts cold.
    pub fn reset(&mut self) {
        if let Some(qp) = &mut self.qp {
            qp.reset();
        }
    }

    /// A run from the evaluated point `x0` of at most `cap` iterations.
    pub fn begin<X>(&self, x0: X, cap: usize) -> Run<T, X, N, M> {
        Run {
            x: x0,
            rho: T::one(),
            radius: self.settings.trust_radius,
            memory: None,
            best: None,
            iterations: 0,
            cap,
            qp_iterations: 0,
        }
    }

    /// A whole run from `x0`: [`Sqp::begin`], then [`Sqp::step`] to its end.
    pub fn solve<P: Nlp<T, N, M>>(
        &mut self,
        problem: &mut P,
        x0: P::Point,
        cap: usize,
    ) -> Outcome<T, P::Point> {
        let mut run = self.begin(x0, cap);
        loop {
            if let Some(outcome) = self.step(problem, &mut run, usize::MAX) {
                return outcome;
            }
        }
    }

    /// At most `budget` iterations of `run` on `problem` (the problem it
    /// began on); `Some` when the run ended. The outcome is always a
    /// status: a trial point the problem cannot evaluate is a rejected
    /// step, an iterate it cannot linearise [`Status::NumericalError`].
    pub fn step<P: Nlp<T, N, M>>(
        &mut self,
        problem: &mut P,
        run: &mut Run<T, P::Point, N, M>,
        budget: usize,
    ) -> Option<Outcome<T, P::Point>> {
        let mut spent = 0;
        loop {
            if problem.solved(&run.x) {
                return Some(self.finish(problem, run, Status::Converged));
            }
            if run.iterations >= run.cap {
                return Some(self.finish(problem, run, Status::BudgetExhausted));
            }
            if spent == budget {
                return None;
            }
            spent += 1;
            run.iterations += 1;
            if let Some(status) = self.iteration(problem, run) {
                return Some(self.finish(problem, run, status));
            }
        }
    }

    /// One iteration from `run.x`; `Some` when the run ends.
    fn iteration<P: Nlp<T, N, M>>(
        &mut self,
        p: &mut P,
        run: &mut Run<T, P::Point, N, M>,
    ) -> Option<Status> {
        let s = self.settings;
        let x = &run.x;
        let (viol, max_viol) = p.rows().violation(x.rows());
        let f = p.objective(x);
        let feasible = max_viol <= s.feasibility_tolerance;
        if feasible && run.best.as_ref().is_none_or(|(b, _)| f < *b) {
            run.best = Some((f, *x));
        }
        let fresh = run.memory.is_none() || s.hessian == Hessian::Model;
        // The iterate was evaluated: a model that cannot linearise it there
        // broke down numerically.
        let Ok((grad, jr)) = p.linearise(x, fresh.then_some(&mut self.model)) else {
            return Some(Status::NumericalError);
        };
        let h = match &mut run.memory {
            Some(m) if !fresh => {
                m.update(&grad, &jr);
                damped(&m.b, s.damping)
            }
            _ => damped(&self.model, s.damping),
        };
        let q = x.q();
        let radius = run.radius;
        let step_lower = SVector::from_fn(|i, _| (p.lower()[i] - q[i]).max(-radius));
        let step_upper = SVector::from_fn(|i, _| (p.upper()[i] - q[i]).min(radius));
        let sub = Linearisation {
            grad: &grad,
            rows: &jr,
            lower: &step_lower,
            upper: &step_upper,
        };
        // Without rows the subproblem has bounds only: its Newton step,
        // shortened to the trust radius, is the step while it stays inside
        // the bounds, without the active-set QP.
        let newton = if p.rows().len == 0 {
            newton_step(&h, &grad, radius, &step_lower, &step_upper)
        } else {
            None
        };
        let d = match newton {
            Some(d) => d,
            None => {
                let row_lower = p.rows().lower - x.rows();
                let row_upper = p.rows().upper - x.rows();
                let (solved, qp) = self.subproblem(&h, &sub, &row_lower, &row_upper);
                // At an infeasible iterate the subproblem may be infeasible,
                // and in f32 the dual active-set QP does not always detect
                // it: it cycles to its cap, or its proximal iterations stall
                // far outside the trust box (which it reports as
                // `NumericalError`). There a step is used only if the QP met
                // its constraints to the feasibility tolerance; otherwise the
                // iterate is restored first.
                let (met, d) = match qp {
                    Some(qp) => {
                        run.qp_iterations += qp.info().iterations;
                        let residual = qp.info().primal_residual;
                        (
                            feasible || residual <= s.feasibility_tolerance,
                            *qp.solution(),
                        )
                    }
                    None => (false, SVector::zeros()),
                };
                match solved {
                    qp::Status::Solved if met => d,
                    _ if solved == qp::Status::Infeasible || !feasible => {
                        return match self.restore(p, x, &sub) {
                            Some(y) => {
                                run.x = y;
                                None
                            }
                            None => Some(Status::Infeasible),
                        };
                    }
                    _ => return Some(Status::NumericalError),
                }
            }
        };
        let decrease = -grad.dot(&d);
        let flat = decrease.abs() <= s.optimality_tolerance * (T::one() + f.abs());
        if feasible && (d.amax() <= s.step_tolerance || flat) {
            return Some(Status::Converged);
        }
        let mut lambda = SVector::<T, M>::zeros();
        if let (None, Some(qp)) = (newton, &self.qp) {
            for (c, l) in qp.multipliers() {
                if let Constraint::Row(r) = c {
                    lambda[r] = l;
                    run.rho = run.rho.max((l.abs() * real(1.1)).min(s.max_penalty));
                }
            }
        }
        let merit = f + run.rho * viol;
        let slope = grad.dot(&d) - run.rho * viol;
        match self.line_search(p, x, &d, &sub, merit, slope, run.rho) {
            Some((y, alpha)) => {
                if s.hessian == Hessian::Bfgs {
                    let step = *y.q() - q;
                    let m = run.memory.get_or_insert_with(|| Curvature::new(h));
                    m.remember(step, grad, jr, lambda);
                }
                run.radius = next_radius(radius, d.amax(), alpha, &s);
                run.x = y;
                None
            }
            None => Some(Status::Stalled),
        }
    }

    /// The outcome of a run that ended with `status`.
    fn finish<P: Nlp<T, N, M>>(
        &self,
        p: &P,
        run: &Run<T, P::Point, N, M>,
        mut status: Status,
    ) -> Outcome<T, P::Point> {
        let tol = self.settings.feasibility_tolerance;
        let mut x = run.x;
        let mut best = run.best;
        let (_, max_viol) = p.rows().violation(x.rows());
        let feasible_now = max_viol <= tol;
        if status == Status::BudgetExhausted || status == Status::Stalled {
            if feasible_now && best.is_none_or(|(b, _)| p.objective(&x) < b) {
                best = Some((p.objective(&x), x));
            }
            if let Some((_, b)) = best {
                x = b;
            }
        }
        let (_, violation) = p.rows().violation(x.rows());
        let info = Info {
            iterations: run.iterations,
            evaluations: p.evaluations(),
            qp_iterations: run.qp_iterations,
            feasible: violation <= tol,
            violation,
        };
        if status == Status::Converged && !info.feasible {
            status = Status::Stalled;
        }
        Outcome { status, x, info }
    }

    /// Sets up and solves the QP subproblem `min ½ dᵀ h d + gᵀ d` within
    /// the step bounds of `sub` and `row_lower ≤ G d ≤ row_upper` (building
    /// the QP workspace at the first): its status, and the solver unless the
    /// data were refused.
    fn subproblem(
        &mut self,
        h: &SMatrix<T, N, N>,
        sub: &Linearisation<'_, T, N, M>,
        row_lower: &SVector<T, M>,
        row_upper: &SVector<T, M>,
    ) -> (qp::Status, Option<&QpSolver<T, N, M>>) {
        let (f, lower, upper, a) = (sub.grad, sub.lower, sub.upper, sub.rows);
        let set = match &mut self.qp {
            Some(qp) => qp
                .update_matrices(h, a)
                .and_then(|_| qp.update_linear(f, lower, upper, row_lower, row_upper)),
            None => QpSolver::new(
                h,
                f,
                lower,
                upper,
                a,
                row_lower,
                row_upper,
                self.settings.qp,
            )
            .map(|qp| {
                self.qp = Some(qp);
            }),
        };
        match (set, &mut self.qp) {
            (Ok(()), Some(qp)) => (qp.solve(), Some(qp)),
            _ => (qp::Status::NumericalError, None),
        }
    }

    /// Armijo backtracking on the ℓ1 merit function, after up to
    /// [`CORRECTIONS`] second-order corrections of a rejected full step
    /// (Nocedal & Wright §18.3), each from the last corrected step. A trial
    /// point the problem cannot evaluate is rejected like one that does not
    /// decrease the merit.
    #[allow(clippy::too_many_arguments)]
    fn line_search<P: Nlp<T, N, M>>(
        &mut self,
        p: &mut P,
        x: &P::Point,
        d: &SVector<T, N>,
        sub: &Linearisation<'_, T, N, M>,
        merit: T,
        slope: T,
        rho: T,
    ) -> Option<(P::Point, T)> {
        let c1: T = real(1e-4);
        let accepts = |p: &P, y: &P::Point, alpha: T| {
            let (viol, _) = p.rows().violation(y.rows());
            p.objective(y) + rho * viol <= merit + c1 * alpha * slope.min(T::zero())
        };
        let mut y = trial(p, x.q(), d)?;
        if accepts(p, &y, T::one()) {
            return Some((y, T::one()));
        }
        // Corrections correct the rows' linearisation: none without rows.
        let corrections = if p.rows().len == 0 { 0 } else { CORRECTIONS };
        let mut step = *d;
        for _ in 0..corrections {
            let Some(d2) = self.correction(p, &y, &step, sub) else {
                break;
            };
            let Some(corrected) = trial(p, x.q(), &d2) else {
                break;
            };
            (y, step) = (corrected, d2);
            if accepts(p, &y, T::one()) {
                return Some((y, T::one()));
            }
        }
        let mut alpha = T::one();
        for _ in 0..self.settings.max_backtracks {
            alpha *= real(0.5);
            if let Some(y) = trial(p, x.q(), &(d * alpha))
                && accepts(p, &y, alpha)
            {
                return Some((y, alpha));
            }
        }
        None
    }

    /// The second-order correction step: the last QP with row bounds
    /// `c_L − c(x + d) + G d` (and `c_U` likewise).
    fn correction<P: Nlp<T, N, M>>(
        &mut self,
        p: &P,
        y: &P::Point,
        d: &SVector<T, N>,
        sub: &Linearisation<'_, T, N, M>,
    ) -> Option<SVector<T, N>> {
        let qp = self.qp.as_mut()?;
        let shift = sub.rows * d - y.rows();
        let row_lower = p.rows().lower + shift;
        let row_upper = p.rows().upper + shift;
        qp.update_linear(sub.grad, sub.lower, sub.upper, &row_lower, &row_upper)
            .ok()?;
        (qp.solve() == qp::Status::Solved).then(|| *qp.solution())
    }

    /// A Gauss–Newton step on the squared violation within the step bounds
    /// of `sub`. `None` if it does not reduce the violation by at least 1 %.
    fn restore<P: Nlp<T, N, M>>(
        &mut self,
        p: &mut P,
        x: &P::Point,
        sub: &Linearisation<'_, T, N, M>,
    ) -> Option<P::Point> {
        let rows = p.rows();
        let c = x.rows();
        let mut g = SMatrix::<T, M, N>::zeros();
        let mut r = SVector::<T, M>::zeros();
        for i in 0..rows.len {
            let below = rows.lower[i] - c[i];
            let above = c[i] - rows.upper[i];
            if below > T::zero() || above > T::zero() {
                g.set_row(i, &sub.rows.row(i));
                r[i] = if below > T::zero() { -below } else { above };
            }
        }
        let (before, _) = rows.violation(c);
        let mut h = g.transpose() * g;
        // gᵀg has the rank of the violated rows only: damped for the QP's
        // conditioning (√ε relative), not by the Levenberg setting alone.
        let floor = T::default_epsilon().sqrt();
        let damp = self.settings.damping.max(floor) * h.diagonal().max().max(T::one());
        h += SMatrix::<T, N, N>::identity() * damp;
        let f = g.transpose() * r;
        let free = SVector::repeat(inf::<T>());
        let least_squares = Linearisation {
            grad: &f,
            rows: &SMatrix::zeros(),
            lower: sub.lower,
            upper: sub.upper,
        };
        self.reset();
        let d = match self.subproblem(&h, &least_squares, &(-free), &free) {
            (qp::Status::Solved, Some(qp)) => Some(*qp.solution()),
            _ => None,
        };
        self.reset();
        let d = d?;
        let mut alpha = T::one();
        for _ in 0..=self.settings.max_backtracks {
            if let Some(y) = trial(p, x.q(), &(d * alpha))
                && p.rows().violation(y.rows()).0 < before * real(0.99)
            {
                return Some(y);
            }
            alpha *= real(0.5);
        }
        None
    }
}

/// The linear terms of an iteration's QP subproblem: `∇f`, the rows'
/// Jacobian `G` and the step bounds (the joint bounds and the trust box).
struct Linearisation<'a, T, const N: usize, const M: usize> {
    grad: &'a SVector<T, N>,
    rows: &'a SMatrix<T, M, N>,
    lower: &'a SVector<T, N>,
    upper: &'a SVector<T, N>,
}

/// The minimiser `d = −H⁻¹ g` of `½ dᵀ H d + gᵀ d` if `H` is positive
/// definite, scaled by `min(1, radius / ‖d‖∞)`, if that lies within
/// `[lower, upper]`. Scaling keeps the direction of the step where clipping
/// it to the trust box would not: for a damped least squares with a pull
/// toward a seed (the IKs) the step then follows Buss (2004, §5), whose
/// clipped steps can wander to a far solution of a redundant chain.
fn newton_step<T: Real, const N: usize>(
    h: &SMatrix<T, N, N>,
    g: &SVector<T, N>,
    radius: T,
    lower: &SVector<T, N>,
    upper: &SVector<T, N>,
) -> Option<SVector<T, N>> {
    let d = Cholesky::new(h)?.solve(&(-g));
    let longest = d.amax();
    let d = if longest > radius {
        d * (radius / longest)
    } else {
        d
    };
    (0..N)
        .all(|i| d[i] >= lower[i] && d[i] <= upper[i])
        .then_some(d)
}

/// The problem evaluated at `q + d`, clamped into the bounds (the QP meets
/// them only to its tolerance); `None` where the problem cannot evaluate it
/// (a numerical breakdown of its model there: the trial is rejected).
fn trial<T: Real, const N: usize, const M: usize, P: Nlp<T, N, M>>(
    p: &mut P,
    q: &SVector<T, N>,
    d: &SVector<T, N>,
) -> Option<P::Point> {
    let (lower, upper) = (p.lower(), p.upper());
    let next = SVector::from_fn(|i, _| (q[i] + d[i]).clamp(lower[i], upper[i]));
    p.evaluate(&next).ok()
}
