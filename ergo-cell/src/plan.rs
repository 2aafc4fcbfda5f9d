//! Decide: the ergonomic posture optimisation of kim2021 §3.1, spread over
//! the cycles, and the robot target made from its optimum (§3.2).
//!
//! While the task waits with the worker for a target for the operating
//! hand, an optimisation begins from the first fresh body state received
//! after the wait began, and runs at most
//! [`PlanSettings::iterations_per_step`](crate::config::PlanSettings::iterations_per_step)
//! SQP iterations per step until it ends. A feasible optimum becomes the
//! target that moves the part by the optimised grip displacement, clamped to
//! the workspace box; an infeasible one is reported, and the next attempt
//! waits for a body state [`Timing::retry`](crate::config::Timing::retry)
//! newer. An optimisation whose wait ended, or whose hand is no longer the
//! task's, is dropped.

use ergo_core::Real;
use ergo_core::body::Side;
use ergo_core::body::kinematics::Posture;
use ergo_core::decide::optimal_posture::{Info, Optimizer, Progress, Solution, Start};
use ergo_core::robot::handover::robot_target;
use ergo_core::robot::task::Target;
use ergo_core::time::{Duration, Instant};
use nalgebra::Isometry3;

use crate::config::Geometry;
use crate::io::{BODY_JOINTS as J, Plan};
use crate::setup::SideSetup;

/// QP rows of the sagittal problem: 4 support edges, 3 part-box axes and
/// the capacity.
pub(crate) const ROWS: usize = 8;

/// What the planner needs to know of this step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Context<'a, T: Real> {
    /// The task waits with the worker for a target.
    pub(crate) waiting: bool,
    /// The task's operating hand.
    pub(crate) hand: Side,
    /// When the task entered its state (s, the cell's time axis).
    pub(crate) since: T,
    /// The fresh posture of the hand's side, its receive time and that
    /// time on the cell's axis (s).
    pub(crate) body: Option<(&'a Posture<T, J>, Instant, T)>,
    /// The TCP now (robot base frame).
    pub(crate) tcp: &'a Isometry3<T>,
}

/// What the planner did in one step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Work<T: Real> {
    /// An optimisation that finished.
    pub(crate) finished: Option<Plan<T>>,
    /// SQP iterations run.
    pub(crate) iterations: usize,
    /// Model evaluations run.
    pub(crate) evaluations: usize,
}

impl<T: Real> Work<T> {
    /// No work.
    const NONE: Self = Self {
        finished: None,
        iterations: 0,
        evaluations: 0,
    };
}

/// An optimisation in progress.
#[derive(Clone, Copy, Debug)]
struct Run<T: Real> {
    hand: Side,
    body_time: Instant,
    body_secs: T,
    /// The start posture's pelvis across (world y, m).
    pelvis_y: T,
    steps: usize,
}

/// The optimiser, the run in progress and the last plan.
#[derive(Clone, Debug)]
pub(crate) struct Planner<T: Real> {
    optimizer: Optimizer<T, J, ROWS>,
    run: Option<Run<T>>,
    last: Option<Plan<T>>,
    failed_at: Option<Instant>,
}

impl<T: Real> Planner<T> {
    pub(crate) fn new(optimizer: Optimizer<T, J, ROWS>) -> Self {
        Self {
            optimizer,
            run: None,
            last: None,
            failed_at: None,
        }
    }

    /// The last plan's target, if it is for `hand` and was computed from a
    /// body state received at or after `since` (the task takes no other).
    pub(crate) fn target(&self, hand: Side, since: T) -> Option<Target<T>> {
        self.last
            .and_then(|p| p.target)
            .filter(|t| t.hand == hand && t.time >= since)
    }

    /// The last plan.
    pub(crate) fn last(&self) -> Option<&Plan<T>> {
        self.last.as_ref()
    }

    /// Whether an optimisation is in progress.
    pub(crate) fn running(&self) -> bool {
        self.run.is_some()
    }

    /// Drops the run in progress and the last plan.
    pub(crate) fn reset(&mut self) {
        self.optimizer.cancel();
        self.run = None;
        self.last = None;
        self.failed_at = None;
    }

