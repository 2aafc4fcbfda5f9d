//! Samples split over several datagrams, joined in a caller-provided buffer
//! (fact sheet §1, "Size limit / splitting").
//!
//! Each part has its own 24-byte header with the same sample counter; the
//! datagram counter's low 7 bits number the parts from 0 and bit 7 marks the
//! last one. The [`Reassembler`] accepts the parts in any order, keeps their
//! payloads in part order in its buffer, and when every part from 0 to the
//! last has arrived writes a single datagram there: the first part's header
//! with counter `0x80`, the summed item count and the joined payload. That
//! datagram parses with [`crate::Message::parse`] like an unsplit one.
//!
//! An unsplit datagram (`0x80`) is handed back as it is, without copying and
//! without disturbing a split sample in progress. One split sample is in
//! flight at a time: a part of a newer sample, another character or another
//! type abandons it (counted in [`Stats::abandoned`]); a part of an older
//! sample is refused. Real MVN has not been seen to split samples (§13.5),
//! so this path is for senders that follow the specification to the letter.
//! Type 13 is split at the application level instead and needs no
//! reassembly.

use core::fmt;

use crate::error::Error;
use crate::header::{Datagram, DatagramCounter, HEADER_LEN, Header};
use crate::items::item_size;

const MAX_PARTS: usize = 128;

/// Why a part was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ReassemblyError {
    /// The part is not a well-formed datagram.
    Wire(Error),
    /// This part of the sample has already arrived.
    DuplicatePart {
        /// Part index.
        part: u8,
    },
    /// The part lies beyond the part marked last, or a second part claims to be last.
    InconsistentLast {
        /// Part index.
        part: u8,
    },
    /// The part belongs to a sample older than the one being assembled.
    Stale {
        /// Its sample counter.
        sample: u32,
    },
    /// The joined sample has more than 255 items or 65535 payload bytes.
    TooLarge,
    /// The joined sample does not fit the buffer.
    BufferTooSmall {
        /// Bytes needed.
        needed: usize,
        /// Buffer size.
        available: usize,
    },
}

impl fmt::Display for ReassemblyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReassemblyError::Wire(e) => write!(f, "bad part: {e}"),
            ReassemblyError::DuplicatePart { part } => write!(f, "part {part} arrived twice"),
            ReassemblyError::InconsistentLast { part } => {
                write!(f, "part {part} contradicts the last-part marker")
            }
            ReassemblyError::Stale { sample } => write!(f, "part of older sample {sample}"),
            ReassemblyError::TooLarge => {
                f.write_str("joined sample exceeds 255 items or 65535 bytes")
            }
            ReassemblyError::BufferTooSmall { needed, available } => {
                write!(
                    f,
                    "joined sample needs {needed} B, buffer has {available} B"
                )
            }
        }
    }
}

impl core::error::Error for ReassemblyError {}

impl From<Error> for ReassemblyError {
    fn from(e: Error) -> Self {
        ReassemblyError::Wire(e)
    }
}

/// What a datagram did.
#[derive(Debug, PartialEq, Eq)]
pub enum Outcome<'a> {
    /// A whole sample: the datagram itself when unsplit, or the joined
    /// datagram in the reassembler's buffer.
    Complete(&'a [u8]),
    /// A part was stored; the sample is not complete yet.
    Pending,
}

/// Counters of what the reassembler saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Unsplit datagrams passed through.
    pub single: u32,
    /// Split samples completed.
    pub joined: u32,
    /// Split samples abandoned incomplete.
    pub abandoned: u32,
    /// Parts refused.
    pub refused: u32,
}

/// Splits a datagram of a fixed-size item type into parts of at most
/// `items_per_part` items, the way the specification describes (§1), and
/// hands each part to `send`; `scratch` must hold the largest part. Returns
/// the number of parts. An item type is required ([`Error::BadPayloadLength`]
/// otherwise), and at most 128 parts ([`Error::TooLarge`]).
pub fn split(
    datagram: &[u8],
    items_per_part: u8,
    scratch: &mut [u8],
    mut send: impl FnMut(&[u8]),
) -> Result<usize, Error> {
    let d = Datagram::new_checked(datagram)?;
    let h = Header::parse(&d);
    let payload = d.payload_slice();
    let size = item_size(h.message_type).ok_or(Error::BadPayloadLength { len: payload.len() })?;
    let per = usize::from(items_per_part.max(1));
    let chunk = per * size;
    let parts = payload.len().div_ceil(chunk).max(1);
    if parts > MAX_PARTS {
        return Err(Error::TooLarge);
    }
    for (k, part) in payload
        .chunks(chunk)
        .chain(payload.is_empty().then_some(&[][..]))
        .enumerate()
    {
        let ph = Header {
            // Both below 128 and 256 (checked above).
            datagram_counter: DatagramCounter {
                part: k as u8,
                last: k + 1 == parts,
            },
            item_count: (part.len() / size) as u8,
            ..h
        };
        let needed = HEADER_LEN + part.len();
        let available = scratch.len();
        let out = scratch
            .get_mut(..needed)
            .ok_or(Error::BufferTooSmall { needed, available })?;
        ph.emit(part.len(), out)?;
        if let Some(dst) = out.get_mut(HEADER_LEN..) {
            dst.copy_from_slice(part);
        }
        send(out);
    }
    Ok(parts)
}

/// What [`Reassembler::accept`] did, without borrowing the buffer.
#[derive(Clone, Copy, Debug)]
enum Step {
    Single,
    Pending,
    Joined(usize),
}

/// The sample being assembled.
#[derive(Clone, Copy, Debug)]
struct InFlight {
    header: Header,
    received: u128,
    last: Option<u8>,
    lens: [u16; MAX_PARTS],
    items: u16,
    used: usize,
}

