//! The 24-byte MXTP datagram header (fact sheet §2) and the message-type
//! codes (§3).
//!
//! [`Datagram`] is the checked, zero-copy view over a whole datagram;
//! [`Header`] is its plain-value representation with `parse` and `emit`.
//! All integers are big-endian; the message type travels as two ASCII
//! digits (`"02"` = `30 32`).

use crate::bytes::{put, u16_at, u32_at};
use crate::error::Error;

/// Length of the header.
pub const HEADER_LEN: usize = 24;

/// The magic bytes `MXTP` at offset 0.
pub const MAGIC: [u8; 4] = *b"MXTP";

/// Default UDP port of the MVN network streamer (fact sheet §1).
pub const DEFAULT_PORT: u16 = 9763;

mod field {
    pub(super) const MAGIC: usize = 0;
    pub(super) const MESSAGE_TYPE: usize = 4;
    pub(super) const SAMPLE_COUNTER: usize = 6;
    pub(super) const DATAGRAM_COUNTER: usize = 10;
    pub(super) const ITEM_COUNT: usize = 11;
    pub(super) const TIME_CODE: usize = 12;
    pub(super) const CHARACTER_ID: usize = 16;
    pub(super) const BODY_SEGMENTS: usize = 17;
    pub(super) const PROPS: usize = 18;
    pub(super) const FINGERS: usize = 19;
    pub(super) const RESERVED: usize = 20;
    pub(super) const PAYLOAD_SIZE: usize = 22;
}

/// An MXTP message type: the two ASCII digits at offset 4.
///
/// Codes this crate does not decode (04, 05, 10, 11, or anything newer) are
/// kept as [`MessageType::Unknown`] and their payload is skipped by its size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MessageType {
    /// `01`: segment poses, position (cm) + Euler angles (deg), Y-up.
    PoseEuler,
    /// `02`: segment poses, position (m) + quaternion, Z-up.
    PoseQuaternion,
    /// `03`: point positions (cm), Y-up.
    PointPositions,
    /// `12`: character meta data (`tag:value` lines).
    MetaData,
    /// `13`: character scaling information.
    Scaling,
    /// `20`: joint angles (deg).
    JointAngles,
    /// `21`: linear segment kinematics.
    LinearKinematics,
    /// `22`: angular segment kinematics.
    AngularKinematics,
    /// `23`: motion tracker kinematics.
    TrackerKinematics,
    /// `24`: centre of mass.
    CenterOfMass,
    /// `25`: time code.
    TimeCode,
    /// Any other two bytes, as they arrived.
    Unknown([u8; 2]),
}

impl MessageType {
    const TABLE: [(MessageType, [u8; 2]); 11] = [
        (MessageType::PoseEuler, *b"01"),
        (MessageType::PoseQuaternion, *b"02"),
        (MessageType::PointPositions, *b"03"),
        (MessageType::MetaData, *b"12"),
        (MessageType::Scaling, *b"13"),
        (MessageType::JointAngles, *b"20"),
        (MessageType::LinearKinematics, *b"21"),
        (MessageType::AngularKinematics, *b"22"),
        (MessageType::TrackerKinematics, *b"23"),
        (MessageType::CenterOfMass, *b"24"),
        (MessageType::TimeCode, *b"25"),
    ];

    /// The type named by two wire bytes.
    pub fn from_code(code: [u8; 2]) -> Self {
        Self::TABLE
            .iter()
            .find(|(_, c)| *c == code)
            .map_or(MessageType::Unknown(code), |(t, _)| *t)
    }

    /// The two wire bytes.
    pub fn code(self) -> [u8; 2] {
        match self {
            MessageType::Unknown(code) => code,
            known => Self::TABLE
                .iter()
                .find(|(t, _)| *t == known)
                .map_or([0; 2], |(_, c)| *c),
        }
    }
}

/// The datagram counter at offset 10: part index in bits 0–6, bit 7 set on
/// the last part (fact sheet §1, "Size limit / splitting"). An unsplit
/// datagram is part 0 and last (`0x80`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DatagramCounter {
    /// Part index, 0–127.
    pub part: u8,
    /// Whether this is the last part of the sample.
    pub last: bool,
}

impl DatagramCounter {
    /// The counter of an unsplit datagram (`0x80`).
    pub const SINGLE: Self = Self {
        part: 0,
        last: true,
    };

    /// Decodes the wire byte.
    pub fn from_byte(b: u8) -> Self {
        Self {
            part: b & 0x7f,
            last: b & 0x80 != 0,
        }
    }

