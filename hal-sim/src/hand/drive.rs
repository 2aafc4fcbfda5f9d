//! The CiA 402 drive state machine of the simulated hand (fact sheet section
//! 2.6): controlword commands decoded by their bits, the transitions they
//! trigger, and the automatic ones (0, 1, 14).

use ergo_softhand::cia402::State;

/// A command decoded from the controlword bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cmd {
    /// `xxxx xx0x`.
    DisableVoltage,
    /// `xxxx x01x`.
    QuickStop,
    /// `xxxx x110`.
    Shutdown,
    /// `xxxx 0111`: switch on, or disable operation.
    SwitchOn,
    /// `xxxx 1111`.
    EnableOperation,
}

fn decode(cw: u16) -> Cmd {
    match (cw & 0x2 != 0, cw & 0x4 != 0, cw & 0x1 != 0, cw & 0x8 != 0) {
        (false, _, _, _) => Cmd::DisableVoltage,
        (true, false, _, _) => Cmd::QuickStop,
        (true, true, false, _) => Cmd::Shutdown,
        (true, true, true, false) => Cmd::SwitchOn,
        (true, true, true, true) => Cmd::EnableOperation,
    }
}

/// The drive state and the last controlword (for the fault-reset edge).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Drive {
    state: State,
    last_cw: u16,
}

impl Default for Drive {
    fn default() -> Self {
        Self::new()
    }
}

impl Drive {
    /// A drive just powered: Not ready to switch on.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            state: State::NotReadyToSwitchOn,
            last_cw: 0,
        }
    }

    /// The state.
    #[must_use]
    pub const fn state(&self) -> State {
        self.state
    }

    /// Whether the motor is powered and follows the target.
    #[must_use]
    pub const fn powered(&self) -> bool {
        matches!(self.state, State::OperationEnabled | State::QuickStopActive)
    }

    /// Applies a controlword; returns whether the state changed.
    pub fn control(&mut self, cw: u16) -> bool {
        let rising_reset = cw & 0x80 != 0 && self.last_cw & 0x80 == 0;
        self.last_cw = cw;
        let before = self.state;
        self.state = match (self.state, decode(cw)) {
            (State::Fault, _) if rising_reset => State::SwitchOnDisabled,
            (State::Fault | State::FaultReactionActive | State::NotReadyToSwitchOn, _) => {
                self.state
            }
            _ if cw & 0x80 != 0 => self.state,
            (State::SwitchOnDisabled, Cmd::Shutdown) => State::ReadyToSwitchOn,
            (State::ReadyToSwitchOn, Cmd::SwitchOn | Cmd::EnableOperation) => State::SwitchedOn,
            (State::SwitchedOn, Cmd::EnableOperation) => State::OperationEnabled,
            (State::SwitchedOn | State::OperationEnabled, Cmd::Shutdown) => State::ReadyToSwitchOn,
            (State::OperationEnabled, Cmd::SwitchOn) => State::SwitchedOn,
            (State::OperationEnabled, Cmd::QuickStop) => State::QuickStopActive,
            (State::QuickStopActive, Cmd::EnableOperation) => State::OperationEnabled,
            (State::QuickStopActive, Cmd::QuickStop) => State::QuickStopActive,
            (_, Cmd::DisableVoltage | Cmd::QuickStop) => State::SwitchOnDisabled,
            (s, _) => s,
        };
        self.state != before
    }

    /// The automatic transitions: 0/1 after power-on, 14 after a fault
    /// reaction.
    pub fn settle(&mut self) {
        self.state = match self.state {
            State::NotReadyToSwitchOn => State::SwitchOnDisabled,
            State::FaultReactionActive => State::Fault,
            s => s,
        };
    }

    /// A fault (transition 13): the motor is switched off.
    pub fn fault(&mut self) {
        if self.state != State::Fault {
            self.state = State::FaultReactionActive;
        }
    }

    /// Disable voltage from any non-fault state (0x6007 = 2).
    pub fn disable_voltage(&mut self) {
        if !matches!(self.state, State::Fault | State::FaultReactionActive) {
            self.state = State::SwitchOnDisabled;
        }
    }

    /// Quick stop (0x6007 = 3), from Operation enabled.
    pub fn quick_stop(&mut self) {
        if self.state == State::OperationEnabled {
            self.state = State::QuickStopActive;
        }
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn enable_fault_and_reset() {
        let mut d = Drive::new();
        d.settle();
        assert_eq!(d.state(), State::SwitchOnDisabled);
        assert!(d.control(0x06));
        assert_eq!(d.state(), State::ReadyToSwitchOn);
        assert!(d.control(0x07));
        assert!(d.control(0x0F));
        assert_eq!(d.state(), State::OperationEnabled);
        assert!(d.powered());
        assert!(d.control(0x02));
        assert_eq!(d.state(), State::QuickStopActive);
        assert!(d.control(0x0F));
        d.fault();
        assert_eq!(d.state(), State::FaultReactionActive);
        assert!(!d.control(0x0F));
        d.settle();
        assert_eq!(d.state(), State::Fault);
        assert!(!d.powered());
        // Only the rising edge of bit 7 resets.
        assert!(d.control(0x80));
        assert_eq!(d.state(), State::SwitchOnDisabled);
        assert!(!d.control(0x80));
        assert!(d.control(0x06));
        assert!(d.control(0x00));
        assert_eq!(d.state(), State::SwitchOnDisabled);
    }
}
