//! A simulated worker for the closed loop of kim2019: the worker holds a
//! power tool and works on a part the robot holds, follows the part with
//! the operating hand, adopts the posture the graphical interface shows,
//! changes hands, moves in the workspace and finally pushes the robot's end
//! effector to end the task (kim2019 §IV: subjects "were instructed to
//! follow the robot end-effector movements in the sagittal plane (xz) and
//! possibly align the whole-body pose to the one illustrated by the
//! graphical interface").
//!
//! The body is ergo-core's `whole_body` model; [`script`] turns a
//! [`SharedWorker`] into a [`Script`] for a [`Character`](crate::suit::Character)
//! of the simulated suit, so the suit streams the worker's motion.
//!
//! # Body behaviour
//!
//! - **Stance.** Both feet stay flat on the ground (double support). The
//!   two legs take the same hip, knee and ankle flexion (their other
//!   joints stay at zero), so anchoring the right foot with
//!   [`Kinematics::anchor`] keeps the left one in place too: the pelvis
//!   follows the legs. [`WorkerConfig::position`] is the ground point under
//!   the pelvis in neutral standing; the feet stand where the zero posture
//!   puts them relative to it (heels on z = 0, as [`Posture::standing`]).
//! - **Target posture.** Each [`Worker::step`] computes a target posture
//!   `q*` that minimises the weighted joint displacement from a preferred
//!   posture `q_p` subject to the operating hand's grip being at the hand
//!   target `x_t`:
//!   `min (u − u_p)ᵀ W (u − u_p)  s.t.  grip(u) = x_t`, over the ten joints
//!   that move the operating hand with the feet planted (`u`: the common
//!   leg flexions, the lumbar joint, the operating shoulder and elbow).
//!   It is solved as the penalty form
//!   `min ½‖x_t − grip(u)‖² + ½ k λ² (u − u_p)ᵀ W (u − u_p)` within the joint
//!   limits [`RANGE`], by ergo-core's SQP (`decide::sqp`, bounds only),
//!   warm-started from the previous `q*`, at most [`IK_ITERATIONS`] per
//!   step. The QP model is `JᵀJ + λ² W` (Gauss–Newton plus the weighted
//!   Levenberg term `(1 − k) λ² W`), so that away from the limits the step
//!   is the weighted damped least squares with the null space pulled toward
//!   `q_p`:
//!   `Δu = k d + W⁻¹Jᵀ (J W⁻¹ Jᵀ + λ² I)⁻¹ (e − k J d)`, `d = u_p − u`,
//!   `k` = ½ (a half step toward `q_p` per iteration, which keeps the
//!   iteration from cycling where the task is strongly nonlinear),
//!   `e = x_t − grip(u)`, with the feet-anchored hand Jacobian
//!   `J = J_h,v − J_f,v + [x_h − x_f]× J_f,ω` (the grip's velocity
//!   relative to the right foot link, from [`Kinematics::hand_jacobian`]
//!   and [`Kinematics::jacobian`] of the foot; the leg columns of both
//!   legs summed). Near a limit the QP holds the joints the step would
//!   carry past it and re-solves the others. Each step moves a joint by at
//!   most 0.3 rad (the trust radius) and is accepted by a backtracking line
//!   search on the objective (at most [`HALVINGS`] halvings); the solve
//!   ends when a step falls below 10⁻⁹ rad or no step decreases the
//!   objective. Its stationary points are those of the damped least
//!   squares, `Jᵀe = k λ² W (u − u_p)`: the weighted minimum up to the
//!   damping. An unreachable target is approached as closely as the
//!   limits allow, and no step can produce a non-finite posture. With no
//!   hand target,
//!   `q* = q_p` (the habitual posture when no guide is shown).
//! - **Effort weights.** "Minimal joint effort" is taken as the displacement
//!   of each joint weighted by the mass it moves with the feet planted (a
//!   proxy for its gravity-torque sensitivity): the whole body above the
//!   feet for the leg joints, the trunk, head and arms for the lumbar joint,
//!   the arm for the shoulder and the forearm and hand for the elbow,
//!   normalised by the body mass. So a worker reaches mostly with the arm
//!   and bends the legs and trunk only as far as the target requires.
//! - **Preferred posture.** `q_p = a q_g + (1 − a) q_h` joint by joint, with
//!   `a` = [`WorkerConfig::alignment`], `q_g` the displayed optimal posture
//!   ([`Worker::set_guide`]) mapped by [`whole_body_from_sagittal`], and
//!   `q_h` the habitual working posture ([`habitual`]); without a guide
//!   `q_p = q_h`. The hand that does not hold the tool rests at [`rest_arm`].
//! - **Reaction.** The body approaches `q*` as a first-order lag with time
//!   constant [`WorkerConfig::reaction_time`]:
//!   `q ← q + (1 − e^{−Δt/τ}) (q* − q)`, exact for a constant `q*`.
//! - **Events.** [`WorkerEvent::PickTool`]: from then on [`Worker::tool`]
//!   reports the tool and the hand holding it (standing in for kim2019's
//!   vision-based tool and operating-hand recognition, §III-D).
//!   [`WorkerEvent::SwitchHands`]: the tool and the hand task move to the
//!   other hand; the freed arm returns to rest through the same lag.
//!   [`WorkerEvent::StepTo`]: both feet and so the pelvis translate to the
//!   new ground point along a quintic `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` (zero
//!   velocity and acceleration at both ends) over the event's duration;
//!   the hand keeps following the target meanwhile.
//!   [`WorkerEvent::Push`]: for its duration the hand pushes the part along
//!   world −y ([`PUSH_DIRECTION`]) with the event's force, reported by
//!   [`Worker::push_force`]; the posture is not changed by the push (the
//!   robot holds the part, kim2019 ends the task on this push along the
//!   robot base's y axis).
//!
//! Everything here is a simulation choice; only the task structure comes
//! from kim2019. The joint ranges are rounded textbook values (see
//! [`RANGE`]).
//!
//! ```
//! use ergo_core::body::anthropometry::{Anthropometry, Sex};
//! use ergo_hal_sim::worker::{Worker, WorkerConfig};
//! use nalgebra::{Vector2, Vector3};
//!
//! let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80)?;
//! let mut worker = Worker::new(WorkerConfig::default_for(a, Vector2::zeros()))?;
//! let target = Vector3::new(0.45, -0.2, 1.0);
//! worker.set_hand_target(Some(target));
//! for k in 1..=1000 {
//!     worker.step(f64::from(k) * 0.002, 0.002)?; // 2 s at 500 Hz
//! }
//! assert!((worker.grip() - target).norm() < 0.01);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use ergo_core::body::Side;
use ergo_core::body::anthropometry::Anthropometry;
use ergo_core::body::kinematics::{Jacobian, Kinematics, Posture};
use ergo_core::body::model::{BodyModel, LinkId};
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::decide::qp;
use ergo_core::decide::sqp::{self, Hessian, Iterate, Nlp, Sqp};
use ergo_core::{Error, Input};
use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};

