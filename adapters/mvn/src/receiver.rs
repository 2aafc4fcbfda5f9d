//! A receiver over `std::net::UdpSocket` (feature `std`): one character's
//! body state, kept fresh.
//!
//! Per datagram ([`Receiver::handle`], which [`Receiver::poll`] calls with
//! what the socket returned):
//!
//! 1. A datagram from another source address than the configured one, or
//!    for another character ID (header byte 16, fact sheet §1), is counted
//!    and ignored.
//! 2. Split samples of the followed character are reassembled ([`crate::reassembly`]); the result is
//!    parsed completely ([`crate::Message::parse`]). Malformed datagrams are
//!    counted and ignored: they never touch the state.
//! 3. A type-02 sample whose counter is not newer than the last accepted one
//!    (wrapping comparison) is late or a duplicate, and is dropped, unless
//!    the stream has been silent for [`ReceiverConfig::resync_after`]: MVN
//!    resets the counter when a session starts (§2), so after a silence any
//!    counter is accepted.
//! 4. An accepted 02 sample is mapped ([`crate::mapping`]) and becomes the
//!    latest [`BodyState`]. Joint angles (20) and the CoM (24) of the same
//!    sample are attached to it whichever arrives first; those of older
//!    samples are dropped.
//!
//! Safety: [`Receiver::fresh`] returns the state only if it is younger than
//! the caller's limit, so a stalled stream, lost datagrams or a corrupt
//! stream lead to `None` (hold the robot) and never to old data presented
//! as new. Every drop is counted in [`ReceiverStats`].

use std::io;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};
use std::vec;
use std::vec::Vec;

use ergo_core::Real;
use ergo_core::body::kinematics::Posture;
use nalgebra::SVector;

use crate::header::Header;
use crate::header::{DEFAULT_PORT, Datagram};
use crate::mapping::{ComState, Mapping, SegmentPoses};
use crate::message::{Body, Message};
use crate::reassembly::{Outcome, Reassembler};

/// Largest datagram the receiver takes (the u16 payload size plus the header).
const MAX_DATAGRAM: usize = 65_535 + crate::HEADER_LEN;

/// The receiver's settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReceiverConfig {
    /// Local address to bind (default `0.0.0.0:9763`).
    pub bind: SocketAddr,
    /// Accept datagrams only from this address (any port), if set.
    pub source: Option<IpAddr>,
    /// The character (avatar) to follow.
    pub character: u8,
    /// After this long without an accepted sample, accept any sample counter.
    pub resync_after: Duration,
}

impl Default for ReceiverConfig {
    fn default() -> Self {
        Self {
            bind: SocketAddr::from(([0, 0, 0, 0], DEFAULT_PORT)),
            source: None,
            character: 0,
            resync_after: Duration::from_secs(1),
        }
    }
}

/// The body state of one sample.
#[derive(Clone, Copy, Debug)]
pub struct BodyState<T: Real, const N: usize> {
    /// Base pose and joint angles from the segment poses (type 02).
    pub posture: Posture<T, N>,
    /// Joint angles from type 20 of the same sample, if it arrived.
    pub joint_angles: Option<SVector<T, N>>,
    /// MVN's CoM of the same sample (type 24), if it arrived.
    pub com: Option<ComState<T>>,
    /// Sample counter.
    pub sample: u32,
    /// Header time code (ms on the MVN clock).
    pub time_code: u32,
    /// When the type-02 datagram was received.
    pub received: Instant,
}

impl<T: Real, const N: usize> BodyState<T, N> {
    /// Time since the sample was received.
    pub fn age(&self, now: Instant) -> Duration {
        now.saturating_duration_since(self.received)
    }
}

/// What the receiver did with one datagram.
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

/// Counters of everything the receiver saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReceiverStats {
    /// Datagrams received.
    pub datagrams: u64,
    /// From another source address.
    pub wrong_source: u64,
    /// For another character.
    pub other_character: u64,
    /// Refused by the parser or the reassembler.
    pub malformed: u64,
    /// Late or duplicate samples.
    pub late_or_duplicate: u64,
    /// Samples the mapping refused (missing segment, non-unit quaternion…).
    pub unmappable: u64,
    /// Body states published.
    pub updates: u64,
}

/// Data of a sample that arrived before its type-02 datagram.
#[derive(Clone, Copy, Debug)]
struct Early<T: Real, const N: usize> {
    sample: u32,
    joint_angles: Option<SVector<T, N>>,
    com: Option<ComState<T>>,
}

/// Whether counter `a` is after `b` (wrapping).
fn newer(a: u32, b: u32) -> bool {
    a.wrapping_sub(b).cast_signed() > 0
}

