//! A one-way link in the caller's time: units (datagrams, CAN frames) go in
//! with [`Link::send`] at a time, the [`Faults`] act on them, and they come
//! out with [`Link::recv`] once due, in order of due time and first in,
//! first out among equal times. Nothing here sleeps or reads a clock, so a
//! simulation stepped in virtual time is exact; the real-time wrappers put
//! the same link in front of a real socket (a thread sends what is due), so
//! faults act the same in both modes.
//!
//! ```
//! use ergo_core::time::{Duration, Instant};
//! use ergo_hal_sim::faults::Faults;
//! use ergo_hal_sim::link::Link;
//!
//! let mut link = Link::new(Faults {
//!     delay: Duration::from_micros(500),
//!     seed: 7,
//!     ..Faults::default()
//! });
//! let t = Instant::from_millis(1);
//! link.send(t, vec![1, 2, 3]);
//! let due = link.next_due().expect("queued");
//! assert!(due >= t && due <= t + Duration::from_micros(500));
//! assert_eq!(link.recv(due), Some(vec![1, 2, 3]));
//! assert_eq!(link.recv(due), None);
//! assert_eq!(link.counts().delivered, 1);
//! ```

use std::collections::BTreeMap;

use ergo_core::time::Instant;

use crate::faults::{FaultCounts, Faults, Injector, Payload};

/// A unit handed out by [`Link::recv_delivery`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Delivery<P> {
    /// The unit.
    pub unit: P,
    /// Which [`Link::send`] it came from (0 for the first).
    pub index: u64,
    /// When it was due: its arrival time.
    pub due: Instant,
    /// Neither corrupted nor truncated.
    pub intact: bool,
}

#[derive(Clone, Debug)]
struct Queued<P> {
    unit: P,
    index: u64,
    due: Instant,
    intact: bool,
}

/// A one-way link with faults (module docs).
#[derive(Clone, Debug)]
pub struct Link<P = Vec<u8>> {
    injector: Injector,
    /// By due time, then by insertion order.
    queue: BTreeMap<(Instant, u64), Queued<P>>,
    /// A held-back unit and its number of copies.
    held: Option<(Queued<P>, u8)>,
    sends: u64,
    inserted: u64,
}

impl<P: Payload> Link<P> {
    /// A link injecting `faults`, empty.
    #[must_use]
    pub fn new(faults: Faults) -> Self {
        Self {
            injector: Injector::new(faults),
            queue: BTreeMap::new(),
            held: None,
            sends: 0,
            inserted: 0,
        }
    }

    /// The faults.
    #[must_use]
    pub fn faults(&self) -> &Faults {
        self.injector.faults()
    }

    /// Other faults from the next unit on, the generator restarted from
    /// their seed; what is queued stays queued, the counters go on.
    pub fn set_faults(&mut self, faults: Faults) {
        self.injector.set_faults(faults);
    }

    /// The counters.
    #[must_use]
    pub fn counts(&self) -> &FaultCounts {
        self.injector.counts()
    }

    /// The value faults of this link's [`Faults`] on one message at `now`,
    /// for the simulator that feeds it ([`Injector::values`]).
    pub fn values(&mut self, now: Instant, values: &mut [f64]) {
        self.injector.values(now, values);
    }

    /// Sends `unit` at `now`: the faults act, and what survives is queued
    /// with its due time (a held-back unit is released behind it).
    pub fn send(&mut self, now: Instant, mut unit: P) {
        let index = self.sends;
        self.sends += 1;
        let fate = self.injector.decide(now, &mut unit, self.held.is_none());
        if fate.copies == 0 {
            return;
        }
        let queued = Queued {
            unit,
            index,
            due: now + fate.delay,
            intact: fate.intact,
        };
        if fate.hold_back {
            self.held = Some((queued, fate.copies));
            return;
        }
        let due = queued.due;
        self.push(queued, fate.copies);
        if let Some((mut held, copies)) = self.held.take() {
            held.due = held.due.max(due);
            self.push(held, copies);
        }
    }

    fn push(&mut self, q: Queued<P>, copies: u8) {
        for _ in 1..copies {
            self.queue.insert((q.due, self.inserted), q.clone());
            self.inserted += 1;
        }
        self.queue.insert((q.due, self.inserted), q);
        self.inserted += 1;
    }

    /// The next unit due by `now`, if any.
    pub fn recv(&mut self, now: Instant) -> Option<P> {
        self.recv_delivery(now).map(|d| d.unit)
    }

    /// The next unit due by `now` with where and when it came from.
    pub fn recv_delivery(&mut self, now: Instant) -> Option<Delivery<P>> {
        let entry = self.queue.first_entry().filter(|e| e.key().0 <= now)?;
        let q = entry.remove();
        self.injector.counts_mut().delivered += 1;
        Some(Delivery {
            unit: q.unit,
            index: q.index,
            due: q.due,
            intact: q.intact,
        })
    }

