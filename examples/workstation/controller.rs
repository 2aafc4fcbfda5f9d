//! The controller side of one 500 Hz cycle: observe (the worker's
//! overloading torques from the suit's body state), decide (retargeting,
//! push detection, posture optimisation, the task state machine) and act
//! (quintic trajectory, Cartesian impedance with double-diagonalisation
//! damping). No I/O here: the cell hands it the FRI measurement, the latest
//! body state and the hand's status, and sends what it answers.

use std::time::Instant;

use ergo_core::assess::muscle::ArmMuscles;
use ergo_core::assess::workspace::{ArmRange, DEFAULT_GRID, scan};
use ergo_core::body::Side;
use ergo_core::body::anthropometry::Anthropometry;
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::{arm, sagittal};
use ergo_core::decide::optimal_posture::{
    ArmCapacity, Assessment, CapacityTerm, Optimizer, PartBox, Problem, Settings, Start,
    TorqueLimits,
};
use ergo_core::observe::cop::Stance;
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::overloading_torques;
use ergo_core::observe::sesc::Sesc;
use ergo_core::robot::contact_force::{PushDetector, external_wrench};
use ergo_core::robot::handover::robot_target;
use ergo_core::robot::iiwa::{Iiwa14, IkSettings, IkStatus};
use ergo_core::robot::impedance::{Impedance, ImpedanceGains, ImpedanceInput};
use ergo_core::robot::retarget::Retarget;
use ergo_core::robot::task::{
    Grip, GripState, Inputs, Motion, RobotLink, State, Step, Target, Task, TaskSettings, Transition,
};
use ergo_core::robot::trajectory::PoseTrajectory;
use ergo_core::{Error, Input};
use nalgebra::{Isometry3, SVector, Vector3};

use crate::scenario::{Scenario, poses, robot_base, workspace};

/// Sagittal joints.
pub const J: usize = sagittal::JOINTS;
/// Robot joints.
pub const R: usize = 7;

/// Peak TCP speeds of the trajectories (m/s, rad/s) and their shortest
/// duration (s): slow enough for a worker to follow.
const LINEAR_SPEED: f64 = 0.25;
const ANGULAR_SPEED: f64 = 0.5;
const MIN_DURATION: f64 = 1.0;
/// After an optimisation found no feasible posture, the next try waits this
/// long (s).
const RETRY: f64 = 1.0;
/// Velocity filter: first-order low-pass of the position differences.
const VELOCITY_FILTER: f64 = 0.3;

/// The worker's body as the suit reports it, mapped onto the sagittal model
/// of the operating side.
#[derive(Clone, Copy, Debug)]
pub struct Body {
    /// Posture.
    pub posture: Posture<f64, J>,
    /// When it was received (s, cell clock).
    pub time: f64,
    /// Whether it is fresh.
    pub fresh: bool,
}

/// What the cell measured this cycle.
#[derive(Clone, Copy, Debug)]
pub struct Measured {
    /// Time (s, cell clock).
    pub time: f64,
    /// Joint positions (rad).
    pub q: SVector<f64, R>,
    /// External joint torques (N·m).
    pub tau_ext: SVector<f64, R>,
    /// The FRI link.
    pub link: RobotLink,
    /// The gripper.
    pub grip: GripState,
    /// The hand holding the recognised tool.
    pub tool: Option<Side>,
}

/// What the controller answers.
#[derive(Clone, Copy, Debug)]
pub struct Command {
    /// Additional joint torques (N·m), or `None` to command nothing.
    pub torque: Option<SVector<f64, R>>,
    /// Gripper command.
    pub grip: Grip,
    /// State change.
    pub transition: Option<Transition<f64>>,
}

/// The cost of one cycle.
#[derive(Clone, Copy, Debug)]
pub struct Cost {
    /// Wall-clock time of observe + decide + act (s).
    pub seconds: f64,
    /// Whether the cycle ran a posture optimisation.
    pub optimised: bool,
}

/// One optimisation, for the report.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// When (s).
    pub time: f64,
    /// For which hand.
    pub hand: Side,
    /// Start posture quantities.
    pub before: Assessment<f64, J>,
    /// Optimised posture quantities.
    pub after: Assessment<f64, J>,
    /// The optimised joint angles.
    pub q: SVector<f64, J>,
    /// SQP iterations.
    pub iterations: usize,
    /// The robot target.
    pub target: Target<f64>,
    /// Whether the robot target was clamped to the workspace.
    pub clamped: bool,
}

/// The sagittal model and what the optimiser needs, for one side.
#[derive(Debug)]
struct SideModel {
    side: Side,
    model: BodyModel<f64, J>,
    sesc: Sesc<f64, J>,
    arm: BodyModel<f64, 4>,
    /// The shoulder's lateral offset from the pelvis (m, world y when facing +x).
    shoulder_y: f64,
}