impl InFlight {
    fn same_sample(&self, h: &Header) -> bool {
        let k = &self.header;
        k.sample_counter == h.sample_counter
            && k.character_id == h.character_id
            && k.message_type == h.message_type
    }
}

/// Joins split samples in a buffer the caller owns (any `AsMut<[u8]>`:
/// `&mut [u8]`, an array, or a `Vec` under std).
#[derive(Debug)]
pub struct Reassembler<B> {
    buf: B,
    flight: Option<InFlight>,
    stats: Stats,
}

impl<B: AsRef<[u8]> + AsMut<[u8]>> Reassembler<B> {
    /// A reassembler that joins samples of up to `buf.len()` bytes (header included).
    pub fn new(buf: B) -> Self {
        Self {
            buf,
            flight: None,
            stats: Stats::default(),
        }
    }

    /// The counters.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Drops the sample in progress, if any (counted as abandoned).
    pub fn reset(&mut self) {
        if self.flight.take().is_some() {
            self.stats.abandoned += 1;
        }
    }

    /// Takes one datagram.
    pub fn push<'s>(&'s mut self, datagram: &'s [u8]) -> Result<Outcome<'s>, ReassemblyError> {
        match self.accept(datagram) {
            Err(e) => {
                self.stats.refused += 1;
                Err(e)
            }
            Ok(Step::Single) => Ok(Outcome::Complete(datagram)),
            Ok(Step::Pending) => Ok(Outcome::Pending),
            Ok(Step::Joined(len)) => Ok(Outcome::Complete(
                self.buf.as_ref().get(..len).unwrap_or(&[]),
            )),
        }
    }

    fn accept(&mut self, datagram: &[u8]) -> Result<Step, ReassemblyError> {
        let d = Datagram::new_checked(datagram)?;
        let h = Header::parse(&d);
        if h.datagram_counter == DatagramCounter::SINGLE {
            self.stats.single += 1;
            return Ok(Step::Single);
        }
        let mut flight = self.flight_for(&h)?;
        let part = h.datagram_counter.part;
        let bit = 1u128 << part;
        if flight.received & bit != 0 {
            return Err(ReassemblyError::DuplicatePart { part });
        }
        let beyond = flight.last.is_some_and(|l| part > l);
        let second_last = h.datagram_counter.last && flight.last.is_some();
        let below = h.datagram_counter.last && flight.received >> part > 1;
        if beyond || second_last || below {
            return Err(ReassemblyError::InconsistentLast { part });
        }
        let payload = d.payload_slice();
        let needed = HEADER_LEN + flight.used + payload.len();
        let items = flight.items + u16::from(h.item_count);
        if needed - HEADER_LEN > usize::from(u16::MAX) || items > 255 {
            return Err(ReassemblyError::TooLarge);
        }
        let available = self.buf.as_ref().len();
        if needed > available {
            return Err(ReassemblyError::BufferTooSmall { needed, available });
        }
        let before: usize = (0..usize::from(part))
            .filter(|&k| flight.received & (1 << k) != 0)
            .map(|k| usize::from(flight.lens.get(k).copied().unwrap_or(0)))
            .sum();
        // Shift the payloads of later parts right and put this one in the gap.
        let too_small = ReassemblyError::BufferTooSmall { needed, available };
        let region = self
            .buf
            .as_mut()
            .get_mut(HEADER_LEN + before..needed)
            .ok_or(too_small)?;
        let later = region.len().checked_sub(payload.len()).ok_or(too_small)?;
        region.copy_within(..later, payload.len());
        if let Some(dst) = region.get_mut(..payload.len()) {
            dst.copy_from_slice(payload);
        }
        if part == 0 {
            flight.header = h;
        }
        flight.received |= bit;
        // Both fit: the payload is at most 65535 bytes (checked above).
        if let Some(l) = flight.lens.get_mut(usize::from(part)) {
            *l = payload.len() as u16;
        }
        flight.items = items;
        flight.used += payload.len();
        if h.datagram_counter.last {
            flight.last = Some(part);
        }
        self.finish(flight)
    }

    /// The in-flight sample `h` belongs to, starting a new one if needed.
    fn flight_for(&mut self, h: &Header) -> Result<InFlight, ReassemblyError> {
        match &self.flight {
            Some(f) if f.same_sample(h) => {}
            Some(f)
                if f.header.character_id == h.character_id
                    && f.header.message_type == h.message_type
                    && h.sample_counter
                        .wrapping_sub(f.header.sample_counter)
                        .cast_signed()
                        < 0 =>
            {
                return Err(ReassemblyError::Stale {
                    sample: h.sample_counter,
                });
            }
            other => {
                if other.is_some() {
                    self.stats.abandoned += 1;
                }
                self.flight = Some(InFlight {
                    header: *h,
                    received: 0,
                    last: None,
                    lens: [0; MAX_PARTS],
                    items: 0,
                    used: 0,
                });
            }
        }
        self.flight.ok_or(ReassemblyError::TooLarge)
    }

    fn finish(&mut self, flight: InFlight) -> Result<Step, ReassemblyError> {
        let complete = flight
            .last
            .is_some_and(|l| flight.received == u128::MAX >> (127 - u32::from(l)));
        if !complete {
            self.flight = Some(flight);
            return Ok(Step::Pending);
        }
        self.flight = None;
        self.stats.joined += 1;
        let header = Header {
            datagram_counter: DatagramCounter::SINGLE,
            // At most 255 (checked when the part was taken).
            item_count: flight.items as u8,
            ..flight.header
        };
        header.emit(flight.used, self.buf.as_mut())?;
        Ok(Step::Joined(HEADER_LEN + flight.used))
    }
}