    /// Encodes the wire byte (the part index is taken modulo 128).
    pub fn to_byte(self) -> u8 {
        (self.part & 0x7f) | if self.last { 0x80 } else { 0 }
    }
}

/// A zero-copy view over one MXTP datagram.
///
/// After [`Datagram::new_checked`] (or [`Datagram::check_len`]) succeeds no
/// accessor panics; none panics before either, they read zeros instead.
/// `new_checked` is for input: it checks the magic, and that the header's
/// payload size matches the bytes present (a payload size of 0 with bytes
/// present is the legacy pre-2019 form and is accepted: the payload is then
/// everything after the header).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Datagram<T: AsRef<[u8]>> {
    buffer: T,
}

impl<T: AsRef<[u8]>> Datagram<T> {
    /// Wraps a buffer without checking it.
    pub const fn new_unchecked(buffer: T) -> Self {
        Self { buffer }
    }

    /// Wraps a buffer and checks it; see [`Datagram::check_len`].
    pub fn new_checked(buffer: T) -> Result<Self, Error> {
        let d = Self::new_unchecked(buffer);
        d.check_len()?;
        Ok(d)
    }

    /// Checks the header length, the magic and the payload size.
    pub fn check_len(&self) -> Result<(), Error> {
        let b = self.buffer.as_ref();
        if b.len() < HEADER_LEN {
            return Err(Error::TooShort { len: b.len() });
        }
        if b.get(..4) != Some(&MAGIC[..]) {
            return Err(Error::BadMagic);
        }
        let declared = usize::from(self.payload_size());
        let available = b.len() - HEADER_LEN;
        if declared > available {
            return Err(Error::Truncated {
                declared,
                available,
            });
        }
        if declared < available && declared != 0 {
            return Err(Error::PayloadSizeMismatch {
                declared,
                actual: available,
            });
        }
        Ok(())
    }

    /// The underlying buffer.
    pub fn into_inner(self) -> T {
        self.buffer
    }

    fn byte(&self, at: usize) -> u8 {
        self.buffer.as_ref().get(at).copied().unwrap_or(0)
    }

    /// The message type.
    pub fn message_type(&self) -> MessageType {
        let t = field::MESSAGE_TYPE;
        MessageType::from_code([self.byte(t), self.byte(t + 1)])
    }

    /// The sample counter.
    pub fn sample_counter(&self) -> u32 {
        u32_at(self.buffer.as_ref(), field::SAMPLE_COUNTER)
    }

    /// The datagram counter (part index and last-part flag).
    pub fn datagram_counter(&self) -> DatagramCounter {
        DatagramCounter::from_byte(self.byte(field::DATAGRAM_COUNTER))
    }

    /// Number of items in this datagram.
    pub fn item_count(&self) -> u8 {
        self.byte(field::ITEM_COUNT)
    }

    /// Time code: milliseconds since the MVN clock started.
    pub fn time_code(&self) -> u32 {
        u32_at(self.buffer.as_ref(), field::TIME_CODE)
    }

    /// Character (avatar) ID.
    pub fn character_id(&self) -> u8 {
        self.byte(field::CHARACTER_ID)
    }

    /// Number of body segments (MVN 2019 and later; meaningful for 01/02/03 only).
    pub fn body_segments(&self) -> u8 {
        self.byte(field::BODY_SEGMENTS)
    }

    /// Number of props (MVN 2019 and later; meaningful for 01/02/03 only).
    pub fn props(&self) -> u8 {
        self.byte(field::PROPS)
    }

    /// Number of finger segments, 0 or 40 (MVN 2019 and later; 01/02/03 only).
    pub fn fingers(&self) -> u8 {
        self.byte(field::FINGERS)
    }

    /// The payload size field.
    pub fn payload_size(&self) -> u16 {
        u16_at(self.buffer.as_ref(), field::PAYLOAD_SIZE)
    }

    /// The payload: the header's payload size worth of bytes after the
    /// header (everything after the header when that size is 0).
    pub fn payload(&self) -> &[u8] {
        payload_of(self.buffer.as_ref())
    }
}

impl<'a> Datagram<&'a [u8]> {
    /// The payload, borrowed for the buffer's lifetime.
    pub fn payload_slice(&self) -> &'a [u8] {
        payload_of(self.buffer)
    }
}