use crate::suit::Script;

/// Joint count of the body.
const N: usize = whole_body::JOINTS;
/// Joints that move the operating hand with the feet planted.
const U: usize = 10;

/// Iteration cap of the posture solve per [`Worker::step`].
pub const IK_ITERATIONS: usize = 10;
/// Largest joint change (rad) of one iteration: the SQP's trust radius.
const MAX_JOINT_STEP: f64 = 0.3;
/// Fraction of the way to the preferred posture one iteration takes in
/// the null space of the hand task (1 overshoots where the task is
/// strongly nonlinear and the iteration can cycle): the pull's weight
/// relative to the damping.
const NULL_SPACE_GAIN: f64 = 0.5;
/// Step halvings of the line search before an iteration gives up.
pub const HALVINGS: usize = 5;
/// The solve ends on a step below this (rad).
const STEP_TOLERANCE: f64 = 1e-9;
/// Damping λ of the least-squares solve (m, in the weighted metric).
const DAMPING: f64 = 0.005;
/// How far back [`Worker::posture_at`] can look (s).
const HISTORY: f64 = 0.25;
/// Most samples kept for [`Worker::posture_at`].
const HISTORY_LEN: usize = 256;
/// The direction of the push force in world axes: −y, the worker's right
/// (the robot base's y axis in kim2019's set-up, facing the worker).
pub const PUSH_DIRECTION: Vector3<f64> = Vector3::new(0.0, -1.0, 0.0);

/// Joint ranges (degrees, lower and upper) of the `whole_body` model, in
/// its joint order and signs: rounded typical active ranges of motion of
/// adults (AAOS 1965, *Joint motion: method of measuring and recording*)
/// [memory, not checked against the source], with ankle dorsiflexion
/// widened to 30° for weight-bearing and knee hyperextension excluded.
pub const RANGE: [(f64, f64); N] = {
    const LEG: [(f64, f64); 6] = [
        (-30.0, 120.0), // hip flexion
        (-45.0, 30.0),  // hip adduction
        (-45.0, 35.0),  // hip internal rotation
        (0.0, 140.0),   // knee flexion
        (-50.0, 30.0),  // ankle dorsiflexion
        (-20.0, 35.0),  // ankle inversion
    ];
    const LUMBAR: [(f64, f64); 3] = [(-25.0, 80.0), (-35.0, 35.0), (-45.0, 45.0)];
    const ARM: [(f64, f64); 4] = [
        (-60.0, 180.0), // shoulder flexion
        (-30.0, 180.0), // shoulder abduction
        (-90.0, 70.0),  // shoulder internal rotation
        (0.0, 150.0),   // elbow flexion
    ];
    let mut r = [(0.0, 0.0); N];
    let mut i = 0;
    while i < 6 {
        r[whole_body::RIGHT_LEG + i] = LEG[i];
        r[whole_body::LEFT_LEG + i] = LEG[i];
        i += 1;
    }
    let mut i = 0;
    while i < 3 {
        r[whole_body::LUMBAR + i] = LUMBAR[i];
        i += 1;
    }
    let mut i = 0;
    while i < 4 {
        r[whole_body::RIGHT_ARM + i] = ARM[i];
        r[whole_body::LEFT_ARM + i] = ARM[i];
        i += 1;
    }
    r
};

