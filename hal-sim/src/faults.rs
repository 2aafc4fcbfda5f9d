//! One fault vocabulary for every simulator: what can go wrong with a
//! datagram or a CAN frame on its way ([`Faults`], acted out by a
//! [`Link`](crate::link::Link)), and with a value a simulator measures
//! before it encodes it; one [`Injector`] draws them from one seeded
//! [`Rng`] and counts them in one [`FaultCounts`].
//!
//! Per unit (datagram or frame) sent at time `t`:
//! - inside the [`stall`](Faults::stall) window nothing is sent (a stalled
//!   stream, a silent node);
//! - inside the activity [`window`](Faults::window) (always, if `None`), in
//!   this order: **loss** (dropped), **corruption** (one bit flipped),
//!   **truncation** (cut to a uniform length shorter than it was),
//!   **delay** (uniform in `[0, delay]`), **duplication** (sent twice, both
//!   at the same time), **reordering** (held back and sent after the next
//!   unit, not before its own due time).
//!
//! **Value faults** act where a simulator chooses (an LBR joint position,
//! a suit segment position, the hand's position feedback): once per
//! message, inside the activity window, one of the values is replaced by
//! NaN with probability [`nan`](Faults::nan), or else offset by
//! `±`[`spike_size`](Faults::spike_size) with probability
//! [`spike`](Faults::spike), before the message is encoded.
//!
//! Each decision is drawn only when its probability is positive, from two
//! streams of the seed (one for the units, one for the values), so a run
//! repeats exactly for a seed, and turning one fault on leaves the pattern
//! of the others alone. Probabilities at or below 0 (or NaN) never act, at
//! or above 1 always.

use embedded_can::Frame;
use ergo_core::time::{Duration, Instant};
use ergo_softhand::CanFrame;

use crate::rng::Rng;

/// A span of the caller's time, `[from, to)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// First instant inside.
    pub from: Instant,
    /// First instant after.
    pub to: Instant,
}

impl Window {
    /// All of time.
    pub const ALWAYS: Self = Self {
        from: Instant::ZERO,
        to: Instant::from_micros(u64::MAX),
    };

    /// `[from, to)`.
    #[must_use]
    pub const fn new(from: Instant, to: Instant) -> Self {
        Self { from, to }
    }

    /// `[from, to)` in seconds after the epoch (to the microsecond;
    /// negative or NaN times are the epoch).
    #[must_use]
    pub fn from_secs_f64(from: f64, to: f64) -> Self {
        let at = |s: f64| Instant::from_micros((s.max(0.0) * 1e6).round() as u64);
        Self::new(at(from), at(to))
    }

    /// Whether `t` is inside.
    #[must_use]
    pub fn contains(&self, t: Instant) -> bool {
        self.from <= t && t < self.to
    }
}

/// The faults to inject (module docs); `Faults::default()` injects none.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Faults {
    /// Probability that a unit is dropped.
    pub loss: f64,
    /// Largest extra delay of a unit, uniform in `[0, delay]`.
    pub delay: Duration,
    /// Probability that a unit is sent twice.
    pub duplicate: f64,
    /// Probability that a unit is held back and sent after the next one.
    pub reorder: f64,
    /// Probability that one bit of a unit is flipped.
    pub corrupt: f64,
    /// Probability that a unit is cut short.
    pub truncate: f64,
    /// Nothing is sent in this window.
    pub stall: Option<Window>,
    /// Probability per message that a value is replaced by NaN.
    pub nan: f64,
    /// Probability per message that a value is offset by a spike.
    pub spike: f64,
    /// Size of a spike, in the value's unit (added or subtracted).
    pub spike_size: f64,
    /// The faults other than the stall act in this window only; `None`:
    /// always.
    pub window: Option<Window>,
    /// Seed of the generator.
    pub seed: u64,
}

impl Faults {
    /// Whether the faults other than the stall act at `t`.
    #[must_use]
    pub fn active(&self, t: Instant) -> bool {
        self.window.is_none_or(|w| w.contains(t))
    }

    /// Whether the stream is stalled at `t`.
    #[must_use]
    pub fn stalled(&self, t: Instant) -> bool {
        self.stall.is_some_and(|w| w.contains(t))
    }
}

