//! Joint fatigue and endurance time (peternel2021 eq. 7-9).
//!
//! Each joint `i` has a fatigue index `u_i ∈ [0, 1]` that follows (eq. 7)
//!
//! - `du/dt = (1 − u) |τ| / λ` while `|τ| ≥ τ_th` (working),
//! - `du/dt = −u R / λ` while `|τ| < τ_th` (recovering),
//!
//! with a joint-specific capacity λ (N·m·s), a recovery rate R (N·m) and a
//! relax threshold τ_th (N·m). For a torque held constant over a step the
//! solution is exact:
//!
//! - working: `u(t + Δt) = 1 − (1 − u) e^(−|τ| Δt / λ)`,
//! - recovering: `u(t + Δt) = u e^(−R Δt / λ)`,
//!
//! stable for any Δt and never leaving [0, 1]. Capacity calibration (eq. 8)
//! assumes full fatigue `u_full = 0.993` (five time constants) after holding
//! `τ_calib` for `T_calib`: `λ = −|τ_calib| T_calib / ln(1 − u_full)`,
//! averaged over pairs. The endurance time (eq. 9) from `u0` to a threshold
//! `u_end` at constant `|τ|` is `T = (λ / |τ|) ln((1 − u0) / (1 − u_end))`,
//! eq. 9 itself being `u0 = 0`, `u_end = u_full`.
//!
//! **Defaults.** R = 0.5, the value peternel2021 used for every joint
//! (after Peternel et al. 2018b); `u_full = 0.993` (eq. 8). The paper gives
//! no λ or τ_th: both are per-joint parameters without defaults — calibrate λ
//! with [`calibrate`]; τ_th = 0 means the joint never recovers while loaded.
//!
//! ```
//! use ergo_core::assess::fatigue::{Fatigue, FatigueParams, calibrate};
//! use nalgebra::SVector;
//!
//! // A shoulder held 20 N·m for 60 s until exhausted, 10 N·m for 130 s:
//! let lambda = calibrate(&[(20.0, 60.0), (10.0, 130.0)])?;
//! let params = FatigueParams::new(SVector::from([lambda]), SVector::from([2.0]))?;
//! let mut f = Fatigue::<f64, 1>::rested();
//! f.step(&params, &SVector::from([15.0]), 10.0)?;
//! // Endurance of 15 N·m from here to exhaustion:
//! let t = params.endurance(0, 15.0, f.u()[0], ergo_core::assess::fatigue::FULL_FATIGUE)?;
//! assert!(t > 0.0 && t < 100.0);
//! # Ok::<(), ergo_core::Error>(())
//! ```

use nalgebra::SVector;

use crate::Real;
use crate::error::{Error, Input, finite, non_negative, positive};
use crate::real;

/// Fatigue reached after five time constants, `u_full` of peternel2021 eq. 8-9.
pub const FULL_FATIGUE: f64 = 0.993;

/// The recovery rate R of peternel2021 (0.5 for all joints).
pub const RECOVERY_RATE: f64 = 0.5;

/// Per-joint parameters of the fatigue model of `N` joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FatigueParams<T, const N: usize> {
    capacity: SVector<T, N>,
    threshold: SVector<T, N>,
    recovery: T,
}

impl<T: Real, const N: usize> FatigueParams<T, N> {
    /// Capacities λ (> 0, N·m·s) and relax thresholds τ_th (≥ 0, N·m) per
    /// joint, with the paper's recovery rate R = 0.5.
    pub fn new(capacity: SVector<T, N>, threshold: SVector<T, N>) -> Result<Self, Error> {
        Self::with_recovery(capacity, threshold, real(RECOVERY_RATE))
    }

    /// As [`FatigueParams::new`] with a recovery rate `R` (≥ 0, N·m).
    pub fn with_recovery(
        capacity: SVector<T, N>,
        threshold: SVector<T, N>,
        recovery: T,
    ) -> Result<Self, Error> {
        for i in 0..N {
            positive(capacity[i], Input::Fatigue("capacity", i))?;
            non_negative(threshold[i], Input::Fatigue("threshold", i))?;
        }
        non_negative(recovery, Input::Fatigue("recovery", 0))?;
        Ok(Self {
            capacity,
            threshold,
            recovery,
        })
    }

    /// Capacities λ.
    pub fn capacity(&self) -> &SVector<T, N> {
        &self.capacity
    }

