//! Emergency messages on COB-ID 0x080 + node (fact sheet sections 2.1 and
//! 2.5): error code `u16` little-endian, the error register (object 0x1001),
//! five manufacturer bytes; always eight bytes.

use super::unknown::code_enum;
use super::{Error, Result, need};

code_enum! {
    /// An emergency error code (CiA 301 table; the ones the fact sheet lists).
    pub enum Code: u16 {
        /// Error reset or no error.
        NoError = 0x0000,
        /// Generic error.
        Generic = 0x1000,
        /// Continuous over-current (device output side).
        OverCurrent = 0x2310,
        /// Over-voltage of the mains.
        OverVoltage = 0x3210,
        /// Under-voltage of the mains.
        UnderVoltage = 0x3220,
        /// Excess ambient temperature.
        Temperature = 0x4210,
        /// Device hardware.
        Hardware = 0x5000,
        /// Device software.
        Software = 0x6100,
        /// CAN overrun (objects lost).
        CanOverrun = 0x8110,
        /// CAN in error-passive mode.
        ErrorPassive = 0x8120,
        /// Life guard error or heartbeat error.
        HeartbeatLost = 0x8130,
        /// Recovered from bus-off.
        RecoveredFromBusOff = 0x8140,
        /// Following error (CiA 402).
        FollowingError = 0x8611,
    }
}

/// Bits of the error register, object 0x1001 (fact sheet section 2.5).
pub mod register {
    /// Generic error.
    pub const GENERIC: u8 = 1 << 0;
    /// Current.
    pub const CURRENT: u8 = 1 << 1;
    /// Voltage.
    pub const VOLTAGE: u8 = 1 << 2;
    /// Temperature.
    pub const TEMPERATURE: u8 = 1 << 3;
    /// Communication error (overrun, error state, heartbeat).
    pub const COMMUNICATION: u8 = 1 << 4;
    /// Device-profile-specific.
    pub const PROFILE: u8 = 1 << 5;
    /// Manufacturer-specific.
    pub const MANUFACTURER: u8 = 1 << 7;
}

/// An emergency message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Repr {
    /// The emergency error code.
    pub code: Code,
    /// The error register (object 0x1001) at the time of the error.
    pub register: u8,
    /// Manufacturer-specific error field.
    pub manufacturer: [u8; 5],
}

impl Repr {
    /// The frame length.
    pub const LEN: usize = 8;

    /// Parses the data of an EMCY frame.
    ///
    /// # Errors
    /// [`Error::BadLength`] unless the frame has eight bytes.
    pub fn parse(data: &[u8]) -> Result<Self> {
        let &[c0, c1, register, m0, m1, m2, m3, m4] = data else {
            return Err(Error::BadLength {
                service: "EMCY",
                got: data.len() as u8,
            });
        };
        Ok(Self {
            code: u16::from_le_bytes([c0, c1]).into(),
            register,
            manufacturer: [m0, m1, m2, m3, m4],
        })
    }

    /// Whether this message clears a previous error ([`Code::NoError`]).
    #[must_use]
    pub fn is_reset(&self) -> bool {
        self.code == Code::NoError
    }

    /// The bytes `emit` writes.
    #[must_use]
    pub const fn buffer_len(&self) -> usize {
        Self::LEN
    }

    /// Writes the frame data into `buf`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] if `buf` is shorter than eight bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize> {
        need(buf, Self::LEN)?;
        buf[..2].copy_from_slice(&u16::from(self.code).to_le_bytes());
        buf[2] = self.register;
        buf[3..8].copy_from_slice(&self.manufacturer);
        Ok(Self::LEN)
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn over_current_layout() {
        // "<HB5s": code 0x2310 little-endian, register with the current bit.
        let bytes = [0x10, 0x23, 0x03, 1, 2, 3, 4, 5];
        let r = Repr::parse(&bytes).expect("parse");
        assert_eq!(r.code, Code::OverCurrent);
        assert_eq!(r.register, register::GENERIC | register::CURRENT);
        assert_eq!(r.manufacturer, [1, 2, 3, 4, 5]);
        let mut buf = [0; 8];
        assert_eq!(r.emit(&mut buf), Ok(8));
        assert_eq!(buf, bytes);
        assert!(!r.is_reset());
    }

    #[test]
    fn codes_and_lengths() {
        assert_eq!(Code::from(0x8130), Code::HeartbeatLost);
        assert_eq!(Code::from(0xFF01), Code::Unknown(0xFF01));
        assert_eq!(u16::from(Code::FollowingError), 0x8611);
        assert!(Repr::parse(&[0; 7]).is_err());
        assert!(Repr::parse(&[0; 8]).expect("reset").is_reset());
    }
}
