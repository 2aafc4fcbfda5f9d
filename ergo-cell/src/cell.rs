//! The cycle: one [`Cell::step`] per FRI period.

use ergo_core::body::Side;
use ergo_core::body::kinematics::Posture;
use ergo_core::decide::optimal_posture::Optimizer;
use ergo_core::observe::load::Tool;
use ergo_core::robot::contact_force::{PushDetector, external_wrench};
use ergo_core::robot::retarget::Retarget;
use ergo_core::robot::task::{self, Grip, Motion, RobotLink, Step, Task};
use ergo_core::time::Instant;
use ergo_core::{Error, Input, Real, real};
use nalgebra::{SVector, Vector3};

use crate::act::{Arm, Measured};
use crate::config::CellConfig;
use crate::io::{
    BODY_JOINTS as J, BodyStatus, Command, Costs, Diagnostics, HoldReason, Inputs, Link, Output,
    ROBOT_JOINTS as R,
};
use crate::meter::Meter;
use crate::observe::{Observation, observe};
use crate::plan::{Context, Planner, Work};
use crate::setup::SideSetup;

/// Shortest and longest step (s) the velocity filter and the trajectory
/// clock take: a repeated timestamp or a long gap does not divide by zero
/// or jump the trajectory.
const DT_MIN: f64 = 1e-4;
const DT_MAX: f64 = 0.02;
/// The step assumed before the first timestamp difference (s).
const DT_FIRST: f64 = 0.002;

/// One co-manipulation cell: every workspace its cycle needs, owned, so the
/// whole cell can live in a `static` on a board.
#[derive(Clone, Debug)]
pub struct Cell<T: Real> {
    config: CellConfig<T>,
    tool: Tool<T>,
    sides: [SideSetup<T>; 2],
    task: Task<T>,
    retarget: Option<Retarget<T>>,
    push: PushDetector<T>,
    planner: Planner<T>,
    arm: Arm<T>,
    epoch: Option<Instant>,
    last: Option<Instant>,
    commanded: bool,
    place: Option<Vector3<T>>,
}

/// The body state of one step, judged.
struct Body<'a, T: Real> {
    status: BodyStatus,
    /// The fresh posture for the task's hand, with its receive time.
    task_side: Option<(&'a Posture<T, J>, Instant)>,
    /// The fresh posture for the tool's hand.
    tool_side: Option<&'a Posture<T, J>>,
}

