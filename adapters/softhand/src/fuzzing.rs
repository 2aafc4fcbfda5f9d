//! Arbitrary bytes through every frame decoder and through the master: the
//! body of the fuzz target `softhand_frames` (`fuzz/`, `cargo +nightly fuzz
//! run softhand_frames`) and of its corpus replay under stable `cargo test`.
//!
//! The bytes are read as records: a header byte (bits 0–3 the data length,
//! at most 8; bit 7 an extended identifier; bits 4–5 the application
//! command for the master's cycle after the frame), the identifier
//! (2 bytes big-endian, or 4 when extended), then the data. Each record is
//! one frame and one master cycle 1 ms later.

use embedded_can::{ExtendedId, Id, StandardId};

use crate::HandConfig;
use crate::frame::CanFrame;
use crate::master::Master;
use crate::master::grasp::Command;
use crate::message::{Message, round_trip};

/// Reads one record from the front of `bytes`: the frame, the command, and
/// the rest; `None` when the bytes run out.
#[must_use]
pub fn record(bytes: &[u8]) -> Option<(CanFrame, Command, &[u8])> {
    let (&header, rest) = bytes.split_first()?;
    let len = usize::from(header & 0x0F).min(8);
    let command = match (header >> 4) & 0x3 {
        0 => Command::Open,
        1 => Command::Close(19_000),
        2 => Command::Disable,
        _ => Command::Close(i32::from(header)),
    };
    let (id, rest) = if header & 0x80 == 0 {
        let (b, rest) = rest.split_first_chunk::<2>()?;
        (
            Id::Standard(StandardId::new(u16::from_be_bytes(*b) & 0x7FF)?),
            rest,
        )
    } else {
        let (b, rest) = rest.split_first_chunk::<4>()?;
        (
            Id::Extended(ExtendedId::new(u32::from_be_bytes(*b) & 0x1FFF_FFFF)?),
            rest,
        )
    };
    let data = rest.get(..len)?;
    let frame = <CanFrame as embedded_can::Frame>::new(id, data)?;
    Some((frame, command, &rest[len..]))
}

/// Runs every record through [`round_trip`] and the master (default
/// settings, one cycle per record); returns the records read, or the first
/// codec inconsistency.
///
/// # Errors
/// The two disagreeing decodings of a frame.
pub fn run(mut bytes: &[u8]) -> Result<usize, (Message, Option<Message>)> {
    let Ok(mut master) = Master::new(HandConfig::default()) else {
        return Ok(0);
    };
    let mut n = 0;
    let mut now_us = 0;
    while let Some((frame, command, rest)) = record(bytes) {
        let _ = round_trip(&frame)?;
        master.on_frame(&frame, now_us);
        now_us += 1000;
        let _ = master.cycle(now_us, command);
        bytes = rest;
        n += 1;
    }
    Ok(n)
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn records() {
        let bytes = [
            0x02, 0x00, 0x00, 0x01, 0x05, 0x81, 0x00, 0x00, 0x01, 0x02, 0xAA,
        ];
        let (f, c, rest) = record(&bytes).expect("nmt");
        assert_eq!(f.cob_id(), Some(0));
        assert_eq!(c, Command::Open);
        let (f, _, rest) = record(rest).expect("extended");
        assert!(embedded_can::Frame::is_extended(&f));
        assert!(rest.is_empty());
        assert_eq!(run(&bytes), Ok(2));
        assert_eq!(run(&[0x08, 0x01]), Ok(0));
    }
}