/// The controller.
#[derive(Debug)]
pub struct Controller {
    robot: Iiwa14<f64>,
    impedance: Impedance<f64, R>,
    task: Task<f64>,
    retarget: Option<Retarget<f64>>,
    dead_zone: f64,
    delay: f64,
    push: PushDetector<f64>,
    optimizer: Optimizer<f64, J, 8>,
    sides: [SideModel; 2],
    muscles: ArmMuscles<f64>,
    capacity_max: f64,
    /// The tool, held at its centre of mass.
    tool: Tool<f64>,
    trajectory: Option<PoseTrajectory<f64>>,
    /// Trajectory clock (s): advances only while not holding.
    clock: f64,
    last_time: Option<f64>,
    q_prev: Option<SVector<f64, R>>,
    qd: SVector<f64, R>,
    q_null: SVector<f64, R>,
    /// Overloading torques of the last fresh body state.
    pub overloading: Option<SVector<f64, J>>,
    /// The worker's place on the floor in the last fresh body state.
    place: Option<Vector3<f64>>,
    /// The TCP pose of this cycle.
    pub tcp: Isometry3<f64>,
    /// The optimisations so far.
    pub plans: Vec<Plan>,
    /// Optimisations that found no feasible posture (or failed), and when
    /// the last one was.
    pub failed: usize,
    failed_at: Option<f64>,
    /// Cost of each cycle: observe + decide + act.
    pub costs: Vec<Cost>,
}

fn side_model(a: &Anthropometry<f64>, side: Side) -> Result<SideModel, Error> {
    let model = sagittal::model(a, side)?;
    Ok(SideModel {
        side,
        sesc: Sesc::from_model(&model),
        model,
        arm: arm::model(a, side)?,
        shoulder_y: match side {
            Side::Right => -a.shoulder_half_spacing,
            Side::Left => a.shoulder_half_spacing,
        },
    })
}

/// `M_max` over the sagittal arm's workspace (no abduction or rotation),
/// as in the polishing example.
fn capacity_max(arm: &BodyModel<f64, 4>, muscles: &ArmMuscles<f64>) -> Result<f64, Error> {
    let range = ArmRange::sagittal();
    let mut kin = Kinematics::new(arm);
    let scanned = scan(
        &mut kin,
        &Posture::zero(),
        Side::Right,
        [0, 1, 2, 3],
        muscles,
        &range,
        &DEFAULT_GRID,
        &mut [],
    )?;
    Ok(scanned.max)
}

fn degrees(d: [f64; J]) -> SVector<f64, J> {
    SVector::from(d.map(f64::to_radians))
}

/// The robot's workspace box as a world box for the optimiser's part
/// constraint (kim2021 eq. 12, 15).
fn part_box() -> PartBox<f64> {
    let (base, b) = (robot_base(), workspace());
    let corners = [b.min, b.max].map(|c| base.transform_point(&c.into()).coords);
    PartBox {
        lower: corners[0].inf(&corners[1]),
        upper: corners[0].sup(&corners[1]),
    }
}

impl Controller {
    /// A controller for `scenario`, the robot at joint position `q0`.
    pub fn new(scenario: &Scenario, q0: &SVector<f64, R>) -> Result<Self, Error> {
        let a = &scenario.anthropometry;
        let muscles = ArmMuscles::mobl()?;
        let sides = [side_model(a, Side::Right)?, side_model(a, Side::Left)?];
        let capacity_max = capacity_max(&sides[0].arm, &muscles)?;
        let robot = Iiwa14::new();
        let tcp = robot.forward_kinematics(q0)?;
        Ok(Self {
            impedance: Impedance::new(ImpedanceGains::default())?,
            task: Task::new(poses(), TaskSettings::default())?,
            retarget: None,
            dead_zone: scenario.dead_zone,
            delay: scenario.delay,
            push: PushDetector::default(),
            optimizer: Optimizer::new(Settings::default())?,
            sides,
            muscles,
            capacity_max,
            tool: Tool::new(scenario.tool_mass, Vector3::zeros())?,
            trajectory: None,
            clock: 0.0,
            last_time: None,
            q_prev: None,
            qd: SVector::zeros(),
            q_null: *q0,
            overloading: None,
            place: None,
            tcp,
            robot,
            plans: Vec::new(),
            failed: 0,
            failed_at: None,
            costs: Vec::new(),
        })
    }

    /// The task's state.
    pub fn state(&self) -> State {
        self.task.state()
    }

    /// The operating hand the task serves.
    pub fn hand(&self) -> Side {
        self.task.hand()
    }

    /// Whether the robot holds the part out to the worker (the phases in
    /// which the worker works on it).
    pub fn carrying(&self) -> bool {
        self.task.with_worker()
    }

