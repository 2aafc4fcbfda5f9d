//! Act: the robot arm's side of a step — its state from the measurement,
//! the quintic trajectory to the task's goal, and the Cartesian impedance
//! torques that pull the TCP along it (kim2019 eq. 8-10).

use ergo_core::robot::iiwa::{Iiwa14, IkStatus};
use ergo_core::robot::impedance::{Impedance, ImpedanceInput};
use ergo_core::robot::task::Motion;
use ergo_core::robot::trajectory::PoseTrajectory;
use ergo_core::{Error, Real};
use nalgebra::{Isometry3, SMatrix, SVector};

use crate::config::MotionSettings;
use crate::io::ROBOT_JOINTS as R;

/// The arm's kinematic state of one step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Measured<T: Real> {
    /// Joint positions (rad).
    pub(crate) q: SVector<T, R>,
    /// The TCP pose (robot base frame).
    pub(crate) tcp: Isometry3<T>,
    /// The TCP Jacobian (base-frame axes).
    pub(crate) jacobian: SMatrix<T, 6, R>,
}

/// The arm: its model, controller and trajectory.
#[derive(Clone, Debug)]
pub(crate) struct Arm<T: Real> {
    robot: Iiwa14<T>,
    impedance: Impedance<T, R>,
    settings: MotionSettings<T>,
    trajectory: Option<PoseTrajectory<T>>,
    /// Trajectory clock (s): advances only while not holding.
    clock: T,
    q_prev: Option<SVector<T, R>>,
    qd: SVector<T, R>,
    /// The null-space rest posture when the trajectory started, and the
    /// goal's: the rest posture moves from one to the other along the
    /// trajectory's quintic.
    null_from: SVector<T, R>,
    null_to: SVector<T, R>,
    /// The pose the impedance pulled to in the last step.
    desired: Isometry3<T>,
}

impl<T: Real> Arm<T> {
    /// An arm at rest at `q0`, its null-space rest posture there.
    pub(crate) fn new(settings: MotionSettings<T>, q0: &SVector<T, R>) -> Result<Self, Error> {
        let robot = Iiwa14::new();
        let desired = robot.forward_kinematics(q0)?;
        Ok(Self {
            robot,
            impedance: Impedance::new(settings.impedance)?,
            settings,
            trajectory: None,
            clock: T::zero(),
            q_prev: None,
            qd: SVector::zeros(),
            null_from: *q0,
            null_to: *q0,
            desired,
        })
    }

    /// The measurement's kinematics, and the joint velocity filtered over
    /// `dt` (s): `q̇ ← a q̇ + (1 − a)(q − q_prev)/dt`.
    pub(crate) fn measure(&mut self, q: &SVector<T, R>, dt: T) -> Result<Measured<T>, Error> {
        let tcp = self.robot.forward_kinematics(q)?;
        let jacobian = self.robot.jacobian(q)?;
        if let Some(p) = self.q_prev {
            let a = self.settings.velocity_filter;
            self.qd += ((q - p) / dt - self.qd) * (T::one() - a);
        }
        self.q_prev = Some(*q);
        Ok(Measured {
            q: *q,
            tcp,
            jacobian,
        })
    }

    /// Whether the trajectory has reached its goal (true with none).
    pub(crate) fn motion_done(&self) -> bool {
        self.trajectory
            .as_ref()
            .is_none_or(|t| self.clock >= t.duration())
    }

    /// The pose the impedance pulled to in the last step.
    pub(crate) fn desired(&self) -> Isometry3<T> {
        self.desired
    }

    /// The torques of `motion` for this step of `dt` seconds (kim2019 eq.
    /// 8-10), `None` for [`Motion::Stop`]. A hold freezes the trajectory
    /// clock and commands zero desired velocity at the frozen pose.
    pub(crate) fn act(
        &mut self,
        motion: &Motion<T>,
        m: &Measured<T>,
        dt: T,
    ) -> Result<Option<SVector<T, R>>, Error> {
        let hold = match motion {
            Motion::Stop => return Ok(None),
            Motion::MoveTo(goal) => {
                self.start_trajectory(goal, m)?;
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
            None => (m.tcp, SVector::zeros()),
        };
        if hold {
            twist = SVector::zeros();
        }
        let mass = self.robot.mass_matrix(&m.q)?;
        let out = self.impedance.torques(&ImpedanceInput {
            jacobian: &m.jacobian,
            mass_matrix: &mass,
            actual: &m.tcp,
            desired: &desired,
            desired_twist: &twist,
            q: &m.q,
            qd: &self.qd,
            q_null: &self.rest_posture(),
        })?;
        self.desired = desired;
        Ok(Some(out.torque))
    }

    /// The null-space rest posture now: moved from the one at the
    /// trajectory's start to the goal's by the trajectory's progress, so a
    /// new goal adds no step to the null-space torque.
    fn rest_posture(&self) -> SVector<T, R> {
        match &self.trajectory {
            Some(t) => self.null_from + (self.null_to - self.null_from) * t.progress(self.clock),
            None => self.null_to,
        }
    }

    /// A quintic from where the trajectory is now to `goal` under the speed
    /// limits; the rest posture moves from where it is now to the goal's
    /// joint posture (inverse kinematics from the measured one) when the IK
    /// converges, else stays.
    fn start_trajectory(&mut self, goal: &Isometry3<T>, m: &Measured<T>) -> Result<(), Error> {
        let from = match &self.trajectory {
            Some(t) => t.sample(self.clock).pose,
            None => m.tcp,
        };
        let s = &self.settings;
        let trajectory = PoseTrajectory::with_speed_limits(
            from,
            *goal,
            s.linear_speed,
            s.angular_speed,
            s.min_duration,
        )?;
        let ik = self.robot.inverse_kinematics(goal, &m.q, &s.ik)?;
        self.null_from = self.rest_posture();
        self.null_to = if ik.status == IkStatus::Converged {
            ik.q
        } else {
            self.null_from
        };
        self.trajectory = Some(trajectory);
        self.clock = T::zero();
        Ok(())
    }
}
