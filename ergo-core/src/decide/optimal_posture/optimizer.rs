//! The posture optimiser: settings, results, and the optimisation spread
//! over calls (one start after another, each a run of the
//! [`Sqp`](crate::decide::sqp::Sqp)).

use nalgebra::{SVector, Vector2, Vector3};

use super::evaluator::{Differences, Evaluator, Frame, Point, Rows, Workspace};
use super::problem::{Kind, Problem, Signature};
use crate::Real;
use crate::body::kinematics::Posture;
use crate::decide::qp;
use crate::decide::sqp::{self, Hessian, Info, Sqp, Status};
use crate::error::{Error, Input};
use crate::real;

/// Optimiser settings; [`Settings::default`] picks values for the scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings<T> {
    /// Cap on SQP iterations per solve (the anytime budget).
    pub max_iterations: usize,
    /// Converged when the QP step is at most this (rad, ∞-norm), or…
    pub step_tolerance: T,
    /// …the change of `f` it predicts, `|∇fᵀd|`, is at most this times
    /// `1 + |f|` (the step then only moves along directions `f` hardly
    /// depends on, e.g. the free arm), and…
    pub optimality_tolerance: T,
    /// …and no constraint is violated by more than this.
    pub feasibility_tolerance: T,
    /// Largest change of a joint angle per iteration (rad).
    pub trust_radius: T,
    /// Relative step of the forward differences.
    pub difference_step: T,
    /// Levenberg damping δ of the Gauss–Newton Hessian, relative to its
    /// largest diagonal entry.
    pub damping: T,
    /// Cap on halvings of the step in the line search.
    pub max_backtracks: usize,
    /// Cap on the penalty ρ of the merit function. ρ follows the largest QP
    /// multiplier; a multiplier blown up by a nearly flat constraint
    /// gradient (e.g. `M̃` at an eigenvalue crossing) would otherwise freeze
    /// the iterates.
    pub max_penalty: T,
    /// Settings of the QP subproblems.
    pub qp: qp::Settings<T>,
}

impl<T: Real> Default for Settings<T> {
    /// f64: 50 iterations, step 1e-6 rad, optimality 1e-7, feasibility
    /// 1e-6, differences 1e-7, damping 1e-6. f32: 50 iterations, step
    /// 1e-3, optimality 1e-4, feasibility 1e-4, differences 1e-3, damping
    /// 1e-4. Both: trust radius 0.3 rad, 8 backtracks, penalty cap 1e4.
    ///
    /// The damping bounds the condition number of the QP's Hessian by about
    /// its inverse: 1e4 in f32 keeps its Cholesky factor accurate (1e4 ε ≈
    /// 1e-3). With 1e-6 in f32, joints the objective hardly depends on (the
    /// free arm) leave the Hessian singular to f32 rounding, the QP falls
    /// back to its proximal iterations, and its steps and multipliers lose
    /// their accuracy.
    fn default() -> Self {
        let double = T::default_epsilon() < real(1e-10);
        let pick = |a: f64, b: f64| real::<T>(if double { a } else { b });
        Self {
            max_iterations: 50,
            step_tolerance: pick(1e-6, 1e-3),
            optimality_tolerance: pick(1e-7, 1e-4),
            feasibility_tolerance: pick(1e-6, 1e-4),
            trust_radius: real(0.3),
            difference_step: pick(1e-7, 1e-3),
            damping: pick(1e-6, 1e-4),
            max_backtracks: 8,
            max_penalty: real(1e4),
            qp: qp::Settings::default(),
        }
    }
}

impl<T: Real> Settings<T> {
    /// Checks that tolerances are finite and positive and caps non-zero.
    pub fn validate(&self) -> Result<(), Error> {
        let checks = [
            (self.step_tolerance, "step_tolerance"),
            (self.optimality_tolerance, "optimality_tolerance"),
            (self.feasibility_tolerance, "feasibility_tolerance"),
            (self.trust_radius, "trust_radius"),
            (self.difference_step, "difference_step"),
            (self.damping, "damping"),
            (self.max_penalty, "max_penalty"),
        ];
        for (v, name) in checks {
            if !(v > T::zero()) || !v.is_finite() {
                return Err(Error::OutOfRange(Input::Optimiser(name)));
            }
        }
        if self.max_iterations == 0 {
            return Err(Error::OutOfRange(Input::Optimiser("max_iterations")));
        }
        self.qp
            .validate()
            .map_err(|_| Error::OutOfRange(Input::Optimiser("qp")))
    }