/// Why a worker could not be built or moved.
#[derive(Debug)]
pub enum WorkerError {
    /// ergo-core refused an input (anthropometry, tool mass, times).
    Model(Error),
    /// A setting outside its range, by description.
    Config(&'static str),
}

impl std::fmt::Display for WorkerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorkerError::Model(e) => write!(f, "model: {e}"),
            WorkerError::Config(what) => write!(f, "configuration: {what}"),
        }
    }
}

impl std::error::Error for WorkerError {}

impl From<Error> for WorkerError {
    fn from(e: Error) -> Self {
        WorkerError::Model(e)
    }
}

/// One scripted event, by time (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WorkerEvent {
    /// The worker picks up the tool with the operating hand.
    PickTool {
        /// When (s).
        t: f64,
    },
    /// The tool and the hand task move to the other hand.
    SwitchHands {
        /// When (s).
        t: f64,
    },
    /// The worker walks to a new spot.
    StepTo {
        /// When the walk starts (s).
        t: f64,
        /// The new ground point under the pelvis (world x, y; m).
        position: Vector2<f64>,
        /// How long the walk takes (s, positive).
        duration: f64,
    },
    /// The worker pushes the part along [`PUSH_DIRECTION`].
    Push {
        /// When the push starts (s).
        t: f64,
        /// Force magnitude (N, not negative).
        force: f64,
        /// How long it lasts (s, positive).
        duration: f64,
    },
}

impl WorkerEvent {
    /// When the event starts (s).
    pub fn time(&self) -> f64 {
        match *self {
            WorkerEvent::PickTool { t }
            | WorkerEvent::SwitchHands { t }
            | WorkerEvent::StepTo { t, .. }
            | WorkerEvent::Push { t, .. } => t,
        }
    }

    fn validate(&self) -> Result<(), Error> {
        let t = self.time();
        if !t.is_finite() {
            return Err(Error::NotFinite(Input::Duration));
        }
        match *self {
            WorkerEvent::StepTo {
                position, duration, ..
            } => {
                if !position.iter().all(|p| p.is_finite()) {
                    return Err(Error::NotFinite(Input::BasePosition));
                }
                positive(duration, Input::Duration)
            }
            WorkerEvent::Push {
                force, duration, ..
            } => {
                if !force.is_finite() {
                    return Err(Error::NotFinite(Input::HandForce));
                }
                if force < 0.0 {
                    return Err(Error::Negative(Input::HandForce));
                }
                positive(duration, Input::Duration)
            }
            _ => Ok(()),
        }
    }
}

fn positive(x: f64, input: Input) -> Result<(), Error> {
    if !x.is_finite() {
        Err(Error::NotFinite(input))
    } else if x <= 0.0 {
        Err(Error::NotPositive(input))
    } else {
        Ok(())
    }
}

/// The worker's settings.
#[derive(Clone, Debug)]
pub struct WorkerConfig {
    /// Body dimensions.
    pub anthropometry: Anthropometry<f64>,
    /// Ground point under the pelvis (world x, y; m); the worker faces +x,
    /// the robot.
    pub position: Vector2<f64>,
    /// Mass of the tool (kg; kim2019: a 3.4 kg polisher, a 4 kg drill).
    pub tool_mass: f64,
    /// The hand holding the tool at the start.
    pub operating_hand: Side,
    /// The script, by time.
    pub events: Vec<WorkerEvent>,
    /// Time constant of the body following its target posture (s).
    pub reaction_time: f64,
    /// How strongly the worker adopts the displayed posture, 0–1.
    pub alignment: f64,
}

impl WorkerConfig {
    /// A right-handed worker at `position` with a 3.4 kg tool, a 0.4 s
    /// reaction time, full alignment and no events.
    pub fn default_for(anthropometry: Anthropometry<f64>, position: Vector2<f64>) -> Self {
        Self {
            anthropometry,
            position,
            tool_mass: 3.4,
            operating_hand: Side::Right,
            events: Vec::new(),
            reaction_time: 0.4,
            alignment: 1.0,
        }
    }

    fn validate(&self) -> Result<(), WorkerError> {
        if !self.position.iter().all(|p| p.is_finite()) {
            return Err(Error::NotFinite(Input::BasePosition).into());
        }
        positive(self.tool_mass, Input::ToolMass)?;
        positive(self.reaction_time, Input::Duration)?;
        if !(0.0..=1.0).contains(&self.alignment) {
            return Err(WorkerError::Config("alignment outside 0..1"));
        }
        for e in &self.events {
            e.validate()?;
        }
        Ok(())
    }
}

