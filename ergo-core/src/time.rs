//! Time as data: a monotonic timestamp and a span, in microseconds.
//!
//! Nothing in ergo reads a clock. The caller (a firmware timer, `std`'s
//! `Instant`, a simulator's virtual clock) stamps each input with an
//! [`Instant`], and every decision that depends on time — staleness of a
//! body state, retry delays, retargeting, a push's duration — is made from
//! those stamps, so a recorded run replays to the same decisions.
//!
//! Microseconds in a `u64` last 584 000 years and keep the resolution of a
//! 1 kHz cycle exactly; arithmetic saturates instead of wrapping or
//! panicking.

use core::fmt;
use core::ops::{Add, Sub};

/// A point on the caller's monotonic clock, in microseconds since an epoch
/// the caller chooses (boot, the start of a run).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Instant {
    micros: u64,
}

/// A span of time in microseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Duration {
    micros: u64,
}

impl Instant {
    /// The epoch.
    pub const ZERO: Self = Self { micros: 0 };

    /// `micros` microseconds after the epoch.
    pub const fn from_micros(micros: u64) -> Self {
        Self { micros }
    }

    /// `millis` milliseconds after the epoch.
    pub const fn from_millis(millis: u64) -> Self {
        Self {
            micros: millis.saturating_mul(1000),
        }
    }

    /// Microseconds since the epoch.
    pub const fn total_micros(self) -> u64 {
        self.micros
    }

    /// Seconds since the epoch, as a float (exact below 2⁵³ µs, 285 years).
    pub fn secs_f64(self) -> f64 {
        self.micros as f64 * 1e-6
    }

    /// The time from `earlier` to `self`, zero if `earlier` is later.
    pub const fn since(self, earlier: Instant) -> Duration {
        Duration {
            micros: self.micros.saturating_sub(earlier.micros),
        }
    }
}

impl Duration {
    /// No time.
    pub const ZERO: Self = Self { micros: 0 };

    /// `micros` microseconds.
    pub const fn from_micros(micros: u64) -> Self {
        Self { micros }
    }

    /// `millis` milliseconds.
    pub const fn from_millis(millis: u64) -> Self {
        Self {
            micros: millis.saturating_mul(1000),
        }
    }

    /// `secs` seconds.
    pub const fn from_secs(secs: u64) -> Self {
        Self {
            micros: secs.saturating_mul(1_000_000),
        }
    }

    /// The span in microseconds.
    pub const fn total_micros(self) -> u64 {
        self.micros
    }

    /// The span in seconds, as a float.
    pub fn secs_f64(self) -> f64 {
        self.micros as f64 * 1e-6
    }
}

impl Add<Duration> for Instant {
    type Output = Instant;

    fn add(self, d: Duration) -> Instant {
        Instant {
            micros: self.micros.saturating_add(d.micros),
        }
    }
}

impl Sub<Duration> for Instant {
    type Output = Instant;

    fn sub(self, d: Duration) -> Instant {
        Instant {
            micros: self.micros.saturating_sub(d.micros),
        }
    }
}

impl Sub for Instant {
    type Output = Duration;

    /// The span from `rhs` to `self`, zero if `rhs` is later ([`Instant::since`]).
    fn sub(self, rhs: Instant) -> Duration {
        self.since(rhs)
    }
}

impl Add for Duration {
    type Output = Duration;

    fn add(self, d: Duration) -> Duration {
        Duration {
            micros: self.micros.saturating_add(d.micros),
        }
    }
}

impl fmt::Display for Instant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}.{:06} s",
            self.micros / 1_000_000,
            self.micros % 1_000_000
        )
    }
}

impl fmt::Display for Duration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}.{:06} s",
            self.micros / 1_000_000,
            self.micros % 1_000_000
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_saturates() {
        let t = Instant::from_millis(5);
        assert_eq!(t - Instant::from_millis(7), Duration::ZERO);
        assert_eq!(t - Duration::from_secs(1), Instant::ZERO);
        assert_eq!(
            Instant::from_micros(u64::MAX) + Duration::from_micros(1),
            Instant::from_micros(u64::MAX)
        );
        assert_eq!((t + Duration::from_micros(250)).total_micros(), 5_250);
        assert_eq!(
            Instant::from_millis(1_500).since(t),
            Duration::from_millis(1_495)
        );
    }

    #[test]
    fn prints_seconds() {
        extern crate std;
        use std::format;
        assert_eq!(format!("{}", Instant::from_micros(2_000_042)), "2.000042 s");
    }
}
