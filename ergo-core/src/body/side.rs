//! The two sides of the body.

use crate::Real;

/// A side of the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The left side (+y).
    Left,
    /// The right side (−y).
    Right,
}

impl Side {
    /// Both sides, left first (the order of per-side arrays).
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// Index into per-side arrays: left 0, right 1.
    pub const fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// `+1` on the left, `−1` on the right: the sign of y for this side.
    pub fn sign<T: Real>(self) -> T {
        match self {
            Side::Left => T::one(),
            Side::Right => -T::one(),
        }
    }
}
