//! The error of every kernel, the input it names, and the checks that
//! produce it (public, so that crates built on ergo-core name their inputs
//! the same way).

use core::fmt;

use crate::body::Side;

/// The input an [`Error`] refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Input {
    /// Joint angle `q[i]` of a posture.
    JointAngle(usize),
    /// Position `x0` of the base frame Σ0.
    BasePosition,
    /// Orientation `θ0` of the base frame Σ0 (a unit quaternion).
    BaseOrientation,
    /// Total body mass.
    BodyMass,
    /// Stature.
    Stature,
    /// A segment parameter of an anthropometric table, by segment name.
    Segment(&'static str),
    /// A body-geometry parameter (joint spacing, foot geometry), by name.
    Geometry(&'static str),
    /// Mass of link `i` (the link moved by joint `i`).
    LinkMass(usize),
    /// Centre of mass of link `i`.
    LinkCom(usize),
    /// Mass of the base link.
    BaseMass,
    /// Centre of mass of the base link.
    BaseCom,
    /// Origin of joint `i` in its parent frame.
    JointOrigin(usize),
    /// Axis of joint `i`.
    JointAxis(usize),
    /// Parent link of joint `i`.
    JointParent(usize),
    /// A hand or foot contact definition.
    Contact(Side),
    /// Mass of a hand-held tool.
    ToolMass,
    /// Centre of mass of a hand-held tool in the hand frame.
    ToolCom,
    /// Load-sharing gains η of the hands.
    HandGains,
    /// Force of an interaction wrench at a hand.
    HandForce,
    /// Moment of an interaction wrench at a hand.
    HandMoment,
    /// Acceleration of the whole-body centre of mass.
    ComAcceleration,
    /// Whole-body centre of mass.
    Com,
    /// Gravitational acceleration.
    Gravity,
    /// Height of the ground plane.
    GroundHeight,
    /// SESC parameter vector Φ.
    SescParameters,
    /// A measured centre of pressure.
    MeasuredCop,
    /// A Kalman-filter setting, by name.
    Filter(&'static str),
    /// A Kalman-filter measurement.
    Measurement,
    /// A point given to the support polygon.
    SupportPoint,
    /// A Jacobian given to a manipulability kernel.
    Jacobian,
    /// A task direction (must be finite and non-zero).
    TaskDirection,
    /// A fatigue parameter of joint `i`, by name.
    Fatigue(&'static str, usize),
    /// A joint torque of joint `i`.
    Torque(usize),
    /// A time step or duration.
    Duration,
    /// A calibration pair (torque, endurance time), by index.
    Calibration(usize),
    /// A muscle parameter of muscle `i`, by name.
    Muscle(&'static str, usize),
    /// A muscle activation.
    Activation(usize),
    /// A setting of the posture optimiser, by name.
    Optimiser(&'static str),
    /// A robot pose (TCP or base placement).
    RobotPose,
    /// A position of the co-manipulated part.
    Part,
    /// The robot side of the shared workspace.
    Workspace,
    /// A setting of the task state machine, by name.
    Task(&'static str),
    /// An input or setting of a robot-side control kernel, by name.
    Control(&'static str),
    /// Velocity `q̇[i]` of joint `i`.
    JointVelocity(usize),
    /// The TCP frame of a robot tool (pose in the flange frame).
    ToolFrame,
    /// The target pose of an inverse-kinematics problem.
    IkTarget,
    /// A setting of an inverse-kinematics solver, by name.
    IkSetting(&'static str),
    /// A setting of a control cycle, by name.
    Cell(&'static str),
}

impl fmt::Display for Input {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Input::JointAngle(i) => write!(f, "joint angle q[{i}]"),
            Input::BasePosition => f.write_str("base position x0"),
            Input::BaseOrientation => f.write_str("base orientation θ0"),
            Input::BodyMass => f.write_str("body mass"),
            Input::Stature => f.write_str("stature"),
            Input::Segment(s) => write!(f, "segment `{s}`"),
            Input::Geometry(s) => write!(f, "body geometry `{s}`"),
            Input::LinkMass(i) => write!(f, "mass of link {i}"),
            Input::LinkCom(i) => write!(f, "centre of mass of link {i}"),
            Input::BaseMass => f.write_str("mass of the base link"),
            Input::BaseCom => f.write_str("centre of mass of the base link"),
            Input::JointOrigin(i) => write!(f, "origin of joint {i}"),
            Input::JointAxis(i) => write!(f, "axis of joint {i}"),
            Input::JointParent(i) => write!(f, "parent of joint {i}"),
            Input::Contact(s) => write!(f, "{s:?} contact frame"),
            Input::ToolMass => f.write_str("tool mass"),
            Input::ToolCom => f.write_str("tool centre of mass"),
            Input::HandGains => f.write_str("hand gains η"),
            Input::HandForce => f.write_str("hand force"),
            Input::HandMoment => f.write_str("hand moment"),
            Input::ComAcceleration => f.write_str("CoM acceleration"),
            Input::Com => f.write_str("centre of mass"),
            Input::Gravity => f.write_str("gravity"),
            Input::GroundHeight => f.write_str("ground height"),
            Input::SescParameters => f.write_str("SESC parameters Φ"),
            Input::MeasuredCop => f.write_str("measured centre of pressure"),
            Input::Filter(s) => write!(f, "filter setting `{s}`"),
            Input::Measurement => f.write_str("measurement"),
            Input::SupportPoint => f.write_str("support point"),
            Input::Jacobian => f.write_str("Jacobian"),
            Input::TaskDirection => f.write_str("task direction"),
            Input::Fatigue(s, i) => write!(f, "fatigue `{s}` of joint {i}"),
            Input::Torque(i) => write!(f, "torque of joint {i}"),
            Input::Duration => f.write_str("duration"),
            Input::Calibration(i) => write!(f, "calibration pair {i}"),
            Input::Muscle(s, i) => write!(f, "`{s}` of muscle {i}"),
            Input::Activation(i) => write!(f, "activation of muscle {i}"),
            Input::Optimiser(s) => write!(f, "optimiser setting `{s}`"),
            Input::RobotPose => f.write_str("robot pose"),
            Input::Part => f.write_str("part position"),
            Input::Workspace => f.write_str("robot workspace box"),
            Input::Task(s) => write!(f, "task setting `{s}`"),
            Input::Control(s) => write!(f, "control input `{s}`"),
            Input::JointVelocity(i) => write!(f, "joint velocity q̇[{i}]"),
            Input::ToolFrame => f.write_str("tool frame"),
            Input::IkTarget => f.write_str("IK target pose"),
            Input::IkSetting(s) => write!(f, "IK setting `{s}`"),
            Input::Cell(s) => write!(f, "cell setting `{s}`"),
        }
    }
}

/// Why an observation-layer kernel refused its input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// The input is NaN or infinite.
    NotFinite(Input),
    /// The input must be strictly positive.
    NotPositive(Input),
    /// The input must not be negative.
    Negative(Input),
    /// The input is outside its valid range (a fraction outside 0..=1, a
    /// non-unit quaternion, a zero axis, a parent that does not precede its joint).
    OutOfRange(Input),
    /// The model has no hand on this side.
    MissingHand(Side),
    /// The model has no foot on this side.
    MissingFoot(Side),
    /// The ground reaction needed to balance the body is not upward: the load
    /// would lift the body off the ground, or the CoM accelerates downward at
    /// `g` or more.
    NoSupport,
    /// The calibration poses do not determine all parameters: `rank` of `needed`.
    RankDeficient {
        /// Numerical rank of the stacked regressor W.
        rank: usize,
        /// Number of parameters to identify.
        needed: usize,
    },
    /// The number of parameters selected by the model differs from the
    /// identification's capacity `P`.
    ParameterCount {
        /// Parameters the model selects.
        selected: usize,
        /// Capacity of the identification.
        capacity: usize,
    },
    /// More items than a fixed capacity holds.
    Capacity {
        /// The capacity.
        capacity: usize,
    },
    /// A decomposition did not converge within its iteration cap.
    NotConverged,
    /// The support points span no area (fewer than three non-collinear points).
    DegenerateSupport,
    /// A matrix is singular where an inverse is needed (e.g. the arm's
    /// Jacobian at a straight elbow).
    Singular(Input),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NotFinite(i) => write!(f, "{i} is not finite"),
            Error::NotPositive(i) => write!(f, "{i} must be positive"),
            Error::Negative(i) => write!(f, "{i} must not be negative"),
            Error::OutOfRange(i) => write!(f, "{i} is out of range"),
            Error::MissingHand(s) => write!(f, "the model has no {s:?} hand"),
            Error::MissingFoot(s) => write!(f, "the model has no {s:?} foot"),
            Error::NoSupport => f.write_str("the ground reaction is not upward"),
            Error::RankDeficient { rank, needed } => write!(
                f,
                "calibration poses have rank {rank}, {needed} parameters need full rank"
            ),
            Error::ParameterCount { selected, capacity } => write!(
                f,
                "the model selects {selected} parameters, the identification holds {capacity}"
            ),
            Error::Capacity { capacity } => write!(f, "more than {capacity} items"),
            Error::NotConverged => f.write_str("decomposition did not converge"),
            Error::DegenerateSupport => f.write_str("support polygon has no area"),
            Error::Singular(i) => write!(f, "{i} is singular"),
        }
    }
}

impl core::error::Error for Error {}

/// Checks that `x` is finite.
pub fn finite<T: crate::Real>(x: T, what: Input) -> Result<T, Error> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::NotFinite(what))
    }
}

/// Checks that every entry of a vector or matrix is finite.
pub fn finite_all<T: crate::Real, R: nalgebra::Dim, C: nalgebra::Dim, S>(
    m: &nalgebra::Matrix<T, R, C, S>,
    what: Input,
) -> Result<(), Error>
where
    S: nalgebra::RawStorage<T, R, C>,
{
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NotFinite(what))
    }
}

/// Checks that `x` is finite and strictly positive.
pub fn positive<T: crate::Real>(x: T, what: Input) -> Result<T, Error> {
    finite(x, what)?;
    if x > T::zero() {
        Ok(x)
    } else {
        Err(Error::NotPositive(what))
    }
}

/// Checks that `x` is finite and not negative.
pub fn non_negative<T: crate::Real>(x: T, what: Input) -> Result<T, Error> {
    finite(x, what)?;
    if x >= T::zero() {
        Ok(x)
    } else {
        Err(Error::Negative(what))
    }
}
