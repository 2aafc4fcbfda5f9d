//! One character's body state from the MVN stream, sans-IO: datagrams in
//! (with their source and the caller's timestamp), body states out. No
//! socket, no clock, no allocation: firmware feeds it from its UDP stack,
//! the std `receiver` (feature `std`) from a `UdpSocket`.
//!
//! Per datagram ([`Session::handle`]):
//!
//! 1. A datagram from another source address than the configured one (or
//!    of unknown source while one is configured), or for another character
//!    ID (header byte 16, fact sheet §1), is counted and ignored.
//! 2. Split samples of the followed character are reassembled
//!    ([`crate::reassembly`], in the caller's buffer); the result is parsed
//!    completely ([`crate::Message::parse`]). Malformed datagrams are
//!    counted and ignored: they never touch the state.
//! 3. A type-02 sample whose counter is not newer than the last accepted one
//!    (wrapping comparison) is late or a duplicate, and is dropped, unless
//!    the stream has been silent for [`SessionConfig::resync_after`] (from
//!    the timestamps the caller gives): MVN resets the counter when a
//!    session starts (§2), so after a silence any counter is accepted.
//! 4. An accepted 02 sample is mapped ([`BodyMapping`]) and becomes the
//!    latest [`BodyState`]. Joint angles (20) and the CoM (24) of the same
//!    sample are attached to it whichever arrives first; those of older
//!    samples are dropped.
//!
//! Safety: [`Session::fresh`] returns the state only if it is younger than
//! the caller's limit, so a stalled stream, lost datagrams or a corrupt
//! stream lead to `None` (hold the robot) and never to old data presented
//! as new. Every drop is counted in [`SessionStats`]. What is published
//! does not depend on the hand the controller serves (see
//! [`crate::body_mapping`]).

use core::net::IpAddr;

use ergo_core::body::kinematics::Posture;
use ergo_core::time::{Duration, Instant};
use ergo_core::{Real, Side};
use nalgebra::SVector;

use crate::body_mapping::BodyMapping;
use crate::header::{Datagram, Header};
use crate::mapping::{ComState, SegmentPoses, check_segments};
use crate::message::{Body, Message};
use crate::reassembly::{Outcome, Reassembler};

/// The session's settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SessionConfig {
    /// Accept datagrams only from this address (any port), if set.
    pub source: Option<IpAddr>,
    /// The character (avatar) to follow.
    pub character: u8,
    /// After this long without an accepted sample, accept any sample counter.
    pub resync_after: Duration,
}

impl Default for SessionConfig {
    /// Any source, character 0, resynchronisation after 1 s.
    fn default() -> Self {
        Self {
            source: None,
            character: 0,
            resync_after: Duration::from_secs(1),
        }
    }
}

/// The body state of one sample: posture `P` and joint angles `J` as the
/// session's [`BodyMapping`] publishes them.
#[derive(Clone, Copy, Debug)]
pub struct BodyState<T: Real, P, J> {
    /// The posture from the segment poses (type 02).
    pub posture: P,
    /// Joint angles from type 20 of the same sample, if it arrived.
    pub joint_angles: Option<J>,
    /// MVN's CoM of the same sample (type 24), if it arrived.
    pub com: Option<ComState<T>>,
    /// The character (avatar) ID.
    pub character: u8,
    /// Sample counter.
    pub sample: u32,
    /// Header time code (ms on the MVN clock).
    pub time_code: u32,
    /// When the type-02 datagram was received (the caller's clock).
    pub received: Instant,
}

/// The state a session with mapping `M` publishes.
pub type StateOf<T, M> =
    BodyState<T, <M as BodyMapping<T>>::Posture, <M as BodyMapping<T>>::JointAngles>;

impl<T: Real, P, J> BodyState<T, P, J> {
    /// Time since the sample was received (zero if `now` is earlier).
    pub fn age(&self, now: Instant) -> Duration {
        now - self.received
    }
}

/// The state of a per-side mapping ([`SagittalPair`](crate::body_mapping::SagittalPair)):
/// `[left, right]`.
impl<T: Real, const N: usize> BodyState<T, [Posture<T, N>; 2], [SVector<T, N>; 2]> {
    /// The posture of `side`.
    pub fn posture_of(&self, side: Side) -> &Posture<T, N> {
        let [left, right] = &self.posture;
        match side {
            Side::Left => left,
            Side::Right => right,
        }
    }

