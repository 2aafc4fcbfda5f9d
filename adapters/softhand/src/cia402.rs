//! The CiA 402 drive profile as the hand uses it (fact sheet section 2.6):
//! the drive state from the statusword, the controlword commands, the modes
//! of operation, and the object indices both master and simulated hand use.

use crate::wire::sdo::Object;

/// Object-dictionary entries of the hand (fact sheet sections 2.5–2.7).
pub mod od {
    use super::Object;

    /// Device type, `u32`: 0x0002_0192 for a CiA 402 servo drive.
    pub const DEVICE_TYPE: Object = Object::new(0x1000, 0);
    /// Error register, `u8`.
    pub const ERROR_REGISTER: Object = Object::new(0x1001, 0);
    /// Consumer heartbeat time 1, `u32`: `node << 16 | ms`.
    pub const HEARTBEAT_CONSUMER: Object = Object::new(0x1016, 1);
    /// Producer heartbeat time, `u16` ms.
    pub const HEARTBEAT_PRODUCER: Object = Object::new(0x1017, 0);
    /// Identity: vendor-ID, `u32`.
    pub const VENDOR_ID: Object = Object::new(0x1018, 1);
    /// Identity: product code, `u32`.
    pub const PRODUCT_CODE: Object = Object::new(0x1018, 2);
    /// Identity: revision number, `u32`.
    pub const REVISION: Object = Object::new(0x1018, 3);
    /// Identity: serial number, `u32`.
    pub const SERIAL: Object = Object::new(0x1018, 4);
    /// RPDO1 communication parameter index.
    pub const RPDO1_COMM: u16 = 0x1400;
    /// RPDO1 mapping index.
    pub const RPDO1_MAP: u16 = 0x1600;
    /// TPDO1 communication parameter index.
    pub const TPDO1_COMM: u16 = 0x1800;
    /// TPDO1 mapping index.
    pub const TPDO1_MAP: u16 = 0x1A00;
    /// Abort connection option code, `i16` (2 = disable voltage).
    pub const ABORT_CONNECTION: Object = Object::new(0x6007, 0);
    /// Controlword, `u16`.
    pub const CONTROLWORD: Object = Object::new(0x6040, 0);
    /// Statusword, `u16`.
    pub const STATUSWORD: Object = Object::new(0x6041, 0);
    /// Modes of operation, `i8`.
    pub const MODE: Object = Object::new(0x6060, 0);
    /// Modes of operation display, `i8`.
    pub const MODE_DISPLAY: Object = Object::new(0x6061, 0);
    /// Position actual value, `i32` ticks.
    pub const POSITION_ACTUAL: Object = Object::new(0x6064, 0);
    /// Max current, `u16` ‰ of the rated current.
    pub const MAX_CURRENT: Object = Object::new(0x6073, 0);
    /// Motor rated current, `u32` mA.
    pub const RATED_CURRENT: Object = Object::new(0x6075, 0);
    /// Current actual value, `i16` ‰ of the rated current.
    pub const CURRENT_ACTUAL: Object = Object::new(0x6078, 0);
    /// Target position, `i32` ticks.
    pub const TARGET_POSITION: Object = Object::new(0x607A, 0);
    /// Software position limit: minimum, `i32` ticks.
    pub const POSITION_LIMIT_MIN: Object = Object::new(0x607D, 1);
    /// Software position limit: maximum, `i32` ticks.
    pub const POSITION_LIMIT_MAX: Object = Object::new(0x607D, 2);
    /// Supported drive modes, `u32` bit field.
    pub const SUPPORTED_MODES: Object = Object::new(0x6502, 0);
    /// Device type value of a CiA 402 servo drive.
    pub const DEVICE_TYPE_SERVO: u32 = 0x0002_0192;
    /// Bit of cyclic synchronous position in 0x6502.
    pub const SUPPORTS_CSP: u32 = 1 << 7;
}

/// The drive state a statusword reports (masks of fact sheet section 2.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Not ready to switch on.
    NotReadyToSwitchOn,
    /// Switch on disabled.
    SwitchOnDisabled,
    /// Ready to switch on.
    ReadyToSwitchOn,
    /// Switched on.
    SwitchedOn,
    /// Operation enabled: the drive follows set-points.
    OperationEnabled,
    /// Quick stop active.
    QuickStopActive,
    /// Fault reaction active.
    FaultReactionActive,
    /// Fault.
    Fault,
    /// A bit pattern that matches no state.
    Invalid(u16),
}

impl State {
    /// Decodes the drive state from a statusword.
    #[must_use]
    pub const fn from_statusword(sw: u16) -> Self {
        match (sw & 0x4F, sw & 0x6F) {
            (0x00, _) => Self::NotReadyToSwitchOn,
            (0x40, _) => Self::SwitchOnDisabled,
            (0x0F, _) => Self::FaultReactionActive,
            (0x08, _) => Self::Fault,
            (_, 0x21) => Self::ReadyToSwitchOn,
            (_, 0x23) => Self::SwitchedOn,
            (_, 0x27) => Self::OperationEnabled,
            (_, 0x07) => Self::QuickStopActive,
            _ => Self::Invalid(sw),
        }
    }

