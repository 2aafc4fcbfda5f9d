//! What a cell is: the worker, the tool, the cell's geometry, and the
//! settings of every stage of the cycle.

use ergo_core::body::anthropometry::Anthropometry;
use ergo_core::decide::optimal_posture::{PartBox, Settings};
use ergo_core::error::{finite_all, non_negative, positive};
use ergo_core::observe::load::Tool;
use ergo_core::robot::contact_force::PushDetector;
use ergo_core::robot::handover::WorkspaceBox;
use ergo_core::robot::iiwa::IkSettings;
use ergo_core::robot::impedance::ImpedanceGains;
use ergo_core::robot::task::{Poses, TaskSettings};
use ergo_core::time::Duration;
use ergo_core::{Error, Input, Real, real};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Where things are in the cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry<T: Real> {
    /// The robot base in the world frame (the worker's frame: x forward,
    /// y left, z up, the floor at z = 0).
    pub robot_base: Isometry3<T>,
    /// The task's fixed poses, in the robot base frame.
    pub poses: Poses<T>,
    /// The robot side of the shared workspace (robot base frame): the
    /// optimiser's part box (kim2021 eq. 12, 15) and the clamp of every
    /// hand-over target (§3.2).
    pub workspace: WorkspaceBox<T>,
}

/// The robot's motion between targets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionSettings<T: Real> {
    /// Peak TCP speed of a trajectory (m/s).
    pub linear_speed: T,
    /// Peak TCP angular speed of a trajectory (rad/s).
    pub angular_speed: T,
    /// Shortest trajectory (s).
    pub min_duration: T,
    /// Weight of the previous estimate in the joint-velocity filter, a
    /// first-order low-pass of the position differences (0 ≤ a < 1).
    pub velocity_filter: T,
    /// Cartesian impedance and null-space gains (kim2019 eq. 8-10).
    pub impedance: ImpedanceGains<T>,
    /// The inverse kinematics of each new goal, whose joint posture becomes
    /// the null-space rest posture.
    pub ik: IkSettings<T>,
}

/// When the worker's data is trusted, and how the cell reacts to the
/// worker moving.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing<T: Real> {
    /// A body state older than this is stale: the task holds in the phases
    /// that use it.
    pub body_max_age: Duration,
    /// After an optimisation that found no feasible posture, the next one
    /// waits for a body state this much newer.
    pub retry: Duration,
    /// Retargeting dead zone (m, kim2019: 5 cm).
    pub dead_zone: T,
    /// Retargeting delay (s, kim2019: 3 s).
    pub delay: T,
}

/// The ergonomic posture optimisation the cell runs (kim2021 §3.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanSettings<T: Real> {
    /// The optimiser.
    pub optimiser: Settings<T>,
    /// SQP iterations per cycle: the optimisation is spread over cycles so
    /// that no cycle runs more than this many.
    pub iterations_per_step: usize,
    /// The muscular manipulability capacity the optimum must keep
    /// (`M̃ ≥ M̃_th`, kim2021 eq. 19).
    pub capacity_threshold: T,
}

/// Everything a [`Cell`](crate::Cell) is built from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellConfig<T: Real> {
    /// The worker.
    pub subject: Anthropometry<T>,
    /// The MVN character (avatar) the cell follows.
    pub character: u8,
    /// Mass of the tool the worker operates (kg).
    pub tool_mass: T,
    /// The tool's CoM in the frame of the hand holding it (m).
    pub tool_com: Vector3<T>,
    /// The cell's geometry.
    pub geometry: Geometry<T>,
    /// Trust in the body data and retargeting.
    pub timing: Timing<T>,
    /// Trajectories and impedance.
    pub motion: MotionSettings<T>,
    /// The task state machine.
    pub task: TaskSettings<T>,
    /// The push gesture that ends the co-manipulation.
    pub push: PushDetector<T>,
    /// The posture optimisation.
    pub plan: PlanSettings<T>,
}