/// What an [`Injector`] (and the [`Link`](crate::link::Link) around it) did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FaultCounts {
    /// Units handed to the link.
    pub sent: u64,
    /// Units (copies included) handed out by the link.
    pub delivered: u64,
    /// Units dropped.
    pub lost: u64,
    /// Units withheld in a stall.
    pub stalled: u64,
    /// Units with a bit flipped.
    pub corrupted: u64,
    /// Units cut short.
    pub truncated: u64,
    /// Units delayed by more than zero.
    pub delayed: u64,
    /// Units sent twice.
    pub duplicated: u64,
    /// Units held back behind the next one.
    pub reordered: u64,
    /// Values replaced by NaN.
    pub nan: u64,
    /// Values offset by a spike.
    pub spiked: u64,
}

/// What a link carries: a datagram or a CAN frame.
pub trait Payload: Clone {
    /// Length in bytes (of the data field, for a CAN frame).
    fn len(&self) -> usize;

    /// Whether it has no bytes to corrupt or cut.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flips bit `bit` (`0..8 × len`, LSB first within each byte).
    fn flip_bit(&mut self, bit: usize);

    /// Cuts it to its first `len` bytes.
    fn truncate(&mut self, len: usize);
}

impl Payload for Vec<u8> {
    fn len(&self) -> usize {
        self.len()
    }

    fn flip_bit(&mut self, bit: usize) {
        if let Some(b) = self.get_mut(bit / 8) {
            *b ^= 1 << (bit % 8);
        }
    }

    fn truncate(&mut self, len: usize) {
        Vec::truncate(self, len);
    }
}

impl Payload for CanFrame {
    fn len(&self) -> usize {
        self.data().len()
    }

    fn flip_bit(&mut self, bit: usize) {
        let mut data = [0; 8];
        let n = self.data().len().min(8);
        data[..n].copy_from_slice(&self.data()[..n]);
        if let Some(b) = data.get_mut(bit / 8) {
            *b ^= 1 << (bit % 8);
        }
        if let Some(f) = CanFrame::new(self.id(), &data[..n]) {
            *self = f;
        }
    }

    fn truncate(&mut self, len: usize) {
        let data = self.data();
        if let Some(f) = CanFrame::new(self.id(), &data[..len.min(data.len())]) {
            *self = f;
        }
    }
}

/// What happens to one unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Fate {
    /// Copies to queue: 0 (lost or stalled), 1 or 2.
    pub copies: u8,
    /// Extra delay.
    pub delay: Duration,
    /// Hold it back behind the next unit.
    pub hold_back: bool,
    /// Neither corrupted nor truncated.
    pub intact: bool,
}

/// Stream of the seed for the unit decisions.
const UNIT_STREAM: u64 = 0;
/// Stream of the seed for the value faults.
const VALUE_STREAM: u64 = 1;

/// Draws the faults of one [`Faults`] and counts them.
#[derive(Clone, Debug)]
pub struct Injector {
    faults: Faults,
    units: Rng,
    values: Rng,
    counts: FaultCounts,
}

impl Default for Injector {
    /// An injector of no faults.
    fn default() -> Self {
        Self::new(Faults::default())
    }
}

impl Injector {
    /// An injector of `faults`, counters at zero.
    #[must_use]
    pub fn new(faults: Faults) -> Self {
        Self {
            faults,
            units: Rng::stream(faults.seed, UNIT_STREAM),
            values: Rng::stream(faults.seed, VALUE_STREAM),
            counts: FaultCounts::default(),
        }
    }

    /// The faults.
    #[must_use]
    pub fn faults(&self) -> &Faults {
        &self.faults
    }

    /// Other faults from now on, the generator restarted from their seed;
    /// the counters go on.
    pub fn set_faults(&mut self, faults: Faults) {
        *self = Self {
            counts: self.counts,
            ..Self::new(faults)
        };
    }

    /// The counters.
    #[must_use]
    pub fn counts(&self) -> &FaultCounts {
        &self.counts
    }

    pub(crate) fn counts_mut(&mut self) -> &mut FaultCounts {
        &mut self.counts
    }

