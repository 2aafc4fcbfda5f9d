//! Whole datagrams: header plus a typed payload, parsed and emitted.
//!
//! [`Message::parse`] checks a datagram completely — header, payload size,
//! item count against the payload, every float finite, every string — and
//! returns a typed view that borrows the buffer; its item iterators then
//! cannot fail. [`Message::emit`] writes the same representation back, so
//! the simulated suit and the tests use the receiver's own layout code.

use crate::bytes::{check_finite, put};
use crate::com::CenterOfMass;
use crate::error::Error;
use crate::header::{Datagram, HEADER_LEN, Header, MessageType};
use crate::items::{
    AngularKinematics, EulerPose, Item, Items, JointAngle, LinearKinematics, PointPosition,
    QuatPose, TrackerKinematics,
};
use crate::meta::MetaData;
use crate::scaling::Scaling;
use crate::timecode::TimeCode;

/// A typed payload.
///
/// Equality compares the decoded values (for item lists: their bytes, which
/// are finite after parsing).
///
/// Fixed-size item lists are [`Items`] iterators over the datagram's bytes;
/// to emit a list of item values use [`Message::emit_items`].
#[derive(Clone, Debug, PartialEq)]
pub enum Body<'a> {
    /// Type 01.
    PoseEuler(Items<'a, EulerPose>),
    /// Type 02.
    PoseQuaternion(Items<'a, QuatPose>),
    /// Type 03.
    PointPositions(Items<'a, PointPosition>),
    /// Type 12.
    MetaData(MetaData<'a>),
    /// Type 13.
    Scaling(Scaling<'a>),
    /// Type 20.
    JointAngles(Items<'a, JointAngle>),
    /// Type 21.
    LinearKinematics(Items<'a, LinearKinematics>),
    /// Type 22.
    AngularKinematics(Items<'a, AngularKinematics>),
    /// Type 23.
    TrackerKinematics(Items<'a, TrackerKinematics>),
    /// Type 24.
    CenterOfMass(CenterOfMass),
    /// Type 25.
    TimeCode(TimeCode),
    /// A type this crate does not decode: the raw payload, skipped by its size.
    Unknown(&'a [u8]),
}

/// A parsed datagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Message<'a> {
    /// The header.
    pub header: Header,
    /// The payload.
    pub body: Body<'a>,
}

fn items<'a, I: Item>(header: &Header, payload: &'a [u8]) -> Result<Items<'a, I>, Error> {
    let count = header.item_count;
    if usize::from(count) * I::SIZE != payload.len() {
        return Err(Error::ItemCount {
            count,
            item_size: I::SIZE,
            payload: payload.len(),
        });
    }
    let floats = (I::SIZE - I::FLOATS_AT) / 4;
    for start in (0..payload.len()).step_by(I::SIZE) {
        check_finite(payload, start + I::FLOATS_AT, floats)
            .map_err(|offset| Error::NonFinite { offset })?;
    }
    Ok(Items::new(payload))
}

impl<'a> Message<'a> {
    /// Checks and parses one datagram.
    ///
    /// Never panics; every malformed input gives an [`Error`] naming what
    /// was wrong. Unknown message types parse to [`Body::Unknown`].
    pub fn parse(datagram: &'a [u8]) -> Result<Self, Error> {
        let d = Datagram::new_checked(datagram)?;
        let header = Header::parse(&d);
        let payload = d.payload_slice();
        let h = &header;
        let body = match header.message_type {
            MessageType::PoseEuler => Body::PoseEuler(items(h, payload)?),
            MessageType::PoseQuaternion => Body::PoseQuaternion(items(h, payload)?),
            MessageType::PointPositions => Body::PointPositions(items(h, payload)?),
            MessageType::MetaData => Body::MetaData(MetaData::parse(payload)?),
            MessageType::Scaling => Body::Scaling(Scaling::parse(payload)?),
            MessageType::JointAngles => Body::JointAngles(items(h, payload)?),
            MessageType::LinearKinematics => Body::LinearKinematics(items(h, payload)?),
            MessageType::AngularKinematics => Body::AngularKinematics(items(h, payload)?),
            MessageType::TrackerKinematics => Body::TrackerKinematics(items(h, payload)?),
            MessageType::CenterOfMass => Body::CenterOfMass(CenterOfMass::parse(payload)?),
            MessageType::TimeCode => Body::TimeCode(TimeCode::parse(payload)?),
            MessageType::Unknown(_) => Body::Unknown(payload),
        };
        Ok(Self { header, body })
    }

    /// Writes a datagram carrying `items` into `buf` and returns its length
    /// ([`HEADER_LEN`] + items × size). The header's message type and item
    /// count are taken from the items; its other fields are written as given.
    pub fn emit_items<I: Item>(
        header: &Header,
        items: &[I],
        buf: &mut [u8],
    ) -> Result<usize, Error> {
        let count = u8::try_from(items.len()).map_err(|_| Error::TooLarge)?;
        let len = items.len() * I::SIZE;
        let out = frame(header, I::TYPE, count, len, buf)?;
        write_items(items, out);
        Ok(HEADER_LEN + len)
    }

    /// Writes a datagram with a typed payload and returns its length. For the
    /// variable-layout types (12, 13, 24, 25) and unknown ones the header's
    /// item count is written as given (the fact sheet leaves it unspecified;
    /// the Xsens sample SDK uses 1); for item lists it is their length.
    pub fn emit_single(header: &Header, body: &Body<'_>, buf: &mut [u8]) -> Result<usize, Error> {
        let (t, len) = match body {
            Body::MetaData(m) => (MessageType::MetaData, m.buffer_len()),
            Body::Scaling(s) => (MessageType::Scaling, s.buffer_len()),
            Body::CenterOfMass(c) => (MessageType::CenterOfMass, c.buffer_len()),
            Body::TimeCode(_) => (MessageType::TimeCode, TimeCode::LEN),
            Body::Unknown(raw) => (header.message_type, raw.len()),
            Body::PoseEuler(i) => return Self::emit_raw::<EulerPose>(header, i, buf),
            Body::PoseQuaternion(i) => return Self::emit_raw::<QuatPose>(header, i, buf),
            Body::PointPositions(i) => return Self::emit_raw::<PointPosition>(header, i, buf),
            Body::JointAngles(i) => return Self::emit_raw::<JointAngle>(header, i, buf),
            Body::LinearKinematics(i) => return Self::emit_raw::<LinearKinematics>(header, i, buf),
            Body::AngularKinematics(i) => {
                return Self::emit_raw::<AngularKinematics>(header, i, buf);
            }
            Body::TrackerKinematics(i) => {
                return Self::emit_raw::<TrackerKinematics>(header, i, buf);
            }
        };
        let out = frame(header, t, header.item_count, len, buf)?;
        match body {
            Body::MetaData(m) => m.write(out),
            Body::Scaling(s) => s.write(out),
            Body::CenterOfMass(c) => c.write(out),
            Body::TimeCode(tc) => tc.write(out),
            Body::Unknown(raw) => put(out, 0, raw),
            _ => {}
        }
        Ok(HEADER_LEN + len)
    }

    fn emit_raw<I: Item>(
        header: &Header,
        items: &Items<'_, I>,
        buf: &mut [u8],
    ) -> Result<usize, Error> {
        let count = u8::try_from(items.len()).map_err(|_| Error::TooLarge)?;
        let raw = items.as_bytes();
        let out = frame(header, I::TYPE, count, raw.len(), buf)?;
        put(out, 0, raw);
        Ok(HEADER_LEN + raw.len())
    }

    /// Writes this message back into `buf` (the inverse of [`Message::parse`]).
    pub fn emit(&self, buf: &mut [u8]) -> Result<usize, Error> {
        Self::emit_single(&self.header, &self.body, buf)
    }

    /// Length of the datagram [`Message::emit`] writes.
    pub fn buffer_len(&self) -> usize {
        HEADER_LEN
            + match &self.body {
                Body::PoseEuler(i) => i.as_bytes().len(),
                Body::PoseQuaternion(i) => i.as_bytes().len(),
                Body::PointPositions(i) => i.as_bytes().len(),
                Body::JointAngles(i) => i.as_bytes().len(),
                Body::LinearKinematics(i) => i.as_bytes().len(),
                Body::AngularKinematics(i) => i.as_bytes().len(),
                Body::TrackerKinematics(i) => i.as_bytes().len(),
                Body::MetaData(m) => m.buffer_len(),
                Body::Scaling(s) => s.buffer_len(),
                Body::CenterOfMass(c) => c.buffer_len(),
                Body::TimeCode(_) => TimeCode::LEN,
                Body::Unknown(raw) => raw.len(),
            }
    }
}

/// Writes `items` back to back into `out` (which must hold them all).
pub fn write_items<I: Item>(items: &[I], out: &mut [u8]) {
    for (item, chunk) in items.iter().zip(out.chunks_exact_mut(I::SIZE)) {
        item.write(chunk);
    }
}

/// Writes the header of a datagram of `payload_len` bytes and returns the
/// payload slice, exactly `payload_len` long.
fn frame<'b>(
    header: &Header,
    t: MessageType,
    count: u8,
    payload_len: usize,
    buf: &'b mut [u8],
) -> Result<&'b mut [u8], Error> {
    if payload_len > usize::from(u16::MAX) {
        return Err(Error::TooLarge);
    }
    let needed = HEADER_LEN + payload_len;
    let available = buf.len();
    let out = buf
        .get_mut(..needed)
        .ok_or(Error::BufferTooSmall { needed, available })?;
    let h = Header {
        message_type: t,
        item_count: count,
        ..*header
    };
    h.emit(payload_len, out)?;
    Ok(out.get_mut(HEADER_LEN..).unwrap_or(&mut []))
}