/// A walk in progress: ground point from `from` to `to` over `[start, start + duration]`.
#[derive(Clone, Copy, Debug)]
struct Walk {
    from: Vector2<f64>,
    to: Vector2<f64>,
    start: f64,
    duration: f64,
}

impl Walk {
    fn at(&self, t: f64) -> Vector2<f64> {
        let s = ((t - self.start) / self.duration).clamp(0.0, 1.0);
        let s = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
        self.from + (self.to - self.from) * s
    }
}

/// The simulated worker.
#[derive(Debug)]
pub struct Worker {
    model: BodyModel<f64, N>,
    tool_mass: f64,
    reaction_time: f64,
    alignment: f64,
    events: Vec<WorkerEvent>,
    next_event: usize,
    hand: Side,
    holding: bool,
    target: Option<Vector3<f64>>,
    guide: Option<SVector<f64, 5>>,
    /// World pose of the right foot link with the ground point at the origin.
    foot: (Matrix3<f64>, Vector3<f64>),
    walk: Walk,
    push: Option<(f64, f64, f64)>,
    weights: SVector<f64, U>,
    /// The solver of the posture solve, kept for its QP workspace.
    sqp: Sqp<f64, U, 0>,
    goal: SVector<f64, N>,
    now: f64,
    posture: Posture<f64, N>,
    grip: Vector3<f64>,
    history: VecDeque<(f64, Posture<f64, N>)>,
}

/// The habitual working posture with the tool in the `hand` (chosen, not
/// from a paper): hips and knees slightly flexed with the pelvis level,
/// trunk slightly bent, the operating upper arm a little forward and the
/// elbow at 90°, the other arm at [`rest_arm`].
pub fn habitual(hand: Side) -> SVector<f64, N> {
    let mut q = SVector::zeros();
    for leg in [whole_body::RIGHT_LEG, whole_body::LEFT_LEG] {
        q[leg] = 0.1;
        q[leg + 3] = 0.2;
        q[leg + 4] = 0.1;
    }
    q[whole_body::LUMBAR] = 0.1;
    let a = arm(hand);
    q[a] = 0.3;
    q[a + 1] = 0.1;
    q[a + 3] = std::f64::consts::FRAC_PI_2;
    rest_arm(&mut q, other(hand));
    q
}

/// Puts the arm on `side` at rest: hanging, slightly forward, elbow
/// slightly bent (chosen, not from a paper).
pub fn rest_arm(q: &mut SVector<f64, N>, side: Side) {
    let a = arm(side);
    q[a] = 0.1;
    q[a + 1] = 0.1;
    q[a + 2] = 0.0;
    q[a + 3] = 0.3;
}

fn arm(side: Side) -> usize {
    match side {
        Side::Right => whole_body::RIGHT_ARM,
        Side::Left => whole_body::LEFT_ARM,
    }
}

fn other(side: Side) -> Side {
    match side {
        Side::Right => Side::Left,
        Side::Left => Side::Right,
    }
}

/// The whole-body joint angles of a sagittal posture (joints HIP, KNEE,
/// ANKLE, SHOULDER, ELBOW of `presets::sagittal`) with the hand on `side`:
/// both legs take the hip, knee and ankle flexion, the lumbar joint stays
/// at zero (so the sagittal shoulder, which joins the pelvis to the upper
/// arm, is the shoulder flexion), the arm on `side` takes the shoulder
/// flexion and the elbow with no abduction or rotation, and the other arm
/// rests ([`rest_arm`]). This inverts the sagittal projection of
/// `ergo_mvn::mapping` (the sagittal model's hand, in its base frame, is at
/// the x, z of the whole-body hand on `side`).
pub fn whole_body_from_sagittal(q: &SVector<f64, 5>, side: Side) -> SVector<f64, N> {
    let mut w = SVector::zeros();
    for leg in [whole_body::RIGHT_LEG, whole_body::LEFT_LEG] {
        w[leg] = q[sagittal::HIP];
        w[leg + 3] = q[sagittal::KNEE];
        w[leg + 4] = q[sagittal::ANKLE];
    }
    let a = arm(side);
    w[a] = q[sagittal::SHOULDER];
    w[a + 3] = q[sagittal::ELBOW];
    rest_arm(&mut w, other(side));
    w
}

/// The whole-body joints of the ten coordinates that move the hand on
/// `side` with the feet planted; a leg coordinate drives both legs.
fn coordinates(side: Side) -> [[usize; 2]; U] {
    let (r, l, lu, a) = (
        whole_body::RIGHT_LEG,
        whole_body::LEFT_LEG,
        whole_body::LUMBAR,
        arm(side),
    );
    [
        [r, l],
        [r + 3, l + 3],
        [r + 4, l + 4],
        [lu, lu],
        [lu + 1, lu + 1],
        [lu + 2, lu + 2],
        [a, a],
        [a + 1, a + 1],
        [a + 2, a + 2],
        [a + 3, a + 3],
    ]
}

