//! Type 25: the time code `HH:MM:SS.mmm` (fact sheet §4.12).
//!
//! Real MVN sends an `i32` length (12) and then the 12 characters, 16 bytes
//! in all; the specification's §2.7.6 describes the bare 12-character string
//! (disagreement D3). The parser accepts both; the emitter writes the
//! 16-byte form.

use crate::bytes::{i32_at, put};
use crate::error::Error;

/// A time of day (UTC per the fact sheet, without a date).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TimeCode {
    /// Hours, 0–23.
    pub hours: u8,
    /// Minutes, 0–59.
    pub minutes: u8,
    /// Seconds, 0–59.
    pub seconds: u8,
    /// Milliseconds, 0–999.
    pub millis: u16,
}

const TEXT_LEN: usize = 12;

impl TimeCode {
    /// Payload length of the emitted (length-prefixed) form.
    pub const LEN: usize = 4 + TEXT_LEN;

    /// A time code from its parts; `None` if one is out of range.
    pub fn new(hours: u8, minutes: u8, seconds: u8, millis: u16) -> Option<Self> {
        (hours < 24 && minutes < 60 && seconds < 60 && millis < 1000).then_some(Self {
            hours,
            minutes,
            seconds,
            millis,
        })
    }

    /// The time of day `ms` milliseconds after midnight (taken modulo a day).
    pub fn from_millis(ms: u64) -> Self {
        let ms = ms % 86_400_000;
        // Each part is below its modulus, so the narrowing casts are exact.
        Self {
            hours: (ms / 3_600_000) as u8,
            minutes: (ms / 60_000 % 60) as u8,
            seconds: (ms / 1000 % 60) as u8,
            millis: (ms % 1000) as u16,
        }
    }

    /// Milliseconds after midnight.
    pub fn to_millis(self) -> u32 {
        u32::from(self.hours) * 3_600_000
            + u32::from(self.minutes) * 60_000
            + u32::from(self.seconds) * 1000
            + u32::from(self.millis)
    }

    /// Parses a 16-byte (length-prefixed) or 12-byte (bare) payload.
    pub fn parse(payload: &[u8]) -> Result<Self, Error> {
        let text = match payload.len() {
            Self::LEN if i32_at(payload, 0) == TEXT_LEN as i32 => payload.get(4..),
            Self::LEN => return Err(Error::BadString { offset: 0 }),
            TEXT_LEN => Some(payload),
            len => return Err(Error::BadPayloadLength { len }),
        };
        Self::from_text(text.unwrap_or(&[])).ok_or(Error::BadTimeCode)
    }

    fn from_text(t: &[u8]) -> Option<Self> {
        let digits = |from: usize, n: usize| -> Option<u16> {
            t.get(from..from + n)?.iter().try_fold(0u16, |acc, &c| {
                c.is_ascii_digit().then(|| acc * 10 + u16::from(c - b'0'))
            })
        };
        let separators = [(2, b':'), (5, b':'), (8, b'.')];
        if t.len() != TEXT_LEN || separators.iter().any(|&(i, c)| t.get(i) != Some(&c)) {
            return None;
        }
        let two = |from| digits(from, 2).and_then(|v| u8::try_from(v).ok());
        Self::new(two(0)?, two(3)?, two(6)?, digits(9, 3)?)
    }

    /// The 12 characters `HH:MM:SS.mmm`.
    pub fn text(&self) -> [u8; TEXT_LEN] {
        let d = |v: u16, place: u16| b'0' + (v / place % 10) as u8;
        let (h, m, s, ms) = (
            u16::from(self.hours),
            u16::from(self.minutes),
            u16::from(self.seconds),
            self.millis,
        );
        [
            d(h, 10),
            d(h, 1),
            b':',
            d(m, 10),
            d(m, 1),
            b':',
            d(s, 10),
            d(s, 1),
            b'.',
            d(ms, 100),
            d(ms, 10),
            d(ms, 1),
        ]
    }

    pub(crate) fn write(&self, b: &mut [u8]) {
        put(b, 0, &(TEXT_LEN as i32).to_be_bytes());
        put(b, 4, &self.text());
    }
}
