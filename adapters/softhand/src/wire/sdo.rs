//! Expedited SDO transfers (fact sheet section 2.3): always eight bytes,
//! byte 0 the command specifier, bytes 1–2 the object index
//! (little-endian), byte 3 the subindex, bytes 4–7 the data (little-endian)
//! or an abort code.
//!
//! Requests (client to server, COB-ID 0x600 + node) and responses (server to
//! client, 0x580 + node) use the same bytes with different meanings, so each
//! has its own `Repr`. Segmented and block transfers are not implemented: they
//! parse as `Other` and a server answers them with
//! [`AbortCode::BadCommand`].

use super::unknown::code_enum;
use super::{Error, Result, need};

/// Byte ranges of an SDO frame.
mod field {
    use core::ops::Range;
    pub(super) const COMMAND: usize = 0;
    pub(super) const INDEX: Range<usize> = 1..3;
    pub(super) const SUBINDEX: usize = 3;
    pub(super) const DATA: Range<usize> = 4..8;
}

/// The SDO frame length.
pub const LEN: usize = 8;

/// A checked view of the eight data bytes of an SDO frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Packet<T: AsRef<[u8]>> {
    buffer: T,
}

impl<T: AsRef<[u8]>> Packet<T> {
    /// Wraps `buffer` without checking its length; accessors may panic on a
    /// short buffer (use [`Packet::new_checked`] for input).
    pub const fn new_unchecked(buffer: T) -> Self {
        Self { buffer }
    }

    /// Wraps `buffer` after [`Packet::check_len`].
    ///
    /// # Errors
    /// [`Error::BadLength`] unless `buffer` is eight bytes long.
    pub fn new_checked(buffer: T) -> Result<Self> {
        let p = Self::new_unchecked(buffer);
        p.check_len()?;
        Ok(p)
    }

    /// Checks that the buffer is exactly eight bytes; after this no accessor
    /// panics.
    ///
    /// # Errors
    /// [`Error::BadLength`] otherwise.
    pub fn check_len(&self) -> Result<()> {
        let len = self.buffer.as_ref().len();
        if len == LEN {
            Ok(())
        } else {
            Err(Error::BadLength {
                service: "SDO",
                got: len.min(255) as u8,
            })
        }
    }

    /// Gives the buffer back.
    pub fn into_inner(self) -> T {
        self.buffer
    }

    /// The command specifier byte.
    pub fn command(&self) -> u8 {
        self.buffer.as_ref()[field::COMMAND]
    }

    /// The object index (little-endian).
    pub fn index(&self) -> u16 {
        let b = &self.buffer.as_ref()[field::INDEX];
        u16::from_le_bytes([b[0], b[1]])
    }

    /// The subindex.
    pub fn subindex(&self) -> u8 {
        self.buffer.as_ref()[field::SUBINDEX]
    }

    /// The four data bytes.
    pub fn data(&self) -> [u8; 4] {
        let b = &self.buffer.as_ref()[field::DATA];
        [b[0], b[1], b[2], b[3]]
    }

    /// The data bytes as a little-endian `u32` (size or abort code).
    pub fn data_u32(&self) -> u32 {
        u32::from_le_bytes(self.data())
    }

    /// The object this frame addresses.
    pub fn object(&self) -> Object {
        Object::new(self.index(), self.subindex())
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Packet<T> {
    /// Sets the command specifier byte.
    pub fn set_command(&mut self, value: u8) {
        self.buffer.as_mut()[field::COMMAND] = value;
    }

    /// Sets the object index and subindex.
    pub fn set_object(&mut self, object: Object) {
        let b = self.buffer.as_mut();
        b[field::INDEX].copy_from_slice(&object.index.to_le_bytes());
        b[field::SUBINDEX] = object.subindex;
    }

    /// Sets the four data bytes.
    pub fn set_data(&mut self, data: [u8; 4]) {
        self.buffer.as_mut()[field::DATA].copy_from_slice(&data);
    }
}

/// An object-dictionary entry: index and subindex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Object {
    /// The object index.
    pub index: u16,
    /// The subindex.
    pub subindex: u8,
}

impl Object {
    /// The entry `index:subindex`.
    #[must_use]
    pub const fn new(index: u16, subindex: u8) -> Self {
        Self { index, subindex }
    }
}

/// The data of an expedited transfer: 1 to 4 bytes, little-endian.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Value {
    bytes: [u8; 4],
    len: u8,
}