fn clamp_to_range(q: &mut SVector<f64, N>) {
    *q = q.zip_zip_map(&RANGE_MIN, &RANGE_MAX, |x, lo, hi| x.clamp(lo, hi));
}

impl Worker {
    /// A worker standing at `config.position` in the habitual posture.
    pub fn new(config: WorkerConfig) -> Result<Self, WorkerError> {
        config.validate()?;
        let model = whole_body::model(&config.anthropometry)?;
        let foot = foot_pose(&model)?;
        let weights = effort_weights(&model);
        let mut events = config.events;
        events.sort_by(|a, b| a.time().total_cmp(&b.time()));
        let goal = habitual(config.operating_hand);
        let walk = Walk {
            from: config.position,
            to: config.position,
            start: 0.0,
            duration: 1.0,
        };
        let mut worker = Self {
            model,
            tool_mass: config.tool_mass,
            reaction_time: config.reaction_time,
            alignment: config.alignment,
            events,
            next_event: 0,
            hand: config.operating_hand,
            holding: false,
            target: None,
            guide: None,
            foot,
            walk,
            push: None,
            weights,
            sqp: Sqp::new(sqp_settings())?,
            goal,
            now: f64::NEG_INFINITY,
            posture: Posture::zero(),
            grip: Vector3::zeros(),
            history: VecDeque::new(),
        };
        worker.pose(goal, f64::NEG_INFINITY)?;
        Ok(worker)
    }

    /// Sets the world position the operating hand's grip should reach (the
    /// part held by the robot); `None`, or a non-finite point, lets the hand
    /// rest at the preferred posture.
    pub fn set_hand_target(&mut self, target: Option<Vector3<f64>>) {
        self.target = target.filter(|x| x.iter().all(|c| c.is_finite()));
    }

    /// Sets the displayed optimal posture, in the joints of
    /// `presets::sagittal` (HIP, KNEE, ANKLE, SHOULDER, ELBOW) for the
    /// operating side; a non-finite posture is treated as `None`.
    pub fn set_guide(&mut self, guide: Option<SVector<f64, 5>>) {
        self.guide = guide.filter(|g| g.iter().all(|c| c.is_finite()));
    }

    /// Advances the body to time `t` (s) by the step `dt` (s, the step of
    /// the first-order lag): fires the events due, moves the feet, solves
    /// the target posture and lets the body follow it. `t` must not go
    /// back in time.
    pub fn step(&mut self, t: f64, dt: f64) -> Result<(), WorkerError> {
        if !t.is_finite() || !dt.is_finite() {
            return Err(Error::NotFinite(Input::Duration).into());
        }
        if dt < 0.0 {
            return Err(Error::Negative(Input::Duration).into());
        }
        if t < self.now {
            return Err(Error::OutOfRange(Input::Duration).into());
        }
        self.fire_events(t);
        let preferred = self.preferred();
        self.goal = match self.target {
            Some(x) => self.solve(&preferred, x, t)?,
            None => preferred,
        };
        let k = 1.0 - (-dt / self.reaction_time).exp();
        let q = self.posture.q + (self.goal - self.posture.q) * k;
        self.pose(q, t)
    }

    fn fire_events(&mut self, t: f64) {
        while let Some(e) = self.events.get(self.next_event).copied() {
            if e.time() > t {
                break;
            }
            self.next_event += 1;
            match e {
                WorkerEvent::PickTool { .. } => self.holding = true,
                WorkerEvent::SwitchHands { .. } => self.hand = other(self.hand),
                WorkerEvent::StepTo {
                    t,
                    position,
                    duration,
                } => {
                    self.walk = Walk {
                        from: self.walk.at(t),
                        to: position,
                        start: t,
                        duration,
                    };
                }
                WorkerEvent::Push { t, force, duration } => {
                    self.push = Some((t, t + duration, force))
                }
            }
        }
    }

    /// `q_p`: the guide blended with the habitual posture.
    fn preferred(&self) -> SVector<f64, N> {
        let habitual = habitual(self.hand);
        let mut q = match self.guide {
            Some(g) => {
                let a = self.alignment;
                whole_body_from_sagittal(&g, self.hand) * a + habitual * (1.0 - a)
            }
            None => habitual,
        };
        clamp_to_range(&mut q);
        q
    }

    /// Places the body with joint angles `q` on the feet at time `t`, and
    /// records it.
    fn pose(&mut self, q: SVector<f64, N>, t: f64) -> Result<(), WorkerError> {
        let mut kin = Kinematics::new(&self.model);
        self.place(&mut kin, &q, t)?;
        self.grip = kin.hand(self.hand)?;
        self.posture = kin.posture();
        self.now = t;
        if t.is_finite() {
            self.history.push_back((t, self.posture));
        }
        while self.history.len() > HISTORY_LEN
            || self.history.front().is_some_and(|(s, _)| *s < t - HISTORY)
        {
            self.history.pop_front();
        }
        Ok(())
    }

