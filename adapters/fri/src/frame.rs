//! Datagram framing of Sunrise FRI (fact sheet `fri.md` §2.4).
//!
//! Variant B (1.14-1.16, 2.5): a datagram is one bare protobuf message.
//! Variant C (2.7): `u32le length N | N bytes protobuf | u32le CRC-32`, the
//! CRC being zlib's over the N protobuf bytes. [`Frame`] is the checked
//! zero-copy view of a variant C datagram.
//!
//! Unlike KUKA's decoder, [`Frame::new_checked`] checks that the datagram is
//! exactly N + 8 bytes long: a shorter one is [`Error::Truncated`], a longer
//! one [`Error::BadLength`].

use crate::crc::crc32;
use crate::error::{Error, Result};

/// Size of the largest FRI datagram either side buffers
/// (`FRI_MONITOR_MSG_MAX_SIZE` = `FRI_COMMAND_MSG_MAX_SIZE`).
pub const MAX_DATAGRAM_LEN: usize = 1500;

/// The Sunrise FRI version a peer speaks. The versions of one wire variant
/// share the framing but not every field (see the schema's comments).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Version {
    /// FRI 1.14, 1.15, 1.16: variant B, 3×4 matrix transformations, the
    /// monitor's `commandedJointPosition`, mirrored in monitoring states.
    V1_14,
    /// FRI 2.5: variant B, quaternion poses, header-only monitoring replies.
    V2_5,
    /// FRI 2.7: variant C framing, `externalForce`, no `endOfMessageData`.
    V2_7,
}

impl Version {
    /// Whether datagrams carry the 2.7 length + CRC-32 frame (variant C).
    pub const fn is_framed(self) -> bool {
        matches!(self, Self::V2_7)
    }

    /// Whether this is a 1.x version.
    pub const fn is_1x(self) -> bool {
        matches!(self, Self::V1_14)
    }

    /// Bytes the framing adds around the protobuf message.
    pub const fn overhead(self) -> usize {
        if self.is_framed() { OVERHEAD } else { 0 }
    }

    /// Elements a transformation carries: 12 (3×4 matrix) in 1.x, 7
    /// (`[tx, ty, tz, qw, qx, qy, qz]`) in 2.x.
    pub const fn transformation_len(self) -> usize {
        if self.is_1x() { 12 } else { 7 }
    }
}

mod field {
    pub(super) const PAYLOAD_START: usize = 4;
}

/// Bytes of the 2.7 frame outside the payload: length and CRC.
pub const OVERHEAD: usize = 8;

/// A read/write view of a variant C (2.7) datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frame<T: AsRef<[u8]>> {
    buffer: T,
}

impl<T: AsRef<[u8]>> Frame<T> {
    /// Wraps a buffer without checking it; accessors may panic until
    /// [`check_len`](Self::check_len) succeeds.
    pub const fn new_unchecked(buffer: T) -> Self {
        Self { buffer }
    }

    /// Wraps a received datagram, checking its length (not its CRC: see
    /// [`check_crc`](Self::check_crc)). For input only.
    pub fn new_checked(buffer: T) -> Result<Self> {
        let frame = Self::new_unchecked(buffer);
        frame.check_len()?;
        Ok(frame)
    }

    /// Checks that the buffer holds the length field, exactly that many
    /// payload bytes and the CRC. After success no accessor panics.
    pub fn check_len(&self) -> Result<()> {
        let available = self.buffer.as_ref().len();
        if available < OVERHEAD {
            return Err(Error::Truncated);
        }
        let declared = self.payload_len();
        let body = available - OVERHEAD;
        if declared > body {
            Err(Error::Truncated)
        } else if declared < body {
            Err(Error::BadLength {
                declared,
                available: body,
            })
        } else {
            Ok(())
        }
    }

    /// Checks the CRC-32 over the payload.
    pub fn check_crc(&self) -> Result<()> {
        let computed = crc32(self.payload());
        let received = self.crc();
        if computed == received {
            Ok(())
        } else {
            Err(Error::BadCrc { received, computed })
        }
    }

    /// Returns the buffer.
    pub fn into_inner(self) -> T {
        self.buffer
    }

    /// The declared protobuf length N (0 if the buffer is shorter than 4
    /// bytes).
    pub fn payload_len(&self) -> usize {
        self.buffer
            .as_ref()
            .first_chunk::<4>()
            .map_or(0, |raw| u32::from_le_bytes(*raw) as usize)
    }

    /// The protobuf bytes (empty if [`check_len`](Self::check_len) would
    /// fail).
    pub fn payload(&self) -> &[u8] {
        let n = self.payload_len();
        self.buffer
            .as_ref()
            .get(field::PAYLOAD_START..)
            .and_then(|b| b.get(..n))
            .unwrap_or(&[])
    }

    /// The CRC-32 carried after the payload (0 if
    /// [`check_len`](Self::check_len) would fail).
    pub fn crc(&self) -> u32 {
        let at = field::PAYLOAD_START.saturating_add(self.payload_len());
        let raw = self
            .buffer
            .as_ref()
            .get(at..)
            .and_then(|b| b.first_chunk::<4>());
        raw.map_or(0, |raw| u32::from_le_bytes(*raw))
    }
}