    /// When the next queued unit is due; `None` if nothing is queued (a
    /// held-back unit waits for the next send or [`Link::flush`]).
    #[must_use]
    pub fn next_due(&self) -> Option<Instant> {
        self.queue.first_key_value().map(|(k, _)| k.0)
    }

    /// Releases a held-back unit at its own due time (the end of a stream,
    /// with no next unit to wait for).
    pub fn flush(&mut self) {
        if let Some((held, copies)) = self.held.take() {
            self.push(held, copies);
        }
    }

    /// Whether nothing is queued or held back.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.queue.is_empty() && self.held.is_none()
    }
}

#[cfg(test)]
mod tests {
    use ergo_core::time::Duration;

    use super::*;
    use crate::faults::Window;

    fn all<P: Payload>(link: &mut Link<P>, now: Instant) -> Vec<P> {
        std::iter::from_fn(|| link.recv(now)).collect()
    }

    #[test]
    fn without_faults_units_pass_in_order_when_due() {
        let mut link = Link::new(Faults::default());
        link.send(Instant::from_millis(2), vec![2]);
        link.send(Instant::from_millis(1), vec![1]);
        link.send(Instant::from_millis(2), vec![3]);
        assert_eq!(link.recv(Instant::ZERO), None);
        assert_eq!(link.next_due(), Some(Instant::from_millis(1)));
        assert_eq!(all(&mut link, Instant::from_millis(5)), [[1], [2], [3]]);
        assert!(link.is_empty());
        let c = link.counts();
        assert_eq!((c.sent, c.delivered), (3, 3));
    }

    #[test]
    fn faults_repeat_for_a_seed_and_are_counted() {
        let faults = Faults {
            loss: 0.1,
            corrupt: 0.1,
            truncate: 0.1,
            duplicate: 0.1,
            reorder: 0.1,
            delay: Duration::from_micros(300),
            stall: Some(Window::new(
                Instant::from_millis(50),
                Instant::from_millis(60),
            )),
            seed: 42,
            ..Faults::default()
        };
        let run = || {
            let mut link = Link::new(faults);
            let mut out = Vec::new();
            for k in 0..200u64 {
                let now = Instant::from_micros(500 * k);
                link.send(now, vec![k as u8; 20]);
                out.extend(std::iter::from_fn(|| link.recv_delivery(now)));
            }
            link.flush();
            out.extend(std::iter::from_fn(|| {
                link.recv_delivery(Instant::from_millis(1000))
            }));
            (out, *link.counts())
        };
        let (a, c) = run();
        assert_eq!(a, run().0, "same seed, same faults");
        assert_eq!(c.stalled, 20, "sends at 50.0, 50.5, … 59.5 ms");
        assert!(c.lost > 5 && c.corrupted > 5 && c.truncated > 5, "{c:?}");
        assert!(
            c.duplicated > 5 && c.reordered > 5 && c.delayed > 100,
            "{c:?}"
        );
        assert_eq!(c.delivered, c.sent - c.stalled - c.lost + c.duplicated);
        assert_eq!(a.len() as u64, c.delivered);
        assert!(a.windows(2).all(|w| w[0].due <= w[1].due), "in due order");
        let damaged = a.iter().filter(|d| !d.intact).count() as u64;
        assert!(damaged >= c.corrupted.max(c.truncated));
        assert!(a.iter().any(|d| d.unit.len() < 20));
        assert!(a.windows(2).any(|w| w[1].index < w[0].index), "reordered");
    }

    #[test]
    fn a_held_back_unit_follows_the_next_one() {
        let mut link = Link::new(Faults {
            reorder: 1.0,
            ..Faults::default()
        });
        let t = Instant::from_millis(1);
        link.send(t, vec![1]);
        assert_eq!(link.next_due(), None, "held back");
        link.send(t + Duration::from_millis(1), vec![2]);
        let now = Instant::from_millis(3);
        assert_eq!(all(&mut link, now), [[2], [1]]);
        link.send(now, vec![3]);
        assert!(!link.is_empty());
        link.flush();
        assert_eq!(all(&mut link, now), [[3]]);
    }

    #[test]
    fn faults_act_only_in_their_window() {
        let mut link = Link::new(Faults {
            loss: 1.0,
            window: Some(Window::new(
                Instant::from_millis(1),
                Instant::from_millis(2),
            )),
            ..Faults::default()
        });
        for ms in 0..4 {
            link.send(Instant::from_millis(ms), vec![ms as u8]);
        }
        assert_eq!(all(&mut link, Instant::from_millis(9)), [[0], [2], [3]]);
        assert_eq!(link.counts().lost, 1);
    }
}