    /// Joint angles `q` with the feet at the ground point of time `t`.
    fn place(
        &self,
        kin: &mut Kinematics<'_, f64, N>,
        q: &SVector<f64, N>,
        t: f64,
    ) -> Result<(), Error> {
        let (link, rotation, origin) = self.anchor(t)?;
        kin.update(&Posture::new(Vector3::zeros(), *q))?;
        kin.anchor(link, &rotation, &origin)
    }

    /// The right foot link and its world pose at time `t`.
    fn anchor(&self, t: f64) -> Result<(LinkId, Matrix3<f64>, Vector3<f64>), Error> {
        let ground = self.walk.at(t);
        let (rotation, origin) = &self.foot;
        let link = self.model.foot(Side::Right)?.link;
        Ok((
            link,
            *rotation,
            origin + Vector3::new(ground.x, ground.y, 0.0),
        ))
    }

    /// The target posture: the SQP solve of the module docs, warm-started
    /// from the previous target.
    #[inline(never)]
    fn solve(
        &mut self,
        preferred: &SVector<f64, N>,
        target: Vector3<f64>,
        t: f64,
    ) -> Result<SVector<f64, N>, WorkerError> {
        let coords = coordinates(self.hand);
        let reduced = |q: &SVector<f64, N>| SVector::<f64, U>::from_fn(|i, _| q[coords[i][0]]);
        let (lower, upper) = (reduced(&RANGE_MIN), reduced(&RANGE_MAX));
        let mut reach = Reach {
            model: &self.model,
            kin: Kinematics::new(&self.model),
            anchor: self.anchor(t)?,
            at: SVector::repeat(f64::NAN),
            template: *preferred,
            coords,
            hand: self.hand,
            target,
            preferred: reduced(preferred),
            weights: self.weights,
            lower,
            upper,
            rows: sqp::Rows::new(),
            evaluations: 0,
        };
        let start = reduced(&self.goal).zip_zip_map(&lower, &upper, |u, l, h| u.clamp(l, h));
        let x0 = reach.evaluate(&start)?;
        let out = self.sqp.solve(&mut reach, x0, IK_ITERATIONS);
        Ok(reach.posture(&out.x.u))
    }

    /// The current posture.
    pub fn posture(&self) -> Posture<f64, N> {
        self.posture
    }

    /// The posture at time `t`, interpolated linearly (joint angles and
    /// base position; base orientation by slerp) between the recorded
    /// steps of the last 0.25 s; clamped to the oldest and newest.
    pub fn posture_at(&self, t: f64) -> Posture<f64, N> {
        let after = self.history.partition_point(|(s, _)| *s < t);
        let (Some(b), Some(a)) = (
            self.history.get(after.wrapping_sub(1)),
            self.history.get(after),
        ) else {
            return match self.history.get(after) {
                Some((_, p)) if after == 0 => *p,
                _ => self.posture,
            };
        };
        let s = ((t - b.0) / (a.0 - b.0)).clamp(0.0, 1.0);
        let (p, q) = (&b.1, &a.1);
        Posture {
            position: p.position.lerp(&q.position, s),
            orientation: p
                .orientation
                .try_slerp(&q.orientation, s, 1e-9)
                .unwrap_or(p.orientation),
            q: p.q.lerp(&q.q, s),
        }
    }

    /// The tool's mass and the hand holding it, once picked. This stands
    /// in for kim2019's recognition of the tool and the operating hand from
    /// the cameras (§III-D): the simulation knows them.
    pub fn tool(&self) -> Option<(f64, Side)> {
        self.holding.then_some((self.tool_mass, self.hand))
    }

    /// The force (N, world axes) the worker's hand applies to the part at
    /// time `t`: the force of a [`WorkerEvent::Push`] in progress along
    /// [`PUSH_DIRECTION`], `None` outside a push. A push is known once
    /// [`Worker::step`] has reached its start.
    pub fn push_force(&self, t: f64) -> Option<Vector3<f64>> {
        let (start, end, force) = self.push?;
        (start..end).contains(&t).then_some(PUSH_DIRECTION * force)
    }

    /// The current world position of the operating hand's grip.
    pub fn grip(&self) -> Vector3<f64> {
        self.grip
    }

    /// The hand that holds, or is to hold, the tool.
    pub fn operating_hand(&self) -> Side {
        self.hand
    }

    /// The body model.
    pub fn model(&self) -> &BodyModel<f64, N> {
        &self.model
    }
}

/// The lower ends of [`RANGE`] (rad).
const RANGE_MIN: SVector<f64, N> = range_end(false);
/// The upper ends of [`RANGE`] (rad).
const RANGE_MAX: SVector<f64, N> = range_end(true);