    /// The settings of the SQP runs: damped BFGS after a Gauss–Newton start.
    fn sqp(&self) -> sqp::Settings<T> {
        sqp::Settings {
            step_tolerance: self.step_tolerance,
            optimality_tolerance: self.optimality_tolerance,
            feasibility_tolerance: self.feasibility_tolerance,
            trust_radius: self.trust_radius,
            damping: self.damping,
            max_backtracks: self.max_backtracks,
            max_penalty: self.max_penalty,
            hessian: Hessian::Bfgs,
            qp: self.qp,
        }
    }
}

/// The ergonomic quantities of one posture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Assessment<T, const N: usize> {
    /// ΔΓ (eq. 8), N·m.
    pub torques: SVector<T, N>,
    /// `f` of eq. 9 with this solve's weights (plus the capacity term).
    pub objective: T,
    /// `M̃`, if the problem has an arm capacity (0 at a singular arm).
    pub capacity: Option<T>,
    /// CoP of the loaded body (world).
    pub cop: Vector2<T>,
    /// The part: grip point of the operating hand (world).
    pub part: Vector3<T>,
}

/// The result of [`Optimizer::solve`].
#[derive(Clone, Copy, Debug)]
pub struct Solution<T, const N: usize> {
    /// How it ended.
    pub status: Status,
    /// The optimised posture, its base placed so the feet stay put.
    pub posture: Posture<T, N>,
    /// The start posture's quantities.
    pub before: Assessment<T, N>,
    /// The optimised posture's quantities.
    pub after: Assessment<T, N>,
    /// The part target in the start posture's base frame Σ0 (kim2021 §3.2:
    /// the robot moves the part by `after.part − before.part`).
    pub part_in_base: Vector3<T>,
    /// The weights `w_k` of eq. 9.
    pub weights: SVector<T, N>,
    /// Statistics.
    pub info: Info<T>,
}

/// Whether to start from the posture given or from the last solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// From the given posture, with an empty QP working set.
    Cold,
    /// From the previous solution (if any) and the QP's last working set;
    /// weights and feet still come from the given posture.
    Warm,
}

/// Progress of an optimisation spread over calls.
#[must_use]
#[derive(Clone, Copy, Debug)]
pub enum Progress<T, const N: usize> {
    /// Not finished; call `resume` again.
    Running,
    /// Finished (any `Status`), with the solution.
    Done(Solution<T, N>),
}

/// Whether `x` beats `best`: feasible before infeasible, then the lower
/// objective (feasible) or the lower violation (infeasible).
fn better<T: Real, const N: usize, const M: usize>(
    ev: &Evaluator<'_, '_, T, N, M>,
    x: &Point<T, N, M>,
    best: Option<&Point<T, N, M>>,
    tol: T,
) -> bool {
    let Some(b) = best else { return true };
    let (vx, vb) = (ev.violation(x), ev.violation(b));
    match (vx <= tol, vb <= tol) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => ev.objective(x) < ev.objective(b),
        (false, false) => vx < vb,
    }
}

/// An optimisation in progress: what [`Optimizer::begin`] fixed, the start
/// being iterated, the best result so far.
#[derive(Clone, Debug)]
struct Run<T, const N: usize, const M: usize> {
    /// The problem's values, to catch a changed problem.
    signature: Signature<T, N>,
    frame: Frame<T, N, M>,
    before: Assessment<T, N>,
    /// The first start (clamped into the bounds).
    first: SVector<T, N>,
    /// Whether the problem's seeds follow the first start.
    seeded: bool,
    /// The next start to begin: 0 the first, `k` seed `k − 1`.
    next: usize,
    /// Cap on SQP iterations over all starts.
    budget: usize,
    /// The start being iterated.
    current: Option<sqp::Run<T, Point<T, N, M>, N, M>>,
    best: Option<(Status, Point<T, N, M>)>,
    info: Info<T>,
}

/// The constraints at the last solution: each row's kind and slack, the
/// joint bounds and angles.
#[derive(Clone, Debug)]
struct Last<T, const N: usize, const M: usize> {
    kinds: [Kind; M],
    slack: SVector<T, M>,
    len: usize,
    bounds: [(T, T); N],
    q: SVector<T, N>,
}

