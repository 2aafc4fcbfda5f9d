//! The hand's process data objects (fact sheet sections 2.4 and 2.7).
//!
//! The master maps, by SDO during configuration:
//! - RPDO1 (master to hand, COB-ID 0x200 + node, 6 bytes): controlword
//!   0x6040 (`u16`), target position 0x607A (`i32`, closure ticks);
//! - TPDO1 (hand to master, COB-ID 0x180 + node, 8 bytes, sent on every
//!   SYNC): statusword 0x6041 (`u16`), position actual value 0x6064 (`i32`),
//!   current actual value 0x6078 (`i16`, ‰ of the rated current 0x6075).
//!
//! All fields are little-endian, packed in mapping order. [`Mapping`] encodes
//! the 32-bit mapping entries (`index << 16 | subindex << 8 | bits`).

use super::sdo::Object;
use super::{Error, Result, need};

/// One entry of a PDO mapping object (0x1600+n / 0x1A00+n).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mapping {
    /// The mapped object.
    pub object: Object,
    /// Its width in bits.
    pub bits: u8,
}

impl Mapping {
    /// The entry for `object` of `bits` bits.
    #[must_use]
    pub const fn new(index: u16, subindex: u8, bits: u8) -> Self {
        Self {
            object: Object::new(index, subindex),
            bits,
        }
    }

    /// The 32-bit value written to the mapping object.
    #[must_use]
    pub const fn to_u32(self) -> u32 {
        (self.object.index as u32) << 16 | (self.object.subindex as u32) << 8 | self.bits as u32
    }

    /// Decodes a 32-bit mapping value.
    #[must_use]
    pub const fn from_u32(raw: u32) -> Self {
        Self::new((raw >> 16) as u16, (raw >> 8) as u8, raw as u8)
    }
}

/// RPDO1's mapping: controlword, target position.
pub const SETPOINT_MAPPING: [Mapping; 2] =
    [Mapping::new(0x6040, 0, 16), Mapping::new(0x607A, 0, 32)];
/// TPDO1's mapping: statusword, position actual value, current actual value.
pub const FEEDBACK_MAPPING: [Mapping; 3] = [
    Mapping::new(0x6041, 0, 16),
    Mapping::new(0x6064, 0, 32),
    Mapping::new(0x6078, 0, 16),
];

/// RPDO1 as the master sends it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Setpoint {
    /// Controlword (0x6040).
    pub controlword: u16,
    /// Target position (0x607A), closure ticks.
    pub target: i32,
}

impl Setpoint {
    /// The frame length.
    pub const LEN: usize = 6;

    /// Parses RPDO1 data.
    ///
    /// # Errors
    /// [`Error::BadLength`] unless the frame has six bytes.
    pub fn parse(data: &[u8]) -> Result<Self> {
        let &[c0, c1, t0, t1, t2, t3] = data else {
            return Err(Error::BadLength {
                service: "RPDO1",
                got: data.len() as u8,
            });
        };
        Ok(Self {
            controlword: u16::from_le_bytes([c0, c1]),
            target: i32::from_le_bytes([t0, t1, t2, t3]),
        })
    }

    /// The bytes `emit` writes.
    #[must_use]
    pub const fn buffer_len(&self) -> usize {
        Self::LEN
    }

    /// Writes RPDO1 data into `buf`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] if `buf` is shorter than six bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize> {
        need(buf, Self::LEN)?;
        buf[..2].copy_from_slice(&self.controlword.to_le_bytes());
        buf[2..6].copy_from_slice(&self.target.to_le_bytes());
        Ok(Self::LEN)
    }
}

/// TPDO1 as the hand sends it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Feedback {
    /// Statusword (0x6041).
    pub statusword: u16,
    /// Position actual value (0x6064), closure ticks.
    pub position: i32,
    /// Current actual value (0x6078), ‰ of the rated current.
    pub current_permille: i16,
}

impl Feedback {
    /// The frame length.
    pub const LEN: usize = 8;

    /// Parses TPDO1 data.
    ///
    /// # Errors
    /// [`Error::BadLength`] unless the frame has eight bytes.
    pub fn parse(data: &[u8]) -> Result<Self> {
        let &[s0, s1, p0, p1, p2, p3, c0, c1] = data else {
            return Err(Error::BadLength {
                service: "TPDO1",
                got: data.len() as u8,
            });
        };
        Ok(Self {
            statusword: u16::from_le_bytes([s0, s1]),
            position: i32::from_le_bytes([p0, p1, p2, p3]),
            current_permille: i16::from_le_bytes([c0, c1]),
        })
    }

    /// The bytes `emit` writes.
    #[must_use]
    pub const fn buffer_len(&self) -> usize {
        Self::LEN
    }

    /// Writes TPDO1 data into `buf`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] if `buf` is shorter than eight bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize> {
        need(buf, Self::LEN)?;
        buf[..2].copy_from_slice(&self.statusword.to_le_bytes());
        buf[2..6].copy_from_slice(&self.position.to_le_bytes());
        buf[6..8].copy_from_slice(&self.current_permille.to_le_bytes());
        Ok(Self::LEN)
    }
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn mapping_entries() {
        // Fact sheet 2.4: `index<<16 | sub<<8 | bits`.
        assert_eq!(SETPOINT_MAPPING[0].to_u32(), 0x6040_0010);
        assert_eq!(SETPOINT_MAPPING[1].to_u32(), 0x607A_0020);
        assert_eq!(FEEDBACK_MAPPING[2].to_u32(), 0x6078_0010);
        assert_eq!(Mapping::from_u32(0x6064_0020), FEEDBACK_MAPPING[1]);
    }

    #[test]
    fn setpoint_layout() {
        let s = Setpoint {
            controlword: 0x000F,
            target: 19000,
        };
        let mut buf = [0; 6];
        assert_eq!(s.emit(&mut buf), Ok(6));
        assert_eq!(buf, [0x0F, 0x00, 0x38, 0x4A, 0x00, 0x00]);
        assert_eq!(Setpoint::parse(&buf), Ok(s));
        assert!(Setpoint::parse(&buf[..5]).is_err());
    }

    #[test]
    fn feedback_layout() {
        // Statusword 0x0237 (operation enabled, as python-canopen saw it).
        let bytes = [0x37, 0x02, 0x10, 0x27, 0x00, 0x00, 0xF4, 0x01];
        let f = Feedback::parse(&bytes).expect("parse");
        assert_eq!(
            f,
            Feedback {
                statusword: 0x0237,
                position: 10000,
                current_permille: 500
            }
        );
        let mut buf = [0; 8];
        assert_eq!(f.emit(&mut buf), Ok(8));
        assert_eq!(buf, bytes);
        assert!(Feedback::parse(&bytes[..6]).is_err());
    }
}
