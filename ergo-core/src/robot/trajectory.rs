//! Quintic rest-to-rest trajectories of the end-effector pose (kim2019,
//! "fifth-order polynomial"; `reference/biomech.md` §8).
//!
//! kim2019 generates the robot's desired position and velocity with a
//! fifth-order polynomial so that velocity and acceleration are zero at both
//! ends. With `τ = t/T`:
//!
//! - `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, `s(0) = 0`, `s(1) = 1`;
//! - `ṡ = (30τ² − 60τ³ + 30τ⁴)/T`, zero at both ends, peak `1.875/T` at `T/2`;
//! - `s̈ = (60τ − 180τ² + 120τ³)/T²`, zero at both ends and at `T/2`.
//!
//! Position: `p(t) = p₀ + Δp s(t)`. Orientation: a rotation about the fixed
//! axis `a` of the relative rotation `R₀ᵀ R₁ = Rot(a, θ)` (θ ∈ [0, π]), by
//! the angle `θ s(t)`: `R(t) = R₀ Rot(a, θ s(t))`. The angular velocity and
//! acceleration are then `ω = R₀ a θ ṡ` and `α = R₀ a θ s̈` in base axes.
//!
//! # Example
//!
//! ```
//! use ergo_core::robot::trajectory::PoseTrajectory;
//! use nalgebra::Isometry3;
//!
//! let start = Isometry3::translation(0.5, 0.0, 0.4);
//! let goal = Isometry3::translation(0.5, 0.3, 0.4);
//! let traj = PoseTrajectory::<f64>::new(start, goal, 2.0)?;
//! let mid = traj.sample(1.0);
//! // The peak speed 1.875 Δ/T at T/2.
//! assert!((mid.twist[1] - 1.875 * 0.3 / 2.0).abs() < 1e-12);
//! assert!(traj.sample(2.5).done);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, Input, finite_all, positive};
use crate::{Real, real};

/// The peak of `ds/dτ` of the quintic, at `τ = ½` (biomech.md §8).
pub const PEAK_RATE: f64 = 1.875;

/// The normalised quintic at one instant: `s` and its time derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuinticSample<T> {
    /// Progress `s ∈ [0, 1]`.
    pub s: T,
    /// `ṡ` (1/s).
    pub rate: T,
    /// `s̈` (1/s²).
    pub acceleration: T,
    /// `t ≥ T`: the motion is over.
    pub done: bool,
}

/// The rest-to-rest quintic `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` over a duration `T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quintic<T> {
    duration: T,
}

impl<T: Real> Quintic<T> {
    /// A quintic over `duration` seconds (finite, positive).
    pub fn new(duration: T) -> Result<Self, Error> {
        Ok(Self {
            duration: positive(duration, Input::Duration)?,
        })
    }

    /// The duration `T` (s).
    pub fn duration(&self) -> T {
        self.duration
    }

    /// `s`, `ṡ`, `s̈` at time `t` from the start, with `t` clamped to
    /// `[0, T]`: before the start (and for NaN) the start, after the end
    /// the end.
    pub fn sample(&self, t: T) -> QuinticSample<T> {
        let d = self.duration;
        let t = if t >= d {
            d
        } else if t > T::zero() {
            t
        } else {
            T::zero()
        };
        let tau = t / d;
        let c = real::<T>;
        let tau2 = tau * tau;
        let tau3 = tau2 * tau;
        let s = tau3 * (c(10.0) + tau * (c(-15.0) + tau * c(6.0)));
        let rate = tau2 * (c(30.0) + tau * (c(-60.0) + tau * c(30.0))) / d;
        let acceleration = tau * (c(60.0) + tau * (c(-180.0) + tau * c(120.0))) / (d * d);
        QuinticSample {
            s,
            rate,
            acceleration,
            done: t >= d,
        }
    }
}

/// The desired pose of one instant of a [`PoseTrajectory`].
#[derive(Clone, Copy, Debug)]
pub struct PoseSample<T> {
    /// Desired pose in the base frame.
    pub pose: Isometry3<T>,
    /// Desired twist (v, ω; base axes).
    pub twist: SVector<T, 6>,
    /// Desired acceleration (linear, angular; base axes).
    pub acceleration: SVector<T, 6>,
    /// The trajectory has reached its goal.
    pub done: bool,
}