    /// One step: drop a run that no longer fits, begin one if the task
    /// waits for a target and none is usable, and run at most `budget` SQP
    /// iterations of it.
    pub(crate) fn step(
        &mut self,
        sides: &[SideSetup<T>; 2],
        geometry: &Geometry<T>,
        retry: Duration,
        ctx: &Context<'_, T>,
        budget: usize,
    ) -> Work<T> {
        if self.run.is_some_and(|r| !ctx.waiting || r.hand != ctx.hand) {
            self.optimizer.cancel();
            self.run = None;
        }
        let idle = self.run.is_none() && ctx.waiting && self.target(ctx.hand, ctx.since).is_none();
        if let (true, Some((posture, time, secs))) = (idle, ctx.body) {
            let retry_due = self.failed_at.is_none_or(|f| time >= f + retry);
            if retry_due && secs >= ctx.since {
                self.begin(&sides[ctx.hand.index()], ctx.hand, posture, time, secs);
            }
        }
        let Some(mut run) = self.run else {
            return Work::NONE;
        };
        let setup = &sides[run.hand.index()];
        let before = self.optimizer.progress();
        run.steps += 1;
        let progress = self.optimizer.resume(&setup.problem(), budget);
        let after = match &progress {
            Ok(Progress::Done(s)) => Some(s.info),
            _ => self.optimizer.progress(),
        };
        let count = |f: fn(&Info<T>) -> usize| {
            let [b, a] = [before, after].map(|i| i.as_ref().map_or(0, f));
            a.saturating_sub(b)
        };
        let mut work = Work {
            finished: None,
            iterations: count(|i| i.iterations),
            evaluations: count(|i| i.evaluations),
        };
        match progress {
            Ok(Progress::Running) => self.run = Some(run),
            Ok(Progress::Done(solution)) => {
                let plan = self.plan(setup, geometry, &run, &solution, ctx.tcp);
                work.finished = Some(plan);
                self.finish(&run, Some(plan));
            }
            Err(_) => self.finish(&run, None),
        }
        work
    }

    fn begin(
        &mut self,
        setup: &SideSetup<T>,
        hand: Side,
        posture: &Posture<T, J>,
        time: Instant,
        secs: T,
    ) {
        let start = self.optimizer.begin(&setup.problem(), posture, Start::Cold);
        self.run = start.is_ok().then_some(Run {
            hand,
            body_time: time,
            body_secs: secs,
            pelvis_y: posture.position.y,
            steps: 0,
        });
        if start.is_err() {
            self.failed_at = Some(time);
        }
    }

    /// Ends `run` with `plan` (none: the optimiser refused the problem).
    fn finish(&mut self, run: &Run<T>, plan: Option<Plan<T>>) {
        self.run = None;
        if plan.is_none_or(|p| p.target.is_none()) {
            self.failed_at = Some(run.body_time);
        }
        if plan.is_some() {
            self.last = plan;
        }
    }

    /// The plan of a finished optimisation: its robot target if feasible
    /// (kim2021 §3.2). The sagittal model is planar, so the part goes in
    /// front of the operating shoulder wherever the worker now stands, and
    /// starts from where the TCP is across.
    fn plan(
        &self,
        setup: &SideSetup<T>,
        geometry: &Geometry<T>,
        run: &Run<T>,
        s: &Solution<T, J>,
        tcp: &Isometry3<T>,
    ) -> Plan<T> {
        let target = s.info.feasible.then(|| {
            let base = geometry.robot_base;
            let mut now = s.before.part;
            now.y = (base * tcp).translation.y;
            let mut optimised = s.after.part;
            optimised.y = run.pelvis_y + setup.shoulder_y();
            robot_target(tcp, &now, &optimised, &base, &geometry.workspace).ok()
        });
        let handover = target.flatten();
        Plan {
            body_time: run.body_time,
            hand: run.hand,
            status: s.status,
            feasible: s.info.feasible,
            iterations: s.info.iterations,
            steps: run.steps,
            before: s.before,
            after: s.after,
            q: s.posture.q,
            target: handover.map(|h| Target {
                pose: h.target,
                hand: run.hand,
                time: run.body_secs,
            }),
            clamped: handover.is_some_and(|h| h.clamped),
        }
    }
}
