//! The task state machine of the co-manipulation cell (kim2019 Fig. 4).
//!
//! kim2019 ("Finite-State Machine"): "The FSM's initial state is identified
//! by the homing primitive in which the robot end effector is in the center
//! of the workspace waiting for an input from the vision module. When the
//! vision system recognizes that the subject is holding a tool, the
//! object-picking state is triggered, and the robot arm picks the
//! corresponding part, bringing it close to the tool to start the
//! comanipulation stage. […] After receiving the optimization pose from the
//! ergonomics module, the robot moves toward the desired configuration […].
//! At this stage, three possible actions can be triggered: hand change,
//! human pose change, and external force detection. If the subject moves in
//! the workspace or he or she switches the tool hand, […] a new path is
//! generated from the trajectory replanning and executed by the move
//! primitive. […] if external forces are detected on the y axis, the object
//! is returned to its original position, and the robotic arm goes back to
//! the homing configuration."
//!
//! [`Task::update`] runs once per control cycle on [`Inputs`] the program
//! assembles (perception, the adapters' health, the motion and grip state,
//! the latest optimised target, and the events of
//! [`retarget`](crate::robot::retarget) and
//! [`contact_force`](crate::robot::contact_force)) and answers with a [`Motion`]
//! and a [`Grip`] command. It never reads a clock and never allocates.
//!
//! # States ([`Phase`] × [`Step`])
//!
//! | phase | steps | leaves when |
//! |---|---|---|
//! | `Homing` | `Moving` to the home pose, then `Waiting` | a tool is recognised in a hand (and the last task's tool has been put down), the hand not in fault → `PartPicking` |
//! | `PartPicking` | `Moving` to the part, `Grasping` | the hand reports `Holding` → `CoManipulation`; no grasp within [`TaskSettings::grasp_timeout`] → open, `Homing` |
//! | `CoManipulation` | `Moving` to the presentation pose near the tool, `Waiting` for an optimised target newer than the arrival, `Approaching` it, `Holding` there | tool hand changes → `HandChange`; worker moved → `Replanning`; push → `ReturningPart` |
//! | `HandChange`, `Replanning` | `Waiting` for an optimised target (for the new hand) computed after the event, `Approaching` it | motion done → `CoManipulation`/`Holding`; push → `ReturningPart` |
//! | `ReturningPart` | `Moving` to the part place, `Releasing` | the hand reports `Open` → `Homing` |
//! | `Stopped` | — | only [`Task::reset`] |
//!
//! # Faults and the reaction to each
//!
//! | fault (input) | reaction |
//! |---|---|
//! | suit stream stale (`body_fresh` false) in `CoManipulation`, `HandChange` or `Replanning` | **hold**: the part stays where it is and no target computed from old body data is accepted; the task resumes when the stream is fresh again. The other phases do not use the body and go on. |
//! | FRI connection quality below GOOD ([`RobotLink::Degraded`]) | **hold**: the trajectory clock stops (the FRI session itself holds the joints); resumes when GOOD again |
//! | FRI commanding lost ([`RobotLink::Lost`]: the overlay ended or was aborted) | **stop**: `Stopped`, terminal; nothing more is commanded until [`Task::reset`] (a restarted overlay must start from a fresh plan) |
//! | hand fault ([`GripState::Fault`]) while the part is held or being grasped | **hold**: the SoftHand's safe state keeps the grip frozen, so the robot keeps the part where it is (releasing or carrying it away could drop it or pull it from the worker); resumes when the fault clears |
//! | hand fault with no part | **return to homing**, and wait there (no new picking) until the fault clears |
//!
//! A hold is reported as [`Motion::Hold`] with the [`Fault`] that causes it;
//! the program keeps commanding the pose the trajectory had reached (the
//! impedance controller keeps running). Faults are checked in this order:
//! lost link, degraded link, hand fault, stale body.

use nalgebra::Isometry3;

use crate::body::Side;
use crate::error::{Error, Input, positive};
use crate::{Real, real};

