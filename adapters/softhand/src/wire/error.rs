//! The one error type of the frame codecs.

use core::fmt;

/// What was wrong with a frame's data, or with an output buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// The frame has a length this service never uses.
    BadLength {
        /// The service whose frame it was.
        service: &'static str,
        /// The length the frame had.
        got: u8,
    },
    /// The output buffer is shorter than `buffer_len()`.
    BufferTooSmall {
        /// The bytes the `Repr` needs.
        needed: u8,
        /// The bytes the buffer had (255 for 255 or more).
        got: u8,
    },
    /// An expedited SDO carries 1 to 4 data bytes; this value is outside that.
    BadSdoSize(u8),
    /// A node-ID outside 1..=127 (or 0..=127 where 0 means "all nodes").
    BadNodeId(u8),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadLength { service, got } => {
                write!(
                    f,
                    "{service} frame with an impossible length of {got} bytes"
                )
            }
            Self::BufferTooSmall { needed, got } => {
                write!(f, "output buffer of {got} bytes, {needed} needed")
            }
            Self::BadSdoSize(n) => write!(f, "expedited SDO of {n} bytes (1..=4 allowed)"),
            Self::BadNodeId(n) => write!(f, "node-ID {n} outside 1..=127"),
        }
    }
}

impl core::error::Error for Error {}