    /// The value faults of one message at `now` (module docs): at most one
    /// of `values` is replaced by NaN or offset by a spike.
    pub fn values(&mut self, now: Instant, values: &mut [f64]) {
        let f = self.faults;
        if values.is_empty() || !f.active(now) {
            return;
        }
        let n = values.len() as u64;
        if self.values.chance(f.nan) {
            let i = self.values.below(n) as usize;
            if let Some(x) = values.get_mut(i) {
                *x = f64::NAN;
                self.counts.nan += 1;
            }
        } else if self.values.chance(f.spike) {
            let i = self.values.below(n) as usize;
            let size = if self.values.chance(0.5) {
                f.spike_size
            } else {
                -f.spike_size
            };
            if let Some(x) = values.get_mut(i) {
                *x += size;
                self.counts.spiked += 1;
            }
        }
    }

    /// The fate of `unit`, sent at `now`; corrupts or cuts it in place.
    /// `may_hold`: nothing is held back yet, so this one may be.
    pub(crate) fn decide<P: Payload>(
        &mut self,
        now: Instant,
        unit: &mut P,
        may_hold: bool,
    ) -> Fate {
        let f = self.faults;
        let c = &mut self.counts;
        let r = &mut self.units;
        c.sent += 1;
        let mut fate = Fate {
            copies: 1,
            delay: Duration::ZERO,
            hold_back: false,
            intact: true,
        };
        if f.stalled(now) {
            c.stalled += 1;
            return Fate { copies: 0, ..fate };
        }
        if !f.active(now) {
            return fate;
        }
        if r.chance(f.loss) {
            c.lost += 1;
            return Fate { copies: 0, ..fate };
        }
        if !unit.is_empty() && r.chance(f.corrupt) {
            unit.flip_bit(r.below(8 * unit.len() as u64) as usize);
            fate.intact = false;
            c.corrupted += 1;
        }
        if !unit.is_empty() && r.chance(f.truncate) {
            unit.truncate(r.below(unit.len() as u64) as usize);
            fate.intact = false;
            c.truncated += 1;
        }
        let max = f.delay.total_micros();
        if max > 0 {
            fate.delay = Duration::from_micros(r.below(max + 1));
            c.delayed += u64::from(fate.delay > Duration::ZERO);
        }
        if r.chance(f.duplicate) {
            fate.copies = 2;
            c.duplicated += 1;
        }
        if may_hold && r.chance(f.reorder) {
            fate.hold_back = true;
            c.reordered += 1;
        }
        fate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payloads_flip_one_bit_and_truncate() {
        let mut v = vec![0u8; 3];
        v.flip_bit(9);
        assert_eq!(v, [0, 2, 0]);
        Payload::truncate(&mut v, 1);
        assert_eq!(v, [0]);
        let mut f = CanFrame::standard(0x185, &[1, 2, 3]).expect("frame");
        f.flip_bit(16);
        assert_eq!(f.data(), [1, 2, 2]);
        Payload::truncate(&mut f, 2);
        assert_eq!(f.data(), [1, 2]);
        assert_eq!(f.id(), CanFrame::standard(0x185, &[]).expect("frame").id());
    }

    #[test]
    fn value_faults_hit_one_value_inside_the_window() {
        let faults = Faults {
            nan: 0.3,
            spike: 0.5,
            spike_size: 10.0,
            window: Some(Window::new(
                Instant::from_millis(10),
                Instant::from_millis(20),
            )),
            ..Faults::default()
        };
        let mut inj = Injector::new(faults);
        let mut outside = [1.0; 4];
        inj.values(Instant::from_millis(20), &mut outside);
        assert_eq!(outside.map(f64::to_bits), [1f64.to_bits(); 4]);
        for k in 0..100 {
            let mut v = [1.0; 4];
            inj.values(Instant::from_micros(10_000 + k), &mut v);
            let changed = v.iter().filter(|x| x.to_bits() != 1f64.to_bits()).count();
            assert!(changed <= 1, "{v:?}");
            assert!(
                v.iter()
                    .all(|x| x.is_nan() || [1.0, 11.0, -9.0].contains(x))
            );
        }
        let c = inj.counts();
        assert!(c.nan > 15 && c.spiked > 15, "{c:?}");
        assert_eq!(c.sent, 0);
    }
}