impl<'a> Frame<&'a [u8]> {
    /// The protobuf bytes, borrowed for as long as the datagram (empty if
    /// [`check_len`](Self::check_len) would fail).
    pub fn into_payload(self) -> &'a [u8] {
        let n = self.payload_len();
        self.buffer
            .get(field::PAYLOAD_START..)
            .and_then(|b| b.get(..n))
            .unwrap_or(&[])
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Frame<T> {
    /// Sets the declared protobuf length (nothing if the buffer is shorter
    /// than 4 bytes).
    pub fn set_payload_len(&mut self, n: usize) {
        if let Some(raw) = self.buffer.as_mut().first_chunk_mut::<4>() {
            *raw = u32::try_from(n).unwrap_or(u32::MAX).to_le_bytes();
        }
    }

    /// The payload bytes, for writing (empty if the buffer is shorter than
    /// the declared length plus 8).
    pub fn payload_mut(&mut self) -> &mut [u8] {
        let n = self.payload_len();
        match self.buffer.as_mut().get_mut(field::PAYLOAD_START..) {
            Some(b) => b.get_mut(..n).unwrap_or_default(),
            None => &mut [],
        }
    }

    /// Computes the CRC-32 over the payload and stores it after the payload
    /// (nothing if the buffer is shorter than the declared length plus 8).
    pub fn fill_crc(&mut self) {
        let n = self.payload_len();
        let Some(body) = self.buffer.as_mut().get_mut(field::PAYLOAD_START..) else {
            return;
        };
        let Some((payload, rest)) = body.split_at_mut_checked(n) else {
            return;
        };
        if let Some(crc) = rest.first_chunk_mut::<4>() {
            *crc = crc32(payload).to_le_bytes();
        }
    }
}

/// The protobuf bytes of a received datagram of `version`: the datagram
/// itself for variant B, the checked payload for variant C (length and CRC
/// verified; under `cfg(fuzzing)` a bad CRC is accepted so the fuzzer
/// reaches the decoder).
pub fn unframe(version: Version, datagram: &[u8]) -> Result<&[u8]> {
    if !version.is_framed() {
        return Ok(datagram);
    }
    let frame = Frame::new_checked(datagram)?;
    if !cfg!(fuzzing) {
        frame.check_crc()?;
    }
    let n = frame.payload_len();
    datagram
        .get(field::PAYLOAD_START..field::PAYLOAD_START + n)
        .ok_or(Error::Truncated)
}

/// Wraps the `payload_len` protobuf bytes already written at
/// `buffer[payload_offset(version)..]` in the framing of `version` and
/// returns the datagram length.
pub fn frame(version: Version, buffer: &mut [u8], payload_len: usize) -> Result<usize> {
    if !version.is_framed() {
        return Ok(payload_len);
    }
    let needed = payload_len.saturating_add(OVERHEAD);
    let available = buffer.len();
    let datagram = buffer
        .get_mut(..needed)
        .ok_or(Error::BufferTooSmall { needed, available })?;
    let mut frame = Frame::new_unchecked(datagram);
    frame.set_payload_len(payload_len);
    frame.fill_crc();
    Ok(needed)
}

/// Where the protobuf bytes start inside a datagram of `version`.
pub const fn payload_offset(version: Version) -> usize {
    if version.is_framed() {
        field::PAYLOAD_START
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // b"\x0a\x00" framed by hand: length 2, payload, zlib.crc32(b"\x0a\x00").
    const FRAMED: [u8; 10] = [2, 0, 0, 0, 0x0a, 0x00, 117, 250, 54, 187];

    #[test]
    fn deconstruct() {
        let f = Frame::new_checked(&FRAMED[..]).expect("valid");
        assert_eq!(f.payload_len(), 2);
        assert_eq!(f.payload(), &[0x0a, 0x00]);
        assert_eq!(f.crc(), crc32(&[0x0a, 0x00]));
        assert_eq!(f.check_crc(), Ok(()));
    }

    #[test]
    fn construct() {
        let mut buf = [0u8; 10];
        buf[4..6].copy_from_slice(&[0x0a, 0x00]);
        assert_eq!(frame(Version::V2_7, &mut buf, 2), Ok(10));
        assert!(frame(Version::V2_7, &mut buf[..9], 2).is_err());
        assert_eq!(buf, FRAMED);
    }

    #[test]
    fn impossible_lengths() {
        assert_eq!(
            Frame::new_checked(&FRAMED[..7]).map(|_| ()),
            Err(Error::Truncated)
        );
        assert_eq!(
            Frame::new_checked(&FRAMED[..9]).map(|_| ()),
            Err(Error::Truncated)
        );
        let mut long = [0u8; 11];
        long[..10].copy_from_slice(&FRAMED);
        assert_eq!(
            Frame::new_checked(&long[..]).map(|_| ()),
            Err(Error::BadLength {
                declared: 2,
                available: 3
            })
        );
        let mut huge = FRAMED;
        huge[3] = 0xff;
        assert_eq!(
            Frame::new_checked(&huge[..]).map(|_| ()),
            Err(Error::Truncated)
        );
    }

    #[test]
    fn bad_crc() {
        let mut bad = FRAMED;
        bad[5] = 1;
        assert!(matches!(
            unframe(Version::V2_7, &bad),
            Err(Error::BadCrc { .. })
        ));
        assert_eq!(unframe(Version::V2_5, &bad), Ok(&bad[..]));
    }
}