    /// The state bits (under the masks) of a statusword reporting this state;
    /// voltage-enabled and remote are added by the drive.
    #[must_use]
    pub const fn statusword_bits(self) -> u16 {
        match self {
            Self::NotReadyToSwitchOn => 0x00,
            Self::SwitchOnDisabled => 0x40,
            Self::ReadyToSwitchOn => 0x21,
            Self::SwitchedOn => 0x23,
            Self::OperationEnabled => 0x27,
            Self::QuickStopActive => 0x07,
            Self::FaultReactionActive => 0x0F,
            Self::Fault => 0x08,
            Self::Invalid(sw) => sw,
        }
    }
}

/// Statusword bits besides the state (fact sheet section 2.6).
pub mod status {
    /// Voltage enabled.
    pub const VOLTAGE_ENABLED: u16 = 1 << 4;
    /// Warning.
    pub const WARNING: u16 = 1 << 7;
    /// Remote: the controlword is processed.
    pub const REMOTE: u16 = 1 << 9;
    /// Target reached.
    pub const TARGET_REACHED: u16 = 1 << 10;
    /// Internal limit active (here: current limit).
    pub const INTERNAL_LIMIT: u16 = 1 << 11;
}

/// Controlword commands (fact sheet section 2.6).
pub mod control {
    /// Shutdown: transitions 2, 6, 8.
    pub const SHUTDOWN: u16 = 0x06;
    /// Switch on: transition 3; also 5 (disable operation).
    pub const SWITCH_ON: u16 = 0x07;
    /// Enable operation: transitions 4, 16.
    pub const ENABLE_OPERATION: u16 = 0x0F;
    /// Disable voltage: transitions 7, 9, 10, 12.
    pub const DISABLE_VOLTAGE: u16 = 0x00;
    /// Quick stop: transition 11.
    pub const QUICK_STOP: u16 = 0x02;
    /// Fault reset (rising edge of bit 7): transition 15.
    pub const FAULT_RESET: u16 = 0x80;
}

/// The controlword that moves a drive in `state` one transition towards
/// Operation enabled (CiA 402 transitions 2, 3, 4 and 15), or `None` when it
/// is there or must get there by itself (transitions 0, 1, 14).
#[must_use]
pub const fn towards_enabled(state: State) -> Option<u16> {
    match state {
        State::SwitchOnDisabled => Some(control::SHUTDOWN),
        State::ReadyToSwitchOn => Some(control::SWITCH_ON),
        State::SwitchedOn => Some(control::ENABLE_OPERATION),
        State::QuickStopActive => Some(control::DISABLE_VOLTAGE),
        State::Fault => Some(control::FAULT_RESET),
        State::OperationEnabled
        | State::NotReadyToSwitchOn
        | State::FaultReactionActive
        | State::Invalid(_) => None,
    }
}

/// Modes of operation (0x6060 / 0x6061).
pub mod mode {
    /// Profile position.
    pub const PROFILE_POSITION: i8 = 1;
    /// Cyclic synchronous position: the mode the master uses.
    pub const CYCLIC_SYNC_POSITION: i8 = 8;
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn statusword_masks() {
        // Fact sheet 2.6, and 0x0237 as python-canopen saw OPERATION ENABLED.
        for (sw, state) in [
            (0x0000, State::NotReadyToSwitchOn),
            (0x0040, State::SwitchOnDisabled),
            (0x0250, State::SwitchOnDisabled),
            (0x0221, State::ReadyToSwitchOn),
            (0x0231, State::ReadyToSwitchOn),
            (0x0233, State::SwitchedOn),
            (0x0237, State::OperationEnabled),
            (0x0617, State::QuickStopActive),
            (0x000F, State::FaultReactionActive),
            (0x0218, State::Fault),
            (0x0001, State::Invalid(0x0001)),
        ] {
            assert_eq!(State::from_statusword(sw), state, "{sw:#06x}");
        }
    }

    #[test]
    fn state_bits_decode_to_themselves() {
        for s in [
            State::NotReadyToSwitchOn,
            State::SwitchOnDisabled,
            State::ReadyToSwitchOn,
            State::SwitchedOn,
            State::OperationEnabled,
            State::QuickStopActive,
            State::FaultReactionActive,
            State::Fault,
        ] {
            let sw = s.statusword_bits() | status::REMOTE;
            assert_eq!(State::from_statusword(sw), s);
        }
    }

    #[test]
    fn enable_sequence() {
        assert_eq!(towards_enabled(State::SwitchOnDisabled), Some(0x06));
        assert_eq!(towards_enabled(State::ReadyToSwitchOn), Some(0x07));
        assert_eq!(towards_enabled(State::SwitchedOn), Some(0x0F));
        assert_eq!(towards_enabled(State::Fault), Some(0x80));
        assert_eq!(towards_enabled(State::OperationEnabled), None);
    }
}
