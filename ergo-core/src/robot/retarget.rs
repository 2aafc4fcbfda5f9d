//! Retargeting the robot's goal after a worker displacement (kim2019,
//! "Robot Interaction Controller": "a delay profile of 3 s and a dead-zone
//! displacement of 5 cm for human movements were deliberately introduced in
//! robot trajectory regeneration").
//!
//! A tracked position (the worker's hand or pelvis) is compared with a
//! reference. Inside the dead zone (distance ≤ `dead_zone`) nothing happens.
//! Once it is outside, a timer starts; if the position stays outside
//! *continuously* for `delay` seconds, the reference moves to the current
//! position and [`Retarget::update`] returns it, so the caller plans a new
//! trajectory. Coming back inside the dead zone cancels the timer.
//!
//! Time is the caller's, in seconds (kernels read no clock). A sample with
//! non-finite time or position is ignored and cancels the timer (a dropout
//! is not evidence of a displacement); a time earlier than the timer's
//! start restarts the timer at that time, so a clock that jumps back can
//! only delay a retarget, never hasten it.
//!
//! # Example
//!
//! ```
//! use ergo_core::robot::retarget::Retarget;
//! use nalgebra::Vector3;
//!
//! let mut r = Retarget::<f64>::default(); // 5 cm, 3 s (kim2019)
//! r.reset(Vector3::zeros());
//! let moved = Vector3::new(0.2, 0.0, 0.0);
//! assert_eq!(r.update(10.0, moved), None); // timer starts
//! assert_eq!(r.update(12.9, moved), None);
//! assert_eq!(r.update(13.0, moved), Some(moved)); // 3 s outside
//! ```

use nalgebra::Vector3;

use crate::error::{Error, Input, non_negative};
use crate::{Real, real};

/// Dead-zone radius of kim2019 (m).
pub const DEAD_ZONE: f64 = 0.05;
/// Delay of kim2019 (s).
pub const DELAY: f64 = 3.0;

/// The dead-zone and delay filter of the retargeting (see the module
/// documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Retarget<T> {
    dead_zone: T,
    delay: T,
    reference: Option<Vector3<T>>,
    outside_since: Option<T>,
}

impl<T: Real> Default for Retarget<T> {
    /// [`DEAD_ZONE`] and [`DELAY`], no reference yet.
    fn default() -> Self {
        Self {
            dead_zone: real(DEAD_ZONE),
            delay: real(DELAY),
            reference: None,
            outside_since: None,
        }
    }
}

impl<T: Real> Retarget<T> {
    /// A filter with a dead-zone radius (m) and a delay (s), both finite and
    /// not negative, and no reference yet.
    pub fn new(dead_zone: T, delay: T) -> Result<Self, Error> {
        Ok(Self {
            dead_zone: non_negative(dead_zone, Input::Control("dead zone"))?,
            delay: non_negative(delay, Input::Duration)?,
            reference: None,
            outside_since: None,
        })
    }

    /// Sets the reference and cancels the timer.
    pub fn reset(&mut self, reference: Vector3<T>) {
        self.reference = Some(reference);
        self.outside_since = None;
    }

    /// The current reference, if any.
    pub fn reference(&self) -> Option<Vector3<T>> {
        self.reference
    }

    /// Feeds the position at time `t`; returns the new reference when one is
    /// set. Without a reference yet, the first finite position becomes the
    /// reference and is returned.
    pub fn update(&mut self, t: T, position: Vector3<T>) -> Option<Vector3<T>> {
        if !t.is_finite() || !position.iter().all(|x| x.is_finite()) {
            self.outside_since = None;
            return None;
        }
        let Some(reference) = self.reference else {
            self.reset(position);
            return Some(position);
        };
        if (position - reference).norm() <= self.dead_zone {
            self.outside_since = None;
            return None;
        }
        let since = match self.outside_since {
            Some(s) if s <= t => s,
            _ => t,
        };
        if t - since >= self.delay {
            self.reset(position);
            Some(position)
        } else {
            self.outside_since = Some(since);
            None
        }
    }
}
