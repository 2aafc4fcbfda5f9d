//! A simulated Xsens MVN suit: scripted workers streamed over UDP in the
//! MXTP format of `protocols/mvn.md`, with fault injection.
//!
//! Each [`Character`] is ergo-core's `whole_body` model driven by a script
//! (posture as a function of time). Per sample the suit emits, per
//! character: segment poses (02, §4.2), joint angles (20, §4.6), linear
//! segment kinematics (21, §4.7), the centre of mass (24, 36-byte form,
//! §4.11) and the time code (25, §4.12), with meta data (12, §4.5) every
//! `meta_every` samples; optional props and finger segments (§5) and the
//! split form of type 02 (§1). All bytes come from `ergo-mvn`'s emitters.
//!
//! What the simulated stream contains:
//! - Segment orientations are the world orientations of the ergo links the
//!   segments ride on (pelvis and L5 on the base; L3 to head and both
//!   shoulders on the trunk; upper arm, forearm and hand, upper leg, lower
//!   leg, foot and toe on their limb links), and segment origins are the
//!   joint centres (pelvis: Σ0; hand: the grip point; toe: the toe point;
//!   spine points evenly between the lumbar joint and the shoulder line).
//!   Props and fingers are rigid with the hand.
//! - The CoM of type 24 is ergo-core's model CoM (`Kinematics::com`);
//!   velocities and accelerations (21, 24) are central differences of the
//!   script over ±1 ms.
//! - Type-20 angles of the joints ergo models are its joint angles in the
//!   convention of `ergo_mvn::mapping` (`(x, y, z)` = second, third, first
//!   joint of the group, in degrees); the other joints get the ZXY
//!   decomposition of the simulated relative segment rotation about
//!   (lateral, anterior, vertical) axes, zero for segments that are rigid
//!   in the model; `Vertical_Pelvis` and `Vertical_T8` decompose the world
//!   orientation.
//!
//! Faults come from the shared vocabulary of [`faults`](crate::faults):
//! the value faults of [`Suit::set_faults`] act on one segment position
//! (types 02 and 21) per character and sample before encoding; loss,
//! delay, duplication, reordering, corruption, truncation and a stalled
//! stream act on the datagrams in a [`Link`], in the caller's time. In
//! virtual time the caller samples the suit, sends the datagrams into the
//! link and takes out what is due; [`Streamer`] does the same on the
//! machine's clock over UDP.
//!
//! ```
//! use ergo_core::body::anthropometry::{Anthropometry, Sex};
//! use ergo_core::body::kinematics::Posture;
//! use ergo_core::time::Instant;
//! use ergo_hal_sim::faults::Faults;
//! use ergo_hal_sim::link::Link;
//! use ergo_hal_sim::suit::{Character, Suit, SuitConfig, scripts};
//!
//! let a = Anthropometry::de_leva(Sex::Female, 60.0, 1.65)?;
//! let mut suit = Suit::new(SuitConfig {
//!     rate_hz: 60.0,
//!     characters: vec![Character {
//!         id: 0,
//!         name: "worker".into(),
//!         anthropometry: a,
//!         script: scripts::lifting(&a, 2.0),
//!         props: 0,
//!         fingers: false,
//!     }],
//!     split_items: None,
//!     meta_every: 0,
//!     start_of_day_ms: 0,
//! })?;
//! let mut link = Link::new(Faults { loss: 0.5, seed: 3, ..Faults::default() });
//! let mut received = 0;
//! for k in 0..10 {
//!     let t = f64::from(k) * suit.period();
//!     let now = Instant::from_micros((t * 1e6).round() as u64);
//!     // The caller's own posture for this sample (here: the zero posture).
//!     for d in suit.sample_with(t, |_id, _t| Posture::zero())? {
//!         link.send(now, d);
//!     }
//!     while let Some(_datagram) = link.recv(now) {
//!         received += 1;
//!     }
//! }
//! assert_eq!(received, link.counts().delivered);
//! assert_eq!(link.counts().sent, 50); // five datagrams per sample
//! assert!(received < 50);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

