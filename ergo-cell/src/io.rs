//! What goes into one step of the cycle and what comes out.

use ergo_core::Error;
use ergo_core::body::Side;
use ergo_core::body::kinematics::Posture;
use ergo_core::body::presets::sagittal;
use ergo_core::decide::optimal_posture::{Assessment, Status};
use ergo_core::robot::task::{Fault, Grip, GripState, State, Target, Transition};
use ergo_core::time::Instant;
use ergo_core::{Input, Real};
use nalgebra::{Isometry3, SVector};

/// Joints of the sagittal body model the cell observes and optimises.
pub const BODY_JOINTS: usize = sagittal::JOINTS;
/// Joints of the robot arm (LBR iiwa 14).
pub const ROBOT_JOINTS: usize = 7;

/// The robot controller's link, as the FRI session reports it for the
/// message being answered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Link {
    /// Not in COMMANDING_ACTIVE: before the overlay starts, or after it
    /// ended or was aborted.
    Monitoring,
    /// COMMANDING_ACTIVE with connection quality GOOD or better.
    Commanding,
    /// COMMANDING_ACTIVE with the quality below GOOD.
    Degraded,
}

/// The robot's measurement of this period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotInput<T: Real> {
    /// Measured joint positions (rad).
    pub q: SVector<T, ROBOT_JOINTS>,
    /// External joint torques as the controller estimates them (N·m).
    pub tau_ext: SVector<T, ROBOT_JOINTS>,
    /// The FRI link.
    pub link: Link,
}

/// The latest body state of the worker, as the suit (or a camera) reports
/// it: the sagittal posture of each side, mapped by the producer for that
/// side, so that the cell's choice of hand never flows back into it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyInput<T: Real> {
    /// The character (avatar) it belongs to.
    pub character: u8,
    /// When its sample was received (the caller's clock).
    pub received: Instant,
    /// The sagittal posture of each side by [`Side::index`] (left first);
    /// `None` where the producer mapped no posture for that side.
    pub sides: [Option<Posture<T, BODY_JOINTS>>; 2],
}

impl<T: Real> BodyInput<T> {
    /// The posture mapped for `side`, if any.
    pub fn posture(&self, side: Side) -> Option<&Posture<T, BODY_JOINTS>> {
        self.sides.get(side.index()).and_then(Option::as_ref)
    }
}

/// Everything one step needs, stamped with the caller's clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs<T: Real> {
    /// Now: when the robot's message arrived (monotonic, the caller's clock).
    pub now: Instant,
    /// The robot's measurement.
    pub robot: RobotInput<T>,
    /// The latest body state, however old (the cell judges its age), if any.
    pub body: Option<BodyInput<T>>,
    /// The gripper, as the hand driver reports it.
    pub grip: GripState,
    /// The hand holding a recognised tool, if any (perception).
    pub tool: Option<Side>,
}

/// Why the cell commands nothing this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoldReason {
    /// The link has not reached COMMANDING_ACTIVE yet.
    NotCommanding,
    /// The link left COMMANDING_ACTIVE after commanding: the task stopped
    /// and commands nothing until the cell is reset.
    Stopped,
    /// An input is invalid (non-finite), named.
    Invalid(Error),
    /// A kernel refused its input (e.g. a singular mass matrix).
    Kernel(Error),
}

/// The command of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command<T: Real> {
    /// Additional joint torques (N·m), every one finite.
    Torque(SVector<T, ROBOT_JOINTS>),
    /// Command nothing new: the FRI session holds its last position with
    /// zero additional torque.
    Hold(HoldReason),
}

/// How the cell judged the body state of this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyStatus {
    /// Fresh, of the followed character, with a posture for the hand in use.
    Fresh,
    /// No body state has arrived.
    Missing,
    /// Older than [`Timing::body_max_age`](crate::config::Timing::body_max_age).
    Stale,
    /// Of another character.
    OtherCharacter,
    /// Fresh, but without a posture for the side the cell needs.
    SideMissing(Side),
    /// Its posture was refused by the kinematics.
    Invalid(Input),
}

/// One finished posture optimisation (kim2021 §3.1) and the robot target
/// made from it (§3.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan<T: Real> {
    /// When the body state it started from was received.
    pub body_time: Instant,
    /// The operating hand it was optimised for.
    pub hand: Side,
    /// How the optimisation ended.
    pub status: Status,
    /// Whether the optimum meets every constraint.
    pub feasible: bool,
    /// SQP iterations over all the steps it ran in.
    pub iterations: usize,
    /// Steps it ran in.
    pub steps: usize,
    /// The start posture's quantities.
    pub before: Assessment<T, BODY_JOINTS>,
    /// The optimum's quantities.
    pub after: Assessment<T, BODY_JOINTS>,
    /// The optimised joint angles.
    pub q: SVector<T, BODY_JOINTS>,
    /// The robot target, if the optimum is feasible.
    pub target: Option<Target<T>>,
    /// Whether the workspace box moved the target.
    pub clamped: bool,
}

/// What a [`Meter`](crate::Meter) read over each stage of the step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Costs {
    /// Observe: the arm's forward kinematics and Jacobian from the
    /// measurement, the body state's judgement, the overloading torques and
    /// the worker's place.
    pub observe: u64,
    /// Decide: the slice of the posture optimisation, the external wrench,
    /// retargeting, the push detector, the task.
    pub decide: u64,
    /// Act: the trajectory (and the inverse kinematics of a new goal), the
    /// mass matrix and the impedance torques.
    pub act: u64,
}

/// What the cell saw and decided in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics<T: Real> {
    /// The task's state after the step.
    pub state: State,
    /// The operating hand the task serves.
    pub hand: Side,
    /// Whether the phase works with the worker (the robot holds the part
    /// out to them).
    pub with_worker: bool,
    /// The fault the task holds for, if any.
    pub fault: Option<Fault>,
    /// The body state's judgement.
    pub body: BodyStatus,
    /// ΔΓ per sagittal joint of the tool in the hand holding it (kim2021
    /// eq. 8), from a fresh body state.
    pub overloading: Option<SVector<T, BODY_JOINTS>>,
    /// The robot target of the last plan for the task's hand.
    pub target: Option<Target<T>>,
    /// `M̃` of the optimum behind that target.
    pub capacity: Option<T>,
    /// The optimised posture to show the worker (the paper's display) while
    /// the robot goes to or holds it.
    pub guide: Option<(Side, SVector<T, BODY_JOINTS>)>,
    /// The TCP pose measured this step (robot base frame).
    pub tcp: Isometry3<T>,
    /// The pose the impedance pulls the TCP to.
    pub desired: Isometry3<T>,
    /// Whether an optimisation is in progress after this step.
    pub optimising: bool,
    /// SQP iterations this step.
    pub iterations: usize,
    /// Model evaluations this step.
    pub evaluations: usize,
    /// The meter's readings per stage.
    pub costs: Costs,
}

/// The result of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output<T: Real> {
    /// The robot command.
    pub command: Command<T>,
    /// The gripper command.
    pub grip: Grip,
    /// The task's state change this step, if any.
    pub transition: Option<Transition<T>>,
    /// An optimisation that finished this step.
    pub plan: Option<Plan<T>>,
    /// What the step saw and decided.
    pub diagnostics: Diagnostics<T>,
}