    /// The type-20 joint angles of `side`, if they arrived.
    pub fn joint_angles_of(&self, side: Side) -> Option<&SVector<T, N>> {
        self.joint_angles.as_ref().map(|[left, right]| match side {
            Side::Left => left,
            Side::Right => right,
        })
    }
}

/// What the session did with one datagram.
#[must_use]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Disposition {
    /// A new body state was published.
    Updated,
    /// Joint angles or the CoM were attached to the latest state, or held for its sample.
    Attached,
    /// Part of a split sample; nothing published yet.
    Pending,
    /// Valid, but not a type the state uses (12, 13, 21, 25, …).
    Unused,
    /// Ignored: see the counters.
    Dropped,
}

/// Counters of everything the session saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SessionStats {
    /// Datagrams received.
    pub datagrams: u64,
    /// From another (or an unknown) source address.
    pub wrong_source: u64,
    /// For another character.
    pub other_character: u64,
    /// Refused by the parser or the reassembler.
    pub malformed: u64,
    /// Late or duplicate samples.
    pub late_or_duplicate: u64,
    /// Samples the mapping refused (missing segment, non-unit quaternion…).
    pub unmappable: u64,
    /// Pose samples whose segment IDs or counts contradict their header
    /// (IDs from 0, a repeated ID, more items than the header's counts):
    /// [`check_segments`].
    pub inconsistent: u64,
    /// Body states published.
    pub updates: u64,
}

/// Data of a sample that arrived before its type-02 datagram.
#[derive(Clone, Copy, Debug)]
struct Early<T: Real, J> {
    sample: u32,
    joint_angles: Option<J>,
    com: Option<ComState<T>>,
}

impl<T: Real, J> Early<T, J> {
    fn empty(sample: u32) -> Self {
        Self {
            sample,
            joint_angles: None,
            com: None,
        }
    }
}

/// Whether counter `a` is after `b` (wrapping).
fn newer(a: u32, b: u32) -> bool {
    a.wrapping_sub(b).cast_signed() > 0
}

/// The session of one character, mapped with `M`, reassembling in `B`
/// (a static array on firmware, a `Vec` under std; 65 559 bytes hold the
/// largest sample the header can describe).
#[derive(Debug)]
pub struct Session<T: Real, M: BodyMapping<T>, B> {
    config: SessionConfig,
    mapping: M,
    reassembler: Reassembler<B>,
    latest: Option<StateOf<T, M>>,
    early: Option<Early<T, M::JointAngles>>,
    stats: SessionStats,
}

impl<T: Real, M: BodyMapping<T>, B: AsRef<[u8]> + AsMut<[u8]>> Session<T, M, B> {
    /// A session before any datagram; `buffer` holds split samples while
    /// they are joined.
    pub fn new(config: SessionConfig, mapping: M, buffer: B) -> Self {
        Self {
            config,
            mapping,
            reassembler: Reassembler::new(buffer),
            latest: None,
            early: None,
            stats: SessionStats::default(),
        }
    }

    /// The settings.
    pub fn config(&self) -> &SessionConfig {
        &self.config
    }

    /// The mapping.
    pub fn mapping(&self) -> &M {
        &self.mapping
    }

    /// The counters.
    pub fn stats(&self) -> SessionStats {
        self.stats
    }

    /// The latest body state, however old.
    pub fn latest(&self) -> Option<&StateOf<T, M>> {
        self.latest.as_ref()
    }

    /// The latest body state if it is at most `max_age` old at `now`.
    pub fn fresh(&self, max_age: Duration, now: Instant) -> Option<&StateOf<T, M>> {
        self.latest.as_ref().filter(|s| s.age(now) <= max_age)
    }