/// What the task is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// The robot waits at (or goes to) the centre of the workspace.
    Homing,
    /// The robot fetches the part that goes with the recognised tool.
    PartPicking,
    /// The robot holds the part for the worker at the ergonomic pose.
    CoManipulation,
    /// The worker switched the tool hand: a new target is planned.
    HandChange,
    /// The worker moved: a new target is planned.
    Replanning,
    /// The worker pushed: the part goes back to its place.
    ReturningPart,
    /// The robot link was lost; only a reset leaves this state.
    Stopped,
}

/// The step within a [`Phase`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    /// Following a trajectory to the phase's goal.
    Moving,
    /// Closing the hand on the part.
    Grasping,
    /// Waiting for an input (a tool, an optimised target).
    Waiting,
    /// Following a trajectory to an optimised target.
    Approaching,
    /// At the optimised target, waiting for an event.
    Holding,
    /// Opening the hand to put the part down.
    Releasing,
}

/// A state of the task: phase and step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct State {
    /// Phase.
    pub phase: Phase,
    /// Step within it.
    pub step: Step,
}

impl State {
    const fn new(phase: Phase, step: Step) -> Self {
        Self { phase, step }
    }
}

/// The state of the robot's FRI connection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RobotLink {
    /// Commanding with quality GOOD or better.
    Commanding,
    /// Commanding, but the quality is below GOOD.
    Degraded,
    /// Not commanding (the overlay ended or was aborted).
    Lost,
}

/// The gripper's state, as the hand driver reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GripState {
    /// Open, nothing held.
    Open,
    /// Closing or opening.
    Moving,
    /// Holding an object.
    Holding,
    /// In its safe state (lost heartbeat, emergency, drive fault).
    Fault,
}

/// An optimised robot target for the part, as the ergonomics module
/// computes it ([`handover::robot_target`](crate::robot::handover::robot_target)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target<T: Real> {
    /// TCP pose in the robot base frame.
    pub pose: Isometry3<T>,
    /// The operating hand it was optimised for.
    pub hand: Side,
    /// When the body data it was computed from was taken (s).
    pub time: T,
}

/// What the task sees in one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs<T: Real> {
    /// Time (s), from the caller's clock.
    pub time: T,
    /// The hand holding a recognised tool, if any.
    pub tool: Option<Side>,
    /// Whether the suit's body data is fresh.
    pub body_fresh: bool,
    /// The FRI connection.
    pub link: RobotLink,
    /// The gripper.
    pub grip: GripState,
    /// Whether the current trajectory has reached its goal.
    pub motion_done: bool,
    /// The latest optimised target.
    pub target: Option<Target<T>>,
    /// The worker left the retargeting dead zone for long enough this cycle.
    pub worker_moved: bool,
    /// The push gesture was detected this cycle.
    pub push: bool,
}

/// The motion command of one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion<T: Real> {
    /// Start a new trajectory from the current desired pose to this one.
    MoveTo(Isometry3<T>),
    /// Go on with the current trajectory (or stay at its end).
    Continue,
    /// Freeze the trajectory where it is.
    Hold(Fault),
    /// Command nothing: the link is lost.
    Stop,
}

/// The gripper command of one cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Grip {
    /// Close on the part.
    Close,
    /// Open.
    Open,
    /// Leave as it is.
    Keep,
}

/// The fault behind a hold or a stop.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fault {
    /// The suit's body data is stale.
    StaleBody,
    /// The FRI connection quality is below GOOD.
    DegradedLink,
    /// The FRI connection is not commanding.
    LostLink,
    /// The hand is in its safe state.
    Hand,
}

/// A state change, for the log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition<T: Real> {
    /// When (s).
    pub time: T,
    /// From.
    pub from: State,
    /// To.
    pub to: State,
}

/// What the task answers in one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output<T: Real> {
    /// The motion command.
    pub motion: Motion<T>,
    /// The gripper command.
    pub grip: Grip,
    /// The state change of this cycle, if any.
    pub transition: Option<Transition<T>>,
}