impl<T: Real> CellConfig<T> {
    /// The cell of kim2019 as ergo's simulated workstation builds it, for
    /// `subject`: a 3 kg polisher, the robot on a 0.8 m table 0.95 m in
    /// front of the worker and facing them, its home, part and presentation
    /// poses and workspace box, a 100 ms body timeout, a 1 s retry, kim2019's
    /// 5 cm / 3 s retargeting, TCP speeds of 0.25 m/s and 0.5 rad/s (1 s at
    /// least), and the optimiser's defaults with two SQP iterations per
    /// cycle and `M̃ ≥ 0.8`.
    pub fn kim2019(subject: Anthropometry<T>) -> Self {
        Self {
            subject,
            character: 0,
            tool_mass: real(3.0),
            tool_com: Vector3::zeros(),
            geometry: Geometry::kim2019(),
            timing: Timing {
                body_max_age: Duration::from_millis(100),
                retry: Duration::from_secs(1),
                dead_zone: real(0.05),
                delay: real(3.0),
            },
            motion: MotionSettings {
                linear_speed: real(0.25),
                angular_speed: real(0.5),
                min_duration: real(1.0),
                velocity_filter: real(0.3),
                impedance: ImpedanceGains::default(),
                ik: IkSettings::default(),
            },
            task: TaskSettings::default(),
            push: PushDetector::default(),
            plan: PlanSettings {
                optimiser: Settings::default(),
                iterations_per_step: 2,
                capacity_threshold: real(0.8),
            },
        }
    }

    /// Checks every setting the kernels do not check when the cell is
    /// built, naming the first that is wrong.
    pub fn validate(&self) -> Result<(), Error> {
        self.tool()?;
        let g = &self.geometry;
        finite_all(&g.robot_base.translation.vector, Input::RobotPose)?;
        finite_all(&g.robot_base.rotation.coords, Input::RobotPose)?;
        WorkspaceBox::new(g.workspace.min, g.workspace.max)?;
        let m = &self.motion;
        positive(m.linear_speed, Input::Cell("linear_speed"))?;
        positive(m.angular_speed, Input::Cell("angular_speed"))?;
        positive(m.min_duration, Input::Cell("min_duration"))?;
        non_negative(m.velocity_filter, Input::Cell("velocity_filter"))?;
        if !(m.velocity_filter < T::one()) {
            return Err(Error::OutOfRange(Input::Cell("velocity_filter")));
        }
        m.impedance.validate()?;
        m.ik.validate()?;
        if self.timing.body_max_age == Duration::ZERO {
            return Err(Error::OutOfRange(Input::Cell("body_max_age")));
        }
        self.plan.optimiser.validate()?;
        if self.plan.iterations_per_step == 0 {
            return Err(Error::OutOfRange(Input::Cell("iterations_per_step")));
        }
        let c = self.plan.capacity_threshold;
        if !(c >= T::zero() && c <= T::one()) {
            return Err(Error::OutOfRange(Input::Cell("capacity_threshold")));
        }
        Ok(())
    }
}

impl<T: Real> CellConfig<T> {
    /// The tool, checked.
    pub fn tool(&self) -> Result<Tool<T>, Error> {
        Tool::new(self.tool_mass, self.tool_com)
    }
}

impl<T: Real> Geometry<T> {
    /// The simulated workstation's cell (kim2019's layout): the robot base
    /// on a 0.8 m table 0.95 m in front of the worker, facing them (robot x
    /// = world −x); home at the workspace centre, the part to its left, the
    /// presentation poses in front of the worker's right and left hands
    /// (world (0.35, ∓0.2, 1.1)), the flange axis towards the worker while
    /// carrying; the robot side of the shared workspace 0.35-0.72 m ahead,
    /// ±0.45 m across, −0.05-0.55 m above the table.
    pub fn kim2019() -> Self {
        let carrying =
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), real(core::f64::consts::FRAC_PI_2));
        let pose = |x: f64, y: f64, z: f64| {
            Isometry3::from_parts(Translation3::new(real(x), real(y), real(z)), carrying)
        };
        let v = |x: f64, y: f64, z: f64| Vector3::new(real(x), real(y), real(z));
        Self {
            robot_base: Isometry3::from_parts(
                Translation3::new(real(0.95), T::zero(), real(0.8)),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), real(core::f64::consts::PI)),
            ),
            poses: Poses {
                home: pose(0.5, 0.0, 0.35),
                part: pose(0.45, 0.4, 0.05),
                presentation: [pose(0.6, -0.2, 0.3), pose(0.6, 0.2, 0.3)],
            },
            workspace: WorkspaceBox {
                min: v(0.35, -0.45, -0.05),
                max: v(0.72, 0.45, 0.55),
            },
        }
    }

    /// The workspace box as a world box, the optimiser's part constraint
    /// (kim2021 eq. 12, 15): the box's corners in the world, sorted.
    pub fn part_box(&self) -> PartBox<T> {
        let [a, b] = [self.workspace.min, self.workspace.max]
            .map(|c| self.robot_base.transform_point(&c.into()).coords);
        PartBox {
            lower: a.inf(&b),
            upper: a.sup(&b),
        }
    }
}