/// The UDP receiver for a body model with `N` joints.
#[derive(Debug)]
pub struct Receiver<T: Real, const N: usize> {
    socket: UdpSocket,
    config: ReceiverConfig,
    mapping: Mapping<T, N>,
    datagram: Vec<u8>,
    reassembler: Reassembler<Vec<u8>>,
    latest: Option<BodyState<T, N>>,
    early: Option<Early<T, N>>,
    stats: ReceiverStats,
}

impl<T: Real, const N: usize> Receiver<T, N> {
    /// Binds `config.bind`.
    pub fn bind(config: ReceiverConfig, mapping: Mapping<T, N>) -> io::Result<Self> {
        Ok(Self::with_socket(
            UdpSocket::bind(config.bind)?,
            config,
            mapping,
        ))
    }

    /// Uses an already bound socket (`config.bind` is then not used).
    pub fn with_socket(socket: UdpSocket, config: ReceiverConfig, mapping: Mapping<T, N>) -> Self {
        Self {
            socket,
            config,
            mapping,
            datagram: vec![0; MAX_DATAGRAM],
            reassembler: Reassembler::new(vec![0; MAX_DATAGRAM]),
            latest: None,
            early: None,
            stats: ReceiverStats::default(),
        }
    }

    /// The local address of the socket.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Maps the samples from now on with `mapping` (for example the
    /// sagittal mapping of the other side after a hand change); the latest
    /// state keeps the mapping it was made with.
    pub fn set_mapping(&mut self, mapping: Mapping<T, N>) {
        self.mapping = mapping;
    }

    /// The counters.
    pub fn stats(&self) -> ReceiverStats {
        self.stats
    }

    /// The latest body state, however old.
    pub fn latest(&self) -> Option<&BodyState<T, N>> {
        self.latest.as_ref()
    }

    /// The latest body state if it is at most `max_age` old at `now`.
    pub fn fresh(&self, max_age: Duration, now: Instant) -> Option<&BodyState<T, N>> {
        self.latest.as_ref().filter(|s| s.age(now) <= max_age)
    }

    /// Waits up to `timeout` (at least 1 ms) for one datagram and handles
    /// it; `Ok(None)` when nothing arrived.
    pub fn poll(&mut self, timeout: Duration) -> io::Result<Option<Disposition>> {
        self.socket
            .set_read_timeout(Some(timeout.max(Duration::from_millis(1))))?;
        match self.socket.recv_from(&mut self.datagram) {
            Ok((len, from)) => {
                let now = Instant::now();
                let d = core::mem::take(&mut self.datagram);
                let r = self.handle(d.get(..len).unwrap_or(&[]), from, now);
                self.datagram = d;
                Ok(Some(r))
            }
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                Ok(None)
            }
            Err(e) => Err(e),
        }
    }

    /// Handles one datagram that arrived from `from` at `now`.
    pub fn handle(&mut self, datagram: &[u8], from: SocketAddr, now: Instant) -> Disposition {
        self.stats.datagrams += 1;
        if self.config.source.is_some_and(|ip| ip != from.ip()) {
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
    fn publish(&mut self, posture: Posture<T, N>, h: &Header, now: Instant) -> Disposition {
        let mine = self.early.take().filter(|e| e.sample == h.sample_counter);
        self.latest = Some(BodyState {
            posture,
            joint_angles: mine.and_then(|e| e.joint_angles),
            com: mine.and_then(|e| e.com),
            sample: h.sample_counter,
            time_code: h.time_code,
            received: now,
        });
        self.stats.updates += 1;
        Disposition::Updated
    }

    fn attach(&mut self, sample: u32, extra: Extra<T, N>) -> Disposition {
        let latest = self.latest.as_mut();
        let slot = match latest {
            Some(s) if s.sample == sample => Some((&mut s.joint_angles, &mut s.com)),
            Some(s) if !newer(sample, s.sample) => None,
            _ => {
                let e = self.early.get_or_insert(Early {
                    sample,
                    joint_angles: None,
                    com: None,
                });
                if e.sample != sample {
                    if !newer(sample, e.sample) {
                        self.stats.late_or_duplicate += 1;
                        return Disposition::Dropped;
                    }
                    *e = Early {
                        sample,
                        joint_angles: None,
                        com: None,
                    };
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
fn late<T: Real, const N: usize>(
    latest: Option<&BodyState<T, N>>,
    config: &ReceiverConfig,
    sample: u32,
    now: Instant,
) -> bool {
    latest.is_some_and(|last| !newer(sample, last.sample) && last.age(now) < config.resync_after)
}

/// What a datagram contributes to the state.
#[derive(Clone, Copy, Debug)]
enum Decoded<T: Real, const N: usize> {
    Pose(Posture<T, N>),
    Extra(Extra<T, N>),
}

/// Joint angles or CoM for a sample.
#[derive(Clone, Copy, Debug)]
enum Extra<T: Real, const N: usize> {
    Joints(SVector<T, N>),
    Com(ComState<T>),
}