    /// Endurance time (s) of joint `i` holding `|torque|` from fatigue `u0`
    /// until `u_end` (eq. 9 generalised): `(λ / |τ|) ln((1 − u0) / (1 − u_end))`.
    /// Zero if `u0 ≥ u_end`; +∞ if the joint is relaxed (`|τ| < τ_th`, or
    /// `τ = 0`) and so never tires.
    pub fn endurance(&self, i: usize, torque: T, u0: T, u_end: T) -> Result<T, Error> {
        let lambda = *self
            .capacity
            .get(i)
            .ok_or(Error::OutOfRange(Input::Torque(i)))?;
        let tau = finite(torque, Input::Torque(i))?.abs();
        fraction(u0, Input::Fatigue("u0", i))?;
        fraction(u_end, Input::Fatigue("u_end", i))?;
        if !(u_end < T::one()) {
            return Err(Error::OutOfRange(Input::Fatigue("u_end", i)));
        }
        if u0 >= u_end {
            return Ok(T::zero());
        }
        if tau < self.threshold[i] || tau == T::zero() {
            return Ok(T::one() / T::zero());
        }
        Ok(lambda / tau * ((T::one() - u0) / (T::one() - u_end)).ln())
    }
}

fn fraction<T: Real>(u: T, what: Input) -> Result<T, Error> {
    finite(u, what)?;
    if u < T::zero() || u > T::one() {
        return Err(Error::OutOfRange(what));
    }
    Ok(u)
}

/// The fatigue state of `N` joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fatigue<T, const N: usize> {
    u: SVector<T, N>,
}

impl<T: Real, const N: usize> Fatigue<T, N> {
    /// Every joint rested, `u = 0`.
    pub fn rested() -> Self {
        Self {
            u: SVector::zeros(),
        }
    }

    /// A state with given fatigue indices (each in [0, 1]).
    pub fn new(u: SVector<T, N>) -> Result<Self, Error> {
        for i in 0..N {
            fraction(u[i], Input::Fatigue("u", i))?;
        }
        Ok(Self { u })
    }

    /// Fatigue indices `u`.
    pub fn u(&self) -> &SVector<T, N> {
        &self.u
    }

    /// Advances every joint by `dt` (≥ 0, s) under joint torques `torque`
    /// held constant over the step, with the exact solution of eq. 7. A
    /// refused input leaves the state unchanged.
    pub fn step(
        &mut self,
        params: &FatigueParams<T, N>,
        torque: &SVector<T, N>,
        dt: T,
    ) -> Result<(), Error> {
        non_negative(dt, Input::Duration)?;
        for (i, t) in torque.iter().enumerate() {
            finite(*t, Input::Torque(i))?;
        }
        for i in 0..N {
            let tau = torque[i].abs();
            let lambda = params.capacity[i];
            self.u[i] = if tau >= params.threshold[i] {
                T::one() - (T::one() - self.u[i]) * (-(tau * dt) / lambda).exp()
            } else {
                self.u[i] * (-(params.recovery * dt) / lambda).exp()
            };
        }
        Ok(())
    }
}

/// Capacity λ from calibration pairs `(τ_calib, T_calib)` (eq. 8), the mean
/// of `−|τ_calib| T_calib / ln(1 − u_full)` over the pairs.
pub fn calibrate<T: Real>(pairs: &[(T, T)]) -> Result<T, Error> {
    if pairs.is_empty() {
        return Err(Error::Capacity { capacity: 0 });
    }
    let full: T = real(FULL_FATIGUE);
    let denominator = -(T::one() - full).ln();
    let mut sum = T::zero();
    for (k, (tau, time)) in pairs.iter().enumerate() {
        let tau = positive(tau.abs(), Input::Calibration(k))?;
        let time = positive(*time, Input::Calibration(k))?;
        sum += tau * time / denominator;
    }
    let n: T = nalgebra::convert(pairs.len() as f64);
    Ok(sum / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_9_is_eq_8_inverted() {
        let lambda = calibrate(&[(12.0f64, 40.0)]).expect("λ");
        let params =
            FatigueParams::new(SVector::from([lambda]), SVector::from([0.0])).expect("params");
        let t = params.endurance(0, 12.0, 0.0, FULL_FATIGUE).expect("T");
        assert!((t - 40.0).abs() < 1e-12);
    }
}
