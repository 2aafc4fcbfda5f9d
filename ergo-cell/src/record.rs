//! A fixed-size binary record of one step's [`Inputs`], so that a run can be
//! recorded on the host and replayed through the cycle anywhere — on the
//! board too — to the same decisions.
//!
//! Layout ([`RECORD_LEN`] bytes, little-endian, floats as `f32`):
//!
//! | bytes | field |
//! |---|---|
//! | 0..8 | `now`, µs (`u64`) |
//! | 8..36 | robot `q`, 7 × `f32` (rad) |
//! | 36..64 | robot `tau_ext`, 7 × `f32` (N·m) |
//! | 64 | link: 0 monitoring, 1 commanding, 2 degraded |
//! | 65 | grip: 0 open, 1 moving, 2 holding, 3 fault |
//! | 66 | tool hand: 0 none, 1 left, 2 right |
//! | 67 | body: bit 0 present, bit 1 left posture, bit 2 right posture |
//! | 68 | body character |
//! | 69..72 | zero |
//! | 72..80 | body `received`, µs (`u64`) |
//! | 80..128 | left posture: base position (3), orientation `i j k w` (4), joints (5), `f32` |
//! | 128..176 | right posture, the same |
//!
//! Floats are stored in single precision whatever the scalar of the cell,
//! so an `f32` and an `f64` replay of one record file see the same numbers.

use ergo_core::Real;
use ergo_core::body::Side;
use ergo_core::body::kinematics::Posture;
use ergo_core::robot::task::GripState;
use ergo_core::time::Instant;
use nalgebra::{Quaternion, SVector, UnitQuaternion, Vector3};

use crate::io::{BODY_JOINTS, BodyInput, Inputs, Link, ROBOT_JOINTS, RobotInput};

/// Bytes per record.
pub const RECORD_LEN: usize = 176;

/// A record that does not decode, by the byte that is wrong.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordError {
    /// The link code at byte 64.
    Link(u8),
    /// The grip code at byte 65.
    Grip(u8),
    /// The tool code at byte 66.
    Tool(u8),
    /// Unknown bits in the body flags at byte 67.
    BodyFlags(u8),
}

impl core::fmt::Display for RecordError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RecordError::Link(c) => write!(f, "unknown link code {c}"),
            RecordError::Grip(c) => write!(f, "unknown grip code {c}"),
            RecordError::Tool(c) => write!(f, "unknown tool code {c}"),
            RecordError::BodyFlags(c) => write!(f, "unknown body flags {c:#04x}"),
        }
    }
}

impl core::error::Error for RecordError {}

fn to_f32<T: Real>(x: T) -> f32 {
    nalgebra::try_convert::<T, f64>(x).unwrap_or(f64::NAN) as f32
}

fn from_f32<T: Real>(x: f32) -> T {
    ergo_core::real(f64::from(x))
}

/// Writes `values` as `f32`s from byte `at`.
fn put_floats<T: Real>(out: &mut [u8; RECORD_LEN], at: usize, values: impl Iterator<Item = T>) {
    let chunks = out
        .get_mut(at..)
        .into_iter()
        .flat_map(|s| s.chunks_exact_mut(4));
    for (chunk, v) in chunks.zip(values) {
        chunk.copy_from_slice(&to_f32(v).to_le_bytes());
    }
}

/// The `f32` at byte `at`.
fn float<T: Real>(bytes: &[u8; RECORD_LEN], at: usize) -> T {
    let mut b = [0u8; 4];
    if let Some(s) = bytes.get(at..at + 4) {
        b.copy_from_slice(s);
    }
    from_f32(f32::from_le_bytes(b))
}

fn u64_at(bytes: &[u8; RECORD_LEN], at: usize) -> u64 {
    let mut b = [0u8; 8];
    if let Some(s) = bytes.get(at..at + 8) {
        b.copy_from_slice(s);
    }
    u64::from_le_bytes(b)
}

fn posture_floats<T: Real>(p: &Posture<T, BODY_JOINTS>) -> impl Iterator<Item = T> + '_ {
    let o = p.orientation.quaternion();
    p.position
        .iter()
        .copied()
        .chain([o.i, o.j, o.k, o.w])
        .chain(p.q.iter().copied())
}

fn posture_at<T: Real>(bytes: &[u8; RECORD_LEN], at: usize) -> Posture<T, BODY_JOINTS> {
    let f = |i: usize| float::<T>(bytes, at + 4 * i);
    Posture {
        position: Vector3::new(f(0), f(1), f(2)),
        orientation: UnitQuaternion::new_unchecked(Quaternion::new(f(6), f(3), f(4), f(5))),
        q: SVector::from_fn(|i, _| f(7 + i)),
    }
}