use ergo_core::body::Side;
use ergo_core::body::anthropometry::Anthropometry;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::{BodyModel, LinkId};
use ergo_core::body::presets::whole_body;
use ergo_core::time::Instant;
use ergo_mvn::mapping::{WHOLE_BODY, decompose};
use ergo_mvn::reassembly::split;
use ergo_mvn::segments::{FINGER_SEGMENTS, JOINT_TABLE, Segment, SegmentKind};
use ergo_mvn::{
    Body, CenterOfMass, ComMotion, DatagramCounter, Header, JointAngle, LinearKinematics, Message,
    MessageType, MetaData, QuatPose, TimeCode,
};
use nalgebra::{Matrix3, Rotation3, SVector, UnitQuaternion, Vector3};

use crate::faults::{FaultCounts, Faults, Injector};
use crate::link::Link;

/// Joint count of the simulated body.
const N: usize = whole_body::JOINTS;

/// Posture of a worker at time `t` (s).
pub type Script = Box<dyn Fn(f64) -> Posture<f64, N> + Send>;

/// Why a suit could not be built.
#[derive(Debug)]
pub enum SuitError {
    /// The anthropometry or model was refused by ergo-core.
    Model(ergo_core::Error),
    /// The rate is outside 60–240 Hz.
    Rate,
    /// More than 4 props, duplicate character IDs, or no character.
    Config(&'static str),
    /// The emitter refused a datagram.
    Wire(ergo_mvn::Error),
}

impl std::fmt::Display for SuitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SuitError::Model(e) => write!(f, "model: {e}"),
            SuitError::Rate => f.write_str("rate outside 60-240 Hz"),
            SuitError::Config(what) => write!(f, "configuration: {what}"),
            SuitError::Wire(e) => write!(f, "emit: {e}"),
        }
    }
}

impl std::error::Error for SuitError {}

impl From<ergo_core::Error> for SuitError {
    fn from(e: ergo_core::Error) -> Self {
        SuitError::Model(e)
    }
}

impl From<ergo_mvn::Error> for SuitError {
    fn from(e: ergo_mvn::Error) -> Self {
        SuitError::Wire(e)
    }
}

/// One streamed worker (an MVN character).
pub struct Character {
    /// Character ID (header byte 16).
    pub id: u8,
    /// Display name (type 12).
    pub name: String,
    /// Body dimensions of the worker.
    pub anthropometry: Anthropometry<f64>,
    /// The motion.
    pub script: Script,
    /// Number of props, 0–4, held in the right hand.
    pub props: u8,
    /// Whether gloves stream the 40 finger segments.
    pub fingers: bool,
}

impl std::fmt::Debug for Character {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Character")
            .field("id", &self.id)
            .field("name", &self.name)
            .field("props", &self.props)
            .field("fingers", &self.fingers)
            .finish_non_exhaustive()
    }
}

/// The suit's settings.
#[derive(Debug)]
pub struct SuitConfig {
    /// Sample rate, 60–240 Hz.
    pub rate_hz: f64,
    /// The characters, each with a distinct ID.
    pub characters: Vec<Character>,
    /// Split type 02 into parts of this many items (§1); `None` sends it whole.
    pub split_items: Option<u8>,
    /// Send meta data (12) every this many samples (0: never).
    pub meta_every: u32,
    /// Time of day of the stream's start (ms after midnight), for type 25.
    pub start_of_day_ms: u64,
}

struct Worker {
    character: Character,
    model: BodyModel<f64, N>,
}

/// The simulated suit: builds the datagrams of each sample.
#[derive(Debug)]
pub struct Suit {
    workers: Vec<Worker>,
    rate_hz: f64,
    split_items: Option<u8>,
    meta_every: u32,
    start_of_day_ms: u64,
    sample: u32,
    values: Injector,
}