impl Value {
    /// The first `len` bytes of `bytes`; the rest are zeroed.
    ///
    /// # Errors
    /// [`Error::BadSdoSize`] unless `1 <= len <= 4`.
    pub fn new(bytes: [u8; 4], len: u8) -> Result<Self> {
        if !(1..=4).contains(&len) {
            return Err(Error::BadSdoSize(len));
        }
        let mut b = [0; 4];
        b[..usize::from(len)].copy_from_slice(&bytes[..usize::from(len)]);
        Ok(Self { bytes: b, len })
    }

    /// A `u8` (or `i8` cast) value.
    #[must_use]
    pub const fn u8(v: u8) -> Self {
        Self {
            bytes: [v, 0, 0, 0],
            len: 1,
        }
    }

    /// A `u16` value.
    #[must_use]
    pub const fn u16(v: u16) -> Self {
        let b = v.to_le_bytes();
        Self {
            bytes: [b[0], b[1], 0, 0],
            len: 2,
        }
    }

    /// A `u32` value.
    #[must_use]
    pub const fn u32(v: u32) -> Self {
        Self {
            bytes: v.to_le_bytes(),
            len: 4,
        }
    }

    /// An `i32` value.
    #[must_use]
    pub const fn i32(v: i32) -> Self {
        Self::u32(v as u32)
    }

    /// The number of data bytes, 1..=4.
    #[must_use]
    pub const fn len(&self) -> u8 {
        self.len
    }

    /// Always `false`: an expedited value has at least one byte.
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        false
    }

    /// The data bytes.
    #[must_use]
    pub fn bytes(&self) -> &[u8] {
        &self.bytes[..usize::from(self.len)]
    }

    /// The value zero-extended to `u32`.
    #[must_use]
    pub const fn to_u32(&self) -> u32 {
        u32::from_le_bytes(self.bytes)
    }

    /// The value sign-extended from its length to `i32`.
    #[must_use]
    pub const fn to_i32(&self) -> i32 {
        let shift = 32 - 8 * self.len as u32;
        ((self.to_u32() << shift) as i32) >> shift
    }
}

code_enum! {
    /// An SDO abort code (fact sheet section 2.3).
    pub enum AbortCode: u32 {
        /// SDO protocol timed out.
        Timeout = 0x0504_0000,
        /// Client/server command specifier not valid or unknown.
        BadCommand = 0x0504_0001,
        /// Unsupported access to an object.
        UnsupportedAccess = 0x0601_0000,
        /// Attempt to read a write-only object.
        WriteOnly = 0x0601_0001,
        /// Attempt to write a read-only object.
        ReadOnly = 0x0601_0002,
        /// Object does not exist in the object dictionary.
        NoObject = 0x0602_0000,
        /// Object cannot be mapped to the PDO.
        NotMappable = 0x0604_0041,
        /// The mapped objects would exceed the PDO length.
        PdoLengthExceeded = 0x0604_0042,
        /// Data type does not match, length of service parameter does not match.
        LengthMismatch = 0x0607_0010,
        /// Subindex does not exist.
        NoSubindex = 0x0609_0011,
        /// Invalid value for parameter (download only).
        ValueInvalid = 0x0609_0030,
        /// Value of parameter written too high.
        ValueTooHigh = 0x0609_0031,
        /// Value of parameter written too low.
        ValueTooLow = 0x0609_0032,
        /// General error.
        General = 0x0800_0000,
        /// Data cannot be transferred or stored to the application.
        CannotStore = 0x0800_0020,
        /// ... because of local control.
        LocalControl = 0x0800_0021,
        /// ... because of the present device state.
        DeviceState = 0x0800_0022,
    }
}