    /// The optimised posture to show the worker (the paper's GUI), if the
    /// task is at or on its way to an optimised target.
    pub fn guide(&self) -> Option<(Side, SVector<f64, J>)> {
        let s = self.task.state();
        let shown = matches!(s.step, Step::Approaching | Step::Holding);
        self.plans
            .last()
            .filter(|p| shown && p.hand == self.task.hand())
            .map(|p| (p.hand, p.q))
    }

    fn side(&self, side: Side) -> &SideModel {
        &self.sides[usize::from(side == Side::Left)]
    }

    /// One cycle.
    pub fn cycle(&mut self, m: &Measured, body: Option<&Body>) -> Result<Command, Error> {
        let started = Instant::now();
        let plans = self.plans.len();
        let dt = self
            .last_time
            .map_or(0.002, |t| (m.time - t).clamp(1e-4, 0.02));
        self.last_time = Some(m.time);
        self.estimate_velocity(&m.q, dt);
        self.tcp = self.robot.forward_kinematics(&m.q)?;
        let jacobian = self.robot.jacobian(&m.q)?;
        let fresh = body.filter(|b| b.fresh);
        self.observe(fresh.filter(|_| m.tool.is_some()), m.tool)?;
        let target = self.decide_target(fresh)?;
        let wrench = external_wrench(&jacobian, &m.tau_ext, 0.0)?;
        let inputs = Inputs {
            time: m.time,
            tool: m.tool,
            body_fresh: fresh.is_some(),
            link: m.link,
            grip: m.grip,
            motion_done: self.motion_done(),
            target,
            worker_moved: self.worker_moved(m.time, fresh)?,
            push: self.push.update(m.time, &wrench),
        };
        let out = self.task.update(&inputs);
        let torque = self.act(&out.motion, &m.q, &jacobian, dt)?;
        self.costs.push(Cost {
            seconds: started.elapsed().as_secs_f64(),
            optimised: self.plans.len() > plans,
        });
        Ok(Command {
            torque,
            grip: out.grip,
            transition: out.transition,
        })
    }

    fn estimate_velocity(&mut self, q: &SVector<f64, R>, dt: f64) {
        if let Some(p) = self.q_prev {
            self.qd += ((q - p) / dt - self.qd) * (1.0 - VELOCITY_FILTER);
        }
        self.q_prev = Some(*q);
    }

    fn motion_done(&self) -> bool {
        self.trajectory
            .as_ref()
            .is_none_or(|t| self.clock >= t.duration())
    }

    /// The retargeting rule of kim2019 on the worker's place on the floor
    /// (the foot's midpoint: bending the knees or leaning is not moving).
    fn worker_moved(&mut self, time: f64, body: Option<&Body>) -> Result<bool, Error> {
        if body.is_none() {
            return Ok(false);
        }
        let Some(p) = self.place else {
            return Ok(false);
        };
        match &mut self.retarget {
            Some(r) => Ok(r.update(time, p).is_some()),
            None => {
                let mut r = Retarget::new(self.dead_zone, self.delay)?;
                r.reset(p);
                self.retarget = Some(r);
                Ok(false)
            }
        }
    }

    /// Observe: ΔΓ of the tool in the hand holding it (kim2021 eq. 8);
    /// nothing without a fresh body state and a recognised tool.
    fn observe(&mut self, body: Option<&Body>, tool: Option<Side>) -> Result<(), Error> {
        let (Some(b), Some(hand)) = (body, tool) else {
            self.overloading = None;
            return Ok(());
        };
        let s = self.side(hand);
        let kin = Kinematics::compute(&s.model, &b.posture)?;
        let env = Environment::default();
        let loads = HandLoads::tool(&kin, s.side, &self.tool, &env)?;
        let ov = overloading_torques(
            &kin,
            &s.sesc,
            &loads,
            Stance::Single(s.side),
            &Vector3::zeros(),
            &env,
        )?;
        let (heel, toe) = kin.heel_toe(s.side)?;
        let place = Vector3::new(heel.x + toe.x, heel.y + toe.y, 0.0) * 0.5;
        self.overloading = Some(ov.torques);
        self.place = Some(place);
        Ok(())
    }

