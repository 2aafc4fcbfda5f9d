//! Frame codecs for the CANopen services the hand uses (fact sheet
//! `softhand-can.md`, section 2): NMT, heartbeat, SYNC, EMCY, expedited SDO
//! and the hand's PDOs.
//!
//! Every codec works on the data bytes of one classic CAN frame and follows
//! the smoltcp pattern: a plain `Repr` with `parse`, `emit` and `buffer_len`
//! (and, for the 8-byte SDO frame, a checked zero-copy [`sdo::Packet`] view).
//! The contract, for every codec here:
//! - `parse` never panics, whatever the bytes; wrong lengths give
//!   [`Error`], and unknown codes are kept as `Unknown(raw)` values, never an
//!   error;
//! - `emit` never panics on a buffer of at least `buffer_len()` bytes, and
//!   returns [`Error::BufferTooSmall`] on a shorter one;
//! - `parse(emit(r)) == r` for every `Repr` (fuzzed and property-tested).

pub mod cob;
pub mod emcy;
pub mod heartbeat;
pub mod nmt;
pub mod pdo;
pub mod sdo;
pub mod sync;

mod error;
mod unknown;

pub use error::Error;

/// The result of a codec.
pub type Result<T> = core::result::Result<T, Error>;

/// Fails with [`Error::BufferTooSmall`] if `buf` is shorter than `len`.
fn need(buf: &[u8], len: usize) -> Result<()> {
    if buf.len() < len {
        Err(Error::BufferTooSmall {
            needed: len as u8,
            got: buf.len().min(255) as u8,
        })
    } else {
        Ok(())
    }
}