/// The record of `inputs`.
pub fn encode<T: Real>(inputs: &Inputs<T>) -> [u8; RECORD_LEN] {
    let mut out = [0u8; RECORD_LEN];
    out[0..8].copy_from_slice(&inputs.now.total_micros().to_le_bytes());
    put_floats(&mut out, 8, inputs.robot.q.iter().copied());
    put_floats(&mut out, 36, inputs.robot.tau_ext.iter().copied());
    out[64] = match inputs.robot.link {
        Link::Monitoring => 0,
        Link::Commanding => 1,
        Link::Degraded => 2,
    };
    out[65] = match inputs.grip {
        GripState::Open => 0,
        GripState::Moving => 1,
        GripState::Holding => 2,
        GripState::Fault => 3,
    };
    out[66] = match inputs.tool {
        None => 0,
        Some(Side::Left) => 1,
        Some(Side::Right) => 2,
    };
    if let Some(b) = &inputs.body {
        let [left, right] = &b.sides;
        out[67] = 1 | u8::from(left.is_some()) << 1 | u8::from(right.is_some()) << 2;
        out[68] = b.character;
        out[72..80].copy_from_slice(&b.received.total_micros().to_le_bytes());
        for (at, p) in [(80, left), (128, right)] {
            if let Some(p) = p {
                put_floats(&mut out, at, posture_floats(p));
            }
        }
    }
    out
}

/// The inputs of a record.
pub fn decode<T: Real>(bytes: &[u8; RECORD_LEN]) -> Result<Inputs<T>, RecordError> {
    let link = match bytes[64] {
        0 => Link::Monitoring,
        1 => Link::Commanding,
        2 => Link::Degraded,
        c => return Err(RecordError::Link(c)),
    };
    let grip = match bytes[65] {
        0 => GripState::Open,
        1 => GripState::Moving,
        2 => GripState::Holding,
        3 => GripState::Fault,
        c => return Err(RecordError::Grip(c)),
    };
    let tool = match bytes[66] {
        0 => None,
        1 => Some(Side::Left),
        2 => Some(Side::Right),
        c => return Err(RecordError::Tool(c)),
    };
    let flags = bytes[67];
    if flags & !0b111 != 0 || (flags != 0 && flags & 1 == 0) {
        return Err(RecordError::BodyFlags(flags));
    }
    let side = |bit: u8, at: usize| (flags & bit != 0).then(|| posture_at(bytes, at));
    let body = (flags & 1 != 0).then(|| BodyInput {
        character: bytes[68],
        received: Instant::from_micros(u64_at(bytes, 72)),
        sides: [side(2, 80), side(4, 128)],
    });
    Ok(Inputs {
        now: Instant::from_micros(u64_at(bytes, 0)),
        robot: RobotInput {
            q: SVector::<T, ROBOT_JOINTS>::from_fn(|i, _| float(bytes, 8 + 4 * i)),
            tau_ext: SVector::from_fn(|i, _| float(bytes, 36 + 4 * i)),
            link,
        },
        body,
        grip,
        tool,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs() -> Inputs<f64> {
        let posture = |s: f64| Posture {
            position: Vector3::new(0.1, -0.2 * s, 0.95),
            orientation: UnitQuaternion::from_euler_angles(0.01, 0.02, 0.3 * s),
            q: SVector::from_fn(|i, _| 0.1 * i as f64 * s),
        };
        Inputs {
            now: Instant::from_micros(12_345_678),
            robot: RobotInput {
                q: SVector::from_fn(|i, _| 0.25 * i as f64 - 0.5),
                tau_ext: SVector::from_fn(|i, _| i as f64),
                link: Link::Degraded,
            },
            body: Some(BodyInput {
                character: 3,
                received: Instant::from_micros(12_340_000),
                sides: [None, Some(posture(1.0))],
            }),
            grip: GripState::Holding,
            tool: Some(Side::Right),
        }
    }

    #[test]
    fn a_record_round_trips_to_single_precision() {
        let i = inputs();
        let back: Inputs<f64> = decode(&encode(&i)).expect("decodes");
        assert_eq!(back.now, i.now);
        assert_eq!(back.robot.link, i.robot.link);
        assert_eq!((back.grip, back.tool), (i.grip, i.tool));
        assert!((back.robot.q - i.robot.q).amax() < 1e-7);
        let (b, w) = (back.body.expect("body"), i.body.expect("body"));
        assert_eq!((b.character, b.received), (w.character, w.received));
        assert_eq!(b.sides[0], None);
        let (p, q) = (b.sides[1].expect("right"), w.sides[1].expect("right"));
        assert!((p.q - q.q).amax() < 1e-6 && (p.position - q.position).amax() < 1e-7);
        assert!(p.orientation.angle_to(&q.orientation) < 1e-6);
        // Single precision is a fixed point: a second trip changes nothing.
        assert_eq!(encode(&back), encode(&i));
        let f: Inputs<f32> = decode(&encode(&i)).expect("decodes in f32");
        assert_eq!(encode(&f), encode(&i));
    }

    #[test]
    fn bad_codes_are_named() {
        let good = encode(&inputs());
        for (at, value, err) in [
            (64, 3, RecordError::Link(3)),
            (65, 9, RecordError::Grip(9)),
            (66, 4, RecordError::Tool(4)),
            (67, 0b1000, RecordError::BodyFlags(0b1000)),
            (67, 0b0100, RecordError::BodyFlags(0b0100)),
        ] {
            let mut r = good;
            r[at] = value;
            assert_eq!(decode::<f64>(&r), Err(err));
        }
    }
}
