//! The wire layer's error: what was wrong with a datagram, or with a buffer
//! handed to an emitter.

use core::fmt;

/// Why a datagram was refused, or an emit could not be done.
///
/// Every variant names what was wrong; all are `Copy` and allocation-free.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// Shorter than the 24-byte header (fact sheet §2).
    TooShort {
        /// Datagram length in bytes.
        len: usize,
    },
    /// The first four bytes are not `MXTP`.
    BadMagic,
    /// The header's payload size is larger than the bytes that arrived.
    Truncated {
        /// Payload size declared in the header.
        declared: usize,
        /// Payload bytes present.
        available: usize,
    },
    /// The datagram carries more bytes than the header's payload size.
    PayloadSizeMismatch {
        /// Payload size declared in the header.
        declared: usize,
        /// Payload bytes present.
        actual: usize,
    },
    /// The item count does not fit the payload of a fixed-size item type.
    ItemCount {
        /// Item count from the header.
        count: u8,
        /// Size of one item of this message type.
        item_size: usize,
        /// Payload size.
        payload: usize,
    },
    /// A float is NaN or infinite.
    NonFinite {
        /// Byte offset of the float in the payload.
        offset: usize,
    },
    /// The payload of a type with a fixed length (24, 25) has another length.
    BadPayloadLength {
        /// Payload size.
        len: usize,
    },
    /// A length-prefixed string is negative, runs past the payload, or is not UTF-8.
    BadString {
        /// Byte offset of the length prefix in the payload.
        offset: usize,
    },
    /// A count (segments or points of type 13) is negative or does not fit.
    BadCount {
        /// Byte offset of the count in the payload.
        offset: usize,
    },
    /// A time code (type 25) is not `HH:MM:SS.mmm` with values in range.
    BadTimeCode,
    /// An emitter's output buffer is too small.
    BufferTooSmall {
        /// Bytes needed.
        needed: usize,
        /// Bytes available.
        available: usize,
    },
    /// An emitter was given more than 255 items, or a payload over 65535 bytes.
    TooLarge,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::TooShort { len } => {
                write!(f, "datagram of {len} B is shorter than the 24-byte header")
            }
            Error::BadMagic => f.write_str("datagram does not start with MXTP"),
            Error::Truncated {
                declared,
                available,
            } => {
                write!(
                    f,
                    "payload size {declared} B but only {available} B arrived"
                )
            }
            Error::PayloadSizeMismatch { declared, actual } => {
                write!(
                    f,
                    "payload size {declared} B but the datagram carries {actual} B"
                )
            }
            Error::ItemCount {
                count,
                item_size,
                payload,
            } => {
                write!(
                    f,
                    "{count} items of {item_size} B do not fill a {payload}-byte payload"
                )
            }
            Error::NonFinite { offset } => write!(f, "non-finite float at payload offset {offset}"),
            Error::BadPayloadLength { len } => {
                write!(f, "payload of {len} B has the wrong length for its type")
            }
            Error::BadString { offset } => {
                write!(f, "bad length-prefixed string at payload offset {offset}")
            }
            Error::BadCount { offset } => write!(f, "bad count at payload offset {offset}"),
            Error::BadTimeCode => f.write_str("time code is not HH:MM:SS.mmm"),
            Error::BufferTooSmall { needed, available } => {
                write!(f, "output buffer of {available} B, {needed} B needed")
            }
            Error::TooLarge => f.write_str("more than 255 items or 65535 payload bytes"),
        }
    }
}

impl core::error::Error for Error {}
