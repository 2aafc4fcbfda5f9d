//! On-wire enumeration codes of Sunrise FRI (fact sheet `fri.md` §2.1) as Rust
//! enums. Every enum keeps a value it does not know as `Unknown(raw)`, so a
//! newer controller's code is carried through instead of failing the parse.

use crate::proto;

/// Declares an enum with an `Unknown(raw)` variant and the conversions to and
/// from the raw integer type `$raw`.
macro_rules! enum_with_unknown {
    (
        $(#[$attr:meta])*
        $name:ident: $raw:ty {
            $( $(#[$vattr:meta])* $variant:ident = $value:expr ),+ $(,)?
        }
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
        pub enum $name {
            $( $(#[$vattr])* $variant, )+
            /// A code this crate does not know, kept as received.
            Unknown($raw),
        }

        impl From<$raw> for $name {
            fn from(raw: $raw) -> Self {
                match raw {
                    $( $value => Self::$variant, )+
                    other => Self::Unknown(other),
                }
            }
        }

        impl From<$name> for $raw {
            fn from(code: $name) -> Self {
                match code {
                    $( $name::$variant => $value, )+
                    $name::Unknown(raw) => raw,
                }
            }
        }
    };
}
pub(crate) use enum_with_unknown;

/// Conversions between a Sunrise code enum and micropb's open enum type.
macro_rules! proto_code {
    ($name:ident, $proto:ty) => {
        impl From<$proto> for $name {
            fn from(code: $proto) -> Self {
                Self::from(code.0)
            }
        }

        impl From<$name> for $proto {
            fn from(code: $name) -> Self {
                <$proto>::from(i32::from(code))
            }
        }
    };
}

enum_with_unknown! {
    /// `FRISessionState`: where the controller's FRI session is.
    SessionState: i32 {
        /// No session; the client sends nothing.
        #[default]
        Idle = 0,
        /// Session open, connection quality insufficient.
        MonitoringWait = 1,
        /// Real-time exchange; quality good enough for command mode.
        MonitoringReady = 2,
        /// An overlay motion is queued; the client must mirror the interpolator.
        CommandingWait = 3,
        /// The controller applies the client's command.
        CommandingActive = 4,
    }
}

impl Quality {
    /// Whether the quality suffices for command mode (GOOD or EXCELLENT).
    pub fn allows_commanding(self) -> bool {
        matches!(self, Self::Good | Self::Excellent)
    }
}

enum_with_unknown! {
    /// `FRIConnectionQuality`, as computed by the controller.
    Quality: i32 {
        /// Poor.
        #[default]
        Poor = 0,
        /// Fair: insufficient for command mode.
        Fair = 1,
        /// Good: sufficient for command mode.
        Good = 2,
        /// Excellent.
        Excellent = 3,
    }
}

enum_with_unknown! {
    /// `SafetyState` of the robot.
    SafetyState: i32 {
        /// Normal operation.
        #[default]
        NormalOperation = 0,
        /// STOP 0 or STOP 1.
        StopLevel0 = 1,
        /// STOP 1 on path.
        StopLevel1 = 2,
        /// STOP 2.
        StopLevel2 = 3,
    }
}

enum_with_unknown! {
    /// `OperationMode` of the controller.
    OperationMode: i32 {
        /// T1.
        #[default]
        Test1 = 0,
        /// T2.
        Test2 = 1,
        /// AUT.
        Automatic = 2,
    }
}

enum_with_unknown! {
    /// `DriveState` of one joint.
    DriveState: i32 {
        /// Drive off.
        #[default]
        Off = 0,
        /// Switching on or off.
        Transitioning = 1,
        /// Drive active.
        Active = 2,
    }
}

enum_with_unknown! {
    /// `ControlMode` of the robot application.
    ControlMode: i32 {
        /// Position control.
        #[default]
        Position = 0,
        /// Cartesian impedance control.
        CartesianImpedance = 1,
        /// Joint impedance control.
        JointImpedance = 2,
        /// No control mode.
        NoControl = 3,
    }
}

enum_with_unknown! {
    /// `ClientCommandMode`: what the overlay expects from the client.
    ClientCommandMode: i32 {
        /// No command.
        #[default]
        NoCommand = 0,
        /// Joint position (`POSITION` in 1.x).
        JointPosition = 1,
        /// Joint position plus a Cartesian wrench.
        Wrench = 2,
        /// Joint position plus joint torque.
        Torque = 3,
        /// Cartesian pose (2.5 and later).
        CartesianPose = 4,
    }
}

enum_with_unknown! {
    /// `OverlayType` of the running motion.
    OverlayType: i32 {
        /// No overlay.
        #[default]
        NoOverlay = 0,
        /// Joint overlay.
        Joint = 1,
        /// Cartesian overlay.
        Cartesian = 2,
    }
}

proto_code!(SessionState, proto::FRISessionState);
proto_code!(Quality, proto::FRIConnectionQuality);
proto_code!(SafetyState, proto::SafetyState);
proto_code!(OperationMode, proto::OperationMode);
proto_code!(DriveState, proto::DriveState);
proto_code!(ControlMode, proto::ControlMode);
proto_code!(ClientCommandMode, proto::ClientCommandMode);
proto_code!(OverlayType, proto::OverlayType);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_and_unknown_codes_round_trip() {
        for raw in -2..8 {
            assert_eq!(i32::from(SessionState::from(raw)), raw);
            assert_eq!(i32::from(ClientCommandMode::from(raw)), raw);
        }
        assert_eq!(SessionState::from(4), SessionState::CommandingActive);
        assert_eq!(Quality::from(9), Quality::Unknown(9));
        assert_eq!(
            ClientCommandMode::from(proto::ClientCommandMode::Torque),
            ClientCommandMode::Torque
        );
    }
}
