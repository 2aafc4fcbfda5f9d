//! What a simulated LBR run is: protocol, periods, overlays, the joint
//! models' parameters and the faults.

use ergo_core::robot::iiwa::Iiwa14;
use ergo_fri::{ClientCommandMode, Joints, Version};

use crate::faults::Faults;

/// Consecutive mirroring replies COMMANDING_WAIT needs before ACTIVE.
pub const SYNC_CYCLES: u32 = 5;
/// How close (rad) a mirrored position must be to the interpolator's: KRC
/// FRI carries single-precision floats.
pub const MIRROR_TOLERANCE: f64 = 1e-6;
/// Cycles the quality is computed over.
pub const QUALITY_WINDOW: usize = 100;
/// IDLE cycles sent at the end of a run.
pub const IDLE_CYCLES: u64 = 3;
/// Standard gravity (m/s², ISO 80000-3), along −z of the robot base.
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// The joint damping of the iiwa_stack description
/// (`iiwa_description/urdf/iiwa14.xacro`, `joint_damping`), N·m·s/rad.
pub const IIWA_STACK_JOINT_DAMPING: f64 = 0.5;

/// Which protocol the simulator speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wire {
    /// Sunrise FRI of this version (1.14 and 2.5: variant B; 2.7: C).
    Sunrise(Version),
    /// The older KRC FRI (916-byte measurement, 376-byte command).
    Krc,
}

/// When the robot application runs an overlay motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlay {
    /// Cycle at which the application requests the overlay (the session
    /// enters COMMANDING_WAIT at the first READY cycle from then on).
    pub start: u64,
    /// Cycle at which the overlay motion ends.
    pub end: u64,
    /// What the client must command.
    pub mode: ClientCommandMode,
}

/// A simulator run.
#[derive(Debug, Clone, PartialEq)]
pub struct LbrConfig {
    /// Protocol.
    pub wire: Wire,
    /// Send period (ms, 1-10).
    pub send_period_ms: u32,
    /// `receiveMultiplier` announced to the client (≥ 1).
    pub receive_multiplier: u32,
    /// Cycles to run before the closing IDLE cycles.
    pub cycles: u64,
    /// Overlay motions, in order.
    pub overlays: Vec<Overlay>,
    /// Joint model time constant τ (s).
    pub time_constant_s: f64,
    /// Start pose, also the interpolator's path (rad).
    pub start: Joints,
    /// Faults on the controller → client datagrams; their value faults act
    /// on the measured joint positions sent.
    pub faults: Faults,
    /// Faults on the client → controller replies (their value faults are
    /// not used).
    pub reply_faults: Faults,
    /// First monitoring sequence counter (the real start is UNKNOWN).
    pub first_sequence: u32,
    /// The arm with its tool (TCP and payload) for the torque-mode dynamics
    /// and the reported torques.
    pub robot: Iiwa14<f64>,
    /// Viscous joint friction `D_f` of the torque-mode dynamics (N·m·s/rad,
    /// every joint).
    pub friction: f64,
    /// Integration steps per cycle of the torque-mode dynamics (≥ 1).
    pub substeps: u32,
    /// Amplitude (N·m) of the uniform noise on the reported external
    /// torque, drawn from a stream of [`faults`](Self::faults)' seed.
    pub external_torque_noise: f64,
}

/// A setting of [`LbrConfig`] out of its range, by field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// `send_period_ms` is not 1-10.
    SendPeriod,
    /// `receive_multiplier` is 0.
    ReceiveMultiplier,
    /// `time_constant_s` is not finite and positive.
    TimeConstant,
    /// `friction` is not finite and non-negative.
    Friction,
    /// `substeps` is 0.
    Substeps,
    /// `external_torque_noise` is not finite and non-negative.
    ExternalTorqueNoise,
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ConfigError::SendPeriod => "send_period_ms must be 1-10",
            ConfigError::ReceiveMultiplier => "receive_multiplier must be at least 1",
            ConfigError::TimeConstant => "time_constant_s must be finite and positive",
            ConfigError::Friction => "friction must be finite and not negative",
            ConfigError::Substeps => "substeps must be at least 1",
            ConfigError::ExternalTorqueNoise => {
                "external_torque_noise must be finite and not negative"
            }
        })
    }
}

impl std::error::Error for ConfigError {}

impl LbrConfig {
    /// A fault-free run speaking `wire` for `cycles` cycles: 1 ms period,
    /// receive multiplier 1, τ = 20 ms, no overlay; the bare arm (TCP at
    /// the flange, no payload), friction [`IIWA_STACK_JOINT_DAMPING`], 10
    /// substeps (100 µs at 1 ms), no noise.
    #[must_use]
    pub fn new(wire: Wire, cycles: u64) -> Self {
        Self {
            wire,
            send_period_ms: 1,
            receive_multiplier: 1,
            cycles,
            overlays: Vec::new(),
            time_constant_s: 0.02,
            start: [0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0],
            faults: Faults::default(),
            reply_faults: Faults::default(),
            first_sequence: 0,
            robot: Iiwa14::new(),
            friction: IIWA_STACK_JOINT_DAMPING,
            substeps: 10,
            external_torque_noise: 0.0,
        }
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// The first setting out of its range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let finite_non_negative = |x: f64| x.is_finite() && x >= 0.0;
        if !(1..=10).contains(&self.send_period_ms) {
            Err(ConfigError::SendPeriod)
        } else if self.receive_multiplier == 0 {
            Err(ConfigError::ReceiveMultiplier)
        } else if !(self.time_constant_s.is_finite() && self.time_constant_s > 0.0) {
            Err(ConfigError::TimeConstant)
        } else if !finite_non_negative(self.friction) {
            Err(ConfigError::Friction)
        } else if self.substeps == 0 {
            Err(ConfigError::Substeps)
        } else if !finite_non_negative(self.external_torque_noise) {
            Err(ConfigError::ExternalTorqueNoise)
        } else {
            Ok(())
        }
    }

    /// The send period (s).
    pub(super) fn dt(&self) -> f64 {
        f64::from(self.send_period_ms) * 1e-3
    }
}
