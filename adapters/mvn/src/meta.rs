//! Type 12: character meta data (fact sheet §4.5): an `i32` byte length and
//! UTF-8 `tag:value` lines (`name:`, `xmid:`, `color:` and any others, in
//! any order; a value may contain `:`).

use crate::bytes::{i32_at, put};
use crate::error::Error;

/// A type-12 payload: the meta-data text, borrowed from the datagram.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MetaData<'a> {
    text: &'a str,
}

impl<'a> MetaData<'a> {
    /// Meta data for emitting; `None` if the text exceeds what a datagram holds.
    pub fn new(text: &'a str) -> Option<Self> {
        (text.len() <= usize::from(u16::MAX) - 4).then_some(Self { text })
    }

    /// Parses a payload: the length prefix must be non-negative and cover
    /// exactly the rest of the payload, and the text must be UTF-8.
    pub fn parse(payload: &'a [u8]) -> Result<Self, Error> {
        let bad = Error::BadString { offset: 0 };
        let n = usize::try_from(i32_at(payload, 0)).map_err(|_| bad)?;
        if payload.len() < 4 || payload.len() - 4 != n {
            return Err(bad);
        }
        let text = core::str::from_utf8(payload.get(4..).unwrap_or(&[])).map_err(|_| bad)?;
        Ok(Self { text })
    }

    /// The whole text.
    pub fn text(&self) -> &'a str {
        self.text
    }

    /// The `(tag, value)` pairs, split at the first `:` of each line; lines
    /// without a `:` are skipped.
    pub fn tags(&self) -> impl Iterator<Item = (&'a str, &'a str)> + use<'a> {
        // Splitting by byte position keeps this path free of panics (`str`'s
        // pattern searchers keep a bounds check); `\n` and `:` are ASCII, so
        // every cut is on a character boundary.
        let text = self.text;
        let mut rest = text;
        core::iter::from_fn(move || {
            while !rest.is_empty() {
                let end = rest.bytes().position(|b| b == b'\n').unwrap_or(rest.len());
                let line = rest.get(..end).unwrap_or("");
                rest = rest.get(end + 1..).unwrap_or("");
                let line = line.strip_suffix('\r').unwrap_or(line);
                if let Some(colon) = line.bytes().position(|b| b == b':') {
                    return Some((line.get(..colon)?, line.get(colon + 1..)?));
                }
            }
            None
        })
    }

    /// The value of the first line tagged `tag`.
    pub fn get(&self, tag: &str) -> Option<&'a str> {
        self.tags().find(|(t, _)| *t == tag).map(|(_, v)| v)
    }

    /// The character's display name (`name:`).
    pub fn name(&self) -> Option<&'a str> {
        self.get("name")
    }

    /// The BodyPack / Awinda-station ID (`xmid:`, hexadecimal).
    pub fn xmid(&self) -> Option<u32> {
        u32::from_str_radix(self.get("xmid")?.trim(), 16).ok()
    }

    /// The character's colour (`color:RRGGBB`).
    pub fn color(&self) -> Option<[u8; 3]> {
        let v = u32::from_str_radix(self.get("color")?.trim(), 16).ok()?;
        let [_, r, g, b] = v.to_be_bytes();
        (v <= 0xff_ffff).then_some([r, g, b])
    }

    /// Payload length this value emits.
    pub fn buffer_len(&self) -> usize {
        4 + self.text.len()
    }

    pub(crate) fn write(&self, b: &mut [u8]) {
        // `new` and `parse` bound the length below `i32::MAX`.
        put(b, 0, &(self.text.len() as i32).to_be_bytes());
        put(b, 4, self.text.as_bytes());
    }
}