    /// Handles one datagram that arrived from `from` (`None`: the stack
    /// does not say) at `now`.
    pub fn handle(&mut self, datagram: &[u8], from: Option<IpAddr>, now: Instant) -> Disposition {
        self.stats.datagrams += 1;
        if self.config.source.is_some_and(|ip| from != Some(ip)) {
            self.stats.wrong_source += 1;
            return Disposition::Dropped;
        }
        // Other characters are set aside before reassembly, so their split
        // samples never interleave with this character's.
        match Datagram::new_checked(datagram) {
            Ok(d) if d.character_id() != self.config.character => {
                self.stats.other_character += 1;
                return Disposition::Dropped;
            }
            Ok(_) => {}
            Err(_) => {
                self.stats.malformed += 1;
                return Disposition::Dropped;
            }
        }
        let whole = match self.reassembler.push(datagram) {
            Ok(Outcome::Complete(bytes)) => bytes,
            Ok(Outcome::Pending) => return Disposition::Pending,
            Err(_) => {
                self.stats.malformed += 1;
                return Disposition::Dropped;
            }
        };
        let Ok(msg) = Message::parse(whole) else {
            self.stats.malformed += 1;
            return Disposition::Dropped;
        };
        let h = msg.header;
        let decoded = match msg.body {
            Body::PoseQuaternion(items) => {
                if late(self.latest.as_ref(), &self.config, h.sample_counter, now) {
                    self.stats.late_or_duplicate += 1;
                    return Disposition::Dropped;
                }
                if check_segments(&h, items.clone()).is_err() {
                    self.stats.inconsistent += 1;
                    return Disposition::Dropped;
                }
                SegmentPoses::from_items(items)
                    .and_then(|p| self.mapping.posture(&p))
                    .map(Decoded::Pose)
            }
            Body::JointAngles(items) => self
                .mapping
                .joint_angles(items)
                .map(|q| Decoded::Extra(Extra::Joints(q))),
            Body::CenterOfMass(c) => Ok(Decoded::Extra(Extra::Com(self.mapping.com(&c)))),
            _ => return Disposition::Unused,
        };
        match decoded {
            Ok(Decoded::Pose(posture)) => self.publish(posture, &h, now),
            Ok(Decoded::Extra(extra)) => self.attach(h.sample_counter, extra),
            Err(_) => {
                self.stats.unmappable += 1;
                Disposition::Dropped
            }
        }
    }

    /// Makes `posture` the latest state, with the joint angles and CoM of
    /// its sample if they came first.
    fn publish(&mut self, posture: M::Posture, h: &Header, now: Instant) -> Disposition {
        let mine = self.early.take().filter(|e| e.sample == h.sample_counter);
        self.latest = Some(BodyState {
            posture,
            joint_angles: mine.and_then(|e| e.joint_angles),
            com: mine.and_then(|e| e.com),
            character: h.character_id,
            sample: h.sample_counter,
            time_code: h.time_code,
            received: now,
        });
        self.stats.updates += 1;
        Disposition::Updated
    }

    fn attach(&mut self, sample: u32, extra: Extra<T, M::JointAngles>) -> Disposition {
        let slot = match self.latest.as_mut() {
            Some(s) if s.sample == sample => Some((&mut s.joint_angles, &mut s.com)),
            Some(s) if !newer(sample, s.sample) => None,
            _ => {
                let e = self.early.get_or_insert(Early::empty(sample));
                if e.sample != sample {
                    if !newer(sample, e.sample) {
                        self.stats.late_or_duplicate += 1;
                        return Disposition::Dropped;
                    }
                    *e = Early::empty(sample);
                }
                Some((&mut e.joint_angles, &mut e.com))
            }
        };
        let Some((joints, com)) = slot else {
            self.stats.late_or_duplicate += 1;
            return Disposition::Dropped;
        };
        let duplicate = match extra {
            Extra::Joints(q) => joints.replace(q).is_some(),
            Extra::Com(c) => com.replace(c).is_some(),
        };
        if duplicate {
            self.stats.late_or_duplicate += 1;
            return Disposition::Dropped;
        }
        Disposition::Attached
    }
}

/// Whether a type-02 sample with counter `sample` is late or a duplicate:
/// not newer than the latest state, which is younger than `resync_after`.
fn late<T: Real, P, J>(
    latest: Option<&BodyState<T, P, J>>,
    config: &SessionConfig,
    sample: u32,
    now: Instant,
) -> bool {
    latest.is_some_and(|last| !newer(sample, last.sample) && last.age(now) < config.resync_after)
}

/// What a datagram contributes to the state.
#[derive(Clone, Copy, Debug)]
enum Decoded<T: Real, P, J> {
    Pose(P),
    Extra(Extra<T, J>),
}

/// Joint angles or CoM for a sample.
#[derive(Clone, Copy, Debug)]
enum Extra<T: Real, J> {
    Joints(J),
    Com(ComState<T>),
}