fn payload_of(b: &[u8]) -> &[u8] {
    let rest = b.get(HEADER_LEN..).unwrap_or(&[]);
    match usize::from(u16_at(b, field::PAYLOAD_SIZE)) {
        0 => rest,
        n => rest.get(..n).unwrap_or(rest),
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Datagram<T> {
    fn set_byte(&mut self, at: usize, v: u8) {
        put(self.buffer.as_mut(), at, &[v]);
    }

    /// Writes the magic.
    pub fn set_magic(&mut self) {
        put(self.buffer.as_mut(), field::MAGIC, &MAGIC);
    }

    /// Sets the message type.
    pub fn set_message_type(&mut self, t: MessageType) {
        put(self.buffer.as_mut(), field::MESSAGE_TYPE, &t.code());
    }

    /// Sets the sample counter.
    pub fn set_sample_counter(&mut self, v: u32) {
        put(
            self.buffer.as_mut(),
            field::SAMPLE_COUNTER,
            &v.to_be_bytes(),
        );
    }

    /// Sets the datagram counter.
    pub fn set_datagram_counter(&mut self, v: DatagramCounter) {
        self.set_byte(field::DATAGRAM_COUNTER, v.to_byte());
    }

    /// Sets the item count.
    pub fn set_item_count(&mut self, v: u8) {
        self.set_byte(field::ITEM_COUNT, v);
    }

    /// Sets the time code (ms).
    pub fn set_time_code(&mut self, v: u32) {
        put(self.buffer.as_mut(), field::TIME_CODE, &v.to_be_bytes());
    }

    /// Sets the character ID.
    pub fn set_character_id(&mut self, v: u8) {
        self.set_byte(field::CHARACTER_ID, v);
    }

    /// Sets the segment counts (body, props, fingers) and clears the reserved bytes.
    pub fn set_counts(&mut self, body: u8, props: u8, fingers: u8) {
        self.set_byte(field::BODY_SEGMENTS, body);
        self.set_byte(field::PROPS, props);
        self.set_byte(field::FINGERS, fingers);
        put(self.buffer.as_mut(), field::RESERVED, &[0, 0]);
    }

    /// Sets the payload size.
    pub fn set_payload_size(&mut self, v: u16) {
        put(self.buffer.as_mut(), field::PAYLOAD_SIZE, &v.to_be_bytes());
    }

    /// The bytes after the header, for writing a payload.
    pub fn payload_mut(&mut self) -> &mut [u8] {
        self.buffer
            .as_mut()
            .get_mut(HEADER_LEN..)
            .unwrap_or(&mut [])
    }
}

/// The header as plain values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Header {
    /// Message type.
    pub message_type: MessageType,
    /// Sample counter (+1 per sampled frame sent; not a time code).
    pub sample_counter: u32,
    /// Part index and last-part flag.
    pub datagram_counter: DatagramCounter,
    /// Items in this datagram.
    pub item_count: u8,
    /// Milliseconds since the MVN clock started.
    pub time_code: u32,
    /// Character (avatar) ID.
    pub character_id: u8,
    /// Body segments (23 in practice).
    pub body_segments: u8,
    /// Props, 0–4.
    pub props: u8,
    /// Finger segments, 0 or 40.
    pub fingers: u8,
}

impl Header {
    /// Reads the header of a checked datagram.
    pub fn parse<T: AsRef<[u8]>>(d: &Datagram<T>) -> Self {
        Self {
            message_type: d.message_type(),
            sample_counter: d.sample_counter(),
            datagram_counter: d.datagram_counter(),
            item_count: d.item_count(),
            time_code: d.time_code(),
            character_id: d.character_id(),
            body_segments: d.body_segments(),
            props: d.props(),
            fingers: d.fingers(),
        }
    }

    /// Writes the header with `payload_len` as the payload size.
    ///
    /// Fails with [`Error::BufferTooSmall`] if `buf` is shorter than
    /// [`HEADER_LEN`], and with [`Error::TooLarge`] if `payload_len` exceeds
    /// 65535.
    pub fn emit(&self, payload_len: usize, buf: &mut [u8]) -> Result<(), Error> {
        if buf.len() < HEADER_LEN {
            return Err(Error::BufferTooSmall {
                needed: HEADER_LEN,
                available: buf.len(),
            });
        }
        let size = u16::try_from(payload_len).map_err(|_| Error::TooLarge)?;
        let mut d = Datagram::new_unchecked(buf);
        d.set_magic();
        d.set_message_type(self.message_type);
        d.set_sample_counter(self.sample_counter);
        d.set_datagram_counter(self.datagram_counter);
        d.set_item_count(self.item_count);
        d.set_time_code(self.time_code);
        d.set_character_id(self.character_id);
        d.set_counts(self.body_segments, self.props, self.fingers);
        d.set_payload_size(size);
        Ok(())
    }
}