impl<T: Real, const N: usize, const M: usize> Last<T, N, M> {
    fn new() -> Self {
        Self {
            kinds: [Kind::Capacity; M],
            slack: SVector::zeros(),
            len: 0,
            bounds: [(T::zero(), T::zero()); N],
            q: SVector::zeros(),
        }
    }

    /// Keeps the rows and bounds of `problem` at `x`.
    fn record(&mut self, rows: &Rows<T, M>, problem: &Problem<'_, T, N>, x: &Point<T, N, M>) {
        let (lower, upper) = (&rows.bounds.lower, &rows.bounds.upper);
        self.len = rows.bounds.len;
        self.kinds = rows.kind;
        for i in 0..self.len {
            self.slack[i] = (x.rows[i] - lower[i]).min(upper[i] - x.rows[i]);
        }
        self.q = x.q;
        for i in 0..N {
            self.bounds[i] = (problem.lower[i], problem.upper[i]);
        }
    }
}

/// The posture optimiser and its warm-start state. `N` joints, `M` QP rows:
/// 6 for the foot closure in double support, one per edge of the support
/// polygon (4 for one foot, up to 8 for two), 3 for the part box, 1 for the
/// capacity constraint, 1 for the hand orientation.
#[derive(Clone, Debug)]
pub struct Optimizer<T, const N: usize, const M: usize> {
    settings: Settings<T>,
    sqp: Sqp<T, N, M>,
    previous: Option<SVector<T, N>>,
    run: Option<Run<T, N, M>>,
    differences: Differences<T, N, M>,
    last: Last<T, N, M>,
}