    /// Decide: while the task waits for a target, optimise once from a body
    /// state newer than the wait's start (kim2021 §3.1) and turn the optimum
    /// into a TCP target (§3.2).
    fn decide_target(&mut self, body: Option<&Body>) -> Result<Option<Target<f64>>, Error> {
        let state = self.task.state();
        let waiting = state.step == Step::Waiting && self.task.with_worker();
        let hand = self.task.hand();
        let current = self
            .plans
            .last()
            .map(|p| p.target)
            .filter(|t| t.hand == hand && t.time >= self.task.since());
        let retry = self
            .failed_at
            .is_none_or(|t| body.is_some_and(|b| b.time >= t + RETRY));
        match (waiting && retry, current, body) {
            (true, None, Some(b)) if b.time >= self.task.since() => match self.optimise(b, hand) {
                Ok(plan) => {
                    self.plans.push(plan);
                    Ok(Some(plan.target))
                }
                // No feasible optimum from this body state: the part stays
                // where it is and the optimiser tries again later.
                Err(_) => {
                    self.failed_at = Some(b.time);
                    self.failed += 1;
                    Ok(None)
                }
            },
            _ => Ok(current),
        }
    }

    fn optimise(&mut self, b: &Body, hand: Side) -> Result<Plan, Error> {
        let s = &self.sides[usize::from(hand == Side::Left)];
        let mut p = Problem::new(
            &s.model,
            &s.sesc,
            s.side,
            self.tool,
            Stance::Single(s.side),
            TorqueLimits::sagittal(),
        );
        p.lower = degrees([-20.0, 0.0, -30.0, 0.0, 10.0]);
        p.upper = degrees([90.0, 120.0, 30.0, 90.0, 120.0]);
        p.part_box = Some(part_box());
        p.capacity = Some(ArmCapacity {
            model: &s.arm,
            muscles: &self.muscles,
            joints: ArmCapacity::<f64>::SAGITTAL,
            max: self.capacity_max,
            term: CapacityTerm::AtLeast(0.8),
        });
        let seeds = [0.25, 0.5, 0.75].map(|t| p.lower + (p.upper - p.lower) * t);
        p.seeds = &seeds;
        let sol = self.optimizer.solve(&p, &b.posture, Start::Cold)?;
        if !sol.info.feasible {
            return Err(Error::OutOfRange(Input::Optimiser("no feasible posture")));
        }
        // The sagittal model is planar: the part goes in front of the
        // operating shoulder, wherever the worker now stands.
        let base = robot_base();
        let tcp_world = base * self.tcp;
        let mut now = sol.before.part;
        now.y = tcp_world.translation.y;
        let mut optimised = sol.after.part;
        optimised.y = b.posture.position.y + s.shoulder_y;
        let h = robot_target(&self.tcp, &now, &optimised, &base, &workspace())?;
        Ok(Plan {
            time: b.time,
            hand,
            before: sol.before,
            after: sol.after,
            q: sol.posture.q,
            iterations: sol.info.iterations,
            target: Target {
                pose: h.target,
                hand,
                time: b.time,
            },
            clamped: h.clamped,
        })
    }

    /// Act: the trajectory and the Cartesian impedance torques (kim2019 eq. 8-10).
    fn act(
        &mut self,
        motion: &Motion<f64>,
        q: &SVector<f64, R>,
        jacobian: &nalgebra::SMatrix<f64, 6, R>,
        dt: f64,
    ) -> Result<Option<SVector<f64, R>>, Error> {
        let hold = match motion {
            Motion::Stop => return Ok(None),
            Motion::MoveTo(goal) => {
                self.start_trajectory(goal, q)?;
                false
            }
            Motion::Continue => false,
            Motion::Hold(_) => true,
        };
        if !hold {
            self.clock += dt;
        }
        let (desired, mut twist) = match &self.trajectory {
            Some(t) => {
                let s = t.sample(self.clock);
                (s.pose, s.twist)
            }
            None => (self.tcp, SVector::zeros()),
        };
        if hold {
            twist = SVector::zeros();
        }
        let mass = self.robot.mass_matrix(q)?;
        let out = self.impedance.torques(&ImpedanceInput {
            jacobian,
            mass_matrix: &mass,
            actual: &self.tcp,
            desired: &desired,
            desired_twist: &twist,
            q,
            qd: &self.qd,
            q_null: &self.q_null,
        })?;
        Ok(Some(out.torque))
    }

    /// A quintic from where the trajectory is now to `goal`, and the joint
    /// posture of the goal (IK) as the null-space rest posture.
    fn start_trajectory(
        &mut self,
        goal: &Isometry3<f64>,
        q: &SVector<f64, R>,
    ) -> Result<(), Error> {
        let from = match &self.trajectory {
            Some(t) => t.sample(self.clock).pose,
            None => self.tcp,
        };
        self.trajectory = Some(PoseTrajectory::with_speed_limits(
            from,
            *goal,
            LINEAR_SPEED,
            ANGULAR_SPEED,
            MIN_DURATION,
        )?);
        self.clock = 0.0;
        let ik = self
            .robot
            .inverse_kinematics(goal, q, &IkSettings::default())?;
        if ik.status == IkStatus::Converged {
            self.q_null = ik.q;
        }
        Ok(())
    }
}
