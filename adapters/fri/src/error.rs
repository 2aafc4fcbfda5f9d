//! The crate's error type: one small `Copy` enum that names what was wrong
//! with a datagram, an output buffer or a reply's ticket.

use core::fmt;

/// A field of the Sunrise FRI schema, named in errors.
pub type FieldName = &'static str;

/// Why a datagram could not be decoded, a message could not be encoded, or
/// a session refused a reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// The datagram ends before the structure it must hold (protobuf record,
    /// frame header or fixed struct).
    Truncated,
    /// A length field disagrees with the datagram: the 2.7 frame declares
    /// `declared` protobuf bytes but the datagram carries `available`
    /// (trailing bytes are also rejected), or a KRC `packetSize` is wrong.
    BadLength {
        /// Length the datagram declares.
        declared: usize,
        /// Length the datagram has.
        available: usize,
    },
    /// The CRC-32 of a 2.7 frame does not match its payload.
    BadCrc {
        /// CRC carried in the frame.
        received: u32,
        /// CRC computed over the payload.
        computed: u32,
    },
    /// `messageIdentifier` (or the KRC `datagramId`) is not the one expected.
    WrongMessageId {
        /// Identifier this message type must carry.
        expected: u32,
        /// Identifier found.
        found: u32,
    },
    /// A repeated field or string holds more than the schema allows
    /// (7 joints, 6 Cartesian elements, 10 I/Os, 5 transformations,
    /// 63 bytes of name, 12 or 7 transformation elements).
    Oversize,
    /// A joint array (`field`) holds `count` values instead of exactly 7.
    JointCount {
        /// Schema field.
        field: FieldName,
        /// Values found.
        count: usize,
    },
    /// A proto2 `required` field is absent.
    MissingField(FieldName),
    /// A string field is not UTF-8.
    NotUtf8,
    /// The bytes are not a valid protobuf encoding (bad varint, wire type,
    /// zero field number, nested record overrunning its parent).
    Malformed,
    /// The output buffer is smaller than `buffer_len()`.
    BufferTooSmall {
        /// Bytes the encoding needs.
        needed: usize,
        /// Bytes the buffer has.
        available: usize,
    },
    /// The reply's ticket is that of a message already answered.
    AlreadyAnswered,
    /// The reply's ticket is not the latest message's: a later datagram was
    /// received (or failed to decode) since.
    Superseded,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Truncated => f.write_str("datagram truncated"),
            Self::BadLength {
                declared,
                available,
            } => {
                write!(
                    f,
                    "length field says {declared} bytes, datagram has {available}"
                )
            }
            Self::BadCrc { received, computed } => {
                write!(
                    f,
                    "CRC-32 mismatch: frame {received:#010x}, payload {computed:#010x}"
                )
            }
            Self::WrongMessageId { expected, found } => {
                write!(f, "message identifier {found:#x}, expected {expected:#x}")
            }
            Self::Oversize => f.write_str("repeated field or string exceeds the schema's capacity"),
            Self::JointCount { field, count } => {
                write!(f, "{field} holds {count} values, expected 7")
            }
            Self::MissingField(field) => write!(f, "required field {field} missing"),
            Self::NotUtf8 => f.write_str("string field is not UTF-8"),
            Self::Malformed => f.write_str("malformed protobuf encoding"),
            Self::BufferTooSmall { needed, available } => {
                write!(f, "output buffer holds {available} bytes, {needed} needed")
            }
            Self::AlreadyAnswered => f.write_str("the ticket's message was already answered"),
            Self::Superseded => f.write_str("the ticket's message was superseded by a later one"),
        }
    }
}

impl core::error::Error for Error {}

impl<E> From<micropb::DecodeError<E>> for Error {
    fn from(e: micropb::DecodeError<E>) -> Self {
        use micropb::DecodeError as D;
        match e {
            D::UnexpectedEof | D::WrongLen => Self::Truncated,
            D::Capacity => Self::Oversize,
            D::Utf8 => Self::NotUtf8,
            _ => Self::Malformed,
        }
    }
}

/// Result of the codec.
pub type Result<T> = core::result::Result<T, Error>;
