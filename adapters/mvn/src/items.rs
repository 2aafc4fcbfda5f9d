//! Fixed-size items (fact sheet §4.1–4.3, §4.6, §4.7, §4.9, §4.10) and the
//! zero-copy iterator over them.
//!
//! Every item starts with one or two big-endian `i32` IDs followed only by
//! big-endian IEEE-754 `f32`s, so one [`Item`] trait describes them all:
//! its size, the offset of its first float, and how to read and write it.

use core::marker::PhantomData;

use crate::bytes::{f32s_at, i32_at, put, put_f32s};
use crate::header::MessageType;

/// A fixed-size item of a message type.
pub trait Item: Copy + Sized {
    /// The message type whose payload is a list of these.
    const TYPE: MessageType;
    /// Bytes per item.
    const SIZE: usize;
    /// Offset of the first float; every byte from there to `SIZE` is a float.
    const FLOATS_AT: usize;
    /// Reads an item from `b` (at least `SIZE` bytes long; shorter reads zeros).
    fn read(b: &[u8]) -> Self;
    /// Writes the item into `b` (at least `SIZE` bytes long; shorter writes nothing).
    fn write(&self, b: &mut [u8]);
}

/// Type 01: a segment pose as position and Euler angles, Y-up (§4.1).
///
/// Positions are centimetres (disagreement D4 of the fact sheet); the Euler
/// sequence is not published (§13.1), so the angles are returned as sent.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EulerPose {
    /// Segment ID (§5).
    pub segment: i32,
    /// Position x, y, z in the Y-up frame (cm).
    pub position_cm: [f32; 3],
    /// Rotation about x, y, z (deg).
    pub rotation_deg: [f32; 3],
}

impl Item for EulerPose {
    const TYPE: MessageType = MessageType::PoseEuler;
    const SIZE: usize = 28;
    const FLOATS_AT: usize = 4;
    fn read(b: &[u8]) -> Self {
        Self {
            segment: i32_at(b, 0),
            position_cm: f32s_at(b, 4),
            rotation_deg: f32s_at(b, 16),
        }
    }
    fn write(&self, b: &mut [u8]) {
        put(b, 0, &self.segment.to_be_bytes());
        put_f32s(b, 4, &self.position_cm);
        put_f32s(b, 16, &self.rotation_deg);
    }
}

/// Type 02: a segment pose as position and quaternion, Z-up (§4.2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuatPose {
    /// Segment ID (§5): body 1–23, then props, then fingers.
    pub segment: i32,
    /// Global position x, y, z (m).
    pub position: [f32; 3],
    /// Global orientation, `[w, x, y, z]`, unit norm, sign not fixed.
    pub orientation: [f32; 4],
}

impl Item for QuatPose {
    const TYPE: MessageType = MessageType::PoseQuaternion;
    const SIZE: usize = 32;
    const FLOATS_AT: usize = 4;
    fn read(b: &[u8]) -> Self {
        Self {
            segment: i32_at(b, 0),
            position: f32s_at(b, 4),
            orientation: f32s_at(b, 16),
        }
    }
    fn write(&self, b: &mut [u8]) {
        put(b, 0, &self.segment.to_be_bytes());
        put_f32s(b, 4, &self.position);
        put_f32s(b, 16, &self.orientation);
    }
}

/// Type 03: a point position, Y-up (§4.3).
///
/// The ID is kept raw: the fact sheet cannot settle whether it is
/// `256 × segment + point` or `100 × segment + point` (D5).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointPosition {
    /// Point ID, as sent.
    pub id: i32,
    /// Position x, y, z in the Y-up frame (cm).
    pub position_cm: [f32; 3],
}

impl Item for PointPosition {
    const TYPE: MessageType = MessageType::PointPositions;
    const SIZE: usize = 16;
    const FLOATS_AT: usize = 4;
    fn read(b: &[u8]) -> Self {
        Self {
            id: i32_at(b, 0),
            position_cm: f32s_at(b, 4),
        }
    }
    fn write(&self, b: &mut [u8]) {
        put(b, 0, &self.id.to_be_bytes());
        put_f32s(b, 4, &self.position_cm);
    }
}

/// Type 20: one joint's angles (§4.6).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointAngle {
    /// Parent connection point: `256 × segment ID + local point`.
    pub parent: i32,
    /// Child connection point: `256 × segment ID + local point`.
    pub child: i32,
    /// Rotation about x, y, z of the ISB ZXY decomposition (deg):
    /// x abduction/adduction or lateral bending, y axial rotation, z flexion.
    pub angles_deg: [f32; 3],
}

impl Item for JointAngle {
    const TYPE: MessageType = MessageType::JointAngles;
    const SIZE: usize = 20;
    const FLOATS_AT: usize = 8;
    fn read(b: &[u8]) -> Self {
        Self {
            parent: i32_at(b, 0),
            child: i32_at(b, 4),
            angles_deg: f32s_at(b, 8),
        }
    }
    fn write(&self, b: &mut [u8]) {
        put(b, 0, &self.parent.to_be_bytes());
        put(b, 4, &self.child.to_be_bytes());
        put_f32s(b, 8, &self.angles_deg);
    }
}

/// Type 21: linear kinematics of a segment, global Z-up (§4.7).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearKinematics {
    /// Segment ID.
    pub segment: i32,
    /// Position (m).
    pub position: [f32; 3],
    /// Velocity (m/s).
    pub velocity: [f32; 3],
    /// Acceleration (m/s²).
    pub acceleration: [f32; 3],
}