/// The fixed poses of the cell, in the robot base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Poses<T: Real> {
    /// Home: the centre of the workspace.
    pub home: Isometry3<T>,
    /// Where the part is picked up and put back.
    pub part: Isometry3<T>,
    /// Where the part is first presented near the tool, per operating hand
    /// (by [`Side::index`]: left first).
    pub presentation: [Isometry3<T>; 2],
}

/// Settings of the task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskSettings<T: Real> {
    /// Longest time the hand may take to report `Holding` (s).
    pub grasp_timeout: T,
}

impl<T: Real> Default for TaskSettings<T> {
    /// A 3 s grasp timeout (the simulated SoftHand closes in about 1 s).
    fn default() -> Self {
        Self {
            grasp_timeout: real(3.0),
        }
    }
}

/// The task state machine.
#[derive(Clone, Copy, Debug)]
pub struct Task<T: Real> {
    poses: Poses<T>,
    settings: TaskSettings<T>,
    state: State,
    entered: T,
    hand: Side,
    /// The tool of the task just done is still in the hand.
    done_with_tool: bool,
    started: bool,
}

impl<T: Real> Task<T> {
    /// A task in `Homing`, about to move home, with validated settings and
    /// finite poses.
    pub fn new(poses: Poses<T>, settings: TaskSettings<T>) -> Result<Self, Error> {
        positive(settings.grasp_timeout, Input::Task("grasp_timeout"))?;
        let [left, right] = poses.presentation;
        for p in [poses.home, poses.part, left, right] {
            crate::error::finite_all(&p.translation.vector, Input::RobotPose)?;
            crate::error::finite_all(&p.rotation.coords, Input::RobotPose)?;
        }
        Ok(Self {
            poses,
            settings,
            state: State::new(Phase::Homing, Step::Moving),
            entered: T::zero(),
            hand: Side::Right,
            done_with_tool: false,
            started: false,
        })
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// When the current state was entered (s).
    pub fn since(&self) -> T {
        self.entered
    }

    /// The operating hand the task serves.
    pub fn hand(&self) -> Side {
        self.hand
    }

    /// Back to `Homing` (also out of `Stopped`).
    pub fn reset(&mut self) {
        self.state = State::new(Phase::Homing, Step::Moving);
        self.started = false;
    }

    /// One cycle: the commands for `inputs`, and the state change if any.
    pub fn update(&mut self, inputs: &Inputs<T>) -> Output<T> {
        let before = self.state;
        let (motion, grip) = match self.fault(inputs) {
            Some(Fault::LostLink) => {
                self.enter(inputs.time, Phase::Stopped, Step::Waiting);
                (Motion::Stop, Grip::Keep)
            }
            Some(Fault::Hand) if self.state.phase == Phase::Homing => self.advance(inputs),
            Some(Fault::Hand) if !self.has_part() => {
                self.enter(inputs.time, Phase::Homing, Step::Moving);
                (Motion::MoveTo(self.poses.home), Grip::Keep)
            }
            Some(fault) => (Motion::Hold(fault), Grip::Keep),
            None => self.advance(inputs),
        };
        let transition = (self.state != before).then_some(Transition {
            time: inputs.time,
            from: before,
            to: self.state,
        });
        Output {
            motion,
            grip,
            transition,
        }
    }

    /// Whether the part is in (or being closed on by) the hand.
    fn has_part(&self) -> bool {
        !matches!(
            (self.state.phase, self.state.step),
            (Phase::Homing, _) | (Phase::PartPicking, Step::Moving) | (Phase::Stopped, _)
        )
    }

    /// Whether the phase works with the worker (the robot holds the part
    /// out to them): CoManipulation, HandChange or Replanning. Only these
    /// phases use the body and take optimised targets.
    pub fn with_worker(&self) -> bool {
        matches!(
            self.state.phase,
            Phase::CoManipulation | Phase::HandChange | Phase::Replanning
        )
    }

    fn fault(&self, i: &Inputs<T>) -> Option<Fault> {
        if self.state.phase == Phase::Stopped || i.link == RobotLink::Lost {
            return Some(Fault::LostLink);
        }
        if i.link == RobotLink::Degraded {
            return Some(Fault::DegradedLink);
        }
        if i.grip == GripState::Fault {
            return Some(Fault::Hand);
        }
        (!i.body_fresh && self.with_worker()).then_some(Fault::StaleBody)
    }

    fn enter(&mut self, time: T, phase: Phase, step: Step) {
        self.state = State::new(phase, step);
        self.entered = time;
    }

    /// The transitions of the fault-free task.
    fn advance(&mut self, i: &Inputs<T>) -> (Motion<T>, Grip) {
        use Phase as P;
        use Step as S;
        let t = i.time;
        if i.tool.is_none() {
            self.done_with_tool = false;
        }
        if !self.started {
            self.started = true;
            self.entered = t;
            return (Motion::MoveTo(self.poses.home), Grip::Keep);
        }
        if i.push && self.with_worker() {
            self.enter(t, P::ReturningPart, S::Moving);
            return (Motion::MoveTo(self.poses.part), Grip::Keep);
        }
        match (self.state.phase, self.state.step) {
            (P::Homing, S::Moving) if i.motion_done => self.enter(t, P::Homing, S::Waiting),
            (P::Homing, S::Waiting) if i.grip != GripState::Fault => {
                if let (Some(hand), false) = (i.tool, self.done_with_tool) {
                    self.hand = hand;
                    self.enter(t, P::PartPicking, S::Moving);
                    return (Motion::MoveTo(self.poses.part), Grip::Open);
                }
            }
            (P::PartPicking, S::Moving) if i.motion_done => {
                self.enter(t, P::PartPicking, S::Grasping);
                return (Motion::Continue, Grip::Close);
            }
            (P::PartPicking, S::Grasping) => {
                if i.grip == GripState::Holding {
                    self.hand = i.tool.unwrap_or(self.hand);
                    self.enter(t, P::CoManipulation, S::Moving);
                    let pose = self.poses.presentation[self.hand.index()];
                    return (Motion::MoveTo(pose), Grip::Keep);
                }
                if t - self.entered > self.settings.grasp_timeout {
                    self.enter(t, P::Homing, S::Moving);
                    return (Motion::MoveTo(self.poses.home), Grip::Open);
                }
            }
            (P::CoManipulation, S::Moving) if i.motion_done => {
                self.enter(t, P::CoManipulation, S::Waiting);
            }
            (P::CoManipulation | P::HandChange | P::Replanning, S::Waiting) => {
                if let Some(target) = i.target.filter(|x| self.accepts(x)) {
                    self.state.step = S::Approaching;
                    return (Motion::MoveTo(target.pose), Grip::Keep);
                }
            }
            (P::CoManipulation | P::HandChange | P::Replanning, S::Approaching)
                if i.motion_done =>
            {
                self.enter(t, P::CoManipulation, S::Holding);
            }
            (P::CoManipulation, S::Holding) => {
                if let Some(hand) = i.tool.filter(|&h| h != self.hand) {
                    self.hand = hand;
                    self.enter(t, P::HandChange, S::Waiting);
                } else if i.worker_moved {
                    self.enter(t, P::Replanning, S::Waiting);
                }
            }
            (P::ReturningPart, S::Moving) if i.motion_done => {
                self.enter(t, P::ReturningPart, S::Releasing);
                return (Motion::Continue, Grip::Open);
            }
            (P::ReturningPart, S::Releasing) if i.grip == GripState::Open => {
                self.done_with_tool = i.tool.is_some();
                self.enter(t, P::Homing, S::Moving);
                return (Motion::MoveTo(self.poses.home), Grip::Keep);
            }
            _ => {}
        }
        (Motion::Continue, Grip::Keep)
    }

    /// A target is taken when it is for the task's hand and was computed
    /// from body data newer than the current step's start.
    fn accepts(&self, target: &Target<T>) -> bool {
        target.hand == self.hand && target.time >= self.entered
    }
}
