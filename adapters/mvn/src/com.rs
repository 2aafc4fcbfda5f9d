//! Type 24: the centre of mass (fact sheet §4.11).
//!
//! Current MVN sends 36 bytes (position, velocity, acceleration); the
//! specification and older senders send 12 (position only, disagreement D2).
//! The parser tells them apart by the payload size and accepts both.

use crate::bytes::{check_finite, f32s_at, put_f32s};
use crate::error::Error;

/// Velocity and acceleration of the centre of mass (36-byte form only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComMotion {
    /// Velocity (m/s), global Z-up.
    pub velocity: [f32; 3],
    /// Acceleration (m/s²), global Z-up.
    pub acceleration: [f32; 3],
}

/// A type-24 payload.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CenterOfMass {
    /// Position (m), global Z-up.
    pub position: [f32; 3],
    /// Velocity and acceleration, `None` for the 12-byte legacy form.
    pub motion: Option<ComMotion>,
}

impl CenterOfMass {
    /// Payload length of the legacy form.
    pub const LEGACY_LEN: usize = 12;
    /// Payload length of the current form.
    pub const LEN: usize = 36;

    /// Parses a 12- or 36-byte payload.
    pub fn parse(payload: &[u8]) -> Result<Self, Error> {
        let motion = match payload.len() {
            Self::LEGACY_LEN => false,
            Self::LEN => true,
            len => return Err(Error::BadPayloadLength { len }),
        };
        check_finite(payload, 0, payload.len() / 4)
            .map_err(|offset| Error::NonFinite { offset })?;
        Ok(Self {
            position: f32s_at(payload, 0),
            motion: motion.then(|| ComMotion {
                velocity: f32s_at(payload, 12),
                acceleration: f32s_at(payload, 24),
            }),
        })
    }

    /// Payload length this value emits.
    pub fn buffer_len(&self) -> usize {
        if self.motion.is_some() {
            Self::LEN
        } else {
            Self::LEGACY_LEN
        }
    }

    pub(crate) fn write(&self, b: &mut [u8]) {
        put_f32s(b, 0, &self.position);
        if let Some(m) = &self.motion {
            put_f32s(b, 12, &m.velocity);
            put_f32s(b, 24, &m.acceleration);
        }
    }
}