impl Item for LinearKinematics {
    const TYPE: MessageType = MessageType::LinearKinematics;
    const SIZE: usize = 40;
    const FLOATS_AT: usize = 4;
    fn read(b: &[u8]) -> Self {
        Self {
            segment: i32_at(b, 0),
            position: f32s_at(b, 4),
            velocity: f32s_at(b, 16),
            acceleration: f32s_at(b, 28),
        }
    }
    fn write(&self, b: &mut [u8]) {
        put(b, 0, &self.segment.to_be_bytes());
        put_f32s(b, 4, &self.position);
        put_f32s(b, 16, &self.velocity);
        put_f32s(b, 28, &self.acceleration);
    }
}

/// Type 22: angular kinematics of a segment, global Z-up (§4.9).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AngularKinematics {
    /// Segment ID.
    pub segment: i32,
    /// Orientation `[w, x, y, z]`.
    pub orientation: [f32; 4],
    /// Angular velocity (rad/s; D6 of the fact sheet).
    pub angular_velocity: [f32; 3],
    /// Angular acceleration (rad/s²).
    pub angular_acceleration: [f32; 3],
}

impl Item for AngularKinematics {
    const TYPE: MessageType = MessageType::AngularKinematics;
    const SIZE: usize = 44;
    const FLOATS_AT: usize = 4;
    fn read(b: &[u8]) -> Self {
        Self {
            segment: i32_at(b, 0),
            orientation: f32s_at(b, 4),
            angular_velocity: f32s_at(b, 20),
            angular_acceleration: f32s_at(b, 32),
        }
    }
    fn write(&self, b: &mut [u8]) {
        put(b, 0, &self.segment.to_be_bytes());
        put_f32s(b, 4, &self.orientation);
        put_f32s(b, 20, &self.angular_velocity);
        put_f32s(b, 32, &self.angular_acceleration);
    }
}

/// Type 23: one motion tracker, 68 bytes (§4.10; D1: not the spec's 44).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackerKinematics {
    /// ID of the segment carrying the tracker.
    pub segment: i32,
    /// Sensor orientation `[w, x, y, z]`, global.
    pub orientation: [f32; 4],
    /// Free acceleration (gravity removed), global (m/s²).
    pub free_acceleration: [f32; 3],
    /// Acceleration, sensor-local (m/s²).
    pub acceleration: [f32; 3],
    /// Angular velocity, sensor-local (rad/s).
    pub angular_velocity: [f32; 3],
    /// Magnetic field, sensor-local (a.u.).
    pub magnetic_field: [f32; 3],
}

impl Item for TrackerKinematics {
    const TYPE: MessageType = MessageType::TrackerKinematics;
    const SIZE: usize = 68;
    const FLOATS_AT: usize = 4;
    fn read(b: &[u8]) -> Self {
        Self {
            segment: i32_at(b, 0),
            orientation: f32s_at(b, 4),
            free_acceleration: f32s_at(b, 20),
            acceleration: f32s_at(b, 32),
            angular_velocity: f32s_at(b, 44),
            magnetic_field: f32s_at(b, 56),
        }
    }
    fn write(&self, b: &mut [u8]) {
        put(b, 0, &self.segment.to_be_bytes());
        put_f32s(b, 4, &self.orientation);
        put_f32s(b, 20, &self.free_acceleration);
        put_f32s(b, 32, &self.acceleration);
        put_f32s(b, 44, &self.angular_velocity);
        put_f32s(b, 56, &self.magnetic_field);
    }
}

/// A zero-copy iterator over the items of a validated payload.
///
/// Built by [`crate::Message::parse`], which has checked the length and that
/// every float is finite, so each step is a plain big-endian read.
#[derive(Clone, Debug, PartialEq)]
pub struct Items<'a, I> {
    bytes: &'a [u8],
    _item: PhantomData<I>,
}

impl<'a, I: Item> Items<'a, I> {
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Self {
            bytes,
            _item: PhantomData,
        }
    }

    /// Number of items left.
    pub fn len(&self) -> usize {
        self.bytes.len() / I::SIZE
    }

    /// Whether no items are left.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Item `i`, without advancing.
    pub fn get(&self, i: usize) -> Option<I> {
        let at = i.checked_mul(I::SIZE)?;
        self.bytes.get(at..at.checked_add(I::SIZE)?).map(I::read)
    }

    /// The raw bytes of the remaining items.
    pub fn as_bytes(&self) -> &'a [u8] {
        self.bytes
    }
}

impl<I: Item> Iterator for Items<'_, I> {
    type Item = I;

    fn next(&mut self) -> Option<I> {
        if self.bytes.len() < I::SIZE {
            return None;
        }
        let (head, rest) = self.bytes.split_at(I::SIZE);
        self.bytes = rest;
        Some(I::read(head))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.len(), Some(self.len()))
    }
}

impl<I: Item> ExactSizeIterator for Items<'_, I> {}

/// Bytes per item of a fixed-size item type (01, 02, 03, 20–23); `None`
/// for the other types.
pub fn item_size(message_type: MessageType) -> Option<usize> {
    Some(match message_type {
        MessageType::PoseEuler => EulerPose::SIZE,
        MessageType::PoseQuaternion => QuatPose::SIZE,
        MessageType::PointPositions => PointPosition::SIZE,
        MessageType::JointAngles => JointAngle::SIZE,
        MessageType::LinearKinematics => LinearKinematics::SIZE,
        MessageType::AngularKinematics => AngularKinematics::SIZE,
        MessageType::TrackerKinematics => TrackerKinematics::SIZE,
        _ => return None,
    })
}