/// A quintic rest-to-rest motion between two poses (see the module
/// documentation).
#[derive(Clone, Copy, Debug)]
pub struct PoseTrajectory<T> {
    start: Isometry3<T>,
    goal: Isometry3<T>,
    quintic: Quintic<T>,
    /// `Δp = p₁ − p₀`.
    displacement: Vector3<T>,
    /// `a θ` in start-frame axes (`R₀ᵀ R₁ = Rot(a, θ)`).
    rotation: Vector3<T>,
}

fn check_pose<T: Real>(x: &Isometry3<T>, what: Input) -> Result<(), Error> {
    finite_all(&x.translation.vector, what)?;
    finite_all(&x.rotation.coords, what)
}

impl<T: Real> PoseTrajectory<T> {
    /// A trajectory from `start` to `goal` over `duration` seconds (finite
    /// and positive); poses must be finite.
    pub fn new(start: Isometry3<T>, goal: Isometry3<T>, duration: T) -> Result<Self, Error> {
        check_pose(&start, Input::Control("start pose"))?;
        check_pose(&goal, Input::Control("goal pose"))?;
        Ok(Self {
            start,
            goal,
            quintic: Quintic::new(duration)?,
            displacement: goal.translation.vector - start.translation.vector,
            rotation: (start.rotation.inverse() * goal.rotation).scaled_axis(),
        })
    }

    /// A trajectory whose duration keeps the peak speeds `1.875 ‖Δp‖/T` and
    /// `1.875 θ/T` within the limits (m/s, rad/s):
    /// `T = max(min_duration, 1.875 ‖Δp‖/v_max, 1.875 θ/ω_max)`. All three
    /// settings must be finite and positive.
    pub fn with_speed_limits(
        start: Isometry3<T>,
        goal: Isometry3<T>,
        max_linear_speed: T,
        max_angular_speed: T,
        min_duration: T,
    ) -> Result<Self, Error> {
        let v = positive(max_linear_speed, Input::Control("max linear speed"))?;
        let w = positive(max_angular_speed, Input::Control("max angular speed"))?;
        let min = positive(min_duration, Input::Duration)?;
        let probe = Self::new(start, goal, min)?;
        let peak = real::<T>(PEAK_RATE);
        let duration = min
            .max(peak * probe.displacement.norm() / v)
            .max(peak * probe.rotation.norm() / w);
        Self::new(start, goal, duration)
    }

    /// The desired pose, twist and acceleration at `t` seconds from the
    /// start, `t` clamped to `[0, T]` (NaN: the start; see [`Quintic::sample`]).
    pub fn sample(&self, t: T) -> PoseSample<T> {
        let q = self.quintic.sample(t);
        let pose = if q.done {
            self.goal
        } else {
            let position = self.start.translation.vector + self.displacement * q.s;
            let rotation =
                self.start.rotation * UnitQuaternion::from_scaled_axis(self.rotation * q.s);
            Isometry3::from_parts(Translation3::from(position), rotation)
        };
        let axis = self.start.rotation * self.rotation;
        let (v, a) = (self.displacement, axis);
        let twist =
            |k: T| SVector::<T, 6>::from([v.x * k, v.y * k, v.z * k, a.x * k, a.y * k, a.z * k]);
        PoseSample {
            pose,
            twist: twist(q.rate),
            acceleration: twist(q.acceleration),
            done: q.done,
        }
    }

    /// The duration `T` (s).
    pub fn duration(&self) -> T {
        self.quintic.duration()
    }

    /// The progress `s(t) ∈ [0, 1]` of the quintic at time `t`, for what
    /// moves along with the pose (e.g. a null-space rest posture).
    pub fn progress(&self, t: T) -> T {
        self.quintic.sample(t).s
    }

    /// The start pose.
    pub fn start(&self) -> &Isometry3<T> {
        &self.start
    }

    /// The goal pose.
    pub fn goal(&self) -> &Isometry3<T> {
        &self.goal
    }
}
