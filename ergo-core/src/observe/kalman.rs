//! A Kalman filter for the CoM velocity and acceleration (kim2021 §2.1).
//!
//! kim2021 obtains the CoM acceleration of eq. 1 "by using the Kalman
//! filtering approach" without giving the model; ergo uses the standard
//! constant-acceleration (white-jerk) model per axis:
//!
//! - state `x = [p, v, a]`, transition `F = [[1, T, T²/2], [0, 1, T], [0, 0, 1]]`
//!   with the sample period `T = 1 / sample_rate`;
//! - process noise from a continuous white jerk of spectral density `q`:
//!   `Q = q [[T⁵/20, T⁴/8, T³/6], [T⁴/8, T³/3, T²/2], [T³/6, T²/2, T]]`;
//! - measurement of the position with variance `r`: `H = [1, 0, 0]`.
//!
//! The three axes share `F`, `Q`, `H` and `r`, so they share one covariance:
//! the filter keeps one 3×3 covariance and a 3×3 state (one column per axis).
//! The covariance update uses the Joseph form, which stays symmetric and
//! positive semi-definite in `f32`.
//!
//! ```
//! use ergo_core::observe::kalman::{ComFilter, KalmanSettings};
//! use nalgebra::Vector3;
//!
//! let mut filter = ComFilter::<f64>::new(KalmanSettings::new(100.0))?;
//! let mut estimate = filter.step(&Vector3::new(0.0, 0.0, 1.0))?;
//! for k in 1..=300 {
//!     let t = k as f64 / 100.0;
//!     estimate = filter.step(&Vector3::new(0.5 * 0.2 * t * t, 0.0, 1.0))?; // 0.2 m/s² along x
//! }
//! assert!((estimate.acceleration.x - 0.2).abs() < 0.01);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::{Matrix3, RowVector3, Vector3};

use crate::Real;
use crate::error::{Error, Input, finite_all, positive};
use crate::real;

/// Settings of a [`ComFilter`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KalmanSettings<T> {
    /// Rate of the CoM samples (Hz).
    pub sample_rate: T,
    /// Spectral density `q` of the white jerk (m²/s⁵).
    pub jerk_density: T,
    /// Variance `r` of a CoM position sample (m²).
    pub position_variance: T,
    /// Initial variances of velocity and acceleration, used at the first
    /// sample (the position starts at the sample with variance `r`).
    pub initial_variance: [T; 2],
}

impl<T: Real> KalmanSettings<T> {
    /// Settings for samples at `sample_rate` Hz with ergo's default noise: a
    /// jerk density of 1 m²/s⁵ (slow human CoM motion) and a position
    /// standard deviation of 1 mm (a motion-capture suit's CoM); initial
    /// velocity and acceleration variances of 1 (m/s)² and 10 (m/s²)². These
    /// are tuning defaults, not literature values: tune them to the data.
    pub fn new(sample_rate: T) -> Self {
        Self {
            sample_rate,
            jerk_density: T::one(),
            position_variance: real(1e-6),
            initial_variance: [T::one(), real(10.0)],
        }
    }

    /// Checks that every setting is finite and positive.
    pub fn validate(&self) -> Result<(), Error> {
        positive(self.sample_rate, Input::Filter("sample_rate"))?;
        positive(self.jerk_density, Input::Filter("jerk_density"))?;
        positive(self.position_variance, Input::Filter("position_variance"))?;
        for v in self.initial_variance {
            positive(v, Input::Filter("initial_variance"))?;
        }
        Ok(())
    }
}

/// The filter's estimate of the CoM (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComEstimate<T> {
    /// Position (m).
    pub position: Vector3<T>,
    /// Velocity (m/s).
    pub velocity: Vector3<T>,
    /// Acceleration (m/s²).
    pub acceleration: Vector3<T>,
}

/// Constant-acceleration Kalman filter of the CoM position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComFilter<T> {
    settings: KalmanSettings<T>,
    f: Matrix3<T>,
    q: Matrix3<T>,
    /// Rows p, v, a; columns x, y, z.
    x: Matrix3<T>,
    p: Matrix3<T>,
    started: bool,
}

impl<T: Real> ComFilter<T> {
    /// A filter waiting for its first sample.
    pub fn new(settings: KalmanSettings<T>) -> Result<Self, Error> {
        settings.validate()?;
        let t = T::one() / settings.sample_rate;
        let half: T = real(0.5);
        let f = Matrix3::new(
            T::one(),
            t,
            half * t * t,
            T::zero(),
            T::one(),
            t,
            T::zero(),
            T::zero(),
            T::one(),
        );
        let (t2, t3) = (t * t, t * t * t);
        let (t4, t5) = (t3 * t, t3 * t2);
        let q = Matrix3::new(
            t5 / real(20.0),
            t4 / real(8.0),
            t3 / real(6.0),
            t4 / real(8.0),
            t3 / real(3.0),
            t2 * half,
            t3 / real(6.0),
            t2 * half,
            t,
        ) * settings.jerk_density;
        Ok(Self {
            settings,
            f,
            q,
            x: Matrix3::zeros(),
            p: Matrix3::zeros(),
            started: false,
        })
    }

    /// Forgets the state; the next sample starts the filter again.
    pub fn reset(&mut self) {
        self.started = false;
    }

    /// Whether the filter has received its first sample.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Advances one sample period without a measurement (a missed sample).
    pub fn predict(&mut self) {
        if self.started {
            self.x = self.f * self.x;
            self.p = self.f * self.p * self.f.transpose() + self.q;
        }
    }

    /// Takes one CoM sample: predicts one period, then corrects with the
    /// sample. A non-finite sample is refused and leaves the state unchanged.
    pub fn step(&mut self, com: &Vector3<T>) -> Result<ComEstimate<T>, Error> {
        finite_all(com, Input::Measurement)?;
        if !self.started {
            self.x = Matrix3::zeros();
            self.x.set_row(0, &com.transpose());
            let [v, a] = self.settings.initial_variance;
            self.p = Matrix3::from_diagonal(&Vector3::new(self.settings.position_variance, v, a));
            self.started = true;
            return Ok(self.estimate());
        }
        self.predict();
        let r = self.settings.position_variance;
        let s = self.p[(0, 0)] + r;
        let k: Vector3<T> = self.p.column(0) / s;
        let innovation: RowVector3<T> = com.transpose() - self.x.row(0);
        self.x += k * innovation;
        let mut i_kh = Matrix3::identity();
        i_kh.set_column(0, &(Vector3::x() - k));
        self.p = i_kh * self.p * i_kh.transpose() + k * k.transpose() * r;
        Ok(self.estimate())
    }

    /// The current estimate (zero before the first sample).
    pub fn estimate(&self) -> ComEstimate<T> {
        ComEstimate {
            position: self.x.row(0).transpose(),
            velocity: self.x.row(1).transpose(),
            acceleration: self.x.row(2).transpose(),
        }
    }

    /// The shared covariance of `[p, v, a]` (per axis).
    pub fn covariance(&self) -> &Matrix3<T> {
        &self.p
    }
}