/// An SDO frame from client to server.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Request {
    /// Expedited download (write): `0x23 | (4 - n) << 2` with size indicated.
    Download {
        /// The object written.
        object: Object,
        /// The value written.
        value: Value,
    },
    /// Upload (read) request, `0x40`.
    Upload {
        /// The object read.
        object: Object,
    },
    /// Abort transfer, `0x80`.
    Abort {
        /// The object of the aborted transfer.
        object: Object,
        /// Why.
        code: AbortCode,
    },
    /// Any other command specifier (segmented or block transfers).
    Other {
        /// The command byte.
        command: u8,
        /// The object bytes as sent.
        object: Object,
        /// The data bytes as sent.
        data: [u8; 4],
    },
}

/// An SDO frame from server to client.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Response {
    /// Download acknowledged, `0x60`.
    DownloadAck {
        /// The object written.
        object: Object,
    },
    /// Expedited upload response: `0x43 | (4 - n) << 2` with size indicated.
    Upload {
        /// The object read.
        object: Object,
        /// Its value.
        value: Value,
    },
    /// Abort transfer, `0x80`.
    Abort {
        /// The object of the aborted transfer.
        object: Object,
        /// Why.
        code: AbortCode,
    },
    /// Any other command specifier (segmented or block transfers).
    Other {
        /// The command byte.
        command: u8,
        /// The object bytes as sent.
        object: Object,
        /// The data bytes as sent.
        data: [u8; 4],
    },
}

/// The four frame shapes both directions share; only the command bytes of
/// the expedited initiate and of the bare (object-only) frame differ.
#[derive(Clone, Copy)]
enum Shape {
    Expedited(Object, Value),
    Bare(Object),
    Abort(Object, AbortCode),
    Other(u8, Object, [u8; 4]),
}

/// The command bytes of one direction.
#[derive(Clone, Copy)]
struct Dialect {
    /// Command class of the expedited initiate (`ccs`/`scs` in bits 5–7).
    expedited: u8,
    /// The command byte of the frame that carries only the object.
    bare: u8,
}

/// Client to server: expedited download (0x2_), upload request (0x40).
const REQUEST: Dialect = Dialect {
    expedited: 0x20,
    bare: 0x40,
};
/// Server to client: expedited upload response (0x4_), download ack (0x60).
const RESPONSE: Dialect = Dialect {
    expedited: 0x40,
    bare: 0x60,
};
const ABORT: u8 = 0x80;

impl Shape {
    fn parse(data: &[u8], d: Dialect) -> Result<Self> {
        let p = Packet::new_checked(data)?;
        let (command, object, data) = (p.command(), p.object(), p.data());
        Ok(if let Some(value) = expedited(command, d.expedited, data) {
            Self::Expedited(object, value)
        } else if command == d.bare {
            Self::Bare(object)
        } else if command == ABORT {
            Self::Abort(object, p.data_u32().into())
        } else {
            Self::Other(command, object, data)
        })
    }

    fn emit(self, buf: &mut [u8], d: Dialect) -> Result<usize> {
        let (command, object, data) = match self {
            Self::Expedited(o, v) => (expedited_command(d.expedited, &v), o, v.bytes),
            Self::Bare(o) => (d.bare, o, [0; 4]),
            Self::Abort(o, code) => (ABORT, o, u32::from(code).to_le_bytes()),
            Self::Other(c, o, data) => (c, o, data),
        };
        need(buf, LEN)?;
        let mut p = Packet::new_unchecked(&mut buf[..LEN]);
        p.set_command(command);
        p.set_object(object);
        p.set_data(data);
        Ok(LEN)
    }

    const fn object(self) -> Object {
        match self {
            Self::Expedited(o, _) | Self::Bare(o) | Self::Abort(o, _) | Self::Other(_, o, _) => o,
        }
    }
}

/// Decodes an expedited initiate of command class `class` (0x20 download
/// request, 0x40 upload response): `e = 1`, with `s = 1` giving `n`.
fn expedited(command: u8, class: u8, data: [u8; 4]) -> Option<Value> {
    if command & 0xF0 != class || command & 0x02 == 0 {
        return None;
    }
    let len = if command & 0x01 != 0 {
        4 - ((command >> 2) & 0x03)
    } else {
        4
    };
    Value::new(data, len).ok()
}