impl std::fmt::Debug for Worker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.character.fmt(f)
    }
}

/// Central-difference step for velocities and accelerations (s).
const H: f64 = 1e-3;

/// The ergo link each body segment rides on, for the `whole_body` model.
fn link(segment: Segment) -> LinkId {
    use Segment::*;
    use whole_body::{LEFT_ARM, LEFT_LEG, LUMBAR, RIGHT_ARM, RIGHT_LEG};
    LinkId::Joint(match segment {
        Pelvis | L5 => return LinkId::Base,
        L3 | T12 | T8 | Neck | Head | RightShoulder | LeftShoulder => LUMBAR + 2,
        RightUpperArm => RIGHT_ARM + 2,
        RightForearm | RightHand => RIGHT_ARM + 3,
        LeftUpperArm => LEFT_ARM + 2,
        LeftForearm | LeftHand => LEFT_ARM + 3,
        RightUpperLeg => RIGHT_LEG + 2,
        RightLowerLeg => RIGHT_LEG + 3,
        RightFoot | RightToe => RIGHT_LEG + 5,
        LeftUpperLeg => LEFT_LEG + 2,
        LeftLowerLeg => LEFT_LEG + 3,
        LeftFoot | LeftToe => LEFT_LEG + 5,
    })
}

/// A segment's origin in the frame of the link it rides on.
fn origin(model: &BodyModel<f64, N>, a: &Anthropometry<f64>, segment: Segment) -> Vector3<f64> {
    use Segment::*;
    let lumbar = model.joints()[whole_body::LUMBAR].origin;
    // The shoulder line above the lumbar joint, in the trunk frame.
    let shoulders = model.joints()[whole_body::RIGHT_ARM].origin.z;
    let spine = |f: f64| Vector3::z() * (shoulders * f);
    let hand = |s| model.hand(s).map_or(Vector3::zeros(), |h| h.grip);
    let toe = |s| model.foot(s).map_or(Vector3::zeros(), |f| f.toe);
    match segment {
        Pelvis | RightUpperArm | RightForearm | LeftUpperArm | LeftForearm => Vector3::zeros(),
        RightUpperLeg | RightLowerLeg | RightFoot | LeftUpperLeg | LeftLowerLeg | LeftFoot => {
            Vector3::zeros()
        }
        L5 => lumbar * 0.5,
        L3 => spine(0.0),
        T12 => spine(1.0 / 3.0),
        T8 => spine(2.0 / 3.0),
        Neck | RightShoulder | LeftShoulder => spine(1.0),
        Head => spine(1.0) + Vector3::z() * (0.5 * a.head.length),
        RightHand => hand(Side::Right),
        LeftHand => hand(Side::Left),
        RightToe => toe(Side::Right),
        LeftToe => toe(Side::Left),
    }
}

/// World pose of every body segment in one posture.
struct Frame {
    position: [Vector3<f64>; 23],
    rotation: [Matrix3<f64>; 23],
    com: Vector3<f64>,
}

fn quat(r: &Matrix3<f64>) -> [f32; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    [q.w as f32, q.i as f32, q.j as f32, q.k as f32]
}