impl<T: Real, const N: usize, const M: usize> Optimizer<T, N, M> {
    /// An optimiser with validated `settings`.
    pub fn new(settings: Settings<T>) -> Result<Self, Error> {
        settings.validate()?;
        Ok(Self {
            settings,
            sqp: Sqp::new(settings.sqp())?,
            previous: None,
            run: None,
            differences: Differences::new(),
            last: Last::new(),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &Settings<T> {
        &self.settings
    }

    /// Optimises the posture of `problem`'s worker, who stands as in
    /// `start` (the current posture, e.g. from the suit): the weights, the
    /// feet and the support polygon come from it. Joint angles outside the
    /// bounds are clamped to them first. The budget is
    /// [`Settings::max_iterations`] per start (the start or the previous
    /// solution, then each of [`Problem::seeds`] on a cold start).
    /// [`Optimizer::begin`], then [`Optimizer::resume`] to the end.
    pub fn solve(
        &mut self,
        problem: &Problem<'_, T, N>,
        start: &Posture<T, N>,
        mode: Start,
    ) -> Result<Solution<T, N>, Error> {
        let budget = self.solve_budget(problem);
        self.solve_within(problem, start, mode, budget)
    }

    /// [`Optimizer::solve`] within at most `budget` SQP iterations in all
    /// (anytime mode): when it runs out, the best feasible posture found so
    /// far is returned with [`Status::BudgetExhausted`].
    pub fn solve_within(
        &mut self,
        problem: &Problem<'_, T, N>,
        start: &Posture<T, N>,
        mode: Start,
        budget: usize,
    ) -> Result<Solution<T, N>, Error> {
        self.run = None;
        let mut ws = self.start(problem, start, mode, budget)?;
        let progress = self.advance(problem, &mut ws, budget);
        self.run = None;
        // The whole budget in one call always ends the optimisation.
        match progress? {
            Progress::Done(s) => Ok(s),
            Progress::Running => Err(Error::OutOfRange(Input::Optimiser("budget"))),
        }
    }

    /// The budget of [`Optimizer::solve`]: [`Settings::max_iterations`] per start.
    fn solve_budget(&self, problem: &Problem<'_, T, N>) -> usize {
        let starts = problem.seeds.len().saturating_add(1);
        self.settings.max_iterations.saturating_mul(starts)
    }

    /// Begins optimising `problem` from `start` (validates, evaluates the
    /// start, sets the weights and the feet): one forward pass for the feet
    /// and one evaluation, no QP. Replaces any optimisation in progress. The
    /// budget is that of [`Optimizer::solve`]; the optimisation then
    /// proceeds by [`Optimizer::resume`].
    pub fn begin(
        &mut self,
        problem: &Problem<'_, T, N>,
        start: &Posture<T, N>,
        mode: Start,
    ) -> Result<(), Error> {
        self.run = None;
        let budget = self.solve_budget(problem);
        self.start(problem, start, mode, budget)?;
        Ok(())
    }

    /// Begins the optimisation of [`Optimizer::begin`] with a total budget
    /// of SQP iterations; the workspaces it evaluated the start in.
    fn start<'m>(
        &mut self,
        problem: &Problem<'m, T, N>,
        start: &Posture<T, N>,
        mode: Start,
        budget: usize,
    ) -> Result<Workspace<'m, T, N>, Error> {
        start.validate()?;
        let (mut frame, mut ws) = Frame::new(problem, start)?;
        let step = self.settings.difference_step;
        let mut ev = Evaluator::new(problem, &mut frame, &mut ws, &mut self.differences, step);
        let current = ev.eval(&start.q)?;
        ev.weigh(&current);
        let before = ev.assess(&current);
        let clamp = |q: &SVector<T, N>| {
            SVector::from_fn(|i, _| q[i].clamp(problem.lower[i], problem.upper[i]))
        };
        let (first, seeded) = match (mode, self.previous) {
            (Start::Warm, Some(q)) => (clamp(&q), false),
            _ => (clamp(&start.q), true),
        };
        if mode == Start::Cold {
            self.sqp.reset();
        }
        if budget == 0 {
            return Err(Error::OutOfRange(Input::Optimiser("budget")));
        }
        self.run = Some(Run {
            signature: problem.signature(),
            frame,
            before,
            first,
            seeded,
            next: 0,
            budget,
            current: None,
            best: None,
            info: Info::new(),
        });
        Ok(ws)
    }

    /// At most `budget` SQP iterations (≥ 1) of the optimisation begun by
    /// [`Optimizer::begin`], on the same problem: the caller passes the same
    /// problem again. A problem whose values differ from those it began with
    /// (bounds, tool, hand, stance, limits, margin, box, orientation,
    /// capacity settings, number of seeds) is refused with
    /// [`Error::OutOfRange`]`(`[`Input::Optimiser`]`("problem"))`, the
    /// optimisation kept; what it borrows (the body model, the SESC
    /// parameters, the arm and its muscles, the seeds' values) is not
    /// compared: given others, the iterates continue on them from where they
    /// are, with the weights, feet and rows fixed at the beginning.
    /// `Err` only for bad input (also a zero budget, or no optimisation
    /// begun); every outcome is a status.
    ///
    /// **Cost.** One SQP iteration evaluates the model at most
    /// `N + B + 5` times (`B` = [`Settings::max_backtracks`]): `N` forward
    /// differences, the full step, three second-order corrections, `B`
    /// backtracks (a restoration needs at most `B + 1`), and the first
    /// evaluation of a start (the start or a seed) in the start's first
    /// iteration; and solves at most 4 QPs (the subproblem and three
    /// corrections, or the subproblem and a restoration). So a call with
    /// `budget = k` costs at most `k (N + B + 5)` evaluations and `4k`
    /// QPs, plus one forward pass for the solution's posture in the call
    /// that returns [`Progress::Done`] (setting up the kinematic workspaces
    /// costs none).
    pub fn resume(
        &mut self,
        problem: &Problem<'_, T, N>,
        budget: usize,
    ) -> Result<Progress<T, N>, Error> {
        if budget == 0 {
            return Err(Error::OutOfRange(Input::Optimiser("budget")));
        }
        match &self.run {
            None => return Err(Error::OutOfRange(Input::Optimiser("no optimisation begun"))),
            Some(run) if run.signature != problem.signature() => {
                return Err(Error::OutOfRange(Input::Optimiser("problem")));
            }
            Some(_) => {}
        }
        let progress = self.advance(problem, &mut Workspace::new(problem), budget);
        if !matches!(progress, Ok(Progress::Running)) {
            self.run = None;
        }
        progress
    }

    /// Whether an optimisation is in progress.
    pub fn running(&self) -> bool {
        self.run.is_some()
    }

    /// Drops the optimisation in progress, if any.
    pub fn cancel(&mut self) {
        self.run = None;
    }

    /// The statistics of the optimisation in progress so far (SQP and QP
    /// iterations of every start, the current one included, and model
    /// evaluations, the beginning's included); `None` when none is in
    /// progress. A caller that spreads the optimisation over control cycles
    /// reads the work of each cycle from the differences.
    pub fn progress(&self) -> Option<Info<T>> {
        let run = self.run.as_ref()?;
        let mut info = run.info;
        info.iterations += run.current.as_ref().map_or(0, |c| c.iterations());
        info.evaluations = run.frame.evaluations;
        Some(info)
    }

    /// At most `budget` iterations of the optimisation in progress, start
    /// after start, in the workspaces `ws`; the solution when the last start
    /// ended or the run's budget is spent.
    fn advance<'m>(
        &mut self,
        problem: &Problem<'m, T, N>,
        ws: &mut Workspace<'m, T, N>,
        budget: usize,
    ) -> Result<Progress<T, N>, Error> {
        let Some(run) = self.run.as_mut() else {
            return Err(Error::OutOfRange(Input::Optimiser("no optimisation begun")));
        };
        let tol = self.settings.feasibility_tolerance;
        let step = self.settings.difference_step;
        let mut ev = Evaluator::new(problem, &mut run.frame, ws, &mut self.differences, step);
        let mut spent = 0;
        loop {
            let current = match &mut run.current {
                Some(current) => current,
                None => {
                    let cap = self
                        .settings
                        .max_iterations
                        .min(run.budget - run.info.iterations);
                    let q0 = match run.next {
                        0 => Some(run.first),
                        k if run.seeded => problem.seeds.get(k - 1).map(|q| {
                            SVector::from_fn(|i, _| q[i].clamp(problem.lower[i], problem.upper[i]))
                        }),
                        _ => None,
                    };
                    let Some(q0) = q0.filter(|_| cap > 0) else {
                        break;
                    };
                    if spent == budget {
                        return Ok(Progress::Running);
                    }
                    if run.next > 0 {
                        self.sqp.reset();
                    }
                    let x0 = ev.eval(&q0)?;
                    run.next += 1;
                    run.current.insert(self.sqp.begin(x0, cap))
                }
            };
            let done = current.iterations();
            let outcome = self.sqp.step(&mut ev, current, budget - spent);
            spent += current.iterations() - done;
            let Some(o) = outcome else {
                return Ok(Progress::Running);
            };
            run.current = None;
            run.info.iterations += o.info.iterations;
            run.info.qp_iterations += o.info.qp_iterations;
            if better(&ev, &o.x, run.best.as_ref().map(|b| &b.1), tol) {
                run.best = Some((o.status, o.x));
                run.info.feasible = o.info.feasible;
                run.info.violation = o.info.violation;
            }
        }
        let Some((status, x)) = &run.best else {
            return Err(Error::OutOfRange(Input::Optimiser("budget")));
        };
        let mut status = *status;
        let seeded = run.seeded && !problem.seeds.is_empty();
        if status == Status::Converged && run.info.iterations >= run.budget && seeded {
            status = Status::BudgetExhausted;
        }
        let mut info = run.info;
        info.evaluations = ev.frame.evaluations;
        self.previous = Some(x.q);
        self.last.record(&ev.frame.rows, problem, x);
        let posture = ev.posture(&x.q)?;
        let (r0, x0) = &ev.frame.base;
        let part_in_base = r0.tr_mul(&(x.part - x0));
        Ok(Progress::Done(Solution {
            status,
            posture,
            before: run.before,
            after: ev.assess(x),
            part_in_base,
            weights: ev.frame.weights,
            info,
        }))
    }