/// The command byte of an expedited initiate with size indicated.
fn expedited_command(class: u8, value: &Value) -> u8 {
    class | ((4 - value.len()) << 2) | 0x03
}

impl Request {
    const fn shape(self) -> Shape {
        match self {
            Self::Download { object, value } => Shape::Expedited(object, value),
            Self::Upload { object } => Shape::Bare(object),
            Self::Abort { object, code } => Shape::Abort(object, code),
            Self::Other {
                command,
                object,
                data,
            } => Shape::Other(command, object, data),
        }
    }

    /// Parses a client-to-server SDO frame.
    ///
    /// # Errors
    /// [`Error::BadLength`] unless the frame has eight bytes.
    pub fn parse(data: &[u8]) -> Result<Self> {
        Ok(match Shape::parse(data, REQUEST)? {
            Shape::Expedited(object, value) => Self::Download { object, value },
            Shape::Bare(object) => Self::Upload { object },
            Shape::Abort(object, code) => Self::Abort { object, code },
            Shape::Other(command, object, data) => Self::Other {
                command,
                object,
                data,
            },
        })
    }

    /// The object the request addresses.
    #[must_use]
    pub const fn object(&self) -> Object {
        self.shape().object()
    }

    /// The bytes `emit` writes: always eight.
    #[must_use]
    pub const fn buffer_len(&self) -> usize {
        LEN
    }

    /// Writes the frame data into `buf`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] if `buf` is shorter than eight bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize> {
        self.shape().emit(buf, REQUEST)
    }
}

impl Response {
    const fn shape(self) -> Shape {
        match self {
            Self::Upload { object, value } => Shape::Expedited(object, value),
            Self::DownloadAck { object } => Shape::Bare(object),
            Self::Abort { object, code } => Shape::Abort(object, code),
            Self::Other {
                command,
                object,
                data,
            } => Shape::Other(command, object, data),
        }
    }

    /// Parses a server-to-client SDO frame.
    ///
    /// # Errors
    /// [`Error::BadLength`] unless the frame has eight bytes.
    pub fn parse(data: &[u8]) -> Result<Self> {
        Ok(match Shape::parse(data, RESPONSE)? {
            Shape::Expedited(object, value) => Self::Upload { object, value },
            Shape::Bare(object) => Self::DownloadAck { object },
            Shape::Abort(object, code) => Self::Abort { object, code },
            Shape::Other(command, object, data) => Self::Other {
                command,
                object,
                data,
            },
        })
    }

    /// The object the response is about.
    #[must_use]
    pub const fn object(&self) -> Object {
        self.shape().object()
    }

    /// The bytes `emit` writes: always eight.
    #[must_use]
    pub const fn buffer_len(&self) -> usize {
        LEN
    }

    /// Writes the frame data into `buf`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] if `buf` is shorter than eight bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize> {
        self.shape().emit(buf, RESPONSE)
    }
}

#[cfg(test)]
mod test {
    use super::*;

    // Fact sheet 2.3 [run], captured between python-canopen master and slave.
    const WRITE_2000: [u8; 8] = [0x2b, 0x00, 0x20, 0x00, 0x39, 0x30, 0x00, 0x00];
    const WRITE_2000_ACK: [u8; 8] = [0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0];
    const READ_1000: [u8; 8] = [0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0];
    const READ_1000_REPLY: [u8; 8] = [0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00];

    fn emitted_request(r: &Request) -> [u8; 8] {
        let mut buf = [0xEE; 8];
        assert_eq!(r.emit(&mut buf), Ok(8));
        buf
    }

    fn emitted_response(r: &Response) -> [u8; 8] {
        let mut buf = [0xEE; 8];
        assert_eq!(r.emit(&mut buf), Ok(8));
        buf
    }