fn f32s(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl Worker {
    fn frame(&self, posture: &Posture<f64, N>) -> Result<Frame, SuitError> {
        let kin = Kinematics::compute(&self.model, posture)?;
        let a = &self.character.anthropometry;
        let mut f = Frame {
            position: [Vector3::zeros(); 23],
            rotation: [Matrix3::identity(); 23],
            com: kin.com(),
        };
        for s in Segment::ALL {
            let l = link(s);
            let missing = || SuitError::Config("segment link");
            f.rotation[s.index()] = kin.rotation(l).ok_or_else(missing)?;
            f.position[s.index()] = kin
                .point(l, &origin(&self.model, a, s))
                .ok_or_else(missing)?;
        }
        Ok(f)
    }

    fn frames(
        &self,
        posture: &dyn Fn(f64) -> Posture<f64, N>,
        t: f64,
    ) -> Result<[Frame; 3], SuitError> {
        Ok([
            self.frame(&posture(t - H))?,
            self.frame(&posture(t))?,
            self.frame(&posture(t + H))?,
        ])
    }
}

/// Velocity and acceleration from three samples `H` apart.
fn differences(
    before: &Vector3<f64>,
    now: &Vector3<f64>,
    after: &Vector3<f64>,
) -> [Vector3<f64>; 2] {
    [
        (after - before) / (2.0 * H),
        (after - 2.0 * now + before) / (H * H),
    ]
}

impl Suit {
    /// A suit streaming `config.characters`.
    pub fn new(config: SuitConfig) -> Result<Self, SuitError> {
        if !(60.0..=240.0).contains(&config.rate_hz) {
            return Err(SuitError::Rate);
        }
        if config.characters.is_empty() {
            return Err(SuitError::Config("no character"));
        }
        let mut workers = Vec::new();
        for character in config.characters {
            if character.props > 4 {
                return Err(SuitError::Config("more than 4 props"));
            }
            if workers
                .iter()
                .any(|b: &Worker| b.character.id == character.id)
            {
                return Err(SuitError::Config("duplicate character ID"));
            }
            let model = whole_body::model(&character.anthropometry)?;
            workers.push(Worker { character, model });
        }
        Ok(Self {
            workers,
            rate_hz: config.rate_hz,
            split_items: config.split_items,
            meta_every: config.meta_every,
            start_of_day_ms: config.start_of_day_ms,
            sample: 0,
            values: Injector::new(Faults::default()),
        })
    }

    /// The sample period (s).
    pub fn period(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// The sample counter of the next sample.
    pub fn next_sample(&self) -> u32 {
        self.sample
    }

    /// The model of character `id`, as the suit moves it.
    pub fn model(&self, id: u8) -> Option<&BodyModel<f64, N>> {
        self.worker(id).map(|b| &b.model)
    }

    fn worker(&self, id: u8) -> Option<&Worker> {
        self.workers.iter().find(|b| b.character.id == id)
    }

    /// The posture of character `id` at time `t`.
    pub fn posture(&self, id: u8, t: f64) -> Option<Posture<f64, N>> {
        self.worker(id).map(|b| (b.character.script)(t))
    }

    /// The value faults (those of `faults` that act before encoding: NaN
    /// and spikes, in `faults.window`) from the next sample on: per
    /// character and sample, one coordinate of one segment position of
    /// types 02 and 21; the generator restarts from `faults.seed`.
    pub fn set_faults(&mut self, faults: Faults) {
        self.values.set_faults(faults);
    }

    /// The value faults injected so far.
    #[must_use]
    pub fn fault_counts(&self) -> &FaultCounts {
        self.values.counts()
    }

    /// Every datagram of the next sample at time `t` (s), all characters,
    /// in the order 12 (when due), 02, 20, 21, 24, 25; advances the sample counter.
    ///
    /// # Errors
    /// A posture the model refuses (non-finite), or an emitter error.
    pub fn sample(&mut self, t: f64) -> Result<Vec<Vec<u8>>, SuitError> {
        self.emit(t, None)
    }

    /// Like [`sample`](Self::sample), with the postures from `posture(id,
    /// t)` (character id, time) instead of the characters' scripts: the
    /// caller hands the postures in, so a simulation stepped in one thread
    /// needs no shared worker.
    ///
    /// # Errors
    /// As [`sample`](Self::sample).
    pub fn sample_with(
        &mut self,
        t: f64,
        posture: impl Fn(u8, f64) -> Posture<f64, N>,
    ) -> Result<Vec<Vec<u8>>, SuitError> {
        self.emit(t, Some(&posture))
    }

    /// The datagrams of one sample, the postures from `posture` or else
    /// from the scripts.
    fn emit(
        &mut self,
        t: f64,
        posture: Option<&dyn Fn(u8, f64) -> Posture<f64, N>>,
    ) -> Result<Vec<Vec<u8>>, SuitError> {
        let mut values = std::mem::take(&mut self.values);
        let mut out = Vec::new();
        let result = self.workers.iter().try_for_each(|worker| {
            let (id, script) = (worker.character.id, &worker.character.script);
            let at = |t: f64| match posture {
                Some(p) => p(id, t),
                None => script(t),
            };
            self.emit_character(worker, t, &at, &mut values, &mut out)
        });
        self.values = values;
        result?;
        self.sample = self.sample.wrapping_add(1);
        Ok(out)
    }

    fn emit_character(
        &self,
        worker: &Worker,
        t: f64,
        posture: &dyn Fn(f64) -> Posture<f64, N>,
        values: &mut Injector,
        out: &mut Vec<Vec<u8>>,
    ) -> Result<(), SuitError> {
        let c = &worker.character;
        let fingers = if c.fingers { FINGER_SEGMENTS as u8 } else { 0 };
        let header = |t_: MessageType| Header {
            message_type: t_,
            sample_counter: self.sample,
            datagram_counter: DatagramCounter::SINGLE,
            // Replaced by the list length for item types; 1 for 12, 24, 25.
            item_count: 1,
            time_code: (t.max(0.0) * 1000.0) as u32,
            character_id: c.id,
            body_segments: 23,
            props: c.props,
            fingers,
        };
        let mut buf = vec![0u8; 4096];
        let push = |len: usize, buf: &[u8], out: &mut Vec<Vec<u8>>| out.push(buf[..len].to_vec());
        if self.meta_every > 0 && self.sample.is_multiple_of(self.meta_every) {
            let text = format!(
                "name:{}\ncolor:{:06X}\nxmid:{:08X}\n",
                c.name,
                0x3366cc,
                0x0012_3400 + u32::from(c.id)
            );
            let meta = MetaData::new(&text).ok_or(SuitError::Config("meta text"))?;
            let len = Message::emit_single(
                &header(MessageType::MetaData),
                &Body::MetaData(meta),
                &mut buf,
            )?;
            push(len, &buf, out);
        }
        let frames = worker.frames(posture, t)?;
        let now = &frames[1];
        let [before, mut poses, after] = frames.each_ref().map(|f| pose_items(f, c));
        // Type 21 follows the item order of type 02 (body, props, fingers; §4.7).
        let mut linear: Vec<LinearKinematics> = poses
            .iter()
            .zip(before.iter().zip(&after))
            .map(|(p, (b, a))| {
                let [v, acc] = differences(&b.1, &p.1, &a.1);
                LinearKinematics {
                    segment: p.0,
                    position: f32s(&p.1),
                    velocity: f32s(&v),
                    acceleration: f32s(&acc),
                }
            })
            .collect();
        // A faulty position is sent as such in 02 and 21 alike.
        value_faults(values, instant(t), &mut poses);
        for (l, p) in linear.iter_mut().zip(&poses) {
            l.position = f32s(&p.1);
        }
        let len = Message::emit_items(
            &header(MessageType::PoseQuaternion),
            &poses.iter().map(quat_pose).collect::<Vec<_>>(),
            &mut buf,
        )?;
        match self.split_items {
            Some(per) => {
                let mut scratch = vec![0u8; 4096];
                split(&buf[..len], per, &mut scratch, |p| out.push(p.to_vec()))?;
            }
            None => push(len, &buf, out),
        }
        let posture = posture(t);
        let len = Message::emit_items(
            &header(MessageType::JointAngles),
            &joint_items(now, &posture.q),
            &mut buf,
        )?;
        push(len, &buf, out);
        let len = Message::emit_items(&header(MessageType::LinearKinematics), &linear, &mut buf)?;
        push(len, &buf, out);
        let [v, a] = differences(&frames[0].com, &now.com, &frames[2].com);
        let com = CenterOfMass {
            position: f32s(&now.com),
            motion: Some(ComMotion {
                velocity: f32s(&v),
                acceleration: f32s(&a),
            }),
        };
        let len = Message::emit_single(
            &header(MessageType::CenterOfMass),
            &Body::CenterOfMass(com),
            &mut buf,
        )?;
        push(len, &buf, out);
        let tc = TimeCode::from_millis(self.start_of_day_ms + (t.max(0.0) * 1000.0) as u64);
        let len = Message::emit_single(
            &header(MessageType::TimeCode),
            &Body::TimeCode(tc),
            &mut buf,
        )?;
        push(len, &buf, out);
        Ok(())
    }
}

/// A pose item in f64: wire ID, position, orientation.
type PoseItem = (i32, Vector3<f64>, Matrix3<f64>);

/// `t` seconds (not negative) as an [`Instant`], to the microsecond.
fn instant(t: f64) -> Instant {
    Instant::from_micros((t.max(0.0) * 1e6).round() as u64)
}

/// The value faults of one sample on the pose positions.
fn value_faults(values: &mut Injector, now: Instant, poses: &mut [PoseItem]) {
    let mut p: Vec<f64> = poses.iter().flat_map(|p| p.1.iter().copied()).collect();
    values.values(now, &mut p);
    for (item, xyz) in poses.iter_mut().zip(p.chunks_exact(3)) {
        item.1 = Vector3::from_column_slice(xyz);
    }
}

/// The pose items in type-02 order: body segments, then props, then left
/// and right fingers.
fn pose_items(f: &Frame, c: &Character) -> Vec<PoseItem> {
    let fingers = if c.fingers { 20 } else { 0 };
    let body = Segment::ALL.iter().map(|s| (SegmentKind::Body(*s), *s));
    let props = (0..c.props).map(|n| (SegmentKind::Prop(n), Segment::RightHand));
    let left = (0..fingers).map(|n| (SegmentKind::LeftFinger(n), Segment::LeftHand));
    let right = (0..fingers).map(|n| (SegmentKind::RightFinger(n), Segment::RightHand));
    body.chain(props)
        .chain(left)
        .chain(right)
        .map(|(kind, carrier)| {
            let i = carrier.index();
            // Props and finger segments sit a little beyond the grip point, along the hand.
            let offset = match kind {
                SegmentKind::Body(_) => 0.0,
                SegmentKind::Prop(n) => 0.02 * f64::from(n + 1),
                SegmentKind::LeftFinger(n) | SegmentKind::RightFinger(n) => {
                    0.004 * f64::from(n + 1)
                }
            };
            let p = f.position[i] - f.rotation[i] * Vector3::z() * offset;
            (kind.id(c.props), p, f.rotation[i])
        })
        .collect()
}

fn quat_pose(&(segment, p, r): &PoseItem) -> QuatPose {
    QuatPose {
        segment,
        position: f32s(&p),
        orientation: quat(&r),
    }
}

/// Type-20 items for the 28 joints of §6.
fn joint_items(f: &Frame, q: &SVector<f64, N>) -> Vec<JointAngle> {
    JOINT_TABLE
        .iter()
        .enumerate()
        .map(|(index, &(_, parent, child))| {
            let group = WHOLE_BODY.iter().find(|g| g.joint == index);
            let [x, y, z] = match group {
                Some(g) => {
                    let a = |k: usize| if k < g.count { q[g.first + k] } else { 0.0 };
                    [a(1), a(2), a(0)]
                }
                None => relative_angles(f, parent, child),
            };
            JointAngle {
                parent,
                child,
                angles_deg: [x, y, z].map(|r| r.to_degrees() as f32),
            }
        })
        .collect()
}

/// ZXY angles `(x, y, z)` of the child segment relative to the parent
/// (the world for `Vertical_*`), about the lateral (−y), anterior (x) and
/// vertical (z) axes.
fn relative_angles(f: &Frame, parent: i32, child: i32) -> [f64; 3] {
    let rot = |point: i32| {
        Segment::from_id(point / 256).map_or(Matrix3::identity(), |s| f.rotation[s.index()])
    };
    let r = if parent == child {
        rot(child)
    } else {
        rot(parent).transpose() * rot(child)
    };
    let [a, b, c] = decompose(&r, [1, 0, 2]);
    [b, c, -a]
}

/// A suit streaming in real time on its own thread; stops when dropped.
#[derive(Debug)]
pub struct Streamer {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Result<(), SuitError>>>,
}

impl Streamer {
    /// Streams `suit` from 127.0.0.1 to `target` at the suit's rate, with
    /// `faults`: its value faults on the suit ([`Suit::set_faults`]), the
    /// others on the datagrams through a [`Link`], sample `k` sent at
    /// `k / rate` after the start.
    ///
    /// # Errors
    /// The socket's.
    pub fn start(mut suit: Suit, faults: Faults, target: SocketAddr) -> std::io::Result<Self> {
        let socket = UdpSocket::bind("127.0.0.1:0")?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        suit.set_faults(faults);
        let thread = std::thread::spawn(move || {
            let mut link = Link::new(faults);
            let start = std::time::Instant::now();
            let mut k = 0u32;
            while !flag.load(Ordering::Relaxed) {
                let t = f64::from(k) * suit.period();
                let due = instant(t);
                let now = Instant::from_micros(start.elapsed().as_micros() as u64);
                if now >= due {
                    for d in suit.sample(t)? {
                        link.send(due, d);
                    }
                    k += 1;
                }
                while let Some(d) = link.recv(now) {
                    // A receiver that is not (yet) listening is not the suit's fault.
                    let _ = socket.send_to(&d, target);
                }
                let next = link.next_due().map_or(due, |d| d.min(due));
                let wait = next.since(Instant::from_micros(start.elapsed().as_micros() as u64));
                std::thread::sleep(std::time::Duration::from_micros(wait.total_micros()));
            }
            Ok(())
        });
        Ok(Self {
            stop,
            thread: Some(thread),
        })
    }

    /// Stops the stream and reports how it ended.
    pub fn stop(mut self) -> Result<(), SuitError> {
        self.halt()
    }

    fn halt(&mut self) -> Result<(), SuitError> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(SuitError::Config("streamer thread panicked")),
            None => Ok(()),
        }
    }
}