    /// Each constraint of the last solve with its slack at the returned
    /// posture (negative when violated): rows first, then joint bounds.
    pub fn slacks(&self) -> impl Iterator<Item = (Kind, T)> + '_ {
        let last = &self.last;
        let rows = (0..last.len).map(|i| (last.kinds[i], last.slack[i]));
        let joints = (0..N).map(|i| {
            let (l, u) = last.bounds[i];
            (Kind::JointLimit(i), (last.q[i] - l).min(u - last.q[i]))
        });
        rows.chain(joints)
    }

    /// The constraints active at the returned posture (slack within the
    /// feasibility tolerance).
    pub fn active(&self) -> impl Iterator<Item = Kind> + '_ {
        let tol = self.settings.feasibility_tolerance * real(10.0);
        self.slacks()
            .filter(move |(k, s)| s.abs() <= tol && !matches!(k, Kind::FootClosure(_)))
            .map(|(k, _)| k)
    }

    /// The constraints the returned posture violates (after
    /// [`Status::Infeasible`]: those that block).
    pub fn violated(&self) -> impl Iterator<Item = Kind> + '_ {
        let tol = self.settings.feasibility_tolerance;
        self.slacks()
            .filter(move |(_, s)| *s < -tol)
            .map(|(k, _)| k)
    }
}
