//! What a session is configured with: the command mode, the limits, and the application's set-point.

use crate::codes::ClientCommandMode;
use crate::frame::Version;
use crate::sunrise::{Joints, Wrench};

/// What the application commands in COMMANDING_ACTIVE.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandMode {
    /// Joint positions only (`clientCommandMode` JOINT_POSITION).
    JointPosition,
    /// Joint positions plus joint torques (TORQUE; joint impedance mode).
    JointPositionTorque,
    /// Joint positions plus a Cartesian wrench (WRENCH; Cartesian impedance).
    Wrench,
}

impl CommandMode {
    pub(super) fn serves(self, controller: Option<ClientCommandMode>) -> bool {
        matches!(
            (self, controller),
            (Self::JointPosition, Some(ClientCommandMode::JointPosition))
                | (Self::JointPositionTorque, Some(ClientCommandMode::Torque))
                | (Self::Wrench, Some(ClientCommandMode::Wrench))
        )
    }
}

/// The application's wish for one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Setpoint {
    /// Joint positions (rad).
    pub joint_position: Joints,
    /// Additional joint torques (N·m), used in [`CommandMode::JointPositionTorque`].
    pub torque: Joints,
    /// Cartesian wrench, used in [`CommandMode::Wrench`].
    pub wrench: Wrench,
}

/// Limits and settings of a session.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Wire version the controller speaks.
    pub version: Version,
    /// What the application commands.
    pub mode: CommandMode,
    /// Lower joint limits (rad).
    pub q_min: Joints,
    /// Upper joint limits (rad).
    pub q_max: Joints,
    /// Maximum joint speed (rad/s); the step per cycle is this × cycle time.
    pub max_velocity: Joints,
    /// Maximum additional joint torque magnitude (N·m).
    pub max_torque: Joints,
    /// Maximum wrench magnitude per component (N, N·m).
    pub max_wrench: Wrench,
    /// Cycle time (s) used when the controller omits `sendPeriod`.
    pub fallback_period_s: f64,
}

const DEG: f64 = core::f64::consts::PI / 180.0;

impl Config {
    /// Limits of a KUKA LBR iiwa 14 R820 (KUKA's specification: axis ranges
    /// ±170°, ±120°, ±170°, ±120°, ±170°, ±120°, ±175°; speeds 85, 85, 100,
    /// 75, 130, 135, 135 °/s; torques 320, 320, 176, 176, 110, 40, 40 N·m),
    /// with a wrench limit of 50 N / 10 N·m chosen by ergo.
    pub fn lbr_iiwa_14(version: Version, mode: CommandMode) -> Self {
        let range = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0].map(|d: f64| d * DEG);
        Self {
            version,
            mode,
            q_min: range.map(|r| -r),
            q_max: range,
            max_velocity: [85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0].map(|d: f64| d * DEG),
            max_torque: [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0],
            max_wrench: [50.0, 50.0, 50.0, 10.0, 10.0, 10.0],
            fallback_period_s: 0.001,
        }
    }
}

/// A [`Config`] value that cannot be used, by field name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// `q_min[i] < q_max[i]`, both finite, is violated.
    JointLimits,
    /// `max_velocity` must be finite and positive.
    MaxVelocity,
    /// `max_torque` must be finite and non-negative.
    MaxTorque,
    /// `max_wrench` must be finite and non-negative.
    MaxWrench,
    /// `fallback_period_s` must be finite and positive.
    FallbackPeriod,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::JointLimits => "q_min must be below q_max, both finite",
            Self::MaxVelocity => "max_velocity must be finite and positive",
            Self::MaxTorque => "max_torque must be finite and non-negative",
            Self::MaxWrench => "max_wrench must be finite and non-negative",
            Self::FallbackPeriod => "fallback_period_s must be finite and positive",
        })
    }
}

impl core::error::Error for ConfigError {}

impl Config {
    /// Checks every limit.
    pub fn validate(&self) -> core::result::Result<(), ConfigError> {
        let ok = |v: &[f64], pos: bool| {
            v.iter()
                .all(|&x| x.is_finite() && if pos { x > 0.0 } else { x >= 0.0 })
        };
        let limits = self
            .q_min
            .iter()
            .zip(&self.q_max)
            .all(|(lo, hi)| lo.is_finite() && hi.is_finite() && lo < hi);
        if !limits {
            Err(ConfigError::JointLimits)
        } else if !ok(&self.max_velocity, true) {
            Err(ConfigError::MaxVelocity)
        } else if !ok(&self.max_torque, false) {
            Err(ConfigError::MaxTorque)
        } else if !ok(&self.max_wrench, false) {
            Err(ConfigError::MaxWrench)
        } else if !ok(&[self.fallback_period_s], true) {
            Err(ConfigError::FallbackPeriod)
        } else {
            Ok(())
        }
    }
}