const fn range_end(upper: bool) -> SVector<f64, N> {
    let mut v = [0.0; N];
    let mut i = 0;
    while i < N {
        let (lo, hi) = RANGE[i];
        v[i] = (if upper { hi } else { lo }).to_radians();
        i += 1;
    }
    SVector::from_array_storage(nalgebra::ArrayStorage([v]))
}

/// The settings of the posture solve (module docs): the problem's model at
/// every iterate, which carries the damping; no rows.
fn sqp_settings() -> sqp::Settings<f64> {
    sqp::Settings {
        step_tolerance: STEP_TOLERANCE,
        optimality_tolerance: f64::EPSILON,
        feasibility_tolerance: f64::EPSILON,
        trust_radius: MAX_JOINT_STEP,
        damping: f64::EPSILON,
        max_backtracks: HALVINGS,
        max_penalty: 1.0,
        hessian: Hessian::Model,
        qp: qp::Settings::default(),
    }
}

/// `k λ²`, the weight of the pull toward the preferred posture.
const PULL: f64 = NULL_SPACE_GAIN * DAMPING * DAMPING;

/// The posture solve as a nonlinear program over the ten coordinates `u`:
/// `f(u) = ½‖x_t − grip(u)‖² + ½ k λ² (u − u_p)ᵀ W (u − u_p)` within
/// [`RANGE`], no rows. The kinematics of the last evaluation are kept for
/// the Jacobian of the iterate (in the SQP the iterate is the point
/// evaluated last).
struct Reach<'w> {
    model: &'w BodyModel<f64, N>,
    kin: Kinematics<'w, f64, N>,
    /// The right foot link and its world pose.
    anchor: (LinkId, Matrix3<f64>, Vector3<f64>),
    /// The coordinates `kin` was last placed at.
    at: SVector<f64, U>,
    /// The joint angles outside the coordinates (the preferred posture).
    template: SVector<f64, N>,
    coords: [[usize; 2]; U],
    hand: Side,
    target: Vector3<f64>,
    /// `u_p`.
    preferred: SVector<f64, U>,
    /// `W`.
    weights: SVector<f64, U>,
    lower: SVector<f64, U>,
    upper: SVector<f64, U>,
    rows: sqp::Rows<f64, 0>,
    evaluations: usize,
}

/// One evaluation: the coordinates and the hand error `x_t − grip(u)`.
#[derive(Clone, Copy, Debug)]
struct Reached {
    u: SVector<f64, U>,
    error: Vector3<f64>,
    rows: SVector<f64, 0>,
}

impl Iterate<f64, U, 0> for Reached {
    fn q(&self) -> &SVector<f64, U> {
        &self.u
    }

    fn rows(&self) -> &SVector<f64, 0> {
        &self.rows
    }
}

impl Reach<'_> {
    /// The whole-body joint angles of coordinates `u`.
    fn posture(&self, u: &SVector<f64, U>) -> SVector<f64, N> {
        let mut q = self.template;
        for (i, c) in self.coords.iter().enumerate() {
            q[c[0]] = u[i];
            q[c[1]] = u[i];
        }
        q
    }

    /// Places the body at `u` unless it is there.
    fn place(&mut self, u: &SVector<f64, U>) -> Result<(), Error> {
        if *u != self.at {
            let (link, rotation, origin) = self.anchor;
            self.kin
                .update(&Posture::new(Vector3::zeros(), self.posture(u)))?;
            self.kin.anchor(link, &rotation, &origin)?;
            self.at = *u;
        }
        Ok(())
    }
}

/// The grip's velocity per coordinate with the right foot link fixed:
/// `J_h,v − J_f,v + [x_h − x_f]× J_f,ω`.
fn reduced_jacobian(
    model: &BodyModel<f64, N>,
    kin: &Kinematics<'_, f64, N>,
    hand: Side,
    coords: &[[usize; 2]; U],
) -> Result<SMatrix<f64, 3, U>, Error> {
    let (mut hand_j, mut foot) = (Jacobian::zeros(), Jacobian::zeros());
    kin.hand_jacobian(hand, &mut hand_j)?;
    let link = model.foot(Side::Right)?.link;
    let foot_origin = kin.origin(link).ok_or(Error::MissingFoot(Side::Right))?;
    kin.jacobian(link, &foot_origin, &mut foot)
        .ok_or(Error::MissingFoot(Side::Right))?;
    let lever = (kin.hand(hand)? - foot_origin).cross_matrix();
    let hv = hand_j.joints.fixed_rows::<3>(0);
    let fv = foot.joints.fixed_rows::<3>(0);
    let fw = foot.joints.fixed_rows::<3>(3);
    let full = hv - fv + lever * fw;
    let mut j = SMatrix::<f64, 3, U>::zeros();
    for (i, c) in coords.iter().enumerate() {
        let mut col = full.column(c[0]).into_owned();
        if c[1] != c[0] {
            col += full.column(c[1]);
        }
        j.set_column(i, &col);
    }
    Ok(j)
}