impl<T: Real> Cell<T> {
    /// A cell for `config`, the robot at rest at joint position `q0`.
    ///
    /// Builds the models of both sides and scans the arm's workspace for
    /// `M_max` (two default-grid scans): this is the one call whose cost is
    /// not bounded per step; call it before the control loop starts.
    pub fn new(config: &CellConfig<T>, q0: &SVector<T, R>) -> Result<Self, Error> {
        config.validate()?;
        joints_finite(q0)?;
        let tool = config.tool()?;
        let part_box = config.geometry.part_box();
        let threshold = config.plan.capacity_threshold;
        let side = |s| SideSetup::new(&config.subject, s, tool, part_box, threshold);
        Ok(Self {
            config: *config,
            tool,
            sides: [side(Side::Left)?, side(Side::Right)?],
            task: Task::new(config.geometry.poses, config.task)?,
            retarget: None,
            push: config.push,
            planner: Planner::new(Optimizer::new(config.plan.optimiser)?),
            arm: Arm::new(config.motion, q0)?,
            epoch: None,
            last: None,
            commanded: false,
            place: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &CellConfig<T> {
        &self.config
    }

    /// The task's state.
    pub fn state(&self) -> task::State {
        self.task.state()
    }

    /// Back to homing, also out of `Stopped`: the task restarts, the
    /// optimisation and the last plan are dropped, and the cell waits for
    /// the link to command again.
    pub fn reset(&mut self) {
        self.task.reset();
        self.planner.reset();
        self.push.reset();
        self.retarget = None;
        self.commanded = false;
    }

    /// One step for the robot message that arrived at `inputs.now`: observe
    /// the worker, decide (retargeting, the push, the task, a bounded slice
    /// of the posture optimisation) and act (the impedance torques). Never
    /// fails: invalid inputs and kernel errors end in
    /// [`Command::Hold`] with the reason, and so does a link that is not
    /// commanding. `meter` is read at the stage boundaries.
    pub fn step(&mut self, inputs: &Inputs<T>, meter: &mut impl Meter) -> Output<T> {
        let start = meter.read();
        let mut out = self.idle_output();
        if let Err(e) = check_robot(inputs) {
            out.command = Command::Hold(HoldReason::Invalid(e));
            return out;
        }
        if inputs.robot.link == Link::Monitoring && !self.commanded {
            out.command = Command::Hold(HoldReason::NotCommanding);
            return out;
        }
        self.commanded = true;
        match self.run(inputs, meter, start, &mut out) {
            Ok(Some(torque)) => out.command = Command::Torque(torque),
            Ok(None) => out.command = Command::Hold(HoldReason::Stopped),
            Err(e) => out.command = Command::Hold(HoldReason::Kernel(e)),
        }
        out
    }

    /// The stages of a commanding step; `Ok(None)` when the task stopped.
    fn run(
        &mut self,
        inputs: &Inputs<T>,
        meter: &mut impl Meter,
        start: u64,
        out: &mut Output<T>,
    ) -> Result<Option<SVector<T, R>>, Error> {
        let now = inputs.now;
        let dt = self.dt(now);
        let time = self.secs(now);
        let m = self.arm.measure(&inputs.robot.q, real(dt))?;
        let body = self.judge(inputs);
        let observation = self.observe(&body, inputs.tool);
        let observed = meter.read();
        let work = self.decide(&body, &m, out);
        let motion = self.task_output(inputs, &body, &m, time, observation.is_some(), out)?;
        let decided = meter.read();
        let torque = self.arm.act(&motion, &m, real(dt))?;
        let acted = meter.read();
        let d = &mut out.diagnostics;
        d.body = body.status;
        d.overloading = observation.map(|o| o.overloading);
        d.iterations = work.iterations;
        d.evaluations = work.evaluations;
        d.costs = Costs {
            observe: observed.wrapping_sub(start),
            decide: decided.wrapping_sub(observed),
            act: acted.wrapping_sub(decided),
        };
        self.diagnose(&m, out);
        Ok(torque)
    }

    /// The time step since the last step, limited to [`DT_MIN`, `DT_MAX`] (s).
    fn dt(&mut self, now: Instant) -> f64 {
        let dt = self
            .last
            .map_or(DT_FIRST, |t| now.since(t).secs_f64().clamp(DT_MIN, DT_MAX));
        self.last = Some(now);
        dt
    }

    /// `t` on the cell's time axis: seconds since its first step.
    fn secs(&mut self, t: Instant) -> T {
        let epoch = *self.epoch.get_or_insert(t);
        real(t.since(epoch).secs_f64())
    }

    /// The body state judged against the timeout, the character and the
    /// sides the task and the tool need.
    fn judge<'a>(&self, inputs: &'a Inputs<T>) -> Body<'a, T> {
        let hand = self.task.hand();
        let none = |status| Body {
            status,
            task_side: None,
            tool_side: None,
        };
        let Some(b) = &inputs.body else {
            return none(BodyStatus::Missing);
        };
        if b.character != self.config.character {
            return none(BodyStatus::OtherCharacter);
        }
        if inputs.now.since(b.received) > self.config.timing.body_max_age {
            return none(BodyStatus::Stale);
        }
        let task_side = b.posture(hand).map(|p| (p, b.received));
        Body {
            status: if task_side.is_some() {
                BodyStatus::Fresh
            } else {
                BodyStatus::SideMissing(hand)
            },
            task_side,
            tool_side: inputs.tool.and_then(|s| b.posture(s)),
        }
    }

    /// ΔΓ of the tool in the hand holding it, and the worker's place; none
    /// without a fresh posture of that side.
    fn observe(&mut self, body: &Body<'_, T>, tool: Option<Side>) -> Option<Observation<T>> {
        let (side, posture) = (tool?, body.tool_side?);
        let s = &self.sides[side.index()];
        let o = observe(s.model(), s.sesc(), side, &self.tool, posture).ok()?;
        self.place = Some(o.place);
        Some(o)
    }

    /// A slice of the posture optimisation.
    fn decide(&mut self, body: &Body<'_, T>, m: &Measured<T>, out: &mut Output<T>) -> Work<T> {
        let state = self.task.state();
        let epoch = self.epoch.unwrap_or(Instant::ZERO);
        let ctx = Context {
            waiting: state.step == Step::Waiting && self.task.with_worker(),
            hand: self.task.hand(),
            since: self.task.since(),
            body: body
                .task_side
                .map(|(p, t)| (p, t, real::<T>(t.since(epoch).secs_f64()))),
            tcp: &m.tcp,
        };
        let c = &self.config;
        let work = self.planner.step(
            &self.sides,
            &c.geometry,
            c.timing.retry,
            &ctx,
            c.plan.iterations_per_step,
        );
        out.plan = work.finished;
        work
    }

    /// Retargeting, the push detector and the task's update.
    fn task_output(
        &mut self,
        inputs: &Inputs<T>,
        body: &Body<'_, T>,
        m: &Measured<T>,
        time: T,
        observed: bool,
        out: &mut Output<T>,
    ) -> Result<Motion<T>, Error> {
        let wrench = external_wrench(&m.jacobian, &inputs.robot.tau_ext, T::zero())?;
        let hand = self.task.hand();
        let task_inputs = task::Inputs {
            time,
            tool: inputs.tool,
            body_fresh: body.task_side.is_some(),
            link: match inputs.robot.link {
                Link::Commanding => RobotLink::Commanding,
                Link::Degraded => RobotLink::Degraded,
                Link::Monitoring => RobotLink::Lost,
            },
            grip: inputs.grip,
            motion_done: self.arm.motion_done(),
            target: self.planner.target(hand, self.task.since()),
            worker_moved: observed && self.worker_moved(time)?,
            push: self.push.update(time, &wrench),
        };
        let o = self.task.update(&task_inputs);
        out.grip = o.grip;
        out.transition = o.transition;
        out.diagnostics.fault = match o.motion {
            Motion::Hold(f) => Some(f),
            _ => None,
        };
        Ok(o.motion)
    }

    /// The retargeting rule of kim2019 on the worker's place on the floor.
    fn worker_moved(&mut self, time: T) -> Result<bool, Error> {
        let Some(p) = self.place else {
            return Ok(false);
        };
        match &mut self.retarget {
            Some(r) => Ok(r.update(time, p).is_some()),
            None => {
                let mut r = Retarget::new(self.config.timing.dead_zone, self.config.timing.delay)?;
                r.reset(p);
                self.retarget = Some(r);
                Ok(false)
            }
        }
    }

    /// The diagnostics that describe the state after the step.
    fn diagnose(&self, m: &Measured<T>, out: &mut Output<T>) {
        let d = &mut out.diagnostics;
        let state = self.task.state();
        let hand = self.task.hand();
        let shown = matches!(state.step, Step::Approaching | Step::Holding);
        let last = self.planner.last().filter(|p| p.hand == hand);
        d.state = state;
        d.hand = hand;
        d.with_worker = self.task.with_worker();
        d.target = last.and_then(|p| p.target);
        d.capacity = last.and_then(|p| p.after.capacity);
        d.guide = last
            .filter(|p| shown && p.target.is_some())
            .map(|p| (p.hand, p.q));
        d.tcp = m.tcp;
        d.desired = self.arm.desired();
        d.optimising = self.planner.running();
    }

    /// The output of a step that commands nothing (filled in by the stages
    /// that run).
    fn idle_output(&self) -> Output<T> {
        let desired = self.arm.desired();
        Output {
            command: Command::Hold(HoldReason::NotCommanding),
            grip: Grip::Keep,
            transition: None,
            plan: None,
            diagnostics: Diagnostics {
                state: self.task.state(),
                hand: self.task.hand(),
                with_worker: self.task.with_worker(),
                fault: None,
                body: BodyStatus::Missing,
                overloading: None,
                target: None,
                capacity: None,
                guide: None,
                tcp: desired,
                desired,
                optimising: self.planner.running(),
                iterations: 0,
                evaluations: 0,
                costs: Costs::default(),
            },
        }
    }
}

/// The robot measurement must be finite to be used.
fn check_robot<T: Real>(inputs: &Inputs<T>) -> Result<(), Error> {
    let r = &inputs.robot;
    joints_finite(&r.q)?;
    if let Some(i) = r.tau_ext.iter().position(|x| !x.is_finite()) {
        return Err(Error::NotFinite(Input::Torque(i)));
    }
    Ok(())
}

/// Joint positions must be finite; the first that is not is named.
fn joints_finite<T: Real>(q: &SVector<T, R>) -> Result<(), Error> {
    match q.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Error::NotFinite(Input::JointAngle(i))),
        None => Ok(()),
    }
}