    #[test]
    fn captured_write_of_0x2000() {
        let r = Request::parse(&WRITE_2000).expect("parse");
        assert_eq!(
            r,
            Request::Download {
                object: Object::new(0x2000, 0),
                value: Value::u16(12345),
            }
        );
        assert_eq!(emitted_request(&r), WRITE_2000);
        let ack = Response::parse(&WRITE_2000_ACK).expect("parse");
        assert_eq!(
            ack,
            Response::DownloadAck {
                object: Object::new(0x2000, 0)
            }
        );
        assert_eq!(emitted_response(&ack), WRITE_2000_ACK);
    }

    #[test]
    fn captured_read_of_0x1000() {
        let r = Request::parse(&READ_1000).expect("parse");
        assert_eq!(
            r,
            Request::Upload {
                object: Object::new(0x1000, 0)
            }
        );
        assert_eq!(emitted_request(&r), READ_1000);
        let reply = Response::parse(&READ_1000_REPLY).expect("parse");
        let Response::Upload { object, value } = reply else {
            panic!("{reply:?}")
        };
        assert_eq!(object, Object::new(0x1000, 0));
        // 0x0002_0192: CiA 402 servo drive.
        assert_eq!(value.to_u32(), 0x0002_0192);
        assert_eq!(emitted_response(&reply), READ_1000_REPLY);
    }

    #[test]
    fn command_bytes_of_every_size() {
        // Fact sheet 2.3: download 0x2F/0x2B/0x27/0x23, upload reply 0x4F/0x4B/0x47/0x43.
        for (len, down, up) in [
            (1, 0x2F, 0x4F),
            (2, 0x2B, 0x4B),
            (3, 0x27, 0x47),
            (4, 0x23, 0x43),
        ] {
            let value = Value::new([1, 2, 3, 4], len).expect("value");
            let object = Object::new(0x607A, 0);
            assert_eq!(
                emitted_request(&Request::Download { object, value })[0],
                down
            );
            assert_eq!(emitted_response(&Response::Upload { object, value })[0], up);
        }
    }

    #[test]
    fn abort_codes() {
        let bytes = [0x80, 0x00, 0x30, 0x01, 0x00, 0x00, 0x02, 0x06];
        let r = Response::parse(&bytes).expect("parse");
        assert_eq!(
            r,
            Response::Abort {
                object: Object::new(0x3000, 1),
                code: AbortCode::NoObject,
            }
        );
        assert_eq!(emitted_response(&r), bytes);
        assert_eq!(AbortCode::from(0x0609_0011), AbortCode::NoSubindex);
        assert_eq!(
            AbortCode::from(0x1234_5678),
            AbortCode::Unknown(0x1234_5678)
        );
    }

    #[test]
    fn values_extend_by_their_length() {
        assert_eq!(Value::u8(0xFF).to_i32(), -1);
        assert_eq!(Value::u16(0xFFFE).to_i32(), -2);
        assert_eq!(Value::i32(-19000).to_i32(), -19000);
        assert_eq!(Value::u16(0xFFFE).to_u32(), 0xFFFE);
        assert_eq!(Value::new([1, 2, 3, 4], 0), Err(Error::BadSdoSize(0)));
        assert_eq!(Value::new([1, 2, 3, 4], 2).expect("v").bytes(), &[1, 2]);
    }

    #[test]
    fn segmented_and_short_frames() {
        // Segmented upload initiate (0x41) is not expedited: kept as Other.
        let seg = [0x41, 0x08, 0x10, 0x00, 0x0A, 0, 0, 0];
        assert!(matches!(
            Response::parse(&seg),
            Ok(Response::Other { command: 0x41, .. })
        ));
        // Expedited without size: four bytes.
        let nosize = [0x22, 0x7A, 0x60, 0x00, 1, 0, 0, 0];
        let Ok(Request::Download { value, .. }) = Request::parse(&nosize) else {
            panic!()
        };
        assert_eq!(value.len(), 4);
        assert!(matches!(
            Request::parse(&[0x40; 7]),
            Err(Error::BadLength { got: 7, .. })
        ));
        assert!(
            Response::DownloadAck {
                object: Object::new(1, 0)
            }
            .emit(&mut [0; 7])
            .is_err()
        );
    }
}