impl Nlp<f64, U, 0> for Reach<'_> {
    type Point = Reached;

    fn evaluate(&mut self, u: &SVector<f64, U>) -> Result<Reached, Error> {
        self.evaluations += 1;
        self.place(u)?;
        Ok(Reached {
            u: *u,
            error: self.target - self.kin.hand(self.hand)?,
            rows: SVector::zeros(),
        })
    }

    fn objective(&self, x: &Reached) -> f64 {
        let d = x.u - self.preferred;
        0.5 * (x.error.norm_squared() + PULL * d.dot(&self.weights.component_mul(&d)))
    }

    /// `∇f = −Jᵀe + k λ² W (u − u_p)`; the model `JᵀJ + λ² W`.
    fn linearise(
        &mut self,
        x: &Reached,
        hessian: Option<&mut SMatrix<f64, U, U>>,
    ) -> Result<(SVector<f64, U>, SMatrix<f64, 0, U>), Error> {
        self.place(&x.u)?;
        let j = reduced_jacobian(self.model, &self.kin, self.hand, &self.coords)?;
        if let Some(h) = hessian {
            *h = j.tr_mul(&j) + SMatrix::from_diagonal(&(self.weights * (DAMPING * DAMPING)));
        }
        let pull = self.weights.component_mul(&(x.u - self.preferred)) * PULL;
        Ok((pull - j.tr_mul(&x.error), SMatrix::zeros()))
    }

    fn lower(&self) -> &SVector<f64, U> {
        &self.lower
    }

    fn upper(&self) -> &SVector<f64, U> {
        &self.upper
    }

    fn rows(&self) -> &sqp::Rows<f64, 0> {
        &self.rows
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }
}

/// World pose of the right foot link in the zero posture with the heels on
/// z = 0 and the ground point under the pelvis at the origin.
fn foot_pose(model: &BodyModel<f64, N>) -> Result<(Matrix3<f64>, Vector3<f64>), Error> {
    let kin = Kinematics::compute(model, &Posture::zero())?;
    let (heel, _) = kin.heel_toe(Side::Right)?;
    let link = model.foot(Side::Right)?.link;
    let missing = Error::MissingFoot(Side::Right);
    let rotation = kin.rotation(link).ok_or(missing)?;
    let origin = kin.origin(link).ok_or(missing)?;
    Ok((rotation, origin - Vector3::z() * heel.z))
}

/// The effort weight of each coordinate: the mass it moves with the feet
/// planted, over the body mass (module docs).
fn effort_weights(model: &BodyModel<f64, N>) -> SVector<f64, U> {
    let total = model.total_mass();
    let legs = model.subtree_mass(whole_body::RIGHT_LEG) + model.subtree_mass(whole_body::LEFT_LEG);
    let coords = coordinates(Side::Right);
    SVector::from_fn(|i, _| {
        let j = coords[i][0];
        let moved = if i < 3 {
            total - legs
        } else {
            model.subtree_mass(j)
        };
        (moved / total).max(1e-3)
    })
}

/// A worker shared between the program that steps it and the suit that
/// streams it.
pub type SharedWorker = Arc<Mutex<Worker>>;

/// The suit script of a shared worker: `worker.posture_at(t)`. If the lock
/// is poisoned, the last posture the script saw (at first, the worker's
/// posture when the script was made).
pub fn script(worker: SharedWorker) -> Script {
    let first = match worker.lock() {
        Ok(w) => w.posture(),
        Err(poisoned) => poisoned.into_inner().posture(),
    };
    let last = Mutex::new(first);
    Box::new(move |t| {
        let mut last = last.lock().unwrap_or_else(|e| e.into_inner());
        if let Ok(w) = worker.lock() {
            *last = w.posture_at(t);
        }
        *last
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ergo_core::body::anthropometry::Sex;

    fn worker() -> Worker {
        let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.8).expect("a");
        Worker::new(WorkerConfig::default_for(a, Vector2::new(0.3, 0.1))).expect("worker")
    }

    #[test]
    fn anchored_jacobian_matches_finite_differences() {
        let w = worker();
        let coords = coordinates(Side::Right);
        let q = habitual(Side::Right);
        let grip = |q: &SVector<f64, N>| {
            let mut kin = Kinematics::new(&w.model);
            w.place(&mut kin, q, 0.0).expect("place");
            kin.hand(Side::Right).expect("hand")
        };
        let mut kin = Kinematics::new(&w.model);
        w.place(&mut kin, &q, 0.0).expect("place");
        let j = reduced_jacobian(&w.model, &kin, Side::Right, &coords).expect("j");
        let h = 1e-6;
        for (i, c) in coords.iter().enumerate() {
            let mut dq = q;
            dq[c[0]] += h;
            if c[1] != c[0] {
                dq[c[1]] += h;
            }
            let fd = (grip(&dq) - grip(&q)) / h;
            assert!(
                (fd - j.column(i)).norm() < 1e-5,
                "column {i}: {fd} vs {}",
                j.column(i)
            );
        }
    }
}