impl Drop for Streamer {
    fn drop(&mut self) {
        let _ = self.halt();
    }
}

/// Scripted workers.
pub mod scripts {
    use super::*;

    /// A worker who lifts a tool from knee height to chest height and puts
    /// it back, once every `period` seconds: hips, knees and lumbar flex
    /// (feet flat, pelvis lowered so the ankles stay on the ground), both
    /// shoulders flex and the elbows bend, with a small trunk twist to the
    /// right and asymmetric arms so every joint group moves.
    pub fn lifting(a: &Anthropometry<f64>, period: f64) -> Script {
        let (thigh, shank, ankle) = (a.thigh.length, a.shank.length, a.ankle_height);
        Box::new(move |t| {
            // 0 when upright, 1 at the bottom of the lift.
            let s = 0.5 - 0.5 * (std::f64::consts::TAU * t / period).cos();
            let hip = 0.9 * s;
            let knee = 1.2 * s;
            let mut q = SVector::<f64, N>::zeros();
            for leg in [whole_body::RIGHT_LEG, whole_body::LEFT_LEG] {
                q[leg] = hip;
                q[leg + 3] = knee;
                q[leg + 4] = knee - hip;
            }
            q[whole_body::LUMBAR] = 0.5 * s;
            q[whole_body::LUMBAR + 2] = -0.1 * s;
            for (arm, k) in [(whole_body::RIGHT_ARM, 1.0), (whole_body::LEFT_ARM, 0.9)] {
                q[arm] = 0.3 + 0.6 * (1.0 - s) * k;
                q[arm + 1] = 0.1 * k;
                q[arm + 2] = 0.2 * s;
                q[arm + 3] = 1.2 - 0.5 * s * k;
            }
            // Pelvis placed so that both ankles stay at (0, ±w, ankle height).
            let shank_pitch = hip - knee;
            let x = -(thigh * hip.sin() + shank * shank_pitch.sin());
            let z = ankle + thigh * hip.cos() + shank * shank_pitch.cos();
            Posture {
                position: Vector3::new(x, 0.0, z),
                orientation: UnitQuaternion::identity(),
                q,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn suit() -> Suit {
        let a = Anthropometry::de_leva(ergo_core::body::anthropometry::Sex::Male, 80.0, 1.8)
            .expect("a");
        Suit::new(SuitConfig {
            rate_hz: 60.0,
            characters: vec![Character {
                id: 3,
                name: "s".into(),
                anthropometry: a,
                script: scripts::lifting(&a, 2.0),
                props: 0,
                fingers: false,
            }],
            split_items: None,
            meta_every: 0,
            start_of_day_ms: 0,
        })
        .expect("suit")
    }

    #[test]
    fn postures_handed_in_give_the_scripts_bytes() {
        let (mut scripted, mut handed, same) = (suit(), suit(), suit());
        for k in 0..3 {
            let t = f64::from(k) * 0.3;
            let from_caller = handed.sample_with(t, |id, t| same.posture(id, t).expect("id 3"));
            assert_eq!(
                scripted.sample(t).expect("sample"),
                from_caller.expect("sample")
            );
        }
    }

    #[test]
    fn value_faults_change_one_segment_coordinate_before_encoding() {
        let (mut clean, mut faulty) = (suit(), suit());
        faulty.set_faults(Faults {
            spike: 1.0,
            spike_size: 0.25,
            seed: 11,
            ..Faults::default()
        });
        for k in 0..5 {
            let t = f64::from(k) / 60.0;
            let (c, f) = (clean.sample(t).expect("c"), faulty.sample(t).expect("f"));
            let differing: Vec<usize> = c
                .iter()
                .zip(&f)
                .map(|(c, f)| c.iter().zip(f).filter(|(a, b)| a != b).count())
                .collect();
            // 02 and 21 carry the spiked position (one f32 each); 20, 24, 25 do not.
            assert!((1..=4).contains(&differing[0]), "{differing:?}");
            assert!((1..=4).contains(&differing[2]), "{differing:?}");
            assert_eq!([differing[1], differing[3], differing[4]], [0, 0, 0]);
        }
        assert_eq!(faulty.fault_counts().spiked, 5);
    }

    #[test]
    fn configurations_are_checked() {
        let a = Anthropometry::de_leva(ergo_core::body::anthropometry::Sex::Female, 60.0, 1.6)
            .expect("a");
        let character = |id| Character {
            id,
            name: String::new(),
            anthropometry: a,
            script: scripts::lifting(&a, 2.0),
            props: 0,
            fingers: false,
        };
        let config = |rate_hz, characters| SuitConfig {
            rate_hz,
            characters,
            split_items: None,
            meta_every: 0,
            start_of_day_ms: 0,
        };
        assert!(matches!(
            Suit::new(config(30.0, vec![character(0)])),
            Err(SuitError::Rate)
        ));
        assert!(matches!(
            Suit::new(config(60.0, vec![])),
            Err(SuitError::Config(_))
        ));
        let dup = vec![character(1), character(1)];
        assert!(matches!(
            Suit::new(config(60.0, dup)),
            Err(SuitError::Config(_))
        ));
    }
}
